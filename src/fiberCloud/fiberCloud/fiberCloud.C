/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The fibre cloud's construction and its flow step, evolve(): per fibre
    sub-step the phases over every set (sample, interactions, step, locate,
    patch interaction, migrate, couple; fiberCloudSampling.C,
    fiberCloudStep.C, fiberCloudTracking.C), the stop polling, the sorting
    into mesh order and the log; write().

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
#include "fvMatrices.H"
#include "fiberCoupling.H"
#include "fiberVolumeFraction.H"

#include <algorithm>
#include <cfenv>
#include <chrono>
#include <cmath>
#include <cstdlib>

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::fiberCloud::setWork& Foam::fiberCloud::work(const fiberSet& s)
{
    // Grown for fibres that migrated here or were injected (amortised:
    // std::vector doubles its capacity), never shrunk
    setWork& w = work_[s.index()];
    const std::size_t nSeg = s.r().size();
    const std::size_t nF = s.nFibers();
    const std::size_t N = s.nSegments();
    if (w.flow.size() < nSeg)
    {
        w.flow.resize(nSeg);
        w.rOld.resize(nSeg);
        w.zOld.resize(nSeg);
        if (s.hasFrames())
        {
            w.yOld.resize(nSeg);
        }
        w.fibreCells.resize(N);
        w.fibreProcs.resize(N);
        w.fibreHints.resize(N);
        if (s.options().scheme == foamfiber::Scheme::extrapolated)
        {
            w.r0.resize(nSeg);
            w.z0.resize(nSeg);
            w.v0.resize(nSeg);
            w.w0.resize(nSeg);
            if (s.hasFrames())
            {
                w.y0.resize(nSeg);
            }
            w.flowMid.resize(nSeg);
            w.cellMid.resize(nSeg);
            w.procMid.resize(nSeg);
            w.locMid.resize(nSeg);
        }
    }
    if (w.skip.size() < nF)
    {
        w.skip.resize(nF);
        w.diag.resize(nF);
        if (s.options().scheme == foamfiber::Scheme::extrapolated)
        {
            w.diagHalf.resize(nF);
        }
    }
    return w;
}


void Foam::fiberCloud::samplePhase()
{
    for (fiberSet& s : sets_)
    {
        sampleSet(s);
    }
}


void Foam::fiberCloud::startContacts()
{
    const dictionary& dict = dictPtr_();
    contacts_.reset(new fiberContacts(dict));
    if (!contacts_->active())
    {
        contacts_.reset();      // nothing allocated or computed
        return;
    }
    const dictionary& cd = dict.subDict("contacts");
    for (fiberSet& s : sets_)
    {
        s.selectExternalLoads();
    }

    // A restart continues the friction history of the state (12.6)
    const word t = mesh_.time().timeName();
    if (stateExists(t))
    {
        readContactHistory(t);
    }

    // The explicit law's step limit (12.4), against the fibre step
    const scalar dtC = contacts_->stableDeltaT(sets_);
    const scalar dt = settings_->fiberDeltaT(mesh_.time().deltaTValue(), sets_);
    if (dt > dtC)
    {
        OStringStream os;
        os.precision(4);
        os  << "contacts: the fibre time step dt = " << dt << " s exceeds the"
            << " contact law's step limit T_c/10 = " << dtC << " s (T_c = 2 pi"
            << " sqrt(m_eff/kn) for the lightest segments, kn = "
            << contacts_->law().kn << " N/m): the explicit contact spring"
            << " gains energy and fibres can pass through each other. Use"
            << " timeStep { type fixed; deltaT " << dtC << "; } (sub-steps of"
            << " the flow step) or a smaller kn";
        fiberInput::warning(cd, os.str());
    }
    Info<< "    Contacts: frictional, kn " << contacts_->law().kn
        << " N/m, range " << contacts_->law().range << " m, mu_s "
        << contacts_->law().muStatic << ", mu_k " << contacts_->law().muKinetic
        << "; step limit " << dtC << " s" << nl << endl;
}


void Foam::fiberCloud::interactionPhase(const scalar dt)
{
    if (!perFibreLoads())
    {
        return;     // fibres that do not touch: nothing to do
    }
    // The contacts at the state before the step (docs/model.md 12.3, and
    // with the walls 11.2): the forces and torques on every segment of
    // every set, added to the set's own external loads (constant per
    // segment) as the step's loads
    if (contacts_.valid())
    {
        contacts_->compute(sets_, dt);
    }
    if (wallContacts_.valid())
    {
        wallContacts_->compute(sets_, dt);
    }
    for (fiberSet& s : sets_)
    {
        setWork& w = work(s);
        const label N = s.nSegments();
        const label nSeg = s.r().size();
        w.Fload.resize(nSeg);
        w.Tload.resize(nSeg);
        const foamfiber::Vec3* Fs = s.externalForce();
        const foamfiber::Vec3* Ts = s.externalTorque();
        if (contacts_.valid())
        {
            const foamfiber::Vec3* Fc = contacts_->force(s.index());
            const foamfiber::Vec3* Tc = contacts_->torque(s.index());
            for (label k = 0; k < nSeg; ++k)
            {
                const label i = k % N;
                w.Fload[k] = Fs ? foamfiber::Vec3(Fs[i] + Fc[k]) : Fc[k];
                w.Tload[k] = Ts ? foamfiber::Vec3(Ts[i] + Tc[k]) : Tc[k];
            }
        }
        else
        {
            for (label k = 0; k < nSeg; ++k)
            {
                const label i = k % N;
                w.Fload[k] = Fs ? Fs[i] : foamfiber::Vec3::Zero();
                w.Tload[k] = Ts ? Ts[i] : foamfiber::Vec3::Zero();
            }
        }
        if (wallContacts_.valid())
        {
            const foamfiber::Vec3* Fw = wallContacts_->force(s.index());
            const foamfiber::Vec3* Tw = wallContacts_->torque(s.index());
            for (label k = 0; k < nSeg; ++k)
            {
                w.Fload[k] += Fw[k];
                w.Tload[k] += Tw[k];
            }
        }
        if (contacts_.valid())
        {
            contacts_->fillOutputs(s);      // the selected outputs (12.5)
        }
    }
}


bool Foam::fiberCloud::stepPhase
(
    const scalar dt,
    foamfiber::StepDiagnostics& diag,
    scalar& maxRe,
    label& badSet,
    label& badFiber
)
{
    for (fiberSet& s : sets_)
    {
        stepFault_.clear();
        if (!stepSet(s, dt, diag, maxRe, badFiber))
        {
            badSet = s.index();
            return false;
        }
    }
    return true;
}


void Foam::fiberCloud::locatePhase()
{
    for (fiberSet& s : sets_)
    {
        locateSet(s);
    }
}


void Foam::fiberCloud::patchPhase()
{
    for (fiberSet& s : sets_)
    {
        patchSet(s);
    }
}


void Foam::fiberCloud::migratePhase()
{
    if (!exchange_.valid())
    {
        return;
    }
    if (contacts_.valid())
    {
        contacts_->migrateHistory(sets_);   // the springs go with the fibres
    }
    for (fiberSet& s : sets_)
    {
        migrateSet(s);
    }
}


void Foam::fiberCloud::couplePhase(const label sub, const label nSub)
{
    if (!coupling_.valid())
    {
        return;     // one-way: the fibres do not act on the flow
    }
    // The force of the step just taken, into the cells the centres were
    // sampled in (docs/model.md 13.2; those of other processors sent back
    // at the end of the flow step); after the last sub-step the prediction
    // of the next flow step's (13.3), from the state and flow of each
    // fibre before it migrates
    const scalar flowDt = mesh_.time().deltaTValue();
    const bool predict = coupling_->implicit() && sub + 1 == nSub;
    if (predict)
    {
        coupling_->startPredict();
    }
    for (const fiberSet& s : sets_)
    {
        coupling_->deposit(s, s.cells(), s.procs(), 1.0/nSub);
        if (predict)
        {
            coupling_->predictSet(s, work_[s.index()].flow.data(), flowDt);
        }
    }
}


Foam::tmp<Foam::fvVectorMatrix> Foam::fiberCloud::SU
(
    const volVectorField& U
)
{
    return coupling_->SU(U);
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
    work_(),
    stepsSinceSort_(sortInterval),
    maxFlowSpeed_(-1),
    meshExtent_(mag(boundBox(U.mesh().points(), true).span())),
    boundSet_(-1),
    boundDt_(0),
    boundDyn_(-1),
    boundSettle_(0),
    stepFault_(),
    timeSample_(0),
    timeStep_(0),
    timeLocate_(0),
    exchange_(),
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
    startContacts();
    startWallContacts();
    startDispersion();
    if (fiberCoupling::selected(dictPtr_()))
    {
        // Two-way coupling (docs/model.md 13): a solved flow only
        if (!flow_->solveFlow())
        {
            FatalIOErrorInEntry(dictPtr_().subDict("coupling"), "type")
                << "Entry 'coupling.type' = twoWay: the flow is not solved"
                << " (flow { type linear; } or frozen true), so the fibres"
                << " cannot act on it; use coupling { type none; } or a"
                << " solved flow (flow { type interpolated; frozen false; })"
                << nl << exit(FatalIOError);
        }
        coupling_.reset
        (
            new fiberCoupling
            (
                name_, dictPtr_(), mesh_, settings_->rhoFluid()
            )
        );
        coupling_->start(sets_);
    }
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


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::fiberCloud::~fiberCloud()
{}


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
    if (coupling_.valid())
    {
        coupling_->startStep(flow_->solveFlow());
    }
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
    if (contacts_.valid())
    {
        contacts_->resetStep();     // the log's totals over the sub-steps
    }
    if (wallContacts_.valid())
    {
        wallContacts_->resetStep();
    }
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

        // The phases of the sub-step, each over every set (no set is a
        // sub-step ahead of another): sample, interactions (none yet),
        // step, locate, patch interaction, migrate, couple (none yet)
        typedef std::chrono::steady_clock clock;
        const auto t0 = clock::now();
        samplePhase();
        dispersionPhase(dt);
        const auto t1 = clock::now();
        interactionPhase(dt);
        label badSet = -1, badFiber = -1;
        if (!stepPhase(dt, diag, maxRe, badSet, badFiber))
        {
            restoreFpEnv();
            stepFailed(sets_[badSet], badFiber, sub, nSub, dt);
        }
        // Before the locate: the cells the step's flow was sampled in
        couplePhase(sub, nSub);
        const auto t2 = clock::now();
        locatePhase();
        patchPhase();
        migratePhase();
        const auto t3 = clock::now();
        timeSample_ += std::chrono::duration<double>(t1 - t0).count();
        timeStep_ += std::chrono::duration<double>(t2 - t1).count();
        timeLocate_ += std::chrono::duration<double>(t3 - t2).count();
    }

    restoreFpEnv();

    if (coupling_.valid())
    {
        // The source of the next solve (docs/model.md 13.3; collective)
        coupling_->endStep(U_);
    }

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
        logStep(seconds, nSub, dt, diag, maxRe, bytesBefore, pc);
        checkRegime(dt, mesh_.time().writeTime());
    }

    if (contacts_.valid())
    {
        // The contacts per set as a time series (docs/model.md 12.5)
        const Time& runTime = mesh_.time();
        contacts_->writeSeries
        (
            runTime.globalPath()/"postProcessing"/name_/"contacts"
           /Time::timeName(runTime.startTime().value()),
            runTime.timeName(),
            sets_
        );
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


void Foam::fiberCloud::logStep
(
    const double seconds,
    const label nSub,
    const scalar dt,
    foamfiber::StepDiagnostics diag,
    scalar maxRe,
    const double bytesBefore,
    const List<List<fiberPatchInteraction::counts>>& pc
) const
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
        << timeStep_ << ", locate " << timeLocate_;
    if (contacts_.valid())
    {
        // Of the core: the interaction phase (benchmarks/contacts.py)
        Info<< ", contacts " << contacts_->seconds();
    }
    Info<< ")";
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
    if (coupling_.valid())
    {
        coupling_->log();
    }
    if (contacts_.valid())
    {
        // Over the flow step's sub-steps (docs/model.md 12): the most
        // contacts of a sub-step, the most sliding, the smallest gap; per
        // set the last sub-step's contacts per fibre with other fibres'
        // segments, mean and variance/mean
        const foamfiber::ContactStatistics& cs = contacts_->stepTotals();
        Info<< name_ << ": contacts " << cs.nContacts << " (sliding "
            << cs.nSliding << "), min gap ";
        if (cs.nContacts)
        {
            Info<< cs.minGap << " m";
        }
        else
        {
            Info<< "- (no contact)";
        }
        if (Pstream::parRun())
        {
            // The copies of other processors' segments of the last sub-step
            Info<< ", referred segments "
                << returnReduce(contacts_->nReferred(), sumOp<label>());
        }
        for (const fiberSet& s : sets_)
        {
            const fiberContacts::setStatistics st = contacts_->statistics(s);
            Info<< "; " << s.name() << ": " << st.mean << " per fibre,"
                << " variance/mean " << st.index();
        }
        Info<< endl;
    }
    if (wallContacts_.valid())
    {
        // Over the flow step's sub-steps (docs/model.md 11.2)
        const foamfiber::WallContactStatistics& ws =
            wallContacts_->stepTotals();
        Info<< name_ << ": wall contacts " << ws.nContacts << " (sliding "
            << ws.nSliding << "), min gap ";
        if (ws.nContacts)
        {
            Info<< ws.minGap << " m" << endl;
        }
        else
        {
            Info<< "- (no contact)" << endl;
        }
    }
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


void Foam::fiberCloud::write() const
{
    if (!active_ || !mesh_.time().writeTime())
    {
        return;
    }
    typedef std::chrono::steady_clock clock;
    const auto t0 = clock::now();
    if (coupling_.valid())
    {
        // The source of the next solve (the restart reads it back)
        coupling_->writeFields();
    }
    if (settings_->outputFields().found(fiberVolumeFraction::outputName()))
    {
        // output { fields (alphaFibres); } (docs/model.md 13.7; collective)
        fiberVolumeFraction::write(name_, mesh_, sets_);
    }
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
