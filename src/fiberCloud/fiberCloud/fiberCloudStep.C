/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The step phase of the fibre cloud (docs/model.md sections 4-9): every
    free fibre of a set advanced by the core (fiberMath/), free chains
    laneWidth fibres at a time (FiberStepper::stepBlock), scheme
    extrapolated in its two phases around the sample of its half-step
    centres (fiberCloudSampling.C), every other selection fibre by fibre;
    then the checks of every stepped fibre (finite, physical) and the run
    stopped with the likely cause when one fails.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "fiberStop.H"

#include <cstdlib>

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

namespace
{

//- The selected fluid outputs of set s from segment o on (output.fields:
//  fluidForce, fluidTorque; docs/model.md section 8), null where not selected
foamfiber::StepOutputs fluidOutputs(Foam::fiberSet& s, const Foam::label o)
{
    foamfiber::StepOutputs out;
    if (!s.fluidForce().empty())
    {
        out.fluidForce = s.fluidForce().data() + o;
    }
    if (!s.fluidTorque().empty())
    {
        out.fluidTorque = s.fluidTorque().data() + o;
    }
    return out;
}

//- The inputs of fibre f (from segment o = f N) of a set: its flow, its
//  equilibrium rotations and, with contacts (Fload non-empty: the
//  interaction phase's loads of every fibre), its own loads; else in keeps
//  the set's shared Fext and Text
void fibreInputs
(
    const Foam::fiberSet& s,
    const Foam::label f,
    const std::vector<foamfiber::SegmentFlow>& flow,
    const std::vector<foamfiber::Vec3>& Fload,
    const std::vector<foamfiber::Vec3>& Tload,
    foamfiber::FiberStepInput& in
)
{
    const Foam::label o = f*s.nSegments();
    in.flow = &flow[o];
    in.theta0 = s.theta0(f);
    if (!Fload.empty())
    {
        in.Fext = Fload.data() + o;
        in.Text = Tload.data() + o;
    }
}


//- Before fibre f of nF is stepped: every stopPollInterval fibres a stop
//  is polled (a stop inside a long step, serial runs; fiberStop.H); false
//  for a stuck fibre (not stepped)
bool fibreToStep
(
    const Foam::Time& runTime,
    const Foam::fiberSet& s,
    const Foam::label f,
    const Foam::label nF
)
{
    if (f > 0 && f % Foam::fiberSet::stopPollInterval == 0)
    {
        Foam::fiberStop::pollLocal(runTime, [&]()
        {
            return "in the fibre step of set " + s.name() + " (fibre "
                + std::to_string(f) + " of " + std::to_string(nF) + ")";
        });
    }
    return s.status()[f] != Foam::fiberSet::STUCK;
}

} // End anonymous namespace


bool Foam::fiberCloud::stepSet
(
    fiberSet& s,
    const scalar dt,
    foamfiber::StepDiagnostics& diag,
    scalar& maxRe,
    label& badFiber
)
{
    using foamfiber::Vec3;

    const label N = s.nSegments();
    foamfiber::FiberStepper& stepper = s.stepper();
    setWork& w = work(s);

    // One step of every free fibre, from a copy of its state (with the
    // frames y of a set with elastic joints, docs/model.md 9.1)
    const bool frames = s.hasFrames();
    std::copy(s.r().begin(), s.r().end(), w.rOld.begin());
    std::copy(s.z().begin(), s.z().end(), w.zOld.begin());
    if (frames)
    {
        std::copy(s.y().begin(), s.y().end(), w.yOld.begin());
    }
    // Inputs shared by the fibres of the set (section 9.6): constants,
    // external force and torque, joint stiffness
    foamfiber::FiberStepInput in
    (
        static_cast<int>(N), s.constants().data(), nullptr
    );
    in.Fext = s.externalForce();
    in.Text = s.externalTorque();
    in.joints = s.jointConstants();
    if (perFibreLoads())
    {
        if (!s.nFibers())
        {
            return true;    // none here (a processor's part): no loads
        }
        // Each fibre's own loads (interactionPhase): fibre f's at f N
        in.Fext = w.Fload.data();
        in.Text = w.Tload.data();
    }
    if
    (
        stepper.blockSteppable() && !frames
     && s.options().startEnd == foamfiber::StartEnd::free
    )
    {
        return stepSetBlock(s, in, dt, diag, maxRe, badFiber);
    }

    // scheme extrapolated: the flow at the half-step centres sampled
    // (second order in solved flows, docs/model.md 7.1); FOAMFIBER_NO_SAMPLER
    // set: the core's first-order Taylor expansion (tests/test_sampling.py)
    static const bool noSampler =
        std::getenv("FOAMFIBER_NO_SAMPLER") != nullptr;
    if (!noSampler && s.options().scheme == foamfiber::Scheme::extrapolated)
    {
        return stepSetExtrapolated(s, in, dt, diag, maxRe, badFiber);
    }

    // Fibre by fibre
    const label nF = s.nFibers();
    const Time& runTime = mesh_.time();
    for (label f = 0; f < nF; ++f)
    {
        if (!fibreToStep(runTime, s, f, nF))
        {
            continue;
        }
        const label o = f*N;
        fibreInputs(s, f, w.flow, w.Fload, w.Tload, in);
        const foamfiber::StepDiagnostics d = stepper.step
        (
            in, dt,
            foamfiber::FiberStateView
            (
                &s.r()[o], &s.z()[o], &s.v()[o], &s.w()[o],
                frames ? &s.y()[o] : nullptr
            ),
            fluidOutputs(s, o)
        );
        if (!fiberStepped(s, f, dt, d, diag, maxRe))
        {
            // The caller stops the run without writing: the last complete
            // written time is the restart point
            badFiber = f;
            return false;
        }
    }
    return true;
}


bool Foam::fiberCloud::stepSetBlock
(
    fiberSet& s,
    const foamfiber::FiberStepInput& in,
    const scalar dt,
    foamfiber::StepDiagnostics& diag,
    scalar& maxRe,
    label& badFiber
)
{
    // Free chains: laneWidth fibres at a time (FiberStepper::stepBlock,
    // each fibre exactly as step); the stuck ones skipped
    const label N = s.nSegments();
    const label nF = s.nFibers();
    setWork& w = work(s);
    for (label f = 0; f < nF; ++f)
    {
        w.skip[f] = s.status()[f] == fiberSet::STUCK;
    }
    foamfiber::FiberBlock blk;
    blk.nFibres = static_cast<int>(nF);
    blk.flow = w.flow.data();
    blk.r = s.r().data();
    blk.z = s.z().data();
    blk.v = s.v().data();
    blk.w = s.w().data();
    blk.skip = w.skip.data();
    // With contacts each fibre has its own loads (in.Fext, in.Text: the
    // set's w.Fload, w.Tload), else one array shared by the fibres
    blk.forceStride = perFibreLoads() ? static_cast<int>(N) : 0;
    blk.Re = s.Re().data();
    blk.jointForce = s.Xend().data();
    // The fluid force and torque of the step (output.fields), else null:
    // not formed
    const foamfiber::StepOutputs fo = fluidOutputs(s, 0);
    blk.fluidForce = fo.fluidForce;
    blk.fluidTorque = fo.fluidTorque;
    blk.diag = w.diag.data();
    s.stepper().stepBlock(in, dt, blk);
    for (label f = 0; f < nF; ++f)
    {
        if (w.skip[f])
        {
            continue;
        }
        const label o = f*N;
        bool finite = true;
        for (label i = 0; i < N; ++i)
        {
            finite = finite && s.r()[o + i].allFinite()
                && s.z()[o + i].allFinite() && s.v()[o + i].allFinite()
                && s.w()[o + i].allFinite();
            maxRe = max(maxRe, s.Re()[o + i]);
        }
        if (!finite || !physical(s, f, dt, w.diag[f]))
        {
            badFiber = f;
            return false;
        }
        diag.combine(w.diag[f]);
    }
    return true;
}


bool Foam::fiberCloud::stepSetExtrapolated
(
    fiberSet& s,
    foamfiber::FiberStepInput& in,
    const scalar dt,
    foamfiber::StepDiagnostics& diag,
    scalar& maxRe,
    label& badFiber
)
{
    // docs/model.md 7.1, as FiberStepper::step with a sampler, in phases
    // over the fibres of the set: (a) the start state saved and the first
    // half step; (b) the half-step centres located (walks from the
    // segments' cells, continued across processors, into separate
    // buffers) and the flow sampled there; (c) the second half step with
    // that flow, the full step from the start state and the combination
    const label N = s.nSegments();
    const label nF = s.nFibers();
    const bool frames = s.hasFrames();
    foamfiber::FiberStepper& stepper = s.stepper();
    setWork& w = work(s);
    auto state = [&](const label o)
    {
        return foamfiber::FiberStateView
        (
            &s.r()[o], &s.z()[o], &s.v()[o], &s.w()[o],
            frames ? &s.y()[o] : nullptr
        );
    };
    auto start = [&](const label o)
    {
        return foamfiber::FiberStateView
        (
            &w.r0[o], &w.z0[o], &w.v0[o], &w.w0[o],
            frames ? &w.y0[o] : nullptr
        );
    };

    // (a)
    const Time& runTime = mesh_.time();
    for (label f = 0; f < nF; ++f)
    {
        if (!fibreToStep(runTime, s, f, nF))
        {
            continue;
        }
        const label o = f*N;
        fibreInputs(s, f, w.flow, w.Fload, w.Tload, in);
        const foamfiber::StepOutputs out = fluidOutputs(s, o);
        w.diagHalf[f] = stepper.beginExtrapolated
        (
            in, dt, state(o), start(o), &out
        );
    }

    // (b) (collective)
    sampleHalfSteps(s);
    addEddies(s, work(s).flowMid);

    // (c)
    for (label f = 0; f < nF; ++f)
    {
        if (s.status()[f] == fiberSet::STUCK)
        {
            continue;
        }
        const label o = f*N;
        fibreInputs(s, f, w.flow, w.Fload, w.Tload, in);
        const foamfiber::StepOutputs out = fluidOutputs(s, o);
        const foamfiber::StepDiagnostics d = stepper.finishExtrapolated
        (
            in, &w.flowMid[o], dt, state(o), start(o), w.diagHalf[f], &out
        );
        if (!fiberStepped(s, f, dt, d, diag, maxRe))
        {
            badFiber = f;
            return false;
        }
    }
    return true;
}


bool Foam::fiberCloud::fiberStepped
(
    fiberSet& s,
    const label f,
    const scalar dt,
    const foamfiber::StepDiagnostics& d,
    foamfiber::StepDiagnostics& diag,
    scalar& maxRe
)
{
    using foamfiber::Vec3;
    const label N = s.nSegments();
    const label o = f*N;
    const bool frames = s.hasFrames();
    const foamfiber::FiberStepper& stepper = s.stepper();
    bool finite = true;
    for (label i = 0; i < N; ++i)
    {
        finite = finite && s.r()[o + i].allFinite()
            && s.z()[o + i].allFinite() && s.v()[o + i].allFinite()
            && s.w()[o + i].allFinite()
            && (!frames || s.y()[o + i].allFinite());
    }
    if (!finite || !physical(s, f, dt, d))
    {
        return false;
    }

    diag.combine(d);
    for (label i = 0; i < N; ++i)
    {
        const int ii = static_cast<int>(i);
        s.Re()[o + i] = stepper.reynolds(ii);
        maxRe = max(maxRe, s.Re()[o + i]);
        s.Xend()[o + i] =
            i + 1 < N ? stepper.jointForce(ii + 1) : Vec3::Zero();
    }
    if (frames)
    {
        // Y_j of joint j (between j-1 and j) on segment j (9.3)
        s.jointMoment()[o] = Vec3::Zero();
        for (label j = 1; j < N; ++j)
        {
            s.jointMoment()[o + j] =
                stepper.jointMoment(static_cast<int>(j));
        }
    }
    if (s.pinned())
    {
        // X_0, acting as -X_0 on segment 0 at P_0 (9.5)
        s.anchorForce()[f] = stepper.anchorForce();
    }
    return true;
}


void Foam::fiberCloud::stepFailed
(
    const fiberSet& s,
    const label bad,
    const label sub,
    const label nSub,
    const scalar dt
)
{
    // Nothing is written: the last complete written time (or the start) is
    // the restart point. A non-finite flow at the fibre is the flow's
    // fault, not the fibre step's
    string flowFault = flowFaultText(s, bad);
    if
    (
        flowFault.empty() && !stepFault_.empty()
     && maxFlowSpeed_*dt > 0.1*meshExtent_
    )
    {
        // The flow itself is not resolved by the step
        OStringStream os;
        os.precision(4);
        os  << "the flow's largest speed " << maxFlowSpeed_
            << " m/s carries a fibre " << maxFlowSpeed_*dt
            << " m per fibre step, against a mesh of "
            << meshExtent_ << " m: check the flow field U (its"
            << " units, a diverged or edited field) or reduce"
            << " the time step";
        flowFault = os.str();
    }
    FatalErrorInFunction
        << "Fibre set " << s.name() << ", fibre "
        << s.fiberIds()[bad] << ": the fibre step gave a "
        << (stepFault_.empty()
            ? "non-finite state (NaN or Inf)"
            : "non-physical state: " + stepFault_).c_str()
        << " in the flow step to time " << mesh_.time().timeName()
        << ", sub-step " << sub + 1 << " of " << nSub
        << " (dt = " << dt << " s)" << nl
        << "    Likely cause: "
        << (flowFault.empty() ? faultCause(s, dt) : flowFault).c_str()
        << nl << "    Nothing was written for this time; the"
        << " run restarts from the last written time"
        << " (startFrom latestTime) or from the start" << nl
        << exit(FatalError);
}


Foam::scalar Foam::fiberCloud::speedLimit
(
    const fiberSet& s,
    const scalar dt,
    scalar& vSettle
) const
{
    // A fibre is carried by the flow and driven by its body and external
    // forces against its drag: it does not move much faster than the flow's
    // largest speed plus the speed its forces give it against the drag
    // (settling, v = F/A with viscous drag, sqrt(F/k_A) with dynamic drag
    // only), whatever its inertia; plus a fibre length per step for its
    // own motion (elastic recoil, rotation). Without any drag nothing
    // bounds the speed (a ballistic fibre): no limit
    const foamfiber::ForceTerms& t = s.options().terms;
    const foamfiber::Vec3* Fext = s.externalForce();
    vSettle = 0;
    scalar L = 0;
    for (label i = 0; i < s.nSegments(); ++i)
    {
        const foamfiber::SegmentConstants& c = s.constants()[i];
        L += c.l;
        const scalar F =
            (t.gravity ? c.bodyForce.norm() : 0)
          + (Fext ? Fext[i].norm() : 0);
        const scalar a = min(c.aY, c.aY + c.aXmY);
        if (t.viscousDrag && a > 0)
        {
            vSettle = max(vSettle, F/a);
        }
        else if (t.dynamicDrag && c.kA > 0)
        {
            vSettle = max(vSettle, Foam::sqrt(F/c.kA));
        }
        else
        {
            return -1;
        }
    }
    return speedFactor*(maxFlowSpeed_ + vSettle) + L/dt;
}


bool Foam::fiberCloud::physical
(
    const fiberSet& s,
    const label f,
    const scalar dt,
    const foamfiber::StepDiagnostics& d
)
{
    // Cheap: one squared norm per segment, and the fibre's diagnostics
    const label N = s.nSegments();
    const label o = f*N;
    if (d.maxJointGap > maxJointGap)
    {
        OStringStream os;
        os.precision(4);
        os  << "a joint gap of " << d.maxJointGap << " segment lengths (more"
            << " than " << maxJointGap << " l: the joints came apart)";
        stepFault_ = os.str();
        return false;
    }
    // Two bounds: the dynamics (speedLimit; none without drag) and the
    // mesh: a segment that moves farther than the mesh's extent in one step
    // is not resolved by it (a frozen flow of 1e6 m/s carries the fibres
    // 1000 m per millisecond step through a box of 0.1 m)
    if (boundSet_ != s.index() || boundDt_ != dt)
    {
        // Once per set and sub-step (the flow's speed changes per evolve,
        // which resets boundSet_)
        boundSet_ = s.index();
        boundDt_ = dt;
        boundDyn_ = speedLimit(s, dt, boundSettle_);
    }
    const scalar vSettle = boundSettle_;
    // With dispersion (model.md 15): the fibre's eddy velocity of the
    // sub-step is part of the flow it follows
    const scalar vDyn =
        boundDyn_ >= 0 && f < label(work(s).eddyMean.size())
      ? boundDyn_ + speedFactor*work(s).eddyMean[f].norm()
      : boundDyn_;
    const scalar vMesh = meshExtent_/dt;
    const scalar vMax = vDyn < 0 ? vMesh : min(vDyn, vMesh);
    const scalar vMax2 = vMax*vMax;
    for (label i = 0; i < N; ++i)
    {
        const scalar v2 = s.v()[o + i].squaredNorm();
        if (v2 > vMax2)
        {
            OStringStream os;
            os.precision(4);
            os  << "segment " << i << " moves at " << Foam::sqrt(v2)
                << " m/s, more than ";
            if (vMax == vMesh)
            {
                os  << "the mesh's extent " << meshExtent_ << " m per step"
                    << " (" << vMesh << " m/s: the step does not resolve the"
                    << " motion)";
            }
            else
            {
                os  << speedFactor << " x (the flow's largest speed "
                    << maxFlowSpeed_ << " m/s + the settling speed of its"
                    << " forces " << vSettle << " m/s"
                    << (s.dispersion().active() ? " + its eddy velocity" : "")
                    << ") + a fibre length per step = " << vDyn << " m/s";
            }
            stepFault_ = os.str();
            return false;
        }
    }
    return true;
}


Foam::string Foam::fiberCloud::flowFaultText
(
    const fiberSet& s,
    const label f
) const
{
    // The flow sampled at the fibre's segments in this step (the set's
    // work flow, fibre-major as the set)
    const std::vector<foamfiber::SegmentFlow>& flowBuf =
        work_[s.index()].flow;
    const label N = s.nSegments();
    for (label i = 0; i < N; ++i)
    {
        const label k = f*N + i;
        if (k >= label(flowBuf.size()))
        {
            break;
        }
        const foamfiber::SegmentFlow& fl = flowBuf[k];
        if (!fl.u.allFinite() || !fl.Omega.allFinite() || !fl.E.allFinite())
        {
            OStringStream os;
            os  << "the flow sampled at segment " << i << " of the fibre is"
                << " not finite (u = (" << fl.u(0) << ' ' << fl.u(1) << ' '
                << fl.u(2) << ")" << (fl.u.allFinite() ? ", its gradient" : "")
                << ") in cell " << s.cells()[k];
            if (Pstream::parRun())
            {
                os  << " of processor "
                    << (s.procs().empty() ? Pstream::myProcNo() : s.procs()[k]);
            }
            os  << ": the flow field U holds NaN or Inf there (the flow solver"
                << " diverged, or a field was written with a non-finite"
                << " value), not a problem of the fibre time step";
            return os.str();
        }
    }
    return string();
}


// ************************************************************************* //
