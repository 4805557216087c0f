/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Minimal inline 3-vector (V3) and symmetric 3x3 tensor (Sym3) types used
    inside the hot loop of the fibre step. They are plain structs of doubles
    so that every operation is inlined and no Eigen debug checks or
    expression templates are left in the inner loop, whatever the
    optimisation level; the public interface of the core stays Eigen.

    The joint-system blocks Q, S, T of the model are symmetric (sums of
    tensors a I + b zz of the segments), so six coefficients suffice.

SourceFiles
    smallTensors.hpp (header only)

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_smallTensors_hpp
#define foamfiber_smallTensors_hpp

#include "fiberTypes.hpp"

#include <cmath>

namespace foamfiber
{
namespace small
{

//- Plain 3-vector
struct V3
{
    double x, y, z;
};

inline V3 v3(double x, double y, double z)
{
    V3 r; r.x = x; r.y = y; r.z = z; return r;
}

inline V3 zero3() { return v3(0, 0, 0); }

inline V3 load(const Vec3& a)
{
    const double* p = a.data();
    return v3(p[0], p[1], p[2]);
}

inline void store(const V3& a, Vec3& b)
{
    double* p = b.data();
    p[0] = a.x; p[1] = a.y; p[2] = a.z;
}

inline V3 operator+(const V3& a, const V3& b)
{
    return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}

inline V3 operator-(const V3& a, const V3& b)
{
    return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}

inline V3 operator-(const V3& a)
{
    return v3(-a.x, -a.y, -a.z);
}

inline V3 operator*(double s, const V3& a)
{
    return v3(s*a.x, s*a.y, s*a.z);
}

inline V3& operator+=(V3& a, const V3& b)
{
    a.x += b.x; a.y += b.y; a.z += b.z; return a;
}

inline V3& operator-=(V3& a, const V3& b)
{
    a.x -= b.x; a.y -= b.y; a.z -= b.z; return a;
}

inline double dot(const V3& a, const V3& b)
{
    return a.x*b.x + a.y*b.y + a.z*b.z;
}

inline V3 cross(const V3& a, const V3& b)
{
    return v3(a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x);
}

inline double norm(const V3& a)
{
    return std::sqrt(dot(a, a));
}

//- E a with E given as an Eigen matrix (column-major storage)
inline V3 mul(const Mat3& E, const V3& a)
{
    const double* e = E.data();
    return v3
    (
        e[0]*a.x + e[3]*a.y + e[6]*a.z,
        e[1]*a.x + e[4]*a.y + e[7]*a.z,
        e[2]*a.x + e[5]*a.y + e[8]*a.z
    );
}


//- Symmetric 3x3 tensor
struct Sym3
{
    double xx, xy, xz, yy, yz, zz;
};

//- a I + b z z^T
inline Sym3 uniaxial(double a, double b, const V3& z)
{
    Sym3 s;
    s.xx = a + b*z.x*z.x;
    s.xy = b*z.x*z.y;
    s.xz = b*z.x*z.z;
    s.yy = a + b*z.y*z.y;
    s.yz = b*z.y*z.z;
    s.zz = a + b*z.z*z.z;
    return s;
}

//- Exact inverse of a I + b z z^T:
//  (a I + b zz)^{-1} = (1/a) I - b/(a (a + b |z|^2)) zz; returns the two
//  coefficients (pa, pb)
inline void uniaxialInverse
(
    double a,
    double b,
    double zz,
    double& pa,
    double& pb
)
{
    const double apb = a + b*zz;
    const double inv = 1.0/(a*apb);
    pa = apb*inv;
    pb = -b*inv;
}

inline V3 mul(const Sym3& s, const V3& a)
{
    return v3
    (
        s.xx*a.x + s.xy*a.y + s.xz*a.z,
        s.xy*a.x + s.yy*a.y + s.yz*a.z,
        s.xz*a.x + s.yz*a.y + s.zz*a.z
    );
}

inline Sym3 operator+(const Sym3& a, const Sym3& b)
{
    Sym3 s;
    s.xx = a.xx + b.xx; s.xy = a.xy + b.xy; s.xz = a.xz + b.xz;
    s.yy = a.yy + b.yy; s.yz = a.yz + b.yz; s.zz = a.zz + b.zz;
    return s;
}

inline Sym3 operator-(const Sym3& a, const Sym3& b)
{
    Sym3 s;
    s.xx = a.xx - b.xx; s.xy = a.xy - b.xy; s.xz = a.xz - b.xz;
    s.yy = a.yy - b.yy; s.yz = a.yz - b.yz; s.zz = a.zz - b.zz;
    return s;
}

inline Sym3 operator-(const Sym3& a)
{
    Sym3 s;
    s.xx = -a.xx; s.xy = -a.xy; s.xz = -a.xz;
    s.yy = -a.yy; s.yz = -a.yz; s.zz = -a.zz;
    return s;
}

inline Sym3 operator*(double f, const Sym3& a)
{
    Sym3 s;
    s.xx = f*a.xx; s.xy = f*a.xy; s.xz = f*a.xz;
    s.yy = f*a.yy; s.yz = f*a.yz; s.zz = f*a.zz;
    return s;
}

//- Inverse by cofactors (adjugate/determinant)
inline Sym3 inverse(const Sym3& a)
{
    const double c00 = a.yy*a.zz - a.yz*a.yz;
    const double c01 = a.xz*a.yz - a.xy*a.zz;
    const double c02 = a.xy*a.yz - a.xz*a.yy;
    const double invDet = 1.0/(a.xx*c00 + a.xy*c01 + a.xz*c02);
    Sym3 s;
    s.xx = c00*invDet;
    s.xy = c01*invDet;
    s.xz = c02*invDet;
    s.yy = (a.xx*a.zz - a.xz*a.xz)*invDet;
    s.yz = (a.xy*a.xz - a.xx*a.yz)*invDet;
    s.zz = (a.xx*a.yy - a.xy*a.xy)*invDet;
    return s;
}

inline void toMat3(const Sym3& s, Mat3& m)
{
    double* p = m.data();
    p[0] = s.xx; p[3] = s.xy; p[6] = s.xz;
    p[1] = s.xy; p[4] = s.yy; p[7] = s.yz;
    p[2] = s.xz; p[5] = s.yz; p[8] = s.zz;
}

inline Sym3 fromMat3(const Mat3& m)
{
    const double* p = m.data();
    Sym3 s;
    s.xx = p[0]; s.xy = p[3]; s.xz = p[6];
    s.yy = p[4]; s.yz = p[7]; s.zz = p[8];
    return s;
}


//- General 3x3 (row-major) for the Thomas multipliers
struct M3
{
    double a[9];
};

//- G H for symmetric G, H
inline M3 mul(const Sym3& G, const Sym3& H)
{
    M3 m;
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

inline V3 mul(const M3& m, const V3& v)
{
    return v3
    (
        m.a[0]*v.x + m.a[1]*v.y + m.a[2]*v.z,
        m.a[3]*v.x + m.a[4]*v.y + m.a[5]*v.z,
        m.a[6]*v.x + m.a[7]*v.y + m.a[8]*v.z
    );
}

//- The symmetric part (upper triangle) of L H, for L H known to be
//  symmetric (L = G S^{-1}, H = G)
inline Sym3 mulSym(const M3& L, const Sym3& H)
{
    Sym3 s;
    s.xx = L.a[0]*H.xx + L.a[1]*H.xy + L.a[2]*H.xz;
    s.xy = L.a[0]*H.xy + L.a[1]*H.yy + L.a[2]*H.yz;
    s.xz = L.a[0]*H.xz + L.a[1]*H.yz + L.a[2]*H.zz;
    s.yy = L.a[3]*H.xy + L.a[4]*H.yy + L.a[5]*H.yz;
    s.yz = L.a[3]*H.xz + L.a[4]*H.yz + L.a[5]*H.zz;
    s.zz = L.a[6]*H.xz + L.a[7]*H.yz + L.a[8]*H.zz;
    return s;
}

} // End namespace small
} // End namespace foamfiber

#endif

// ************************************************************************* //
