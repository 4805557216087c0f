/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    One time step of one fibre: forces and torques (docs/model.md section 4),
    inertia (section 5), the joint-force system (section 6, thesis
    2.18-2.27), the position and orientation update (section 7, 2.30-2.31)
    and the diagnostics (section 8); with elastic joints or a fixed start
    end the coupled (X, w) system of section 9.6 and the update of 9.7.

SourceFiles
    fiberStepper.cpp

\*---------------------------------------------------------------------------*/

#include "fiberStepper.hpp"
#include "fiberChain.hxx"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

//- The term parts are inlined (as in the lane kernel, fiberBlockStep.cpp)
#if defined(__GNUC__)
#define FOAMFIBER_INLINE inline __attribute__((always_inline))
#else
#define FOAMFIBER_INLINE inline
#endif

namespace foamfiber
{

namespace
{

//- The force terms (terms/forceTerms.hxx) on double and small::V3
namespace scalarTerms
{
using namespace small;

#define FOAMFIBER_TERM_BODIES
#include "forceTerms.hxx"
#undef FOAMFIBER_TERM_BODIES

//- The segment view of the terms (termBase.hxx) for one segment of one fibre
struct Segment
{
    typedef double D;
    typedef small::V3 V;

    const SegmentConstants& c;
    const Fluid& fluid;
    const FiberStepInput& in;
    const SegmentFlow& flow;
    const int i;
    V z, v, w, u, Omega, rel, zxEz;
    double zz;

    Segment
    (
        const SegmentConstants& c_,
        const Fluid& fluid_,
        const FiberStepInput& in_,
        const SegmentFlow& flow_,
        const int i_
    )
    :
        c(c_), fluid(fluid_), in(in_), flow(flow_), i(i_)
    {}

    static double all(const double x) { return x; }
    template<class F>
    static double eachLane(const double x, F f) { return f(x); }
    static V zero() { return small::zero3(); }
    V E(const V& a) const { return small::mul(flow.E, a); }
    V input(const Vec3* a) const { return small::load(a[i]); }
    V constant(const Vec3& x) const { return small::load(x); }
};

#include "segmentSystem.hxx"

} // End namespace scalarTerms

const double pi = 3.14159265358979323846;

std::string formatNumber(double x)
{
    std::ostringstream os;
    os.precision(10);
    os << x;
    return os.str();
}

void requirePositive(const char* name, double x)
{
    if (!(x > 0) || !std::isfinite(x))
    {
        throw std::invalid_argument
        (
            std::string("segment ") + name + " = " + formatNumber(x)
          + " must be positive and finite"
        );
    }
}

void requireNonNegative(const char* name, double x)
{
    if (!(x >= 0) || !std::isfinite(x))
    {
        throw std::invalid_argument
        (
            std::string(name) + " = " + formatNumber(x)
          + " must be non-negative and finite"
        );
    }
}

} // End anonymous namespace


SegmentConstants::SegmentConstants()
:
    d(0), l(0), halfL(0), m(0), volume(0),
    re(0), e(0), res(),
    aY(0), aXmY(0), cY(0), cXmY(0), hY(0),
    kA(0), kC(0),
    Iperp(0), Ipar(0), IdotCoeff(0),
    bodyForce(Vec3::Zero())
{}


FiberStepper::FiberStepper(const ModelOptions& opts)
:
    opts_(opts),
    capacity_(0),
    lastN_(0),
    lastAlpha_(0),
    anchor_(Vec3::Zero())
{
    const ForceTerms& t = opts_.terms;
    requireNonNegative("fluid density rhoF", opts_.fluid.rho);
    requireNonNegative("fluid kinematic viscosity nu", opts_.fluid.nu);
    // The coefficients of the registered terms (terms/forceTerms.hxx)
#define FOAMFIBER_TERM_COEFF(term, name, def)                                 \
    requireNonNegative(#term " coefficient " #name, t.name);
    FOAMFIBER_FORCE_TERM_COEFFS(FOAMFIBER_TERM_COEFF)
#undef FOAMFIBER_TERM_COEFF
    requireNonNegative("tikhonov alpha", opts_.tikhonovAlpha);
    if (t.gravity && !t.g.allFinite())
    {
        throw std::invalid_argument("gravity vector must be finite");
    }
    // correlationDrag raises viscousDrag's coefficients (docs/model.md 14);
    // it holds the cylinder's form drag, which dynamicDrag would add again
    if (t.correlationDrag && (!t.viscousDrag || t.dynamicDrag))
    {
        throw std::invalid_argument
        (
            "correlationDrag needs viscousDrag and excludes dynamicDrag (it"
            " raises the viscous drag to the finite-Re cylinder drag, form"
            " drag included; docs/model.md section 14)"
        );
    }
    if (t.correlationDrag && !(opts_.fluid.eta() > 0))
    {
        throw std::invalid_argument
        (
            "correlationDrag needs a positive viscosity nu (Re = |u - v| d/nu)"
        );
    }
    if (t.rotationalInertia == RotationalInertia::none)
    {
        if (!t.viscousDrag || !(opts_.fluid.eta() > 0))
        {
            throw std::invalid_argument
            (
                "rotational inertia 'none' needs viscousDrag with a positive"
                " viscosity (otherwise the rotation matrix K = C is"
                " singular, docs/model.md section 5)"
            );
        }
    }
    if (opts_.elastic.active)
    {
        requireNonNegative("elasticJoints E", opts_.elastic.E);
        if (opts_.elastic.G >= 0 || !std::isfinite(opts_.elastic.G))
        {
            requireNonNegative("elasticJoints G", opts_.elastic.G);
        }
        requireNonNegative("elasticJoints dampingTime", opts_.elastic.dampingTime);
    }
    if (opts_.coupled())
    {
        if (opts_.solver != Solver::direct || opts_.scheme == Scheme::thesis)
        {
            throw std::invalid_argument
            (
                "elastic joints and a fixed start end (pinned, clamped) need"
                " solver direct and scheme projected or extrapolated"
                " (docs/model.md 9.8)"
            );
        }
    }
}


SegmentConstants FiberStepper::segmentConstants(const FiberParams& p) const
{
    requirePositive("diameter d", p.d);
    requirePositive("length l", p.l);
    if (!(p.rho >= 0) || !std::isfinite(p.rho))
    {
        throw std::invalid_argument
        (
            "segment density rho = " + formatNumber(p.rho)
          + " must be non-negative and finite"
        );
    }

    const ForceTerms& t = opts_.terms;
    const double eta = opts_.fluid.eta();
    const double rhoF = opts_.fluid.rho;

    SegmentConstants c;
    c.d = p.d;
    c.l = p.l;
    c.halfL = 0.5*p.l;

    // m = rho pi d^2 l/4, V = pi d^2 l/4 (docs/model.md section 1)
    c.volume = pi*p.d*p.d*p.l/4.0;
    c.m = p.rho*pi*p.d*p.d*p.l/4.0;

    // Validity of Cox's relation (docs/model.md section 3)
    if (t.viscousDrag || t.dynamicDrag)
    {
        checkCoxValidity(p.l/p.d);
    }

    // Resistance functions (2.7-2.8, 2.3.1; section 3)
    if (t.viscousDrag)
    {
        const EquivalentSpheroid s = equivalentSpheroid(p.l, p.d);
        c.re = s.re;
        c.e = s.e;
        c.res = resistanceFunctions(s.e, s.oneMinusE2, s.re);
    }

    const double l3 = p.l*p.l*p.l;

    // A^v = 3 pi eta l [Y^A I + (X^A - Y^A) zz] (2.11)
    // C^v = pi eta l^3 [Y^C I + (X^C - Y^C) zz] (2.12)
    if (t.viscousDrag)
    {
        c.aY = 3.0*pi*eta*p.l*c.res.YA;
        c.aXmY = 3.0*pi*eta*p.l*(c.res.XA - c.res.YA);
        c.cY = pi*eta*l3*c.res.YC;
        c.cXmY = pi*eta*l3*(c.res.XC - c.res.YC);
    }

    // strain-rate torque pi eta l^3 Y^H z x (E z) (2.13, errata): the
    // H^v : E part of the viscous drag, with viscousDrag and strainTorque
    if (t.viscousDrag && t.strainTorque)
    {
        c.hY = pi*eta*l3*c.res.YH;
    }

    // A^I = 1/2 C_D rho_f d l v_perp P_perp,
    // C^I = 1/24 C_D rho_f d l^3 v_perp P_perp (2.17)
    if (t.dynamicDrag)
    {
        c.kA = 0.5*t.cD*rhoF*p.d*p.l;
        c.kC = t.cD*rhoF*p.d*l3/24.0;
    }

    // Inertia (B.12-B.15, 4.3; section 5)
    const double R = 0.5*p.d;
    switch (t.rotationalInertia)
    {
        case RotationalInertia::cylinder:
        {
            c.Iperp = c.m*(p.l*p.l + 3.0*R*R)/12.0;
            c.Ipar = c.m*R*R/2.0;
            c.IdotCoeff = c.m*(3.0*R*R - p.l*p.l)/12.0;
            break;
        }
        case RotationalInertia::thinRod:
        {
            c.Iperp = c.m*p.l*p.l/12.0;
            c.Ipar = c.Iperp;
            break;
        }
        case RotationalInertia::none:
        {
            break;
        }
    }

    // (m - rho_f V) g (section 4)
    if (t.gravity)
    {
        c.bodyForce = (c.m - rhoF*c.volume)*t.g;
    }

    return c;
}


void FiberStepper::computeConstants
(
    const int N,
    const FiberParams* p,
    SegmentConstants* c
) const
{
    for (int i = 0; i < N; ++i)
    {
        c[i] = segmentConstants(p[i]);
    }
}


std::vector<SegmentConstants> FiberStepper::computeConstants
(
    const std::vector<FiberParams>& p
) const
{
    std::vector<SegmentConstants> c(p.size());
    computeConstants(static_cast<int>(p.size()), p.data(), c.data());
    return c;
}


void FiberStepper::jointConstants
(
    const int N,
    const SegmentConstants* c,
    JointConstants* jc
) const
{
    const ElasticJoints& el = opts_.elastic;
    for (int j = 1; j < N; ++j)
    {
        jc[j-1] = el.active
          ? jointStiffness
            (
                c[j-1].d, c[j-1].l, c[j].d, c[j].l, el.E, el.shearModulus()
            )
          : JointConstants();
    }
}


std::vector<JointConstants> FiberStepper::jointConstants
(
    const std::vector<SegmentConstants>& c
) const
{
    const int N = static_cast<int>(c.size());
    std::vector<JointConstants> jc(N > 1 ? static_cast<std::size_t>(N - 1) : 0);
    jointConstants(N, c.data(), jc.data());
    return jc;
}


Vec3 FiberStepper::jointMoment(const int j) const
{
    if (!opts_.elastic.active)
    {
        return Vec3::Zero();
    }
    return Y_[static_cast<std::size_t>(j - 1)];
}


void FiberStepper::reserve(const int maxN)
{
    if (maxN <= capacity_)
    {
        return;
    }
    capacity_ = maxN;
    const std::size_t n = static_cast<std::size_t>(maxN);
    seg_.resize(n);
    negPpR_.resize(n);
    PmR_.resize(n);
    relSqr_.resize(n);
    d_.resize(n);
    hydro_.resize(n);
    blockWork_.resize(blockWorkSize(maxN));
    S_.resize(n);
    V_.resize(n);
    X_.resize(n);
    Sinv_.resize(n);
    Vp_.resize(n);
    if (opts_.solver == Solver::tikhonov)
    {
        Qm_.resize(n);
        Sm_.resize(n);
        Tm_.resize(n);
        Vm_.resize(n);
        Xm_.resize(n);
        tikhonov_.reserve(maxN - 1);
    }
    if (opts_.coupled())
    {
        Kfull_.resize(n);
        rhsW_.resize(n);
        Y_.resize(n);
        B_.resize(n);
        Gbuf_.resize(48*n);
        sol_.resize(n);
    }
    if (opts_.scheme == Scheme::extrapolated)
    {
        rB_.resize(n);
        zB_.resize(n);
        vB_.resize(n);
        wB_.resize(n);
        yB_.resize(n);
        flowMid_.resize(n);
        Xa_.resize(n);
        Ya_.resize(n);
        Fa2_.resize(n);
        Ta2_.resize(n);
        Fb_.resize(n);
        Tb_.resize(n);
    }
}


void FiberStepper::solveTikhonov(const int n)
{
    using namespace small;

    // Row k (joint j = k+1): Q_k = -(P_k + R_k), S_k, T_k = -(P_{k+1} + R_{k+1})
    for (int k = 0; k < n; ++k)
    {
        toMat3(negPpR_[k], Qm_[k]);
        toMat3(S_[k], Sm_[k]);
        toMat3(negPpR_[k+1], Tm_[k]);
        Vm_[k] = Vec3(V_[k].x, V_[k].y, V_[k].z);
    }
    lastAlpha_ = tikhonov_.solve
    (
        n, Qm_.data(), Sm_.data(), Tm_.data(), Vm_.data(),
        opts_.tikhonovAlpha, Xm_.data()
    );
    for (int k = 0; k < n; ++k)
    {
        X_[k] = load(Xm_[k]);
    }
}


namespace
{

//- sin(a) and 1 - cos(a) to full precision; Taylor series (Horner) for
//  |a| < 0.1 (truncation below 1e-18 relative), the library otherwise
inline void sinOneMinusCos(const double a, double& sa, double& omc)
{
    if (std::abs(a) < 0.1)
    {
        // Reciprocals folded at compile time: no division in the chain
        const double a2 = a*a;
        sa = a*(1.0 - a2*(1.0/6.0)*(1.0 - a2*(1.0/20.0)*(1.0 - a2*(1.0/42.0)
            *(1.0 - a2*(1.0/72.0)*(1.0 - a2*(1.0/110.0))))));
        omc = 0.5*a2*(1.0 - a2*(1.0/12.0)*(1.0 - a2*(1.0/30.0)
            *(1.0 - a2*(1.0/56.0)*(1.0 - a2*(1.0/90.0)
            *(1.0 - a2*(1.0/132.0))))));
    }
    else
    {
        sa = std::sin(a);
        omc = 1.0 - std::cos(a);
    }
}

//- In-place LU factorisation with partial pivoting of a 6x6 matrix stored
//  column-major in a[36] (a(i, j) = a[i + 6 j]; the unblocked algorithm
//  with whole-row swaps: P A = L U, L unit lower)
inline void lu6(double* a, int piv[6])
{
    for (int k = 0; k < 6; ++k)
    {
        int p = k;
        double big = std::abs(a[k + 6*k]);
        for (int i = k + 1; i < 6; ++i)
        {
            const double x = std::abs(a[i + 6*k]);
            if (x > big)
            {
                big = x;
                p = i;
            }
        }
        piv[k] = p;
        if (p != k)
        {
            for (int j = 0; j < 6; ++j)
            {
                std::swap(a[k + 6*j], a[p + 6*j]);
            }
        }
        const double inv = 1.0/a[k + 6*k];
        for (int i = k + 1; i < 6; ++i)
        {
            a[i + 6*k] *= inv;
        }
        for (int j = k + 1; j < 6; ++j)
        {
            const double akj = a[k + 6*j];
            for (int i = k + 1; i < 6; ++i)
            {
                a[i + 6*j] -= a[i + 6*k]*akj;
            }
        }
    }
}


//- Solve L U X = P B in place for the 6x8 right-hand sides B, row-major
//  (b[8 r + c]: row r, column c), with the factors of lu6; the columns are
//  the innermost loop (fixed length 8: vectorised)
inline void solve6x8
(
    const double* __restrict a,
    const int piv[6],
    double* __restrict b
)
{
    // P B (the swaps in order), then the unit lower and upper solves
    for (int k = 0; k < 6; ++k)
    {
        if (piv[k] != k)
        {
            for (int c = 0; c < 8; ++c)
            {
                std::swap(b[8*k + c], b[8*piv[k] + c]);
            }
        }
    }
    // Rows as Eigen 8-vectors: the row updates are done in SIMD packets
    typedef Eigen::Map<Eigen::Matrix<double, 8, 1>> Row;
    for (int k = 0; k < 5; ++k)
    {
        const Eigen::Matrix<double, 8, 1> rk = Row(b + 8*k);
        for (int i = k + 1; i < 6; ++i)
        {
            Row(b + 8*i) -= a[i + 6*k]*rk;
        }
    }
    for (int k = 5; k >= 0; --k)
    {
        Row(b + 8*k) *= 1.0/a[k + 6*k];
        const Eigen::Matrix<double, 8, 1> rk = Row(b + 8*k);
        for (int i = 0; i < k; ++i)
        {
            Row(b + 8*i) -= a[i + 6*k]*rk;
        }
    }
}

} // End anonymous namespace


StepDiagnostics FiberStepper::step
(
    const int N,
    const SegmentConstants* c,
    const SegmentFlow* flow,
    const Vec3* Fext,
    const double dt,
    Vec3* r,
    Vec3* z,
    Vec3* v,
    Vec3* w
)
{
    FiberStepInput in(N, c, flow);
    in.Fext = Fext;
    return step(in, dt, FiberStateView(r, z, v, w));
}


StepDiagnostics FiberStepper::step
(
    const FiberStepInput& in,
    const double dt,
    const FiberStateView& state
)
{
    if (opts_.scheme == Scheme::extrapolated)
    {
        return stepExtrapolated(nullptr, in, dt, state);
    }
    return stepOnce(in, dt, state);
}


StepDiagnostics FiberStepper::step
(
    const FiberStepInput& in,
    const double dt,
    const FiberStateView& state,
    const StepOutputs& out
)
{
    StepDiagnostics d;
    if (opts_.scheme == Scheme::extrapolated)
    {
        d = stepExtrapolated(&out, in, dt, state);
    }
    else
    {
        d = stepOnce(in, dt, state, &out);
    }
    const int N = in.N;
    for (int i = 0; i < N; ++i)
    {
        if (out.Re)
        {
            out.Re[i] = reynolds(i);
        }
        if (out.jointForce)
        {
            out.jointForce[i] =
                i + 1 < N ? jointForce(i + 1) : Vec3(Vec3::Zero());
        }
    }
    return d;
}


void FiberStepper::fluidOutputs
(
    const int i,
    const SegmentFlow& f,
    const small::V3& z,
    const small::V3& vNew,
    const small::V3& wNew,
    const StepOutputs& out
) const
{
    using namespace small;

    // F_h = A (u - v_n) + F^E_fluid, T_h = C (Omega - w_n) + T^E, with A,
    // C, T^E of the step (z at n-1) and v_n, w_n the solved velocities
    const HydroWork& hw = hydro_[i];
    if (out.fluidForce)
    {
        const V3 rel = load(f.u) - vNew;
        store
        (
            (hw.aA*rel + (hw.bA*dot(z, rel))*z) + hw.FE,
            out.fluidForce[i]
        );
    }
    if (out.fluidTorque)
    {
        const V3 relW = load(f.Omega) - wNew;
        store
        (
            (hw.aC*relW + (hw.bC*dot(z, relW))*z) + hw.TE,
            out.fluidTorque[i]
        );
    }
}


StepDiagnostics FiberStepper::stepOnce
(
    const FiberStepInput& in,
    const double dt,
    const FiberStateView& state,
    const StepOutputs* out
)
{
    using namespace small;

    const ForceTerms& t = opts_.terms;
    const int N = in.N;
    const SegmentConstants* c = in.c;
    const SegmentFlow* flow = in.flow;
    Vec3* r = state.r;
    Vec3* z = state.z;
    Vec3* v = state.v;
    Vec3* w = state.w;
    Vec3* y = state.y;

    if (N < 1)
    {
        throw std::invalid_argument("fibre with N < 1 segments");
    }
    if (!(dt > 0))
    {
        throw std::invalid_argument
        (
            "time step dt = " + formatNumber(dt) + " must be positive"
        );
    }
    if (const char* missing = scalarTerms::Terms::inputError(t, in))
    {
        throw std::invalid_argument(missing);
    }
    const bool coupled = opts_.coupled();
    if (opts_.elastic.active && N > 1 && (!y || !in.joints))
    {
        throw std::invalid_argument
        (
            "elastic joints need the frames y and the joint constants"
        );
    }

    reserve(N);
    lastN_ = N;
    lastAlpha_ = 0;

    const double invDt = 1.0/dt;
    const bool fluidOut = out && (out->fluidForce || out->fluidTorque);

    SegmentWork* sw = seg_.data();

    // ---- Per segment: s_i, b_i, M_i^{-1}, K_i^{-1}, R_i (section 6) ----
    // A, C, I/dt and M are of the form a I + b zz, inverted exactly in
    // closed form; the one-dyad gyroscopic term of the cylinder makes
    // K = U + c (w x z) z^T, U = I/dt + C, inverted by Sherman-Morrison.
    for (int i = 0; i < N; ++i)
    {
        const SegmentConstants& ci = c[i];
        const SegmentFlow& fi = flow[i];
        SegmentWork& wk = sw[i];
        d_[i] = ci.d;

        const V3 zi = load(z[i]);
        const V3 vi = load(v[i]);
        const V3 ui = load(fi.u);
        const V3 rel = ui - vi;
        const double zz = dot(zi, zi);

        // |u - v|^2 for Re_s = d |u - v|/nu (2.3; section 8), evaluated
        // on request by reynolds(i)
        relSqr_[i] = dot(rel, rel);

        // The force terms, M^{-1}, s and the rotation's right-hand side
        // (segmentSystem.hxx, shared with the SIMD lanes)
        scalarTerms::Segment sg(ci, opts_.fluid, in, fi, i);
        sg.z = zi;
        sg.v = vi;
        sg.w = load(w[i]);
        sg.u = ui;
        sg.Omega = load(fi.Omega);
        sg.rel = rel;
        sg.zz = zz;
        sg.zxEz = zero3();
        scalarTerms::SegmentRhs<double, V3> o;
        scalarTerms::segmentRhs(t, invDt, sg, o);
        wk.pa = o.pa;
        wk.pb = o.pb;
        wk.s = o.s;
        if (fluidOut)
        {
            // The fluid's part for the outputs: A, C, T^E and the explicit
            // parts of the fluid terms
            HydroWork& hw = hydro_[i];
            hw.aA = o.a.aA;
            hw.bA = o.a.bA;
            hw.aC = o.a.aC;
            hw.bC = o.a.bC;
            hw.TE = o.a.TE;
            hw.FE = zero3();
            scalarTerms::Terms::fluidForce(t, sg, hw.FE);
            scalarTerms::Terms::fluidTorque(t, sg, hw.TE);
        }
        if (coupled)
        {
            // K = aU I + bU zz^T + q z^T as a full matrix (section 9.6);
            // its inverse is not needed
            const Vec3 ze(zi.x, zi.y, zi.z);
            Kfull_[i] = o.aU*Mat3::Identity() + o.bU*(ze*ze.transpose())
              + Vec3(o.q.x, o.q.y, o.q.z)*ze.transpose();
            rhsW_[i] = o.rhsW;
            continue;
        }
        scalarTerms::segmentInverse
        (
            t, sg, o, wk.ka, wk.hv, wk.b, wk.lZb, PmR_[i], negPpR_[i]
        );
    }

    if (coupled)
    {
        return stepCoupled(in, dt, state, out);
    }

    // ---- Joint system (2.27; section 6), row k = joint j = k+1 ----
    //  Q_j = -(P_{j-1} + R_{j-1}), S_j = P_{j-1} - R_{j-1} + P_j - R_j,
    //  T_j = -(P_j + R_j),
    //  V_j = -(s_{j-1} - (l_{j-1}/2) Z_{j-1} b_{j-1} - s_j - (l_j/2) Z_j b_j)
    //  All blocks are symmetric and Q_{j+1} = T_j.
    const int n = N - 1;
    for (int k = 0; k < n; ++k)
    {
        S_[k] = PmR_[k] + PmR_[k+1];
        V_[k] = -(sw[k].s - sw[k].lZb - sw[k+1].s - sw[k+1].lZb);
    }
    if (n > 0)
    {
        if (opts_.solver == Solver::direct)
        {
            // Off-diagonal blocks O_k = T_k = Q_{k+1} = -(P_{k+1} + R_{k+1})
            solveSymmetricBlockTridiagonal
            (
                n, S_.data(), negPpR_.data() + 1, V_.data(), X_.data(),
                Sinv_.data(), Vp_.data()
            );
        }
        else
        {
            solveTikhonov(n);
        }
    }

    // ---- Velocities (section 6) ----
    //  v_i = s_i + M_i^{-1} (X_{i+1} - X_i)
    //  w_i = b_i + (l_i/2) K_i^{-1} Z_i (X_{i+1} + X_i)
    for (int i = 0; i < N; ++i)
    {
        const SegmentWork& wk = sw[i];
        const V3 zi = load(z[i]);
        const V3 Xlo = (i > 0) ? X_[i-1] : zero3();
        const V3 Xhi = (i < n) ? X_[i] : zero3();
        const V3 dX = Xhi - Xlo;
        store(wk.s + wk.pa*dX + (wk.pb*dot(zi, dX))*zi, v[i]);
        // K^{-1} y = ka y + (z.y) hv
        const V3 y = cross(zi, Xhi + Xlo);
        store(wk.b + c[i].halfL*(wk.ka*y + dot(zi, y)*wk.hv), w[i]);
        if (fluidOut)
        {
            fluidOutputs(i, flow[i], zi, load(v[i]), load(w[i]), *out);
        }
    }

    StepDiagnostics diag;

    // ---- Residual of (*) with z at n-1 (section 8) ----
    //  v_i + (l_i/2) w_i x z_i - v_{i+1} + (l_{i+1}/2) w_{i+1} x z_{i+1}
    double maxRes2 = 0;
    if (n > 0)
    {
        V3 endVel = load(v[0]) + c[0].halfL*cross(load(w[0]), load(z[0]));
        for (int i = 1; i < N; ++i)
        {
            const V3 wz = c[i].halfL*cross(load(w[i]), load(z[i]));
            const V3 vi = load(v[i]);
            const V3 res = endVel - (vi - wz);
            const double res2 = dot(res, res);
            if (res2 > maxRes2)
            {
                maxRes2 = res2;
            }
            endVel = vi + wz;
        }
    }
    diag.maxConstraintResidual = std::sqrt(maxRes2);

    // ---- Position and orientation update (section 7) ----
    if (opts_.scheme != Scheme::thesis)
    {
        double mSum = 0;
        V3 mr = zero3();
        V3 mv = zero3();
        for (int i = 0; i < N; ++i)
        {
            const double mi = c[i].m;
            mSum += mi;
            mr += mi*load(r[i]);
            mv += mi*load(v[i]);

            // Exact rotation by a = |w| dt about k = w/|w| (Rodrigues):
            // z_n = cos(a) z + sin(a) (k x z) + (1 - cos(a)) (k.z) k,
            // then z_n /= |z_n|
            V3 zn = load(z[i]);
            const V3 wi = load(w[i]);
            const double wNorm = norm(wi);
            V3 k = zero3();
            double sa = 0, omc = 0;
            if (wNorm > 0)
            {
                k = (1.0/wNorm)*wi;
                sinOneMinusCos(wNorm*dt, sa, omc);
                zn = (1.0 - omc)*zn + sa*cross(k, zn) + (omc*dot(k, zn))*k;
            }
            zn = (1.0/norm(zn))*zn;
            store(zn, z[i]);

            // The frame turns with the axis, then one Gram-Schmidt step
            // (docs/model.md section 9.1)
            if (y)
            {
                V3 yn = load(y[i]);
                if (wNorm > 0)
                {
                    yn = (1.0 - omc)*yn + sa*cross(k, yn) + (omc*dot(k, yn))*k;
                }
                yn = yn - dot(yn, zn)*zn;
                store((1.0/norm(yn))*yn, y[i]);
            }
        }

        // c_n = c_{n-1} + dt sum m_i v_i / sum m_i
        const double invM = 1.0/mSum;
        const V3 cNew = invM*mr + dt*(invM*mv);

        // Rebuild: q_0 = 0, q_{i+1} = q_i + (l_i/2) z_i + (l_{i+1}/2) z_{i+1},
        // r_i = q_i + c_n - sum_k m_k q_k / sum_k m_k
        V3 q = zero3();
        V3 mq = zero3();
        V3 zPrev = load(z[0]);
        store(q, r[0]);
        for (int i = 1; i < N; ++i)
        {
            const V3 zi = load(z[i]);
            q += c[i-1].halfL*zPrev + c[i].halfL*zi;
            store(q, r[i]);
            mq += c[i].m*q;
            zPrev = zi;
        }
        const V3 qBar = invM*mq;
        for (int i = 0; i < N; ++i)
        {
            store((load(r[i]) + cNew) - qBar, r[i]);
        }

        // Velocity rebuild (section 7, step 4): the joints move together
        // with the new axes, p_0 = 0,
        // p_{i+1} = p_i + (l_i/2) w_i x z_i + (l_{i+1}/2) w_{i+1} x z_{i+1},
        // v_i = p_i + sum_k m_k v_k / sum_k m_k - sum_k m_k p_k / sum_k m_k
        const V3 vBar = invM*mv;
        V3 p = zero3();
        V3 mp = zero3();
        V3 hwPrev = c[0].halfL*cross(load(w[0]), load(z[0]));
        store(p, v[0]);
        for (int i = 1; i < N; ++i)
        {
            const V3 hw = c[i].halfL*cross(load(w[i]), load(z[i]));
            p += hwPrev + hw;
            store(p, v[i]);
            mp += c[i].m*p;
            hwPrev = hw;
        }
        const V3 pBar = invM*mp;
        for (int i = 0; i < N; ++i)
        {
            store((load(v[i]) + vBar) - pBar, v[i]);
        }
    }
    else
    {
        // Thesis (2.30-2.31): r_n = r + dt v, z_n = z + dt w x z
        for (int i = 0; i < N; ++i)
        {
            const V3 zi = load(z[i]);
            store(load(r[i]) + dt*load(v[i]), r[i]);
            store(zi + dt*cross(load(w[i]), zi), z[i]);
            if (y)
            {
                const V3 yi = load(y[i]);
                store(yi + dt*cross(load(w[i]), yi), y[i]);
            }
        }
    }

    // ---- Diagnostics after the update (section 8) ----
    chainDiagnostics(N, c, r, z, diag);
    diag.maxFrameError = frameError(N, y, z);

    return diag;
}


StepDiagnostics FiberStepper::step
(
    const std::vector<SegmentConstants>& c,
    const std::vector<SegmentFlow>& flow,
    const double dt,
    FiberState& state,
    const std::vector<Vec3>* Fext
)
{
    const int N = state.size();
    if
    (
        static_cast<int>(c.size()) != N
     || static_cast<int>(flow.size()) != N
     || static_cast<int>(state.z.size()) != N
     || static_cast<int>(state.v.size()) != N
     || static_cast<int>(state.w.size()) != N
     || (Fext && static_cast<int>(Fext->size()) != N)
    )
    {
        throw std::invalid_argument
        (
            "FiberStepper::step: inconsistent numbers of segments"
        );
    }
    return step
    (
        N, c.data(), flow.data(), Fext ? Fext->data() : nullptr, dt,
        state.r.data(), state.z.data(), state.v.data(), state.w.data()
    );
}


StepDiagnostics FiberStepper::stepCoupled
(
    const FiberStepInput& in,
    const double dt,
    const FiberStateView& st,
    const StepOutputs* out
)
{
    // docs/model.md sections 9.3-9.7: unknowns p_i = (X_i, w_i), i = 0..N-1
    // (X_0 the reaction at a pinned start point, X_N = 0); the velocities
    // are eliminated locally, v_i = s_i + P_i (X_{i+1} - X_i).
    using namespace small;

    const int N = in.N;
    const SegmentConstants* c = in.c;
    Vec3* r = st.r;
    Vec3* z = st.z;
    Vec3* v = st.v;
    Vec3* w = st.w;
    Vec3* y = st.y;
    const ElasticJoints& el = opts_.elastic;
    const bool pinned = opts_.startEnd == StartEnd::pinned;
    const bool clamped = opts_.startEnd == StartEnd::clamped;
    const bool implicitMoments =
        el.moments == JointMoments::implicitMoments;
    const SegmentWork* sw = seg_.data();
    const Mat3 I3 = Mat3::Identity();

    // P_i = M_i^{-1} = pa I + pb zz^T and s_i; a clamped segment 0 does
    // not move: P_0 = 0, s_0 = 0 (section 9.6)
    auto Pmat = [&](int i) -> Mat3
    {
        if (clamped && i == 0)
        {
            return Mat3::Zero();
        }
        return sw[i].pa*I3 + sw[i].pb*(z[i]*z[i].transpose());
    };
    auto svec = [&](int i) -> Vec3
    {
        if (clamped && i == 0)
        {
            return Vec3::Zero();
        }
        return Vec3(sw[i].s.x, sw[i].s.y, sw[i].s.z);
    };

    // ---- Joint moments at n-1 (sections 9.2-9.4) ----
    //  Y_j = R_{j-1} J^{-T}(theta_j) K_j (theta_j - theta0_j),
    //  implicit: B_j = (dt + tau_d) K^tan_j,
    //  explicit: B_j = 0, Y_j += tau_d K^tan_j (w_j - w_{j-1})
    for (int j = 1; j < N; ++j)
    {
        Vec3& Yj = Y_[j-1];
        Mat3& Bj = B_[j-1];
        if (!el.active)
        {
            Yj.setZero();
            Bj.setZero();
            continue;
        }
        const JointState js = jointState
        (
            y[j-1], z[j-1], y[j], z[j], in.joints[j-1],
            in.theta0 ? in.theta0[j-1] : Vec3::Zero()
        );
        Yj = js.moment;
        if (implicitMoments)
        {
            Bj = (dt + el.dampingTime)*js.tangent;
        }
        else
        {
            Bj.setZero();
            if (el.dampingTime > 0)
            {
                Yj += el.dampingTime*(js.tangent*(w[j] - w[j-1]));
            }
        }
    }

    // ---- Block-tridiagonal system, 6x6 blocks (section 9.6) ----
    //  constraint of joint i (1 <= i <= N-1):
    //    -P_{i-1} X_{i-1} - h_{i-1} Z_{i-1} w_{i-1} + (P_{i-1} + P_i) X_i
    //      - h_i Z_i w_i - P_i X_{i+1} = s_i - s_{i-1}
    //  rotation of segment i:
    //    -B_i w_{i-1} - h_i Z_i X_i + (K_i + B_i + B_{i+1}) w_i
    //      - h_i Z_i X_{i+1} - B_{i+1} w_{i+1} = rhs_i + Y_{i+1} - Y_i
    //  i.e. A_i p_{i-1} + D_i p_i + C_i p_{i+1} = b_i with
    //    A_i = [[-P_{i-1}, -h_{i-1} Z_{i-1}], [0, -B_i]],
    //    D_i = [[P_{i-1} + P_i, -h_i Z_i], [-h_i Z_i, K_i + B_i + B_{i+1}]],
    //    C_i = [[-P_i, 0], [-h_i Z_i, -B_{i+1}]];
    //  start row: pinned, P_0 X_0 - h_0 Z_0 w_0 - P_0 X_1 = s_0; free and
    //  clamped, X_0 = 0; clamped also w_0 = 0 (and P_0 = 0, s_0 = 0).
    //
    // Block Thomas elimination (right-looking), assembled and eliminated
    // in one pass, 6x6 LU with partial pivoting per block:
    //  D'_i = D_i - A_i G_{i-1},  b'_i = b_i - A_i g_{i-1},
    //  [G_i | g_i] = D'^{-1}_i [C_i | b'_i];
    //  p_{N-1} = g_{N-1},  p_i = g_i - G_i p_{i+1}.
    //  A_i G is formed from the blocks: top rows P_{i-1} T + h Z_{i-1} U
    //  (P = pa I + pb zz^T, Z U a cross product per column), bottom rows
    //  B_i U, for G = [T; U]. G_i and g_i are kept row-major, 6 x 8
    //  (columns 0-5 G, 6 g, 7 padding), in Gbuf_.
    const Vec3 zero(Vec3::Zero());
    double* const Gb = Gbuf_.data();
    for (int i = 0; i < N; ++i)
    {
        const bool fixed0 = clamped && i == 0;
        const double pa = fixed0 ? 0.0 : sw[i].pa;
        const double pb = fixed0 ? 0.0 : sw[i].pb;
        const Vec3& zi = z[i];
        const double hi = c[i].halfL;
        const Vec3 si = svec(i);

        // D_i, column-major M[r + 6 c]; right-hand side b
        double M[36];
        double b[6];
        Mat3 Kd = Kfull_[i];
        Vec3 rhsRot(rhsW_[i].x, rhsW_[i].y, rhsW_[i].z);
        Vec3 bTop = zero;
        double pam = 0, pbm = 0;
        Vec3 zm = zero;
        if (i > 0)
        {
            const bool fixedm = clamped && i == 1;
            pam = fixedm ? 0.0 : sw[i-1].pa;
            pbm = fixedm ? 0.0 : sw[i-1].pb;
            zm = z[i-1];
            bTop = si - svec(i-1);
            Kd += B_[i-1];
            rhsRot -= Y_[i-1];
        }
        if (i < N - 1)
        {
            Kd += B_[i];
            rhsRot += Y_[i];
        }
        for (int a = 0; a < 3; ++a)
        {
            for (int k = 0; k < 3; ++k)
            {
                const double delta = (a == k) ? 1.0 : 0.0;
                // P_{i-1} + P_i
                M[a + 6*k] = (pam + pa)*delta + pbm*zm(a)*zm(k) + pb*zi(a)*zi(k);
                M[3 + a + 6*(3 + k)] = Kd(a, k);
            }
        }
        // -h Z and its place twice: -h Z(a, k) = -h eps_akm z_m
        {
            const double hx = hi*zi(0), hy = hi*zi(1), hz = hi*zi(2);
            const double mhZ[9] = {0, -hz, hy, hz, 0, -hx, -hy, hx, 0};
            // mhZ[a + 3 k] = -(h Z)(a, k), column-major
            for (int a = 0; a < 3; ++a)
            {
                for (int k = 0; k < 3; ++k)
                {
                    M[a + 6*(3 + k)] = mhZ[a + 3*k];
                    M[3 + a + 6*k] = mhZ[a + 3*k];
                }
            }
        }
        for (int a = 0; a < 3; ++a)
        {
            b[a] = bTop(a);
            b[3 + a] = rhsRot(a);
        }

        // Start row (i = 0)
        if (i == 0)
        {
            if (pinned)
            {
                // top-left P_0 (no segment -1), b_top = s_0
                for (int a = 0; a < 3; ++a)
                {
                    for (int k = 0; k < 3; ++k)
                    {
                        M[a + 6*k] = pa*((a == k) ? 1.0 : 0.0) + pb*zi(a)*zi(k);
                    }
                    b[a] = si(a);
                }
            }
            else
            {
                // X_0 = 0: top rows [I 0], and X_0 out of the rotation rows
                for (int a = 0; a < 3; ++a)
                {
                    for (int k = 0; k < 6; ++k)
                    {
                        M[a + 6*k] = (a == k) ? 1.0 : 0.0;
                    }
                    for (int k = 0; k < 3; ++k)
                    {
                        M[3 + a + 6*k] = 0.0;
                    }
                    b[a] = 0.0;
                }
            }
            if (clamped)
            {
                // w_0 = 0: bottom rows [0 I]
                for (int a = 0; a < 3; ++a)
                {
                    for (int k = 0; k < 6; ++k)
                    {
                        M[3 + a + 6*k] = (3 + a == k) ? 1.0 : 0.0;
                    }
                    b[3 + a] = 0.0;
                }
            }
        }

        // D'_i = D_i - A_i G_{i-1}, b'_i = b_i - A_i g_{i-1}:
        // -A_i [T; U] = [P_{i-1} T + h_{i-1} Z_{i-1} U; B_i U]
        if (i > 0)
        {
            const double* Gp = Gb + 48*(i-1);
            const double hm = c[i-1].halfL;
            const Mat3& Bm = B_[i-1];
            for (int col = 0; col < 7; ++col)
            {
                const Vec3 T(Gp[col], Gp[8 + col], Gp[16 + col]);
                const Vec3 U(Gp[24 + col], Gp[32 + col], Gp[40 + col]);
                const Vec3 top =
                    pam*T + (pbm*zm.dot(T))*zm + hm*zm.cross(U);
                const Vec3 bot = Bm*U;
                if (col < 6)
                {
                    for (int a = 0; a < 3; ++a)
                    {
                        M[a + 6*col] += top(a);
                        M[3 + a + 6*col] += bot(a);
                    }
                }
                else
                {
                    for (int a = 0; a < 3; ++a)
                    {
                        b[a] += top(a);
                        b[3 + a] += bot(a);
                    }
                }
            }
        }

        int piv[6];
        lu6(M, piv);

        // [G_i | g_i] = D'^{-1} [C_i | b'_i], C_i = [[-P_i, 0], [-h Z_i,
        // -B_{i+1}]] (zero for the last segment; rows of X_0 and, clamped,
        // of w_0 zero at i = 0)
        double* G = Gb + 48*i;
        const bool last = (i == N - 1);
        const bool topZero = (i == 0 && !pinned);
        const bool botZero = (i == 0 && clamped);
        {
            const double hx = hi*zi(0), hy = hi*zi(1), hz = hi*zi(2);
            const double mhZ[9] = {0, -hz, hy, hz, 0, -hx, -hy, hx, 0};
            for (int a = 0; a < 3; ++a)
            {
                for (int k = 0; k < 3; ++k)
                {
                    const double Pak =
                        pa*((a == k) ? 1.0 : 0.0) + pb*zi(a)*zi(k);
                    G[8*a + k] = (last || topZero) ? 0.0 : -Pak;
                    G[8*a + 3 + k] = 0.0;
                    G[8*(3 + a) + k] =
                        (last || botZero) ? 0.0 : mhZ[a + 3*k];
                    G[8*(3 + a) + 3 + k] =
                        (last || botZero) ? 0.0 : -B_[i](a, k);
                }
                G[8*a + 6] = b[a];
                G[8*(3 + a) + 6] = b[3 + a];
                G[8*a + 7] = 0.0;
                G[8*(3 + a) + 7] = 0.0;
            }
        }
        solve6x8(M, piv, G);
    }
    // Back substitution: p_{N-1} = g_{N-1}, p_i = g_i - G_i p_{i+1}
    for (int i = N - 1; i >= 0; --i)
    {
        const double* G = Gb + 48*i;
        Vec6& p = sol_[i];
        for (int r = 0; r < 6; ++r)
        {
            double x = G[8*r + 6];
            if (i < N - 1)
            {
                const Vec6& q = sol_[i+1];
                for (int k = 0; k < 6; ++k)
                {
                    x -= G[8*r + k]*q(k);
                }
            }
            p(r) = x;
        }
    }

    // ---- New velocities and joint forces ----
    //  v_i = s_i + P_i (X_{i+1} - X_i)
    anchor_ = pinned ? Vec3(sol_[0].head<3>()) : Vec3::Zero();
    for (int i = 0; i < N; ++i)
    {
        const Vec3 Xlo = (i > 0 || pinned) ? Vec3(sol_[i].head<3>()) : Vec3::Zero();
        const Vec3 Xhi = (i < N - 1) ? Vec3(sol_[i+1].head<3>()) : Vec3::Zero();
        v[i] = svec(i) + Pmat(i)*(Xhi - Xlo);
        if (i > 0)
        {
            X_[i-1] = load(Vec3(sol_[i].head<3>()));
        }
    }
    // w at n-1 is still needed for nothing below: overwrite
    for (int i = 0; i < N; ++i)
    {
        w[i] = sol_[i].tail<3>();
    }
    if (out && (out->fluidForce || out->fluidTorque))
    {
        for (int i = 0; i < N; ++i)
        {
            fluidOutputs(i, in.flow[i], load(z[i]), load(v[i]), load(w[i]), *out);
        }
    }

    StepDiagnostics diag;

    // ---- Residual of (*) with z at n-1, and of a fixed start point ----
    //  end of i: v_i + (l_i/2) w_i x z_i, start of i+1: v - (l/2) w x z
    double maxRes = 0;
    for (int i = 0; i + 1 < N; ++i)
    {
        const Vec3 res = (v[i] + c[i].halfL*w[i].cross(z[i]))
          - (v[i+1] - c[i+1].halfL*w[i+1].cross(z[i+1]));
        maxRes = std::max(maxRes, res.norm());
    }
    if (pinned || clamped)
    {
        maxRes = std::max
        (
            maxRes, (v[0] - c[0].halfL*w[0].cross(z[0])).norm()
        );
    }
    diag.maxConstraintResidual = maxRes;

    // Joint moments of the step: Y_j^n = Y_j + B_j (w_j - w_{j-1})
    if (el.active && implicitMoments)
    {
        for (int j = 1; j < N; ++j)
        {
            Y_[j-1] += B_[j-1]*(w[j] - w[j-1]);
        }
    }

    // ---- Update (sections 7, 9.7): exact rotation of z and y ----
    const Vec3 r0 = r[0];
    const Vec3 z0 = z[0];
    for (int i = 0; i < N; ++i)
    {
        if (clamped && i == 0)
        {
            continue;   // segment 0 kept to the last bit
        }
        const double wNorm = w[i].norm();
        Vec3 zn = z[i];
        Vec3 k = Vec3::Zero();
        double sa = 0, omc = 0;
        if (wNorm > 0)
        {
            k = w[i]/wNorm;
            sinOneMinusCos(wNorm*dt, sa, omc);
            zn = (1.0 - omc)*zn + sa*k.cross(zn) + (omc*k.dot(zn))*k;
        }
        zn /= zn.norm();
        z[i] = zn;
        if (y)
        {
            Vec3 yn = y[i];
            if (wNorm > 0)
            {
                yn = (1.0 - omc)*yn + sa*k.cross(yn) + (omc*k.dot(yn))*k;
            }
            y[i] = orthonormalised(yn, zn);
        }
    }

    // Chain rebuilt from the new axes: q_0 = 0,
    // q_{i+1} = q_i + (l_i/2) z_i + (l_{i+1}/2) z_{i+1}; velocities rebuilt
    // likewise: p_{i+1} = p_i + (l_i/2) w_i x z_i + (l_{i+1}/2) w_{i+1} x z_{i+1}
    double mSum = 0;
    Vec3 mr = Vec3::Zero();
    Vec3 mv = Vec3::Zero();
    for (int i = 0; i < N; ++i)
    {
        mSum += c[i].m;
        mr += c[i].m*r[i];
        mv += c[i].m*v[i];
    }
    const Vec3 v0 = v[0];
    Vec3 mq, mp;
    chainFromAxes(N, c, z, w, r, v, mq, mp);
    Vec3 rShift, vShift;
    if (pinned)
    {
        // P_0 stays: r_0 = P_0 + (l_0/2) z_0; v_0 = (l_0/2) w_0 x z_0
        rShift = (r0 - c[0].halfL*z0) + c[0].halfL*z[0];
        vShift = c[0].halfL*w[0].cross(z[0]);
    }
    else if (clamped)
    {
        rShift = r0;
        vShift = v0;
    }
    else
    {
        // c_n = c_{n-1} + dt sum m v/sum m, velocity of the centre kept
        const double invM = 1.0/mSum;
        rShift = (invM*mr + dt*(invM*mv)) - invM*mq;
        vShift = invM*mv - invM*mp;
    }
    for (int i = 0; i < N; ++i)
    {
        r[i] += rShift;
        v[i] += vShift;
    }

    chainDiagnostics(N, c, r, z, diag);
    diag.maxFrameError = frameError(N, y, z);
    return diag;
}

} // End namespace foamfiber

// ************************************************************************* //
