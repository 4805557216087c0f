/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The lane kernel of FiberStepper::stepBlock (fiberBlockStep.cpp includes
    it twice: for the x86-64 baseline, and under the AVX2 target with
    FOAMFIBER_KERNEL_AVX2 defined, each copy in its own namespace). Not a
    header of its own: no include guard.

\*---------------------------------------------------------------------------*/

// * * * * * * * * * * * * * * * Lane packs  * * * * * * * * * * * * * * * //

typedef double v2d __attribute__((vector_size(16)));
typedef long long v2i __attribute__((vector_size(16)));

//- A SIMD register type: its lanes, lane mask type and square root
template<class V> struct Reg;

template<> struct Reg<v2d>
{
    enum { lanes = 2 };
    typedef v2i I;
    static FOAMFIBER_INLINE v2d sqrt(const v2d a)
    {
#if defined(__SSE2__)
        return _mm_sqrt_pd(a);
#else
        return v2d{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
    }
};

#if defined(FOAMFIBER_KERNEL_AVX2)
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));

template<> struct Reg<v4d>
{
    enum { lanes = 4 };
    typedef v4i I;
    static FOAMFIBER_INLINE v4d sqrt(const v4d a)
    {
        return _mm256_sqrt_pd(a);
    }
};
#endif

//- K registers V: K Reg<V>::lanes fibres, one per lane
template<class V, int K>
struct Pack
{
    V p[K];
};

template<class V, int K>
FOAMFIBER_INLINE Pack<V, K> splat(const double s)
{
    Pack<V, K> r;
    for (int k = 0; k < K; ++k)
    {
        for (int j = 0; j < Reg<V>::lanes; ++j)
        {
            r.p[k][j] = s;
        }
    }
    return r;
}

//- The number of lanes of a value type and a value on every lane
template<class D> struct Lanes;

template<> struct Lanes<double>
{
    enum { value = 1 };
    static FOAMFIBER_INLINE double all(const double s) { return s; }
    static FOAMFIBER_INLINE double load(const double* a) { return a[0]; }
};

template<class V, int K> struct Lanes<Pack<V, K>>
{
    enum { value = Reg<V>::lanes*K };
    static FOAMFIBER_INLINE Pack<V, K> all(const double s)
    {
        return splat<V, K>(s);
    }

    //- Lane l from a[l]
    static FOAMFIBER_INLINE Pack<V, K> load(const double* a)
    {
        Pack<V, K> r;
        for (int k = 0; k < K; ++k)
        {
            for (int j = 0; j < Reg<V>::lanes; ++j)
            {
                r.p[k][j] = a[Reg<V>::lanes*k + j];
            }
        }
        return r;
    }
};

#define FOAMFIBER_PACK_BINARY(OP)                                             \
template<class V, int K>                                                      \
FOAMFIBER_INLINE Pack<V, K> operator OP                                       \
(const Pack<V, K>& a, const Pack<V, K>& b)                                    \
{                                                                             \
    Pack<V, K> r;                                                             \
    for (int k = 0; k < K; ++k) { r.p[k] = a.p[k] OP b.p[k]; }                \
    return r;                                                                 \
}                                                                             \
template<class V, int K>                                                      \
FOAMFIBER_INLINE Pack<V, K> operator OP(const double a, const Pack<V, K>& b)  \
{                                                                             \
    const Pack<V, K> s = splat<V, K>(a);                                      \
    Pack<V, K> r;                                                             \
    for (int k = 0; k < K; ++k) { r.p[k] = s.p[k] OP b.p[k]; }                \
    return r;                                                                 \
}                                                                             \
template<class V, int K>                                                      \
FOAMFIBER_INLINE Pack<V, K> operator OP(const Pack<V, K>& a, const double b)  \
{                                                                             \
    const Pack<V, K> s = splat<V, K>(b);                                      \
    Pack<V, K> r;                                                             \
    for (int k = 0; k < K; ++k) { r.p[k] = a.p[k] OP s.p[k]; }                \
    return r;                                                                 \
}                                                                             \
template<class V, int K>                                                      \
FOAMFIBER_INLINE Pack<V, K>& operator OP##=                                   \
(Pack<V, K>& a, const Pack<V, K>& b)                                          \
{                                                                             \
    for (int k = 0; k < K; ++k) { a.p[k] = a.p[k] OP b.p[k]; }                \
    return a;                                                                 \
}                                                                             \
template<class V, int K>                                                      \
FOAMFIBER_INLINE Pack<V, K>& operator OP##=(Pack<V, K>& a, const double b)    \
{                                                                             \
    const Pack<V, K> s = splat<V, K>(b);                                      \
    for (int k = 0; k < K; ++k) { a.p[k] = a.p[k] OP s.p[k]; }                \
    return a;                                                                 \
}

FOAMFIBER_PACK_BINARY(+)
FOAMFIBER_PACK_BINARY(-)
FOAMFIBER_PACK_BINARY(*)
FOAMFIBER_PACK_BINARY(/)

#undef FOAMFIBER_PACK_BINARY

template<class V, int K>
FOAMFIBER_INLINE Pack<V, K> operator-(const Pack<V, K>& a)
{
    Pack<V, K> r;
    for (int k = 0; k < K; ++k)
    {
        r.p[k] = -a.p[k];
    }
    return r;
}

//- Lane masks (all bits set where true)
template<class V, int K>
struct Mask
{
    typename Reg<V>::I p[K];
};

template<class V, int K>
FOAMFIBER_INLINE Mask<V, K> operator<(const Pack<V, K>& a, const Pack<V, K>& b)
{
    Mask<V, K> m;
    for (int k = 0; k < K; ++k)
    {
        m.p[k] = a.p[k] < b.p[k];
    }
    return m;
}

template<class V, int K>
FOAMFIBER_INLINE Mask<V, K> operator<(const Pack<V, K>& a, const double b)
{
    return a < splat<V, K>(b);
}

template<class V, int K>
FOAMFIBER_INLINE Mask<V, K> operator>(const Pack<V, K>& a, const double b)
{
    return splat<V, K>(b) < a;
}

//- m ? a : b, lane by lane
template<class V, int K>
FOAMFIBER_INLINE Pack<V, K> select
(
    const Mask<V, K>& m,
    const Pack<V, K>& a,
    const Pack<V, K>& b
)
{
    typedef typename Reg<V>::I I;
    Pack<V, K> r;
    for (int k = 0; k < K; ++k)
    {
        const I ia = reinterpret_cast<I>(a.p[k]);
        const I ib = reinterpret_cast<I>(b.p[k]);
        const I ir = (ia & m.p[k]) | (ib & ~m.p[k]);
        r.p[k] = reinterpret_cast<V>(ir);
    }
    return r;
}

FOAMFIBER_INLINE double select(const bool m, const double a, const double b)
{
    return m ? a : b;
}

template<class V, int K>
FOAMFIBER_INLINE bool lane(const Mask<V, K>& m, const int l)
{
    return m.p[l/Reg<V>::lanes][l % Reg<V>::lanes] != 0;
}

FOAMFIBER_INLINE bool lane(const bool m, int) { return m; }

template<class V, int K>
FOAMFIBER_INLINE double lane(const Pack<V, K>& a, const int l)
{
    return a.p[l/Reg<V>::lanes][l % Reg<V>::lanes];
}

FOAMFIBER_INLINE double lane(const double a, int) { return a; }

template<class V, int K>
FOAMFIBER_INLINE void setLane(Pack<V, K>& a, const int l, const double x)
{
    a.p[l/Reg<V>::lanes][l % Reg<V>::lanes] = x;
}

FOAMFIBER_INLINE void setLane(double& a, int, const double x) { a = x; }

template<class V, int K>
FOAMFIBER_INLINE Pack<V, K> sqrtOf(const Pack<V, K>& a)
{
    Pack<V, K> r;
    for (int k = 0; k < K; ++k)
    {
        r.p[k] = Reg<V>::sqrt(a.p[k]);
    }
    return r;
}

FOAMFIBER_INLINE double sqrtOf(const double a) { return std::sqrt(a); }

//- |a| (the sign bit cleared)
template<class V, int K>
FOAMFIBER_INLINE Pack<V, K> absOf(const Pack<V, K>& a)
{
    typedef typename Reg<V>::I I;
    I mask;
    for (int j = 0; j < Reg<V>::lanes; ++j)
    {
        mask[j] = 0x7fffffffffffffffLL;
    }
    Pack<V, K> r;
    for (int k = 0; k < K; ++k)
    {
        const I ia = reinterpret_cast<I>(a.p[k]) & mask;
        r.p[k] = reinterpret_cast<V>(ia);
    }
    return r;
}

FOAMFIBER_INLINE double absOf(const double a) { return std::abs(a); }

//- b > a ? b : a, as "if (b > a) a = b"
template<class D>
FOAMFIBER_INLINE D maxOf(const D& a, const D& b)
{
    return select(a < b, b, a);
}

//- b < a ? b : a, as std::min(a, b)
template<class D>
FOAMFIBER_INLINE D minOf(const D& a, const D& b)
{
    return select(b < a, b, a);
}


// * * * * * * * * * * * * * * 3-vectors of lanes  * * * * * * * * * * * * //

template<class D>
struct V3
{
    D x, y, z;
};

template<class D>
FOAMFIBER_INLINE V3<D> v3(const D& x, const D& y, const D& z)
{
    V3<D> r;
    r.x = x; r.y = y; r.z = z;
    return r;
}

template<class D>
FOAMFIBER_INLINE V3<D> zero3()
{
    const D o = Lanes<D>::all(0.0);
    return v3(o, o, o);
}

template<class D>
FOAMFIBER_INLINE V3<D> operator+(const V3<D>& a, const V3<D>& b)
{
    return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}

template<class D>
FOAMFIBER_INLINE V3<D> operator-(const V3<D>& a, const V3<D>& b)
{
    return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}

template<class D>
FOAMFIBER_INLINE V3<D> operator-(const V3<D>& a)
{
    return v3(-a.x, -a.y, -a.z);
}

template<class D>
FOAMFIBER_INLINE V3<D> operator*(const D& s, const V3<D>& a)
{
    return v3(s*a.x, s*a.y, s*a.z);
}

template<class V, int K>
FOAMFIBER_INLINE V3<Pack<V, K>> operator*
(
    const double s,
    const V3<Pack<V, K>>& a
)
{
    return v3(s*a.x, s*a.y, s*a.z);
}

template<class D>
FOAMFIBER_INLINE V3<D>& operator+=(V3<D>& a, const V3<D>& b)
{
    a.x += b.x; a.y += b.y; a.z += b.z;
    return a;
}

template<class D>
FOAMFIBER_INLINE D dot(const V3<D>& a, const V3<D>& b)
{
    return a.x*b.x + a.y*b.y + a.z*b.z;
}

template<class D>
FOAMFIBER_INLINE V3<D> cross(const V3<D>& a, const V3<D>& b)
{
    return v3(a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x);
}

template<class D>
FOAMFIBER_INLINE D norm(const V3<D>& a)
{
    return sqrtOf(dot(a, a));
}

//- Symmetric 3x3 of lanes
template<class D>
struct Sym3
{
    D xx, xy, xz, yy, yz, zz;
};

//- a I + b z z^T
template<class D>
FOAMFIBER_INLINE Sym3<D> uniaxial(const D& a, const D& b, const V3<D>& z)
{
    Sym3<D> s;
    s.xx = a + b*z.x*z.x;
    s.xy = b*z.x*z.y;
    s.xz = b*z.x*z.z;
    s.yy = a + b*z.y*z.y;
    s.yz = b*z.y*z.z;
    s.zz = a + b*z.z*z.z;
    return s;
}

//- (a I + b zz)^{-1} = (1/a) I - b/(a (a + b |z|^2)) zz: (pa, pb)
template<class D>
FOAMFIBER_INLINE void uniaxialInverse
(
    const D& a,
    const D& b,
    const D& zz,
    D& pa,
    D& pb
)
{
    const D apb = a + b*zz;
    const D inv = 1.0/(a*apb);
    pa = apb*inv;
    pb = -b*inv;
}

template<class D>
FOAMFIBER_INLINE Sym3<D> operator+(const Sym3<D>& a, const Sym3<D>& b)
{
    Sym3<D> s;
    s.xx = a.xx + b.xx; s.xy = a.xy + b.xy; s.xz = a.xz + b.xz;
    s.yy = a.yy + b.yy; s.yz = a.yz + b.yz; s.zz = a.zz + b.zz;
    return s;
}

template<class D>
FOAMFIBER_INLINE Sym3<D> operator-(const Sym3<D>& a, const Sym3<D>& b)
{
    Sym3<D> s;
    s.xx = a.xx - b.xx; s.xy = a.xy - b.xy; s.xz = a.xz - b.xz;
    s.yy = a.yy - b.yy; s.yz = a.yz - b.yz; s.zz = a.zz - b.zz;
    return s;
}

template<class D>
FOAMFIBER_INLINE V3<D> mul(const Sym3<D>& s, const V3<D>& a)
{
    return v3
    (
        s.xx*a.x + s.xy*a.y + s.xz*a.z,
        s.xy*a.x + s.yy*a.y + s.yz*a.z,
        s.xz*a.x + s.yz*a.y + s.zz*a.z
    );
}

//- Inverse by cofactors (as small::inverse)
template<class D>
FOAMFIBER_INLINE Sym3<D> inverse(const Sym3<D>& a)
{
    const D c00 = a.yy*a.zz - a.yz*a.yz;
    const D c01 = a.xz*a.yz - a.xy*a.zz;
    const D c02 = a.xy*a.yz - a.xz*a.yy;
    const D invDet = 1.0/(a.xx*c00 + a.xy*c01 + a.xz*c02);
    Sym3<D> s;
    s.xx = c00*invDet;
    s.xy = c01*invDet;
    s.xz = c02*invDet;
    s.yy = (a.xx*a.zz - a.xz*a.xz)*invDet;
    s.yz = (a.xy*a.xz - a.xx*a.yz)*invDet;
    s.zz = (a.xx*a.yy - a.xy*a.xy)*invDet;
    return s;
}

//- General 3x3 (row-major)
template<class D>
struct M3
{
    D a[9];
};

//- G H for symmetric G, H (as small::mul)
template<class D>
FOAMFIBER_INLINE M3<D> mul(const Sym3<D>& G, const Sym3<D>& H)
{
    M3<D> m;
    m.a[0] = G.xx*H.xx + G.xy*H.xy + G.xz*H.xz;
    m.a[1] = G.xx*H.xy + G.xy*H.yy + G.xz*H.yz;
    m.a[2] = G.xx*H.xz + G.xy*H.yz + G.xz*H.zz;
    m.a[3] = G.xy*H.xx + G.yy*H.xy + G.yz*H.xz;
    m.a[4] = G.xy*H.xy + G.yy*H.yy + G.yz*H.yz;
    m.a[5] = G.xy*H.xz + G.yy*H.yz + G.yz*H.zz;
    m.a[6] = G.xz*H.xx + G.yz*H.xy + G.zz*H.xz;
    m.a[7] = G.xz*H.xy + G.yz*H.yy + G.zz*H.yz;
    m.a[8] = G.xz*H.xz + G.yz*H.yz + G.zz*H.zz;
    return m;
}

template<class D>
FOAMFIBER_INLINE V3<D> mul(const M3<D>& m, const V3<D>& v)
{
    return v3
    (
        m.a[0]*v.x + m.a[1]*v.y + m.a[2]*v.z,
        m.a[3]*v.x + m.a[4]*v.y + m.a[5]*v.z,
        m.a[6]*v.x + m.a[7]*v.y + m.a[8]*v.z
    );
}

//- Upper triangle of L H (as small::mulSym)
template<class D>
FOAMFIBER_INLINE Sym3<D> mulSym(const M3<D>& L, const Sym3<D>& H)
{
    Sym3<D> s;
    s.xx = L.a[0]*H.xx + L.a[1]*H.xy + L.a[2]*H.xz;
    s.xy = L.a[0]*H.xy + L.a[1]*H.yy + L.a[2]*H.yz;
    s.xz = L.a[0]*H.xz + L.a[1]*H.yz + L.a[2]*H.zz;
    s.yy = L.a[3]*H.xy + L.a[4]*H.yy + L.a[5]*H.yz;
    s.yz = L.a[3]*H.xz + L.a[4]*H.yz + L.a[5]*H.zz;
    s.zz = L.a[6]*H.xz + L.a[7]*H.yz + L.a[8]*H.zz;
    return s;
}


// * * * * * * * * * * * * * Gather and scatter  * * * * * * * * * * * * * //

//- Lane l of v from a[idx[l]]
template<class D>
FOAMFIBER_INLINE V3<D> gather(const Vec3* a, const int* idx)
{
    const int W = Lanes<D>::value;
    double t[3][W];
    for (int l = 0; l < W; ++l)
    {
        const double* p = a[idx[l]].data();
        t[0][l] = p[0];
        t[1][l] = p[1];
        t[2][l] = p[2];
    }
    return v3(Lanes<D>::load(t[0]), Lanes<D>::load(t[1]), Lanes<D>::load(t[2]));
}

template<class D>
FOAMFIBER_INLINE void scatter(const V3<D>& v, Vec3* a, const int* idx)
{
    for (int l = 0; l < Lanes<D>::value; ++l)
    {
        double* p = a[idx[l]].data();
        p[0] = lane(v.x, l);
        p[1] = lane(v.y, l);
        p[2] = lane(v.z, l);
    }
}

//- E a, E of lane l from flow[idx[l]].E (column-major)
template<class D>
FOAMFIBER_INLINE V3<D> mulE(const SegmentFlow* flow, const int* idx, const V3<D>& a)
{
    const int W = Lanes<D>::value;
    double t[9][W];
    for (int l = 0; l < W; ++l)
    {
        const double* p = flow[idx[l]].E.data();
        for (int k = 0; k < 9; ++k)
        {
            t[k][l] = p[k];
        }
    }
    D e[9];
    for (int k = 0; k < 9; ++k)
    {
        e[k] = Lanes<D>::load(t[k]);
    }
    return v3
    (
        e[0]*a.x + e[3]*a.y + e[6]*a.z,
        e[1]*a.x + e[4]*a.y + e[7]*a.z,
        e[2]*a.x + e[5]*a.y + e[8]*a.z
    );
}

template<class D>
FOAMFIBER_INLINE V3<D> bcast(const Vec3& a)
{
    return v3(Lanes<D>::all(a(0)), Lanes<D>::all(a(1)), Lanes<D>::all(a(2)));
}


// * * * * * * * * * * * * * * * * Rotation * * * * * * * * * * * * * * * * //

//- sin(a) and 1 - cos(a), as sinOneMinusCos of fiberStepper.cpp: the
//  Taylor series (Horner) for |a| < 0.1, the library otherwise; the series
//  is evaluated on every lane with a replaced by 0 where |a| >= 0.1 (no
//  overflow), those lanes then from the library
template<class D>
FOAMFIBER_INLINE void sinOneMinusCos(const D& a, D& sa, D& omc)
{
    const auto small = absOf(a) < 0.1;
    const D as = select(small, a, Lanes<D>::all(0.0));
    const D a2 = as*as;
    sa = as*(1.0 - a2*(1.0/6.0)*(1.0 - a2*(1.0/20.0)*(1.0 - a2*(1.0/42.0)
        *(1.0 - a2*(1.0/72.0)*(1.0 - a2*(1.0/110.0))))));
    omc = 0.5*a2*(1.0 - a2*(1.0/12.0)*(1.0 - a2*(1.0/30.0)
        *(1.0 - a2*(1.0/56.0)*(1.0 - a2*(1.0/90.0)
        *(1.0 - a2*(1.0/132.0))))));
    for (int l = 0; l < Lanes<D>::value; ++l)
    {
        if (!lane(small, l))
        {
            const double al = lane(a, l);
            setLane(sa, l, std::sin(al));
            setLane(omc, l, 1.0 - std::cos(al));
        }
    }
}


// * * * * * * * * * * * * * * * * Work data  * * * * * * * * * * * * * * * //

template<class D>
struct SegWork
{
    V3<D> r, z, v, w;       //!< the state (gathered, scattered at the end)
    V3<D> s, b, lZb, hv;    //!< as FiberStepper::SegmentWork
    D ka, pa, pb;
    D relSqr;               //!< |u - v|^2 at the start
    Sym3<D> PmR;            //!< P_i - R_i
    Sym3<D> negPpR;         //!< -(P_i + R_i)
};

template<class D>
struct JointWork
{
    Sym3<D> S, Sinv;
    V3<D> V, Vp, X;
};

//- The fluid's part of a segment, for the outputs fluidForce, fluidTorque
//  (as FiberStepper::HydroWork)
template<class D>
struct HydroLanes
{
    D aA, bA, aC, bC;
    V3<D> TE, FE, u, Om;
};


// * * * * * * * * * * * * * * * * Force terms  * * * * * * * * * * * * * * //

#define FOAMFIBER_TERM_BODIES
#include "forceTerms.hxx"
#undef FOAMFIBER_TERM_BODIES

//- The segment view of the terms (termBase.hxx): segment i of the fibres
//  of the lanes
template<class L>
struct LaneSegment
{
    typedef L D;
    typedef V3<L> V;

    const SegmentConstants& c;
    const Fluid& fluid;
    const FiberStepInput& in;
    const SegmentFlow* flow;
    const int* idx;             //!< lane l: flow and state at idx[l]
    const int* fidx;            //!< lane l: Fext, Text at fidx[l]
    V z, v, w, u, Omega, rel, zxEz;
    D zz;

    LaneSegment
    (
        const SegmentConstants& c_,
        const Fluid& fluid_,
        const FiberStepInput& in_,
        const SegmentFlow* flow_,
        const int* idx_,
        const int* fidx_
    )
    :
        c(c_), fluid(fluid_), in(in_), flow(flow_), idx(idx_), fidx(fidx_)
    {}

    static FOAMFIBER_INLINE D all(const double x) { return Lanes<D>::all(x); }
    template<class F>
    static FOAMFIBER_INLINE D eachLane(const D& x, F f)
    {
        D r = x;
        for (int l = 0; l < Lanes<D>::value; ++l)
        {
            setLane(r, l, f(lane(x, l)));
        }
        return r;
    }
    static FOAMFIBER_INLINE V zero() { return zero3<D>(); }
    FOAMFIBER_INLINE V E(const V& a) const { return mulE(flow, idx, a); }
    FOAMFIBER_INLINE V input(const Vec3* a) const { return gather<D>(a, fidx); }
    FOAMFIBER_INLINE V constant(const Vec3& x) const { return bcast<D>(x); }
};

#include "segmentSystem.hxx"



// * * * * * * * * * * * * * * * * The kernel * * * * * * * * * * * * * * * //

//- One step of Lanes<D>::value fibres (lane l: fibre fib[l] of the block),
//  the operations of FiberStepper::stepOnce for a free chain, in its order
template<class D>
FOAMFIBER_INLINE void stepLanes
(
    const ModelOptions& opts,
    const FiberStepInput& in,
    const double dt,
    const FiberBlock& blk,
    const int* fib,
    double* work
)
{
    const int W = Lanes<D>::value;
    const ForceTerms& t = opts.terms;
    const int N = in.N;
    const int n = N - 1;
    const SegmentConstants* c = in.c;

    SegWork<D>* sw = reinterpret_cast<SegWork<D>*>(work);
    JointWork<D>* jw = reinterpret_cast<JointWork<D>*>(sw + N);
    HydroLanes<D>* hy = reinterpret_cast<HydroLanes<D>*>(jw + N);

    const double invDt = 1.0/dt;
    const bool fluidOut = blk.fluidForce || blk.fluidTorque;

    int base[16];       // fibre offsets
    int fOff[16];       // offsets of Fext, Text
    for (int l = 0; l < W; ++l)
    {
        base[l] = fib[l]*N;
        fOff[l] = fib[l]*blk.forceStride;
    }

    // ---- Per segment: s_i, b_i, M_i^{-1}, K_i^{-1}, R_i (section 6) ----
    for (int i = 0; i < N; ++i)
    {
        const SegmentConstants& ci = c[i];
        SegWork<D>& wk = sw[i];
        int idx[16];
        int fidx[16];
        for (int l = 0; l < W; ++l)
        {
            idx[l] = base[l] + i;
            fidx[l] = fOff[l] + i;
        }

        double tu[6][16];
        for (int l = 0; l < W; ++l)
        {
            const SegmentFlow& fl = blk.flow[idx[l]];
            const double* pu = fl.u.data();
            const double* po = fl.Omega.data();
            for (int k = 0; k < 3; ++k)
            {
                tu[k][l] = pu[k];
                tu[3 + k][l] = po[k];
            }
        }
        const V3<D> ui = v3
        (
            Lanes<D>::load(tu[0]), Lanes<D>::load(tu[1]), Lanes<D>::load(tu[2])
        );
        const V3<D> Om = v3
        (
            Lanes<D>::load(tu[3]), Lanes<D>::load(tu[4]), Lanes<D>::load(tu[5])
        );
        wk.r = gather<D>(blk.r, idx);
        wk.z = gather<D>(blk.z, idx);
        wk.v = gather<D>(blk.v, idx);
        wk.w = gather<D>(blk.w, idx);
        const V3<D>& zi = wk.z;
        const V3<D>& vi = wk.v;
        const V3<D> rel = ui - vi;
        const D zz = dot(zi, zi);
        wk.relSqr = dot(rel, rel);

        // The force terms, M^{-1}, s, K^{-1}, b, R (segmentSystem.hxx), as
        // in stepOnce
        LaneSegment<D> sg(ci, opts.fluid, in, blk.flow, idx, fidx);
        sg.z = zi;
        sg.v = vi;
        sg.w = wk.w;
        sg.u = ui;
        sg.Omega = Om;
        sg.rel = rel;
        sg.zz = zz;
        sg.zxEz = zero3<D>();
        SegmentRhs<D, V3<D>> o;
        segmentRhs(t, invDt, sg, o);
        wk.pa = o.pa;
        wk.pb = o.pb;
        wk.s = o.s;
        if (fluidOut)
        {
            HydroLanes<D>& hw = hy[i];
            hw.aA = o.a.aA;
            hw.bA = o.a.bA;
            hw.aC = o.a.aC;
            hw.bC = o.a.bC;
            hw.TE = o.a.TE;
            hw.FE = zero3<D>();
            Terms::fluidForce(t, sg, hw.FE);
            Terms::fluidTorque(t, sg, hw.TE);
            hw.u = ui;
            hw.Om = Om;
        }
        segmentInverse(t, sg, o, wk.ka, wk.hv, wk.b, wk.lZb, wk.PmR, wk.negPpR);
    }

    // ---- Joint system (2.27; section 6) by symmetric block Thomas ----
    //  (the operations of solveSymmetricBlockTridiagonal), off-diagonal
    //  blocks O_k = -(P_{k+1} + R_{k+1})
    for (int k = 0; k < n; ++k)
    {
        jw[k].S = sw[k].PmR + sw[k+1].PmR;
        jw[k].V = -(sw[k].s - sw[k].lZb - sw[k+1].s - sw[k+1].lZb);
    }
    if (n > 0)
    {
        jw[0].Sinv = inverse(jw[0].S);
        jw[0].Vp = jw[0].V;
        for (int k = 1; k < n; ++k)
        {
            const Sym3<D>& O = sw[k].negPpR;
            const M3<D> L = mul(O, jw[k-1].Sinv);
            jw[k].Sinv = inverse(jw[k].S - mulSym(L, O));
            jw[k].Vp = jw[k].V - mul(L, jw[k-1].Vp);
        }
        jw[n-1].X = mul(jw[n-1].Sinv, jw[n-1].Vp);
        for (int k = n-2; k >= 0; --k)
        {
            jw[k].X = mul(jw[k].Sinv, jw[k].Vp - mul(sw[k+1].negPpR, jw[k+1].X));
        }
    }

    // ---- Velocities (section 6) ----
    for (int i = 0; i < N; ++i)
    {
        SegWork<D>& wk = sw[i];
        const V3<D>& zi = wk.z;
        const V3<D> Xlo = (i > 0) ? jw[i-1].X : zero3<D>();
        const V3<D> Xhi = (i < n) ? jw[i].X : zero3<D>();
        const V3<D> dX = Xhi - Xlo;
        wk.v = wk.s + wk.pa*dX + (wk.pb*dot(zi, dX))*zi;
        const V3<D> y = cross(zi, Xhi + Xlo);
        wk.w = wk.b + c[i].halfL*(wk.ka*y + dot(zi, y)*wk.hv);
        if (fluidOut)
        {
            // F_h = A (u - v_n) + F^E, T_h = C (Omega - w_n) + T^E, as
            // FiberStepper::fluidOutputs
            const HydroLanes<D>& hw = hy[i];
            int idx[16];
            for (int l = 0; l < W; ++l)
            {
                idx[l] = base[l] + i;
            }
            if (blk.fluidForce)
            {
                const V3<D> relV = hw.u - wk.v;
                scatter
                (
                    (hw.aA*relV + (hw.bA*dot(zi, relV))*zi) + hw.FE,
                    blk.fluidForce, idx
                );
            }
            if (blk.fluidTorque)
            {
                const V3<D> relW = hw.Om - wk.w;
                scatter
                (
                    (hw.aC*relW + (hw.bC*dot(zi, relW))*zi) + hw.TE,
                    blk.fluidTorque, idx
                );
            }
        }
    }

    // ---- Residual of (*) with z at n-1 (section 8) ----
    D maxRes2 = Lanes<D>::all(0.0);
    if (n > 0)
    {
        V3<D> endVel = sw[0].v + c[0].halfL*cross(sw[0].w, sw[0].z);
        for (int i = 1; i < N; ++i)
        {
            const V3<D> wz = c[i].halfL*cross(sw[i].w, sw[i].z);
            const V3<D>& vi = sw[i].v;
            const V3<D> res = endVel - (vi - wz);
            maxRes2 = maxOf(maxRes2, dot(res, res));
            endVel = vi + wz;
        }
    }
    const D maxResidual = sqrtOf(maxRes2);

    // ---- Position and orientation update (section 7) ----
    if (opts.scheme != Scheme::thesis)
    {
        double mSum = 0;
        V3<D> mr = zero3<D>();
        V3<D> mv = zero3<D>();
        for (int i = 0; i < N; ++i)
        {
            SegWork<D>& wk = sw[i];
            const double mi = c[i].m;
            mSum += mi;
            mr += mi*wk.r;
            mv += mi*wk.v;

            // Rodrigues (a lane with w = 0 keeps z: k = 0, a = 0)
            V3<D> zn = wk.z;
            const V3<D>& wi = wk.w;
            const D wNorm = norm(wi);
            const auto turns = wNorm > 0.0;
            const D one = Lanes<D>::all(1.0);
            const D invW = select(turns, 1.0/select(turns, wNorm, one),
                Lanes<D>::all(0.0));
            const V3<D> k = invW*wi;
            D sa, omc;
            sinOneMinusCos(select(turns, wNorm*dt, Lanes<D>::all(0.0)), sa, omc);
            const V3<D> znT =
                (1.0 - omc)*zn + sa*cross(k, zn) + (omc*dot(k, zn))*k;
            zn = v3
            (
                select(turns, znT.x, zn.x),
                select(turns, znT.y, zn.y),
                select(turns, znT.z, zn.z)
            );
            wk.z = (1.0/norm(zn))*zn;
        }

        const double invM = 1.0/mSum;
        const V3<D> cNew = invM*mr + dt*(invM*mv);

        V3<D> q = zero3<D>();
        V3<D> mq = zero3<D>();
        sw[0].r = q;
        for (int i = 1; i < N; ++i)
        {
            q += c[i-1].halfL*sw[i-1].z + c[i].halfL*sw[i].z;
            sw[i].r = q;
            mq += c[i].m*q;
        }
        const V3<D> qBar = invM*mq;
        for (int i = 0; i < N; ++i)
        {
            sw[i].r = (sw[i].r + cNew) - qBar;
        }

        const V3<D> vBar = invM*mv;
        V3<D> p = zero3<D>();
        V3<D> mp = zero3<D>();
        V3<D> hwPrev = c[0].halfL*cross(sw[0].w, sw[0].z);
        sw[0].v = p;
        for (int i = 1; i < N; ++i)
        {
            const V3<D> hw = c[i].halfL*cross(sw[i].w, sw[i].z);
            p += hwPrev + hw;
            sw[i].v = p;
            mp += c[i].m*p;
            hwPrev = hw;
        }
        const V3<D> pBar = invM*mp;
        for (int i = 0; i < N; ++i)
        {
            sw[i].v = (sw[i].v + vBar) - pBar;
        }
    }
    else
    {
        // Thesis (2.30-2.31)
        for (int i = 0; i < N; ++i)
        {
            SegWork<D>& wk = sw[i];
            const V3<D> zi = wk.z;
            wk.r = wk.r + dt*wk.v;
            wk.z = zi + dt*cross(wk.w, zi);
        }
    }

    // ---- Diagnostics after the update (section 8, as chainDiagnostics) ----
    V3<D> endPrev = sw[0].r + c[0].halfL*sw[0].z;
    D zzMin = dot(sw[0].z, sw[0].z);
    D zzMax = zzMin;
    D maxGap2 = Lanes<D>::all(0.0);
    for (int i = 1; i < N; ++i)
    {
        const V3<D>& zi = sw[i].z;
        const V3<D>& ri = sw[i].r;
        const D zzi = dot(zi, zi);
        zzMin = minOf(zzMin, zzi);
        zzMax = maxOf(zzMax, zzi);
        const V3<D> gap = (ri - c[i].halfL*zi) - endPrev;
        const double meanL = 0.5*(c[i-1].l + c[i].l);
        maxGap2 = maxOf(maxGap2, dot(gap, gap)/(meanL*meanL));
        endPrev = ri + c[i].halfL*zi;
    }
    const D normErr = maxOf
    (
        absOf(sqrtOf(zzMin) - 1.0), absOf(sqrtOf(zzMax) - 1.0)
    );
    const D gapErr = sqrtOf(maxGap2);

    // ---- Scatter the state and the results ----
    const double nu = opts.fluid.nu;
    for (int i = 0; i < N; ++i)
    {
        int idx[16];
        for (int l = 0; l < W; ++l)
        {
            idx[l] = base[l] + i;
        }
        const SegWork<D>& wk = sw[i];
        scatter(wk.r, blk.r, idx);
        scatter(wk.z, blk.z, idx);
        scatter(wk.v, blk.v, idx);
        scatter(wk.w, blk.w, idx);
        if (blk.Re)
        {
            // Re_s = d |u - v|/nu (2.3), as FiberStepper::reynolds
            const D Re = nu > 0 ? c[i].d*sqrtOf(wk.relSqr)/nu
                : Lanes<D>::all(0.0);
            for (int l = 0; l < W; ++l)
            {
                blk.Re[idx[l]] = lane(Re, l);
            }
        }
        if (blk.jointForce)
        {
            if (i < n)
            {
                scatter(jw[i].X, blk.jointForce, idx);
            }
            else
            {
                for (int l = 0; l < W; ++l)
                {
                    blk.jointForce[idx[l]] = Vec3::Zero();
                }
            }
        }
    }
    if (blk.diag)
    {
        for (int l = 0; l < W; ++l)
        {
            StepDiagnostics& d = blk.diag[fib[l]];
            d.maxConstraintResidual = lane(maxResidual, l);
            d.maxAxisNormError = lane(normErr, l);
            d.maxJointGap = lane(gapErr, l);
            d.maxFrameError = 0;
        }
    }
}


// ************************************************************************* //
