/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    A linear flow u(x) = U0 + G x, G_ab = du_a/dx_b, evaluated exactly
    (docs/model.md section 2):
        E     = (G + G^T)/2
        Omega = (G_32 - G_23, G_13 - G_31, G_21 - G_12)/2
    so that (G - G^T)/2 a = Omega x a. Used by the mesh-free driver and the
    tests.

SourceFiles
    linearFlow.hpp (header only)

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_linearFlow_hpp
#define foamfiber_linearFlow_hpp

#include "fiberTypes.hpp"

namespace foamfiber
{

class LinearFlow
:
    public FlowSampler
{
public:

    LinearFlow() : U0_(Vec3::Zero()), G_(Mat3::Zero()) { update(); }

    LinearFlow(const Vec3& U0, const Mat3& G) : U0_(U0), G_(G) { update(); }

    //- Simple shear u = (gammaDot y, 0, 0): G_12 = gammaDot
    static LinearFlow shear(double gammaDot)
    {
        Mat3 G = Mat3::Zero();
        G(0, 1) = gammaDot;
        return LinearFlow(Vec3::Zero(), G);
    }

    const Vec3& U0() const { return U0_; }
    const Mat3& G() const { return G_; }

    //- u(x) = U0 + G x (docs/model.md section 2)
    Vec3 velocity(const Vec3& x) const { return U0_ + G_*x; }

    //- Omega = (G_32 - G_23, G_13 - G_31, G_21 - G_12)/2 (= curl(u)/2)
    const Vec3& Omega() const { return Omega_; }

    //- E = (G + G^T)/2 (gamma-dot of thesis 2.6)
    const Mat3& E() const { return E_; }

    //- Flow at a segment centre x
    void evaluate(const Vec3& x, SegmentFlow& f) const
    {
        f.u = velocity(x);
        f.Omega = Omega_;
        f.E = E_;
    }

    //- Flow at the N segment centres r[0..N-1]
    void evaluate(int N, const Vec3* r, SegmentFlow* f) const
    {
        for (int i = 0; i < N; ++i)
        {
            evaluate(r[i], f[i]);
        }
    }

    //- As evaluate: the FlowSampler of the second-order scheme (7.1)
    void sample(int N, const Vec3* x, SegmentFlow* f) const override
    {
        evaluate(N, x, f);
    }

private:

    void update()
    {
        E_ = 0.5*(G_ + G_.transpose());
        Omega_ <<
            0.5*(G_(2, 1) - G_(1, 2)),
            0.5*(G_(0, 2) - G_(2, 0)),
            0.5*(G_(1, 0) - G_(0, 1));
    }

    Vec3 U0_;
    Mat3 G_;
    Vec3 Omega_;
    Mat3 E_;
};

} // End namespace foamfiber

#endif

// ************************************************************************* //
