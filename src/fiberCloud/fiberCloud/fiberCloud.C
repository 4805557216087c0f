/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "boundBox.H"
#include "dictionaryChecks.H"
#include "fiberCloudKinematicView.H"
#include "OSspecific.H"
#include "wordRes.H"
#include "fiberStop.H"

#include <algorithm>
#include <map>
#include <cfenv>
#include <chrono>
#include <cmath>
#include <cstdlib>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

// A cell near any point of the mesh, for the start of the locate walk of a
// fibre's first segment at start-up: a grid of bins over the bounding box
// of the mesh, about one bin per cell, each holding a cell whose centre
// lies in it; the empty bins take the cell of a neighbouring bin (breadth
// first). The walk from it is a few cells long, where a walk from the
// previous fibre (placement box puts fibres anywhere) crosses the mesh.
// The walk ends in the cell holding the point whatever its start (convex
// cells; a point on a face may end in either cell).
class startCells
{
    Foam::point lo_;
    Foam::scalar inv_[3];
    Foam::label n_[3];
    Foam::labelList cell_;

    Foam::label bin(const Foam::point& p, const int k) const
    {
        const Foam::scalar x = (p[k] - lo_[k])*inv_[k];
        return x <= 0 ? 0 : x >= n_[k] ? n_[k] - 1 : Foam::label(x);
    }

public:

    explicit startCells(const Foam::polyMesh& mesh)
    {
        using namespace Foam;
        const label nCells = mesh.nCells();
        if (nCells == 0)
        {
            n_[0] = n_[1] = n_[2] = 0;
            return;
        }
        const boundBox bb(mesh.points(), false);
        const vector span = bb.span();
        lo_ = bb.min();
        // Bin side h: volume of the box / nCells, the zero spans left out
        scalar vol = 1;
        label dims = 0;
        for (int k = 0; k < 3; ++k)
        {
            if (span[k] > 0)
            {
                vol *= span[k];
                ++dims;
            }
        }
        const scalar h = dims ? std::pow(vol/nCells, 1.0/dims) : 1;
        label nBins = 1;
        for (int k = 0; k < 3; ++k)
        {
            n_[k] = span[k] > 0 ? max(label(1), label(span[k]/h)) : 1;
            n_[k] = min(n_[k], label(1024));
            inv_[k] = span[k] > 0 ? n_[k]/span[k] : 0;
            nBins *= n_[k];
        }
        cell_.setSize(nBins, -1);
        const vectorField& C = mesh.cellCentres();
        DynamicList<label> queue(nBins);
        forAll(C, celli)
        {
            const point& c = C[celli];
            const label b =
                bin(c, 0) + n_[0]*(bin(c, 1) + n_[1]*bin(c, 2));
            if (cell_[b] < 0)
            {
                cell_[b] = celli;
                queue.append(b);
            }
        }
        for (label q = 0; q < queue.size(); ++q)
        {
            const label b = queue[q];
            const label i = b % n_[0];
            const label j = (b/n_[0]) % n_[1];
            const label k = b/(n_[0]*n_[1]);
            const label nb[6][3] =
            {
                {i-1, j, k}, {i+1, j, k}, {i, j-1, k},
                {i, j+1, k}, {i, j, k-1}, {i, j, k+1}
            };
            for (const auto& c : nb)
            {
                if
                (
                    c[0] >= 0 && c[0] < n_[0] && c[1] >= 0 && c[1] < n_[1]
                 && c[2] >= 0 && c[2] < n_[2]
                )
                {
                    const label o = c[0] + n_[0]*(c[1] + n_[1]*c[2]);
                    if (cell_[o] < 0)
                    {
                        cell_[o] = cell_[b];
                        queue.append(o);
                    }
                }
            }
        }
    }

    //- A cell near p (-1: the mesh has no cells)
    Foam::label operator()(const Foam::point& p) const
    {
        if (cell_.empty())
        {
            return -1;
        }
        return cell_[bin(p, 0) + n_[0]*(bin(p, 1) + n_[1]*bin(p, 2))];
    }
};

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloud::read(const dictionary& dict)
{
    // Every rule that needs no mesh: fiberCloudSettings (also run by
    // checkFiberCloud without a mesh)
    settings_.reset(new fiberCloudSettings(dict));
    active_ = settings_->active();
    if (!active_)
    {
        return;
    }

    locator_ = &meshLocator::New(mesh_);

    flow_ = carrierFlow::New(dict.subDict("flow"), U_);

    writeVTK_ = settings_->writeVTK();
    writeLog_ = settings_->writeLog();

    // The fibre sets
    typedef std::chrono::steady_clock clock;
    const auto tStart = clock::now();
    const Time& runTime = mesh_.time();
    const bool restart = stateExists(runTime.timeName());
    const dictionary& setsDict = dict.subDict("fiberSets");
    // A cell near any point: the start of the locate walks at start-up
    const startCells nearCell(mesh_);
    if (Pstream::parRun())
    {
        // docs/parallel.md: every fibre owned whole by one processor
        exchange_.reset(new fiberExchange(mesh_));
    }

    // A parallel start from the dictionary: every processor draws every
    // fibre (the serial placement, so ids and shapes are the serial ones),
    // a chunk at a time, and keeps those whose segment 0 lies in its part,
    // the lowest processor on a tie (fiberExchange::claim, by a walk from a
    // cell near the point); the cells of the kept segments 0 by set
    std::map<label, DynamicList<label>> seg0Cells;
    fiberSet::startFilter keep;
    if (exchange_.valid() && !restart)
    {
        const label me = Pstream::myProcNo();
        keep = [&, me]
        (
            const fiberSet& s, const label firstId, const UList<point>& p0,
            boolList& mask
        )
        {
            labelList cell0;
            const labelList owner = exchange_->claim
            (
                p0, cell0,
                [&](const point& p)
                {
                    label exitFace = -1;
                    return locate(p, nearCell(p), exitFace);
                }
            );
            mask.setSize(p0.size());
            forAll(owner, j)
            {
                if (owner[j] < 0)
                {
                    FatalIOErrorInFunction(setsDict)
                        << "Fibre set " << s.name() << ", fibre "
                        << firstId + j << ": segment 0 starts outside"
                        << " the mesh, at " << p0[j] << nl
                        << "    Move the placement (min/max/points) inside"
                        << " the domain" << nl << exit(FatalIOError);
                }
                mask[j] = owner[j] == me;
                if (mask[j])
                {
                    seg0Cells[s.index()].append(cell0[j]);
                }
            }
        };
    }
    settings_->createSets(runTime, nu_, restart, sets_, keep);
    for (fiberSet& s : sets_)
    {
        if (exchange_.valid())
        {
            if (s.options().scheme == foamfiber::Scheme::extrapolated)
            {
                FatalIOErrorInFunction(setsDict)
                    << "Fibre set " << s.name() << ": scheme extrapolated"
                    << " (entry fiberSets." << s.name() << ".scheme) does not"
                    << " run in parallel yet (its half-step samples are"
                    << " located inside the fibre step)" << nl
                    << "    Use scheme projected (or thesis) in a parallel"
                    << " run, or run the case on one processor" << nl
                    << exit(FatalIOError);
            }
        }
        const DynamicList<label>& c0 = seg0Cells[s.index()];
        for (label j = 0; j < c0.size() && j < s.nFibers(); ++j)
        {
            s.cells()[j*s.nSegments()] = c0[j];
        }
    }
    label maxN = 0;
    for (const fiberSet& s : sets_)
    {
        maxN = max(maxN, s.nSegments());
        needGradient_ = needGradient_ || s.needsGradient();
        anyFrames_ = anyFrames_ || s.hasFrames();
        anyTheta0_ = anyTheta0_ || s.initialEquilibrium();
        anyPinned_ = anyPinned_ || s.pinned();
    }

    // The sub-step cap and the warnings on the fibre time step, once
    settings_->checkStart(runTime.deltaTValue(), sets_);

    // Continuous injection, for the sets that select it
    injectors_.setSize(sets_.size());
    nInjectedStep_ = labelList(sets_.size(), 0);
    forAll(sets_, si)
    {
        if (sets_[si].injection().active)
        {
            anyInjection_ = true;
            injectors_.set
            (
                si,
                new fiberInjector
                (
                    mesh_, sets_[si],
                    setDictionary(dict, sets_[si].name())
                )
            );
        }
    }

    // The model of every patch (docs/model.md section 11)
    patchInteraction_.reset
    (
        new fiberPatchInteraction
        (
            mesh_.boundaryMesh(), dict, settings_->wall(), sets_.size()
        )
    );
    if (writeLog_)
    {
        patchInteraction_->report(Info);
    }

    if (restart)
    {
        readState(runTime.timeName());
    }

    // Work arrays: fibres are only ever removed, so sized once
    label maxSeg = 0;
    for (const fiberSet& s : sets_)
    {
        maxSeg = max(maxSeg, label(s.r().size()));
    }
    flowBuf_.assign(maxSeg, foamfiber::SegmentFlow());
    rOld_.assign(maxSeg, foamfiber::Vec3::Zero());
    zOld_.assign(maxSeg, foamfiber::Vec3::Zero());
    yOld_.assign(anyFrames_ ? maxSeg : 0, foamfiber::Vec3::Zero());
    cellOld_.setSize(maxN, -1);

    const auto tSets = clock::now();

    // Locate every segment; a fibre must start inside the mesh. Each
    // centre is found by a walk from the previous segment's cell, the first
    // segment from a cell near it (startCells): the octree of the cells
    // (expensive to build: a third of the start-up on the cavity tutorial)
    // is built only if a walk leaves the mesh
    for (fiberSet& s : sets_)
    {
        const labelPair out = locateStart
        (
            s, 0, [&nearCell](const point& p) { return nearCell(p); }
        );
        if (out.first() >= 0 && restart)
        {
            // The fibre comes from the written state, not the placement
            const label k = out.first()*s.nSegments() + out.second();
            FatalIOErrorInFunction(setsDict)
                << "Restart from " << runTime.timeName() << ": fibre set "
                << s.name() << ", fibre " << s.fiberIds()[out.first()]
                << ": segment " << out.second() << " of the written state, at "
                << point(s.r()[k](0), s.r()[k](1), s.r()[k](2)) << ", is"
                << " outside the mesh: the mesh no longer contains it (changed"
                << " since the state " << runTime.timeName() << "/uniform/"
                << name_ << "State was written)" << nl
                << "    Restart with the mesh the state was computed in, or"
                << " start from the initial conditions (startFrom startTime"
                << " with a start time without fibre state)" << nl
                << exit(FatalIOError);
        }
        if (out.first() >= 0)
        {
            const label k = out.first()*s.nSegments() + out.second();
            FatalIOErrorInFunction(setsDict)
                << "Fibre set " << s.name() << ", fibre "
                << s.fiberIds()[out.first()] << ": segment " << out.second()
                << " starts outside the mesh, at "
                << point(s.r()[k](0), s.r()[k](1), s.r()[k](2)) << nl
                << "    Move the placement (min/max/points) inside the"
                << " domain" << nl << exit(FatalIOError);
        }
        if (exchange_.valid())
        {
            // At a restart a centre on a processor face may have been read
            // by the other processor: segment 0's processor owns the fibre
            migrateSet(s);
        }
    }

    const auto tLocate = clock::now();

    // Initial velocities from the flow
    flow_->update(needGradient_);
    for (fiberSet& s : sets_)
    {
        if (restart || !s.initialVelocityFluid())
        {
            continue;
        }
        sampleSet(s);
        for (std::size_t k = 0; k < s.r().size(); ++k)
        {
            s.v()[k] = flowBuf_[k].u;
            s.w()[k] = flowBuf_[k].Omega;
        }
    }

    // The start-up phases (benchmarks/startup_output.py reads this line)
    const auto tEnd = clock::now();
    auto sec = [](const clock::duration d)
    {
        return std::chrono::duration<double>(d).count();
    };
    Info<< "    fiberCloud start-up: sets " << sec(tSets - tStart)
        << " s, locate " << sec(tLocate - tSets) << " s, flow and initial"
        << " velocities " << sec(tEnd - tLocate) << " s" << endl;
}


Foam::label Foam::fiberCloud::locate
(
    const point& p,
    const label start,
    label& exitFace
) const
{
    label pyramidFace = -1;
    return locator_->locate(p, start, exitFace, pyramidFace);
}


bool Foam::fiberCloud::locateFiber
(
    fiberSet& s,
    const label f,
    label& exitFace
) const
{
    const label N = s.nSegments();
    const bool weights = flow_->usesWeights();
    for (label i = 0; i < N; ++i)
    {
        const label k = f*N + i;
        const foamfiber::Vec3& r = s.r()[k];
        const point p(r(0), r(1), r(2));
        label pyramidFace = -1;
        const label c =
            locator_->locate(p, s.cells()[k], exitFace, pyramidFace);
        if (c < 0)
        {
            return false;
        }
        s.cells()[k] = c;
        if (weights)
        {
            // The tetrahedron and weights where the centre is located,
            // read by every sample of this step (interpolatedFlow)
            if (pyramidFace < 0)
            {
                pyramidFace = locator_->pyramidFace(p, c);
            }
            locator_->weights(p, c, pyramidFace, s.hints()[k]);
        }
    }
    return true;
}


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
    typedef std::chrono::steady_clock clock;

    const label N = s.nSegments();
    const label nSeg = s.r().size();
    foamfiber::FiberStepper& stepper = s.stepper();
    const polyBoundaryMesh& patches = mesh_.boundaryMesh();
    if (label(rOld_.size()) < nSeg)
    {
        // Fibres that migrated here or were injected: room for them
        rOld_.resize(nSeg);
        zOld_.resize(nSeg);
        if (anyFrames_)
        {
            yOld_.resize(nSeg);
        }
    }

    // 1. The flow at every segment centre of the set
    auto t0 = clock::now();
    sampleSet(s);
    auto t1 = clock::now();

    // 2. One step of every free fibre, from a copy of its state (with the
    //    frames y of a set with elastic joints, docs/model.md 9.1)
    const bool frames = s.hasFrames();
    std::copy(s.r().begin(), s.r().end(), rOld_.begin());
    std::copy(s.z().begin(), s.z().end(), zOld_.begin());
    if (frames)
    {
        std::copy(s.y().begin(), s.y().end(), yOld_.begin());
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
    const label nF = s.nFibers();
    const bool block =
        stepper.blockSteppable() && !frames
     && s.options().startEnd == foamfiber::StartEnd::free;
    if (block)
    {
        // Free chains: laneWidth fibres at a time (FiberStepper::stepBlock,
        // each fibre exactly as step); the stuck ones skipped
        if (label(skipBuf_.size()) < nF)
        {
            skipBuf_.resize(nF);
            diagBuf_.resize(nF);
        }
        for (label f = 0; f < nF; ++f)
        {
            skipBuf_[f] = s.status()[f] == fiberSet::STUCK;
        }
        foamfiber::FiberBlock blk;
        blk.nFibres = static_cast<int>(nF);
        blk.flow = flowBuf_.data();
        blk.r = s.r().data();
        blk.z = s.z().data();
        blk.v = s.v().data();
        blk.w = s.w().data();
        blk.skip = skipBuf_.data();
        blk.forceStride = 0;
        blk.Re = s.Re().data();
        blk.jointForce = s.Xend().data();
        blk.diag = diagBuf_.data();
        stepper.stepBlock(in, dt, blk);
        for (label f = 0; f < nF; ++f)
        {
            if (skipBuf_[f])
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
            if (!finite || !physical(s, f, dt, diagBuf_[f]))
            {
                badFiber = f;
                return false;
            }
            diag.combine(diagBuf_[f]);
        }
    }
    // scheme extrapolated: the flow at the half-step centres sampled
    // (second order in solved flows, docs/model.md 7.1); FOAMFIBER_NO_SAMPLER
    // set: the core's first-order Taylor expansion (tests/test_sampling.py)
    static const bool noSampler =
        std::getenv("FOAMFIBER_NO_SAMPLER") != nullptr;
    const bool sampled =
        !block && !noSampler
     && s.options().scheme == foamfiber::Scheme::extrapolated;
    if (sampled && !sampler_.valid())
    {
        label maxN = 0;
        for (const fiberSet& t : sets_)
        {
            maxN = max(maxN, t.nSegments());
        }
        sampler_.reset(new segmentSampler(*locator_, flow_(), maxN));
    }
    in.sampler = sampled ? sampler_.get() : nullptr;
    const Time& runTime = mesh_.time();
    for (label f = 0; f < nF && !block; ++f)
    {
        if (f > 0 && f % fiberSet::stopPollInterval == 0)
        {
            // A stop inside a long step (serial runs; fiberStop.H)
            fiberStop::pollLocal(runTime, [&]()
            {
                return "in the fibre step of set " + s.name() + " (fibre "
                    + std::to_string(f) + " of " + std::to_string(nF) + ")";
            });
        }
        if (s.status()[f] == fiberSet::STUCK)
        {
            continue;
        }
        const label o = f*N;
        Vec3* r = &s.r()[o];
        Vec3* z = &s.z()[o];
        Vec3* v = &s.v()[o];
        Vec3* w = &s.w()[o];
        Vec3* y = frames ? &s.y()[o] : nullptr;

        in.flow = &flowBuf_[o];
        if (sampled)
        {
            sampler_->setFiber(&s.cells()[o], &s.hints()[o]);
        }
        in.theta0 = s.theta0(f);
        const foamfiber::StepDiagnostics d = stepper.step
        (
            in, dt, foamfiber::FiberStateView(r, z, v, w, y)
        );

        bool finite = true;
        for (label i = 0; i < N; ++i)
        {
            finite = finite && r[i].allFinite() && z[i].allFinite()
                && v[i].allFinite() && w[i].allFinite()
                && (!y || y[i].allFinite());
        }
        if (!finite || !physical(s, f, dt, d))
        {
            // The caller stops the run without writing: the last complete
            // written time is the restart point
            badFiber = f;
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
    }
    auto t2 = clock::now();

    // 3. Locate the new centres (and their tetrahedra and weights for the
    //    next sample); wall interaction for fibres that left
    if (label(locOld_.size()) < N)
    {
        locOld_.resize(N);
    }
    if (exchange_.valid())
    {
        // Walks continued across processors, then the fibres whose
        // segment 0 changed part sent whole to their new owner
        locateSetParallel(s);
        migrateSet(s);
    }
    label removedBefore = 0;    // fibres removed earlier in this pass
    for (label f = 0; f < s.nFibers() && !exchange_.valid(); /* below */)
    {
        if (f > 0 && f % fiberSet::stopPollInterval == 0)
        {
            fiberStop::pollLocal(runTime, [&]()
            {
                return "while locating the fibres of set " + s.name()
                    + " (fibre "
                    + std::to_string(f) + " of "
                    + std::to_string(s.nFibers()) + ")";
            });
        }
        const label o = f*N;
        const label oOld = o + removedBefore*N;   // index in rOld_, zOld_
        if (s.status()[f] == fiberSet::STUCK)
        {
            ++f;
            continue;
        }
        for (label i = 0; i < N; ++i)
        {
            cellOld_[i] = s.cells()[o + i];
            locOld_[i] = s.hints()[o + i];
        }

        label exitFace = -1;
        if (locateFiber(s, f, exitFace))
        {
            ++f;
            continue;
        }

        // A segment centre left the domain: the model of its patch
        const label patchi =
            exitFace >= 0 ? patches.whichPatch(exitFace) : -1;
        if (leaveThroughPatch(s, f, patchi))
        {
            ++removedBefore;
            continue;   // fibre f is now the next one
        }

        // Kept where it was before the step
        for (label i = 0; i < N; ++i)
        {
            s.cells()[o + i] = cellOld_[i];
            s.hints()[o + i] = locOld_[i];
        }
        keepAtWall
        (
            s, f, oOld, patchi,
            mesh_.faceAreas()[exitFace]/mag(mesh_.faceAreas()[exitFace])
        );
        ++f;
    }
    auto t3 = clock::now();

    timeSample_ += std::chrono::duration<double>(t1 - t0).count();
    timeStep_ += std::chrono::duration<double>(t2 - t1).count();
    timeLocate_ += std::chrono::duration<double>(t3 - t2).count();
    return true;
}


bool Foam::fiberCloud::leaveThroughPatch
(
    fiberSet& s,
    const label f,
    const label patchi
)
{
    const fiberPatchModel& model = patchInteraction_->model(patchi);
    if (model.keepsFibre())
    {
        return false;
    }
    const fiberPatchModel::outcome o = model.interact(s, f, Zero);
    patchInteraction_->count(s.index(), patchi, o);
    s.removeFiber(f, o == fiberPatchModel::outcome::escaped);
    return true;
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
    const scalar vDyn = boundDyn_;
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
                    << " forces " << vSettle << " m/s) + a fibre length per"
                    << " step = " << vDyn << " m/s";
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
    // The flow sampled at the fibre's segments in this step (flowBuf_,
    // fibre-major as the set)
    const label N = s.nSegments();
    for (label i = 0; i < N; ++i)
    {
        const label k = f*N + i;
        if (k >= label(flowBuf_.size()))
        {
            break;
        }
        const foamfiber::SegmentFlow& fl = flowBuf_[k];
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


void Foam::fiberCloud::keepAtWall
(
    fiberSet& s,
    const label f,
    const label oOld,
    const label patchi,
    const vector& nf
)
{
    const label N = s.nSegments();
    const label o = f*N;
    for (label i = 0; i < N; ++i)
    {
        s.r()[o + i] = rOld_[oOld + i];
        s.z()[o + i] = zOld_[oOld + i];
    }
    if (s.hasFrames())
    {
        for (label i = 0; i < N; ++i)
        {
            s.y()[o + i] = yOld_[oOld + i];
        }
    }
    // The velocities (and status) by the patch's model (rebound, stick)
    patchInteraction_->count
    (
        s.index(), patchi, patchInteraction_->model(patchi).interact(s, f, nf)
    );
}


Foam::fiberCloud::segmentSampler::segmentSampler
(
    const meshLocator& locator,
    const carrierFlow& flow,
    const label maxN
)
:
    locator_(locator),
    flow_(flow),
    cells_(nullptr),
    locs_(nullptr),
    c_(maxN, -1),
    loc_(maxN)
{}


void Foam::fiberCloud::segmentSampler::sample
(
    int N,
    const foamfiber::Vec3* x,
    foamfiber::SegmentFlow* flow
) const
{
    const bool weights = flow_.usesWeights();
    for (int i = 0; i < N; ++i)
    {
        const point p(x[i](0), x[i](1), x[i](2));
        label exitFace = -1, pyramidFace = -1;
        label c = locator_.locate(p, cells_[i], exitFace, pyramidFace);
        if (c < 0)
        {
            // Outside the mesh (a half-step centre beyond a wall): the
            // segment's cell, the nearest of its tetrahedra
            c = cells_[i];
            pyramidFace = -1;
        }
        c_[i] = c;
        loc_[i] = locs_[i];
        if (weights)
        {
            if (pyramidFace < 0)
            {
                pyramidFace = locator_.pyramidFace(p, c);
            }
            locator_.weights(p, c, pyramidFace, loc_[i]);
        }
    }
    flow_.sample(N, x, c_.data(), loc_.data(), flow);
}


void Foam::fiberCloud::sortFibers(const bool byId)
{
    for (fiberSet& s : sets_)
    {
        const label n = s.nFibers();
        const label N = s.nSegments();
        // Key: the cell of the middle segment (mesh order), or the fibre id
        std::vector<label> key(n);
        for (label f = 0; f < n; ++f)
        {
            key[f] = byId ? s.fiberIds()[f] : s.cells()[f*N + N/2];
        }
        labelList order(identity(n));
        std::stable_sort
        (
            order.begin(), order.end(),
            [&key](const label a, const label b) { return key[a] < key[b]; }
        );
        bool same = true;
        forAll(order, k)
        {
            if (order[k] != k)
            {
                same = false;
                break;
            }
        }
        if (!same)
        {
            s.reorder(order);
        }
    }
}


Foam::scalar Foam::fiberCloud::fiberDeltaT(const scalar flowDeltaT) const
{
    return settings_->fiberDeltaT(flowDeltaT, sets_);
}


Foam::dictionary Foam::fiberCloud::setDictionary
(
    const dictionary& cloudDict,
    const word& setName
)
{
    return fiberCloudSettings::setDictionary(cloudDict, setName);
}


void Foam::fiberCloud::warnVtkCloud() const
{
    // vtkCloud writes the clouds of particles (a 'cloud' object of the mesh
    // with positions): the fibre cloud is none, and vtkCloud writes nothing
    // for it, without a word
    const dictionary* fns = mesh_.time().controlDict().findDict("functions");
    if (!fns)
    {
        return;
    }
    for (const entry& e : *fns)
    {
        if (!e.isDict())
        {
            continue;
        }
        const dictionary& fd = e.dict();
        if (fd.lookupOrDefault<word>("type", word::null) != "vtkCloud")
        {
            continue;
        }
        // vtkCloud's selection: clouds, else cloud (default defaultCloud)
        wordRes select;
        fd.readIfPresent("clouds", select);
        if (select.empty())
        {
            select.resize(1);
            select[0] = wordRe
            (
                fd.lookupOrDefault<word>("cloud", "defaultCloud")
            );
        }
        if (!select.match(name_))
        {
            continue;
        }
        const string vtk("VTK/" + name_ + "/" + name_ + ".vtp.series");
        fiberInput::warning
        (
            fd,
            "function object " + e.keyword() + " (type vtkCloud) selects the"
            " fibre cloud " + name_ + ", which it cannot write: vtkCloud"
            " writes OpenFOAM's particle clouds, and writes nothing for a"
            " fibre cloud. The fibre cloud writes its own VTK, one polyline"
            " per fibre at every write time: " + vtk
          + (
                writeVTK_
              ? string(" (output { vtk true; }, on)")
              : string(" (output { vtk true; }, off in " + dictPtr_->name()
              + ": turn it on)")
            )
          + "; remove the function object " + e.keyword()
          + " or " + name_ + " from its clouds"
        );
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberCloud::fiberCloud
(
    const word& cloudName,
    const volVectorField& U,
    const dimensionedScalar& nu
)
:
    name_(cloudName),
    mesh_(U.mesh()),
    U_(U),
    nu_(nu.value()),
    dictPtr_(),
    active_(false),
    flow_(),
    settings_(),
    patchInteraction_(),
    writeVTK_(true),
    writeLog_(true),
    sets_(),
    needGradient_(false),
    anyFrames_(false),
    anyTheta0_(false),
    anyPinned_(false),
    locator_(nullptr),
    flowBuf_(),
    rOld_(),
    zOld_(),
    yOld_(),
    cellOld_(),
    locOld_(),
    skipBuf_(),
    diagBuf_(),
    stepsSinceSort_(sortInterval),
    maxFlowSpeed_(-1),
    meshExtent_(mag(boundBox(U.mesh().points(), true).span())),
    boundSet_(-1),
    boundDt_(0),
    boundDyn_(-1),
    boundSettle_(0),
    stepFault_(),
    sampler_(),
    timeSample_(0),
    timeStep_(0),
    timeLocate_(0),
    exchange_(),
    cellsPrev_(),
    procsPrev_(),
    hintsPrev_(),
    nSampled_(0),
    nRemote_(0),
    injectors_(),
    anyInjection_(false),
    nInjectedStep_(),
    kinematicView_()
{
    IOobject io
    (
        cloudName + "Properties",
        mesh_.time().constant(),
        mesh_,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    );

    if (!io.typeHeaderOk<IOdictionary>(true))
    {
        Info<< "    No " << io.name() << ": no fibres, flow only" << nl
            << endl;
        return;
    }

    // Duplicate keywords are an error (fiberCloudSettings::readDictionary)
    dictPtr_ = fiberCloudSettings::readDictionary(cloudName, mesh_);
    read(dictPtr_());

    if (!active_)
    {
        Info<< "    " << io.name() << ": inactive, flow only" << nl << endl;
        return;
    }

    // OpenFOAM's cloud function objects (cloudInfo) find the cloud as a
    // kinematicCloud under its name; a second cloud of the same name (the
    // fiberCloud function object in fiberIcoFoam, which carries its own)
    // would move the same fibres twice
    if (mesh_.foundObject<fiberCloudKinematicView>(name_))
    {
        // The solver by its executable's name (argList sets it): icoFoam with
        // two function objects of one cloud is not fiberIcoFoam
        const string app(getEnv("FOAM_EXECUTABLE"));
        const bool own = app == "fiberIcoFoam";
        FatalErrorInFunction
            << "A second fibre cloud " << name_ << ": this solver ("
            << (app.empty() ? string("?") : app).c_str() << ") already"
            << " carries a fibre cloud named " << name_ << " ("
            << (
                   own
                 ? "fiberIcoFoam's own cloud"
                 : "another 'type fiberCloud' function object of that cloud"
               )
            << "), which already runs in this solver: a second one would"
            << " move the fibres twice" << nl
            << "    Remove the second function object"
            << (own ? " (or run icoFoam, pimpleFoam, ... with it)" : "")
            << ", or give it another cloud (entry cloud)" << nl
            << exit(FatalError);
    }
    warnVtkCloud();
    kinematicView_.reset
    (
        new fiberCloudKinematicView
        (
            IOobject
            (
                name_, mesh_.time().timeName(), mesh_, IOobject::NO_READ,
                IOobject::NO_WRITE, true
            ),
            *this
        )
    );

    Info<< "    " << returnReduce(nFibers(), sumOp<label>()) << " fibres in "
        << sets_.size() << " sets:";
    for (const fiberSet& s : sets_)
    {
        Info<< ' ' << s.name() << " ("
            << returnReduce(s.nFibers(), sumOp<label>()) << " x "
            << s.nSegments() << " segments)";
    }
    if (exchange_.valid())
    {
        Info<< nl << "    on " << Pstream::nProcs() << " processors (each fibre"
            << " owned whole by the processor of its segment 0)";
    }
    Info<< nl << endl;

    // Nothing is written at the start time (OpenFOAM's convention): a
    // written state is always one a run computed, and an edited dictionary
    // is never hidden by a state written from the previous one
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::fiberCloud::nFibers() const
{
    label n = 0;
    for (const fiberSet& s : sets_)
    {
        n += s.nFibers();
    }
    return n;
}


void Foam::fiberCloud::evolve()
{
    if (!active_)
    {
        return;
    }

    const auto start = std::chrono::steady_clock::now();

    flow_->update(needGradient_);
    if (maxFlowSpeed_ < 0 || flow_->solveFlow())
    {
        // The bound of a physical fibre speed (stepSet; once for a frozen
        // or analytic flow)
        maxFlowSpeed_ = flow_->maxSpeed();
    }
    boundSet_ = -1;

    // Memory order follows the mesh (every sortInterval flow steps, and
    // after a write): the fibres in the order of their middle segment's
    // cell, so that sampling and locating read the mesh data in order.
    // Each fibre's step is independent of the others: the order changes no
    // result
    // (FOAMFIBER_NO_SORT set: never, for benchmarks/moving_fibres.py)
    static const bool noSort = std::getenv("FOAMFIBER_NO_SORT") != nullptr;
    if (!noSort && ++stepsSinceSort_ >= sortInterval)
    {
        sortFibers(false);
        stepsSinceSort_ = 0;
    }

    // The fibres entering over this flow step (sets with injection)
    if (anyInjection_)
    {
        inject();
    }

    const scalar flowDt = mesh_.time().deltaTValue();
    // FatalIOError beyond timeStep.maxSubSteps (the flow deltaT may change)
    const label nSub = settings_->nSubSteps(flowDt, sets_);
    const scalar dt = flowDt/nSub;

    // OpenFOAM traps floating-point exceptions (FOAM_SIGFPE): hold them
    // during the fibre steps so that a NaN is detected per fibre and
    // reported with its last good state instead of a crash
    std::fenv_t fpEnv;
    std::feholdexcept(&fpEnv);
    auto restoreFpEnv = [&fpEnv]()
    {
        std::feclearexcept(FE_ALL_EXCEPT);
        std::fesetenv(&fpEnv);
    };

    foamfiber::StepDiagnostics diag;
    scalar maxRe = 0;
    timeSample_ = timeStep_ = timeLocate_ = 0;
    nSampled_ = nRemote_ = 0;
    const double bytesBefore =
        exchange_.valid() ? exchange_->bytesReceived() : 0;
    const Time& runTime = mesh_.time();
    for (label sub = 0; sub < nSub; ++sub)
    {
        // Every processor takes every sub-step: a stop agreed here
        // (fiberStop.H); not before the first, so that a flow step of one
        // sub-step stops at its end (the step finished, as written)
        if (sub > 0)
        {
            fiberStop::pollCollective(runTime, [&]()
            {
                return "in the fibre sub-step " + std::to_string(sub + 1)
                    + " of " + std::to_string(nSub);
            });
        }
        for (fiberSet& s : sets_)
        {
            label bad = -1;
            stepFault_.clear();
            if (!stepSet(s, dt, diag, maxRe, bad))
            {
                restoreFpEnv();
                // Nothing is written: the last complete written time (or
                // the start) is the restart point. A non-finite flow at the
                // fibre is the flow's fault, not the fibre step's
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
                    << " in the flow step to time " << runTime.timeName()
                    << ", sub-step " << sub + 1 << " of " << nSub
                    << " (dt = " << dt << " s)" << nl
                    << "    Likely cause: "
                    << (flowFault.empty() ? faultCause(s, dt) : flowFault).c_str()
                    << nl << "    Nothing was written for this time; the"
                    << " run restarts from the last written time"
                    << " (startFrom latestTime) or from the start" << nl
                    << exit(FatalError);
            }
        }
    }

    restoreFpEnv();

    // A write time writes the fibres in the order of their ids (the order
    // of placement, restart and removal, as without sorting): the next
    // step sorts again
    if (mesh_.time().writeTime())
    {
        sortFibers(true);
        stepsSinceSort_ = sortInterval;
    }

    const double seconds = std::chrono::duration<double>
    (
        std::chrono::steady_clock::now() - start
    ).count();

    // The counts per set and patch, summed over the processors once for
    // the log and the time series (docs/model.md section 11)
    const bool patchCounts = writeLog_ || patchInteraction_->selected();
    const List<List<fiberPatchInteraction::counts>> pc
    (
        patchCounts
      ? patchInteraction_->globalCounts()
      : List<List<fiberPatchInteraction::counts>>()
    );

    if (writeLog_)
    {
        // Whole fibres, each counted by its owner: global sums and maxima
        label nRemoved = 0, nEscaped = 0, nStuck = 0;
        for (const fiberSet& s : sets_)
        {
            nRemoved += s.nRemoved();
            nEscaped += s.nEscaped();
            for (const label st : s.status())
            {
                nStuck += (st == fiberSet::STUCK);
            }
        }
        label nFib = nFibers();
        if (exchange_.valid())
        {
            reduce(nRemoved, sumOp<label>());
            reduce(nEscaped, sumOp<label>());
            reduce(nStuck, sumOp<label>());
            reduce(nFib, sumOp<label>());
            reduce(maxRe, maxOp<scalar>());
            reduce(diag.maxJointGap, maxOp<scalar>());
            reduce(diag.maxAxisNormError, maxOp<scalar>());
            reduce(diag.maxFrameError, maxOp<scalar>());
        }
        Info<< name_ << ": fibres " << nFib
            << " (removed " << nRemoved << ", escaped " << nEscaped
            << ", stuck " << nStuck << "), max Re_s " << maxRe
            << ", max joint gap " << diag.maxJointGap << " l"
            << ", max ||z|-1| " << diag.maxAxisNormError;
        if (anyFrames_)
        {
            // max(|y.z|, ||y|-1|) over the segments (model.md 9.8)
            Info<< ", max frame error " << diag.maxFrameError;
        }
        Info
            << ", fibre step " << seconds << " s (" << nSub
            << " x " << dt << " s; sample " << timeSample_ << ", core "
            << timeStep_ << ", locate " << timeLocate_ << ")";
        if (exchange_.valid())
        {
            // benchmarks/parallel_cloud.py reads this: the remote share of
            // the samples and the bytes received, over all processors
            const scalar nS = returnReduce(scalar(nSampled_), sumOp<scalar>());
            const scalar nR = returnReduce(scalar(nRemote_), sumOp<scalar>());
            const scalar kB = returnReduce
            (
                scalar(exchange_->bytesReceived() - bytesBefore),
                sumOp<scalar>()
            )/1024;
            Info<< ", remote samples " << 100*nR/max(nS, scalar(1))
                << " %, received " << kB << " kB";
        }
        Info<< endl;
        if (anyInjection_)
        {
            // Per set: fibres in the domain, injected (this step, in all),
            // escaped through outlets, removed at walls (global)
            Info<< name_ << ": per set:";
            for (const fiberSet& s : sets_)
            {
                const label si = s.index();
                Info<< ' ' << s.name() << " (fibres "
                    << returnReduce(s.nFibers(), sumOp<label>())
                    << ", injected " << nInjectedStep_[si] << " now, "
                    << s.injection().count(mesh_.time().value())
                    << " in all, escaped "
                    << returnReduce(s.nEscaped(), sumOp<label>())
                    << ", removed "
                    << returnReduce(s.nRemoved(), sumOp<label>()) << ")";
            }
            Info<< endl;
        }
        // Per set, the patches where fibres escaped, were removed, stuck or
        // rebounded (cumulative, global; docs/model.md section 11)
        for (const fiberSet& s : sets_)
        {
            const string line = patchInteraction_->summary(pc[s.index()]);
            if (!line.empty())
            {
                Info<< name_ << ": patches of set " << s.name() << ": "
                    << line.c_str() << endl;
            }
        }
    }

    if (patchInteraction_->selected())
    {
        // The counts per set and patch as a time series
        const Time& runTime = mesh_.time();
        wordList names(sets_.size());
        forAll(sets_, si)
        {
            names[si] = sets_[si].name();
        }
        patchInteraction_->writeSeries
        (
            runTime.globalPath()/"postProcessing"/name_/"patchInteraction"
           /Time::timeName(runTime.startTime().value()),
            runTime.timeName(),
            names,
            pc
        );
    }
}


void Foam::fiberCloud::write() const
{
    if (!active_ || !mesh_.time().writeTime())
    {
        return;
    }
    typedef std::chrono::steady_clock clock;
    const auto t0 = clock::now();
    writeStateTo(mesh_.time().timePath());
    const auto t1 = clock::now();
    if (writeVTK_)
    {
        writeVTK(mesh_.time().timeName());
    }
    if (writeLog_)
    {
        // benchmarks/startup_output.py reads this line
        const auto t2 = clock::now();
        Info<< "fiberCloud: wrote " << mesh_.time().timeName() << ": state "
            << std::chrono::duration<double>(t1 - t0).count() << " s, VTK "
            << std::chrono::duration<double>(t2 - t1).count() << " s" << endl;
    }
}


// ************************************************************************* //
