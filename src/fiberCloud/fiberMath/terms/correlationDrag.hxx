/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Finite-Reynolds drag of a segment (docs/model.md section 14): raises the
    viscous (Stokes) drag of the equivalent spheroid (viscousDrag, which it
    needs and follows in the list) to the drag of a long cylinder at the
    segment Reynolds numbers of the slip u - v at the segment centre,
        Re_n = |P_perp (u - v)| d/nu,   Re_t = |z.(u - v)| d/nu,
    per direction the larger of the two drags per unit length:
        c_n = max(3 pi eta Y^A,  eta g_n(Re_n))      (normal)
        c_t = max(3 pi eta X^A,  eta g_t(Re_t))      (tangential)
        A = l [c_n (I - zz) + c_t zz]
    with g_n, g_t the cylinder correlations of cylinderDrag.hpp (Kaplun,
    White; boundary-layer C_t = 4 Re_t^(-1/2)). The Stokes drag of the
    finite segment holds while the Oseen length nu/|u - v| exceeds the
    segment; the infinite cylinder's drag (whose log is cut by the Oseen
    length instead of the length) takes over where it is the larger
    (Khayat & Cox 1989: the cross-over at Re l/d of order one).
    The rotation about the normal axes and the strain-rate torque of the
    viscous drag are scaled by the same normal ratio f_n = c_n/(3 pi eta Y^A)
    (the cross-flow principle, as dynamicDrag scales its torque with the
    centre's v_perp; Jeffery's lambda = Y^H/Y^C is unchanged); the axial
    rotation keeps its Stokes coefficient. Below both cross-overs the
    coefficients are viscousDrag's exactly (f_n = 1).

    A term of forceTerms.hxx (see termBase.hxx); no include guard.

\*---------------------------------------------------------------------------*/

struct CorrelationDrag
:
    public TermBase
{
    static const bool fluid = true;

    static bool selected(const ForceTerms& t) { return t.correlationDrag; }

    //- On viscousDrag's sums (aA = 3 pi eta l Y^A, bA = 3 pi eta l
    //  (X^A - Y^A), aC = pi eta l^3 Y^C, bC, T^E): A = c_n l I + (c_t - c_n)
    //  l zz; C_perp and T^E times f_n
    template<class S, class A>
    static FOAMFIBER_INLINE void coefficients
    (
        const ForceTerms&,
        const S& s,
        A& a
    )
    {
        typedef typename S::D D;
        typedef typename S::V V;
        const double etaL = s.fluid.eta()*s.c.l;
        const double dNu = s.c.d/s.fluid.nu;
        const double cnS = s.c.aY;
        const double ctS = s.c.aY + s.c.aXmY;
        const D relT = dot(s.z, s.rel);
        const V relN = s.rel - relT*s.z;

        // f_n = c_n/c_n^S and c_t l per lane (the correlations are scalar)
        const D fn = S::eachLane
        (
            dot(relN, relN),
            [&](const double un2)
            {
                const double c =
                    etaL*cylinderDrag::normal(dNu*std::sqrt(un2));
                return c > cnS ? c/cnS : 1.0;
            }
        );
        const D ct = S::eachLane
        (
            relT*relT,
            [&](const double ut2)
            {
                const double c =
                    etaL*cylinderDrag::tangential(dNu*std::sqrt(ut2));
                return c > ctS ? c : ctS;
            }
        );
        const D cn = fn*cnS;
        a.aA = cn;
        a.bA = ct - cn;
        const D aC = fn*a.aC;
        a.bC = (a.aC + a.bC) - aC;
        a.aC = aC;
        a.TE = fn*a.TE;
    }
};

// ************************************************************************* //
