/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    What a force term is (OpenFOAM forceSuSp-style, docs/model.md section
    4): per segment an implicit part, the coefficients of the uniaxial
    tensors
        A = aA I + bA z z^T   (translation, multiplies u - v)
        C = aC I + bC z z^T   (rotation, multiplies Omega - w)
    and an explicit torque T^E of the fluid (summed with C Omega), plus an
    explicit force (summed after A u) and torque (after C Omega + T^E).
    The step solves, per segment (2.18-2.20),
        (m/dt + A) v = m/dt v_{n-1} + A u + F,
        (Idot + I/dt + C) w = I/dt w_{n-1} + C Omega + T^E + T.

    A term is a struct of static functions (all optional, TermBase's do
    nothing), each templated on the segment view S (the lane type: S::D a
    scalar or a SIMD pack of lanes, S::V its 3-vector):
        selected(terms)                 the runtime selection (ForceTerms)
        inputError(terms, in)           message for a missing input, or null
        prepare(terms, s)               shared per-segment values (s.zxEz)
        coefficients(terms, s, sums)    implicit part and T^E (fluid terms)
        force(terms, s, F)              explicit force
        torque(terms, s, T)             explicit torque
    and fluid: its explicit parts act from the fluid (they go into the
    step's fluidForce/fluidTorque outputs; A, C and T^E always do).

    The segment view S gives (read only, except zxEz in prepare):
        c            the SegmentConstants of the segment (d, l, m, volume,
                     the resistance functions res, and the constants the
                     existing terms keep there)
        fluid        the Fluid (rho_f, nu): a new term can form its
                     coefficients from c, fluid and ForceTerms' coefficients
                     (per segment, scalar work shared by the lanes) without
                     a new SegmentConstants field
        z, v, w      axis, velocity, angular velocity at n-1 (S::V)
        u, Omega     fluid velocity and angular velocity (S::V)
        rel          u - v (S::V);  zz  |z|^2 (S::D)
        zxEz         z x (E z), zero unless a term's prepare sets it
        in           the FiberStepInput of the step
        E(a)         E a (S::V)
        input(a)     this segment's value of the per-segment array a[N]
        constant(x)  the Vec3 x on every lane
        all(x)       the double x on every lane (static)
        eachLane(x, f)  f(x_l) on every lane l, f a scalar function of a
                     double (static; for a term's scalar correlation)

    Not a header of its own: included (through forceTerms.hxx) in the
    namespace of each kernel copy, no include guard.

\*---------------------------------------------------------------------------*/

//- The per-segment sums of the terms' implicit parts
template<class D, class V>
struct TermSums
{
    D aA, bA;       //!< A = aA I + bA z z^T
    D aC, bC;       //!< C = aC I + bC z z^T
    V TE;           //!< explicit torque of the fluid
};

//- Default (empty) parts of a term
struct TermBase
{
    static const bool fluid = false;

    static const char* inputError(const ForceTerms&, const FiberStepInput&)
    {
        return nullptr;
    }

    template<class S>
    static FOAMFIBER_INLINE void prepare(const ForceTerms&, S&)
    {}

    template<class S, class A>
    static FOAMFIBER_INLINE void coefficients(const ForceTerms&, const S&, A&)
    {}

    template<class S, class V>
    static FOAMFIBER_INLINE void force(const ForceTerms&, const S&, V&)
    {}

    template<class S, class V>
    static FOAMFIBER_INLINE void torque(const ForceTerms&, const S&, V&)
    {}
};

//- The end of a TermList: never selected
struct TermEnd
:
    public TermBase
{
    static bool selected(const ForceTerms&) { return false; }
};

//- Compile-time list of terms: each pass calls the selected terms' parts
//  in list order (the order of the sums)
template<class... Ts>
struct TermList;

//- The empty list: no parts (TermBase's), no fluid parts
template<>
struct TermList<>
:
    public TermBase
{
    template<class S, class V>
    static FOAMFIBER_INLINE void fluidForce(const ForceTerms&, const S&, V&)
    {}

    template<class S, class V>
    static FOAMFIBER_INLINE void fluidTorque(const ForceTerms&, const S&, V&)
    {}
};

template<class T, class... Ts>
struct TermList<T, Ts...>
{
    typedef TermList<Ts...> Rest;

    //- The first missing input of a selected term, or null
    static const char* inputError(const ForceTerms& t, const FiberStepInput& in)
    {
        const char* e = T::selected(t) ? T::inputError(t, in) : nullptr;
        return e ? e : Rest::inputError(t, in);
    }

    template<class S>
    static FOAMFIBER_INLINE void prepare(const ForceTerms& t, S& s)
    {
        if (T::selected(t))
        {
            T::prepare(t, s);
        }
        Rest::prepare(t, s);
    }

    template<class S, class A>
    static FOAMFIBER_INLINE void coefficients
    (
        const ForceTerms& t,
        const S& s,
        A& a
    )
    {
        if (T::selected(t))
        {
            T::coefficients(t, s, a);
        }
        Rest::coefficients(t, s, a);
    }

    template<class S, class V>
    static FOAMFIBER_INLINE void force(const ForceTerms& t, const S& s, V& F)
    {
        if (T::selected(t))
        {
            T::force(t, s, F);
        }
        Rest::force(t, s, F);
    }

    template<class S, class V>
    static FOAMFIBER_INLINE void torque(const ForceTerms& t, const S& s, V& M)
    {
        if (T::selected(t))
        {
            T::torque(t, s, M);
        }
        Rest::torque(t, s, M);
    }

    //- The explicit forces of the fluid terms only (the outputs)
    template<class S, class V>
    static FOAMFIBER_INLINE void fluidForce
    (
        const ForceTerms& t,
        const S& s,
        V& F
    )
    {
        if (T::fluid && T::selected(t))
        {
            T::force(t, s, F);
        }
        Rest::fluidForce(t, s, F);
    }

    //- The explicit torques of the fluid terms only (the outputs; T^E is
    //  in the sums)
    template<class S, class V>
    static FOAMFIBER_INLINE void fluidTorque
    (
        const ForceTerms& t,
        const S& s,
        V& M
    )
    {
        if (T::fluid && T::selected(t))
        {
            T::torque(t, s, M);
        }
        Rest::fluidTorque(t, s, M);
    }
};

// ************************************************************************* //
