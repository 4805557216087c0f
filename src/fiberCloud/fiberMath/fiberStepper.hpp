/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    One time step of one flexible fibre (thesis 2.18-2.31, docs/model.md
    sections 4-8), given the flow (u, Omega, E) at the segment centres.

    Usage:
    \verbatim
        foamfiber::ModelOptions opts;            // terms, fluid, solver, scheme
        foamfiber::FiberStepper stepper(opts);   // validates the options
        std::vector<foamfiber::SegmentConstants> c =
            stepper.computeConstants(params);    // once per fibre set
        // every step, for every fibre:
        foamfiber::StepDiagnostics d =
            stepper.step(N, c.data(), flow, Fext, dt, r, z, v, w);
        stepper.reynolds(i);     // Re_s of segment i in that step
        stepper.jointForce(j);   // X_j, j = 1..N-1, of that step
    \endverbatim

    The per-segment outputs of a step, computed only when asked (null
    arrays: not formed): Re_s, the joint forces and the force and torque of
    the fluid on each segment (StepOutputs; FiberBlock is one for stepBlock):
    \verbatim
        foamfiber::StepOutputs out;
        out.fluidForce = Fh;  out.fluidTorque = Th;   // N each
        stepper.step(in, dt, foamfiber::FiberStateView(r, z, v, w), out);
    \endverbatim

    The force terms are the compile-time list of terms/forceTerms.hxx (one
    struct per term in terms/, forceSuSp-style: implicit A, C coefficients,
    the fluid's explicit torque, explicit force and torque), summed in list
    order by the scalar step, the coupled step and the SIMD lanes alike.

    With elastic joints or a fixed start end (docs/model.md section 9) the
    step takes a FiberStepInput (joint stiffness, equilibrium rotations,
    external torques) and a FiberStateView that includes the frames y:
    \verbatim
        std::vector<foamfiber::JointConstants> k =
            stepper.jointConstants(c);           // once per fibre set
        foamfiber::FiberStepInput in(N, c.data(), flow);
        in.joints = k.data();  in.theta0 = theta0;   // N-1 each
        foamfiber::FiberStateView s(r, z, v, w, y);
        stepper.step(in, dt, s);
        stepper.jointMoment(j);  // Y_j of that step (elastic + damping)
        stepper.anchorForce();   // X_0: reaction at a pinned start point
    \endverbatim

    Several free chains of the same segments at once (issue 13; one SIMD
    lane per fibre, bit for bit the results of step):
    \verbatim
        foamfiber::FiberBlock b;        // nFibres fibres of N, one after
        b.nFibres = F;  b.flow = flow;  // the other: segment i of fibre f
        b.r = r;  b.z = z;  b.v = v;  b.w = w;   // at f N + i
        b.skip = stuck;  b.Re = Re;  b.jointForce = X;  b.diag = diag;
        stepper.stepBlock(in, dt, b);   // in: N, c, Fext, Text
    \endverbatim

    The stepper owns work arrays which grow to the largest N seen and are
    reused: after the first call with a given N no memory is allocated
    (solver direct; tikhonov reallocates when N changes). Terms not selected
    in ForceTerms are not computed. A stepper is not thread-safe: use one
    per thread.

SourceFiles
    fiberStepper.cpp
    fiberBlockStep.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_fiberStepper_hpp
#define foamfiber_fiberStepper_hpp

#include "fiberTypes.hpp"
#include "resistanceFunctions.hpp"
#include "cylinderDrag.hpp"
#include "blockTridiagonal.hpp"
#include "smallTensors.hpp"
#include "elasticJoints.hpp"

#include <cmath>
#include <vector>

namespace foamfiber
{

//- Constants of one segment for a given model (fluid, terms): they depend
//  only on d, l, rho, the fluid and the term selection, never on the state,
//  and are computed once per fibre set by FiberStepper::computeConstants.
struct SegmentConstants
{
    double d;           //!< diameter [m]
    double l;           //!< length [m]
    double halfL;       //!< l/2
    double m;           //!< mass rho pi d^2 l/4 [kg]
    double volume;      //!< displaced volume pi d^2 l/4 [m^3]

    double re;                  //!< Cox spheroid aspect ratio (0: unused)
    double e;                   //!< its eccentricity (0: unused)
    ResistanceFunctions res;    //!< X^A..Y^H (zero: unused)

    double aY;          //!< 3 pi eta l Y^A
    double aXmY;        //!< 3 pi eta l (X^A - Y^A)
    double cY;          //!< pi eta l^3 Y^C
    double cXmY;        //!< pi eta l^3 (X^C - Y^C)
    double hY;          //!< pi eta l^3 Y^H

    double kA;          //!< 1/2 C_D rho_f d l
    double kC;          //!< 1/24 C_D rho_f d l^3

    double Iperp;       //!< moment of inertia about an axis normal to z
    double Ipar;        //!< moment of inertia about z
    double IdotCoeff;   //!< m (3 R^2 - l^2)/12 (cylinder), else 0

    Vec3 bodyForce;     //!< (m - rho_f V) g, zero without gravity

    SegmentConstants();
};


//- Inputs of one fibre's step (pointers to arrays owned by the caller)
struct FiberStepInput
{
    int N;                          //!< number of segments
    const SegmentConstants* c;      //!< [N]
    const SegmentFlow* flow;        //!< [N] at the current centres
    const Vec3* Fext;               //!< [N] with externalForce, else null
    const Vec3* Text;               //!< [N] with externalTorque, else null
    const JointConstants* joints;   //!< [N-1] with elastic joints
    const Vec3* theta0;             //!< [N-1] equilibrium rotations
                                    //!< (section 9.2); null: straight
    const FlowSampler* sampler;     //!< scheme extrapolated: the flow at
                                    //!< the half-step centres; null: the
                                    //!< first-order Taylor expansion of
                                    //!< flow about the old centres (7.1)

    FiberStepInput
    (
        int N_ = 0,
        const SegmentConstants* c_ = nullptr,
        const SegmentFlow* flow_ = nullptr
    )
    :
        N(N_), c(c_), flow(flow_), Fext(nullptr), Text(nullptr),
        joints(nullptr), theta0(nullptr), sampler(nullptr)
    {}
};


//- The state of one fibre, advanced in place (arrays of N). y may be
//  null without elastic joints; when given it is turned with z (9.1).
struct FiberStateView
{
    Vec3* r;
    Vec3* z;
    Vec3* v;
    Vec3* w;
    Vec3* y;

    FiberStateView
    (
        Vec3* r_, Vec3* z_, Vec3* v_, Vec3* w_, Vec3* y_ = nullptr
    )
    :
        r(r_), z(z_), v(v_), w(w_), y(y_)
    {}
};


//- Optional per-segment outputs of a step (arrays of N owned by the caller;
//  null: not computed, nothing costs). Given to FiberStepper::step; the
//  FiberBlock of stepBlock is one (arrays of nFibres N there).
//  fluidForce and fluidTorque are the force and torque of the fluid on
//  each segment in the step, with A, C and T^E as assembled in it (z and
//  v, w at n-1) and v_n, w_n the velocities the step solved for (before
//  the chain rebuild of section 7, which keeps sum m v):
//      F_h = A (u - v_n) + F^E,   T_h = C (Omega - w_n) + T^E + T^F
//  A, C, T^E: the implicit parts and the strain-rate torque of the fluid
//  terms (viscousDrag, dynamicDrag, strainTorque); F^E, T^F: the explicit
//  parts of terms marked fluid (none today). gravity (with buoyancy) and
//  the external loads are not fluid forces. So that, per segment,
//      m (v_n - v_{n-1})/dt = F_h + (m - rho_f V) g + F^ext + X_{i+1} - X_i
//  and summed over a free chain the joint forces cancel.
struct StepOutputs
{
    double* Re;                 //!< Re_s (reynolds), or null
    Vec3* jointForce;           //!< X_{i+1} on segment i (jointForce(i+1)),
                                //!< zero on the last segment; or null
    Vec3* fluidForce;           //!< F_h [N], or null
    Vec3* fluidTorque;          //!< T_h [N m], or null

    StepOutputs()
    :
        Re(nullptr), jointForce(nullptr), fluidForce(nullptr),
        fluidTorque(nullptr)
    {}
};


//- Several fibres of the same segments for FiberStepper::stepBlock: nFibres
//  fibres of N segments stored one after the other (segment i of fibre f
//  at index f N + i of flow, r, z, v, w and of the outputs)
struct FiberBlock
:
    public StepOutputs          // Re, jointForce, fluidForce, fluidTorque:
                                // [nFibres N], or null
{
    int nFibres;
    const SegmentFlow* flow;    //!< [nFibres N] at the current centres
    Vec3* r;                    //!< [nFibres N], advanced in place
    Vec3* z;
    Vec3* v;
    Vec3* w;
    const unsigned char* skip;  //!< [nFibres]: non-zero, not stepped
                                //!< (outputs untouched); null: none
    int forceStride;            //!< FiberStepInput::Fext and Text of fibre
                                //!< f start at f forceStride: 0 (one array
                                //!< of N for all) or N (one per fibre)
    StepDiagnostics* diag;      //!< [nFibres] out, or null

    FiberBlock()
    :
        StepOutputs(),
        nFibres(0), flow(nullptr), r(nullptr), z(nullptr), v(nullptr),
        w(nullptr), skip(nullptr), forceStride(0), diag(nullptr)
    {}
};


class FiberStepper
{
public:

    //- Fibres stepped together by stepBlock (SIMD lanes)
    static const int laneWidth = 4;

    //- Construct for the given options; throws std::invalid_argument for
    //  an inconsistent selection (inertia none without viscous drag,
    //  negative C_D, alpha, density or viscosity).
    explicit FiberStepper(const ModelOptions& opts);

    const ModelOptions& options() const { return opts_; }

    //- Constants of a segment (docs/model.md sections 1, 3-5):
    //      m = rho pi d^2 l/4, V = pi d^2 l/4,
    //      A^v = 3 pi eta l [Y^A I + (X^A - Y^A) zz]          (2.11)
    //      C^v = pi eta l^3 [Y^C I + (X^C - Y^C) zz]          (2.12)
    //      H^v: E -> pi eta l^3 Y^H z x (E z)                 (2.13, errata)
    //        (with viscousDrag and strainTorque)
    //      A^I = 1/2 C_D rho_f d l v_perp P_perp,
    //      C^I = 1/24 C_D rho_f d l^3 v_perp P_perp           (2.17)
    //      cylinder: I = m(l^2 + 3R^2)/12 (I - zz) + m R^2/2 zz  (B.12),
    //                Idot = m(3R^2 - l^2)/12 (w_{n-1} x z) z^T
    //                (one dyad of B.15, docs/model.md section 5)
    //      thinRod:  I = m l^2/12 identity                    (4.3)
    //  Throws std::invalid_argument for d, l not positive, rho negative
    //  or, with viscous or dynamic drag selected, l/d < exp(1.24^2)
    //  (the message names the value and the limit).
    SegmentConstants segmentConstants(const FiberParams& p) const;

    //- Constants of N segments
    void computeConstants
    (
        int N,
        const FiberParams* p,
        SegmentConstants* c
    ) const;

    //- Constants of a fibre
    std::vector<SegmentConstants> computeConstants
    (
        const std::vector<FiberParams>& p
    ) const;

    //- Joint stiffness of a fibre (docs/model.md section 9.3) from the
    //  segment constants and the elastic options: jc[j-1] for joint j =
    //  1..N-1 (jointStiffness of the two segments). Zero without elastic
    //  joints.
    void jointConstants
    (
        int N,
        const SegmentConstants* c,
        JointConstants* jc
    ) const;

    //- As above, N - 1 joints of a fibre
    std::vector<JointConstants> jointConstants
    (
        const std::vector<SegmentConstants>& c
    ) const;

    //- Size the work arrays for fibres of up to maxN segments
    void reserve(int maxN);

    //- Advance one fibre of N segments by dt (docs/model.md sections 4-8,
    //  thesis 2.18-2.31), with every coefficient tensor at the state n-1:
    //      M = m/dt I + A,  s = M^{-1} (m/dt v_{n-1} + A u + F)       (2.18)
    //      K = Idot + I/dt + C,
    //      b = K^{-1} (I/dt w_{n-1} + C Omega + T^E)                  (2.20)
    //      P = M^{-1},  R = (l/2)^2 Z K^{-1} Z,  Z a = z x a
    //      Q_j X_{j-1} + S_j X_j + T_j X_{j+1} = V_j,  j = 1..N-1     (2.27)
    //        Q_j = -(P_{j-1} + R_{j-1}),  S_j = P_{j-1} - R_{j-1} + P_j - R_j,
    //        T_j = -(P_j + R_j),
    //        V_j = -(s_{j-1} - (l_{j-1}/2) Z_{j-1} b_{j-1} - s_j - (l_j/2) Z_j b_j)
    //      v = s + P (X_{i+1} - X_i),  w = b + (l/2) K^{-1} Z (X_{i+1} + X_i)
    //      projected: z rotated by |w| dt about w (Rodrigues), c_n = c_{n-1}
    //        + dt sum m v/sum m, chain rebuilt from the new axes     (section 7)
    //      thesis: r += dt v, z += dt w x z                     (2.30-2.31)
    //  A, C, I/dt and M are of the form a I + b zz and are inverted in
    //  closed form; K (with the one-dyad Idot) by Sherman-Morrison; the
    //  joint system by symmetric block Thomas elimination (solver direct)
    //  or the dense Tikhonov solve.
    //  In: c[N], flow[N] at the current centres, Fext[N] (constant
    //  external force per segment; read only with externalForce selected,
    //  may be null otherwise). In/out: r, z, v, w (N each). Returns the
    //  diagnostics of section 8. Throws std::invalid_argument for N < 1,
    //  dt <= 0 or a missing Fext.
    StepDiagnostics step
    (
        int N,
        const SegmentConstants* c,
        const SegmentFlow* flow,
        const Vec3* Fext,
        double dt,
        Vec3* r,
        Vec3* z,
        Vec3* v,
        Vec3* w
    );

    //- As above on a FiberState; Fext may be null
    StepDiagnostics step
    (
        const std::vector<SegmentConstants>& c,
        const std::vector<SegmentFlow>& flow,
        double dt,
        FiberState& state,
        const std::vector<Vec3>* Fext = nullptr
    );

    //- Advance one fibre by dt, every option of sections 4-9: external
    //  torques (with externalTorque), elastic joints and fixed start ends
    //  (the coupled (X, w) system of section 9.6, 6x6 block Thomas), the
    //  frames y turned with z (section 9.1; required with elastic joints).
    //  Without elastic joints and with a free start this is the step
    //  above, bit for bit (with y, if given, turned as well).
    //  Scheme extrapolated (second order, docs/model.md 7.1): from the
    //  state s, a = two projected steps of dt/2 (the second with the flow
    //  at the centres after the first: in.sampler, or without one
    //  u + E dr + Omega x dr, Omega and E unchanged), b = one projected
    //  step of dt; then w = 2 w_a - w_b, z = (2 z_a - z_b)/|2 z_a - z_b|,
    //  y = orthonormalised 2 y_a - y_b, centre of mass and its velocity
    //  2 c_a - c_b (free start), and the chain and its velocities rebuilt
    //  as in section 7 (from P_0 pinned; segment 0 kept clamped). Joint
    //  forces, moments and the anchor force: 2 X_a - X_b (X_a of the
    //  second half step); Reynolds numbers those of the old state. A step
    //  that does not resolve the rotation (|z_a - z_b| or dt |w_a - w_b|
    //  above 0.1 for a segment) keeps a, the two half steps.
    //  Throws std::invalid_argument for a missing input the options need,
    //  N < 1 or dt <= 0; elastic joints and fixed start ends need solver
    //  direct and scheme projected or extrapolated (checked by the
    //  constructor).
    StepDiagnostics step
    (
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state
    );

    //- As above, and the outputs asked for in out (arrays of N): Re_s and
    //  the joint forces as reynolds() and jointForce(), the fluid force and
    //  torque of StepOutputs. Scheme extrapolated: the fluid force and
    //  torque of the step are the Richardson combination of the mean force
    //  over the step, (F_a1 + F_a2) - F_b from the impulses (dt/2) F_a1 +
    //  (dt/2) F_a2 of the two half steps and dt F_b of the full one (the
    //  half steps' mean (F_a1 + F_a2)/2 where the safeguard keeps a).
    StepDiagnostics step
    (
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state,
        const StepOutputs& out
    );

    //- Scheme extrapolated (docs/model.md 7.1) in two phases, for a caller
    //  that samples the flow at the half-step centres itself, between the
    //  two calls, for many fibres at once (the cloud: serial, or parallel
    //  where a half-step centre may lie in another processor's part).
    //  beginExtrapolated saves the state into start (arrays of N owned by
    //  the caller; y when the state has frames) and takes the first half
    //  step dt/2 in place; its diagnostics go to finishExtrapolated. The
    //  caller then samples the flow at the centres state.r into flowMid
    //  [N]. finishExtrapolated takes the second half step with flowMid,
    //  the full step dt from start (in place there: start is consumed)
    //  and combines them as step does: begin, sample, finish is step(in,
    //  dt, state) with in.sampler giving flowMid, bit for bit, whatever
    //  the stepper did for other fibres in between (the results of the
    //  last step, reynolds() ..., are those of finishExtrapolated). in is
    //  the same for both calls (in.flow at the old centres; in.sampler is
    //  not read). Throws std::invalid_argument as step does, for another
    //  scheme, or for a missing flowMid or start.y
    //  With out (fluidForce, fluidTorque: arrays of N, or null) begin
    //  writes the first half step's fluid force and torque there and
    //  finish replaces them by the step's (as step with outputs).
    StepDiagnostics beginExtrapolated
    (
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state,
        const FiberStateView& start,
        const StepOutputs* out = nullptr
    );

    StepDiagnostics finishExtrapolated
    (
        const FiberStepInput& in,
        const SegmentFlow* flowMid,
        double dt,
        const FiberStateView& state,
        const FiberStateView& start,
        const StepDiagnostics& first,
        const StepOutputs* out = nullptr
    );

    //- Advance the fibres of a block by dt, each exactly as step(in, dt,
    //  ...) would (the same operations in the same order, so a fibre's
    //  result does not depend on the fibres stepped with it): in gives N,
    //  the constants c (shared by the fibres), Fext and Text (with the
    //  block's forceStride); in.flow is not read (the block's flow is).
    //  Free chains with solver direct and scheme projected or thesis
    //  (blockSteppable()) are stepped laneWidth fibres at a time in a
    //  structure-of-arrays layout, on AVX2 where the CPU has it, else SSE2
    //  (fiberBlockStep.cpp); any other
    //  selection fibre by fibre with step (without frames: a set with
    //  elastic joints or a fixed start needs step, for y, jointMoment and
    //  anchorForce). No memory is allocated after the first call with a
    //  given N. The per-fibre results (Re_s, X_j, diagnostics) are written
    //  to the block's outputs; reynolds() and jointForce() are not those
    //  of any fibre after this call. Throws std::invalid_argument as step
    //  does, or for a forceStride other than 0 or N.
    void stepBlock
    (
        const FiberStepInput& in,
        double dt,
        const FiberBlock& block
    );

    //- Whether stepBlock steps several fibres at a time for these options
    bool blockSteppable() const;

    // Results of the last step (valid until the next call)

        //- Number of segments of the last step
        int lastN() const { return lastN_; }

        //- Reynolds number of segment i (0..N-1) in the last step:
        //  Re_s = rho_f d |u - v|/eta = d |u - v|/nu (thesis 2.3), with v
        //  at the start of the step (the velocity the drag tensors were
        //  evaluated with). Evaluated on request (one square root).
        //  Zero when nu = 0 (no fluid).
        double reynolds(int i) const
        {
            const std::size_t k = static_cast<std::size_t>(i);
            const double nu = opts_.fluid.nu;
            return nu > 0 ? d_[k]*std::sqrt(relSqr_[k])/nu : 0.0;
        }

        //- Joint force X_j, j = 1..N-1 (docs/model.md section 6): it acts
        //  as +X_j on segment j-1 (at its end point) and as -X_j on
        //  segment j (at its start point)
        Vec3 jointForce(int j) const
        {
            const small::V3& x = X_[static_cast<std::size_t>(j - 1)];
            return Vec3(x.x, x.y, x.z);
        }

        //- Absolute Tikhonov alpha of the last step (0 with solver direct)
        double lastTikhonovAlpha() const { return lastAlpha_; }

        //- Joint moment Y_j^n, j = 1..N-1, of the last step (elastic plus
        //  damping, linearised as solved; docs/model.md section 9.4): it
        //  acts as +Y_j on segment j-1 and -Y_j on segment j. Zero without
        //  elastic joints.
        Vec3 jointMoment(int j) const;

        //- Reaction X_0 at a pinned start point in the last step: it acts
        //  as -X_0 on segment 0 at P_0 (section 9.5). Zero otherwise.
        Vec3 anchorForce() const { return anchor_; }


private:

    //- Work data of one segment for one step
    struct SegmentWork
    {
        small::V3 s;            //!< s_i
        small::V3 b;            //!< b_i
        small::V3 lZb;          //!< (l_i/2) Z_i b_i
        small::V3 hv;           //!< K_i^{-1} y = ka y + (z_i.y) hv
        double ka;
        double pa;              //!< P_i = M_i^{-1} = pa I + pb z z^T
        double pb;
    };

    void solveTikhonov(int n);

    //- Doubles of stepBlock work for fibres of up to maxN segments
    static std::size_t blockWorkSize(int maxN);

    //- Work data of the fluid's part of one segment (the outputs only)
    struct HydroWork
    {
        double aA, bA, aC, bC;  //!< A, C of the step
        small::V3 TE;           //!< T^E (+ explicit torques of fluid terms)
        small::V3 FE;           //!< explicit forces of fluid terms
    };

    //- fluidForce[i], fluidTorque[i] of out from hydro_[i]
    void fluidOutputs
    (
        int i,
        const SegmentFlow& f,
        const small::V3& z,
        const small::V3& vNew,
        const small::V3& wNew,
        const StepOutputs& out
    ) const;

    //- One step of the first-order scheme (projected or thesis;
    //  extrapolated is stepped as projected); the fluid force and torque
    //  into out if given (Re and jointForce: by step)
    StepDiagnostics stepOnce
    (
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state,
        const StepOutputs* out = nullptr
    );

    //- The second-order step of docs/model.md 7.1 for one fibre
    //  (beginExtrapolated, the flow of in.sampler or the Taylor expansion,
    //  finishExtrapolated; fiberStepperExtrapolated.cpp)
    StepDiagnostics stepExtrapolated
    (
        const StepOutputs* out,
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state
    );

    //- The coupled step of section 9.6 after the per-segment pass
    StepDiagnostics stepCoupled
    (
        const FiberStepInput& in,
        double dt,
        const FiberStateView& state,
        const StepOutputs* out
    );

    ModelOptions opts_;

    int capacity_;
    int lastN_;
    double lastAlpha_;

    std::vector<SegmentWork> seg_;
    std::vector<small::Sym3> negPpR_;   //!< -(P_i + R_i) = Q_{i+1} = T_i
    std::vector<small::Sym3> PmR_;      //!< P_i - R_i
    std::vector<double> relSqr_;        //!< |u_i - v_i|^2 at the start
    std::vector<double> d_;             //!< d_i of the last step
    std::vector<HydroWork> hydro_;      //!< fluid parts (outputs asked)
    std::vector<double> blockWork_;     //!< stepBlock lanes (raw storage)

    // Per joint
    std::vector<small::Sym3> S_;
    std::vector<small::V3> V_;
    std::vector<small::V3> X_;
    std::vector<small::Sym3> Sinv_;     //!< Thomas work
    std::vector<small::V3> Vp_;         //!< Thomas work

    // Tikhonov only
    std::vector<Mat3> Qm_;
    std::vector<Mat3> Sm_;
    std::vector<Mat3> Tm_;
    std::vector<Vec3> Vm_;
    std::vector<Vec3> Xm_;
    TikhonovSolver tikhonov_;

    // Coupled system (section 9.6) only
    Vec3 anchor_;
    std::vector<Mat3> Kfull_;           //!< K_i (3x3)
    std::vector<small::V3> rhsW_;       //!< rhs_i of the rotation rows
    std::vector<Vec3> Y_;               //!< Y_j, j = 1..N-1 (index j-1)
    std::vector<Mat3> B_;               //!< B_j, j = 1..N-1 (index j-1)
    typedef Eigen::Matrix<double, 6, 1, Eigen::DontAlign> Vec6;
    std::vector<double> Gbuf_;          //!< [G_i | g_i], 6 x 8 row-major
    std::vector<Vec6> sol_;             //!< (X_i, w_i)

    // Scheme extrapolated only (section 7.1): the start state and the
    // state of the full step b (stepExtrapolated), the flow at the
    // half-step centres, and X, Y of the second half step
    std::vector<Vec3> rB_, zB_, vB_, wB_, yB_;
    std::vector<SegmentFlow> flowMid_;
    std::vector<small::V3> Xa_;
    std::vector<Vec3> Ya_;

    //- The fluid force and torque of the second half step and of the full
    //  step (outputs of scheme extrapolated only)
    std::vector<Vec3> Fa2_, Ta2_, Fb_, Tb_;
};

} // End namespace foamfiber

#endif

// ************************************************************************* //
