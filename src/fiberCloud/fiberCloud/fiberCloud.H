/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberCloud

Description
    The cloud of flexible fibres carried by an incompressible flow (Andric
    2012, chapter 3; one-way, or two-way with coupling { type twoWay; },
    docs/model.md section 13): the OpenFOAM layer around the
    OpenFOAM-free fibre core of fiberMath/ (docs/model.md).

    Each flow time step, evolve() advances every fibre by one or more fibre
    steps: the flow (u, Omega, E) is sampled at the segment centres by the
    selected carrierFlow (interpolated from U, or an analytic linear flow),
    the core solves the joint forces and moves the segments, and every
    segment centre is located in the mesh again by a walk from its last
    cell (octree search as a fall-back). A segment that leaves the domain
    through a wall patch triggers the wall interaction; through any other
    patch the fibre escapes and is removed and counted. Each fibre sub-step
    is a sequence of phases, each over every set, so that no set is a
    sub-step ahead of another: sample, interactions (none yet: a contact
    model), step, couple (two-way coupling: the step's fluid force into the
    cells sampled, fiberCoupling), locate, patch interaction, migrate
    (parallel). Serial and parallel runs take the same
    locate path (no exchange in serial). Scheme extrapolated is stepped in
    the core's two phases around the sample of the half-step centres
    (located from the segments' cells into separate buffers, across
    processors in parallel).

    Locating gives each centre its cell and, for cellPoint sampling, its
    tetrahedron and barycentric weights (meshLocator), read by the next
    sample. Free chains are stepped laneWidth fibres at a time
    (FiberStepper::stepBlock). Every sortInterval flow steps the fibres of
    each set are put in the order of their middle segment's cell (memory
    follows the mesh, so the per-step cost stays flat as the fibres mix);
    at a write time they are put back in fibre-id order, so that the
    written files are those of an unsorted run.

    Output at each write time (never at the start time: the cloud writes
    nothing on its own at start, as OpenFOAM's clouds), after the flow
    fields, in <time>/lagrangian/<cloudName>/ (read by ParaView's OpenFOAM
    reader and pyvista):
      positions       legacy positions "(x y z) celli" of the segment centres
      centre, axis, U, omega     r, z, velocity, angular velocity (vector)
      setId, fiberId, segmentId, status      (label)
      d, l, Re        diameter, length, segment Reynolds number (scalar)
      jointForce      connectivity force at the segment's end point (vector)
    and, when some set has elastic joints (docs/model.md section 9; zero on
    the segments of the other sets):
      y               frame axis of the segment (vector, section 9.1)
      jointMoment     moment Y_j of joint j (between segments j-1 and j) of
                      the last step on segment j, zero on segment 0 (9.3)
      theta0          with equilibrium initial: the equilibrium rotation
                      theta0_j on segment j, zero on segment 0 (9.2)
      anchorForce     with startEnd pinned: the reaction X_0 at the start
                      point on segment 0, zero elsewhere (9.5)
    written with 17 significant digits so that a restart continues the same
    trajectory. Last, <time>/uniform/<cloudName>State: the counters, per set
    the fibre and segment counts and which of y and theta0 the restart reads
    back, the list of field files with their length, and the dictionary
    the state was computed with; a state without it (or with a field file
    missing or short) is incomplete (fiberCloudIO.C). Then
    VTK/<cloudName>/<cloudName>_<time>.vtp (raw appended binary; one
    polyline per fibre through the start and end points of its segments,
    per-segment fields as point data, fiberId, setId, status as cell data)
    with a .vtp.series file for ParaView. Every write failure is a
    FatalError.

    Start and restart (docs/model.md, "Case life cycle"): a start time with
    a complete cloud state is a restart from it (the dictionary is compared
    with the one of the state: set names, segment counts, segment lengths
    and the initial conditions must match, other changes are warned about
    and used); a start time written by a run (uniform/time) or with a
    partial cloud state is a FatalError naming the folder; otherwise the
    fibre sets are created from the dictionary. A non-finite fibre state
    stops the run with a FatalError naming the set, fibre, time, sub-step,
    dt and the likely cause, and writes nothing.

Usage
    constant/fiberCloudProperties (every keyword; see also the tutorials):
    \verbatim
    active          true;           // optional, default true
    rhoFluid        1.2;            // fluid density [kg/m3] (icoFoam's
                                    // fluid is kinematic)
    g               (0 -9.81 0);    // optional, default (0 0 0) [m/s2]
    flow
    {
        type        interpolated;   // interpolated | linear
        // interpolated: frozen false; fastCellPoint true;
        //               interpolationSchemes { U cellPoint; }
        // linear:       U0 (0 0 0); G (0 1 0 0 0 0 0 0 0);
    }
    timeStep
    {
        type        fixed;          // fixed | responseTime | flow (default)
        deltaT      1e-4;           // fixed: the fibre time step [s]
        factor      0.5;            // responseTime: dt = factor * min tau
        maxSubSteps 10000;          // optional, default 10000: more
                                    // sub-steps per flow step stop the run
    }
    wallInteraction rebound;        // rebound | stick | remove
    output
    {
        vtk         true;           // optional, default true
        log         true;           // optional, default true: a line per
                                    // flow step
    }
    fiberDefaults                   // optional: entries shared by every
    {                               // fibre set, which a set may override
        segments    7;
    }
    fiberSets
    {
        mySet { ... }               // see fiberSet.H
    }
    \endverbatim

    The dictionary is read by fiberCloudSettings (every rule that needs no
    mesh; also run by the checkFiberCloud utility without a mesh, so that
    the checker and the solver share one copy of each rule); a keyword given
    twice is an error.

    Parallel runs (decomposePar, mpirun -np N ... -parallel, reconstructPar;
    docs/parallel.md): each fibre is owned whole by the processor whose
    part holds its segment 0 and migrates whole when segment 0 moves to
    another part; segments in another processor's part are located and
    sampled there (fiberExchange: one exchange per sample and per locate
    pass); the counters of the log and of the state are global. Each
    processor writes the segments whose centres lie in its part (as
    decomposePar splits a state) with a global state dictionary; a
    restart reads the segments by (setId, fiberId, segmentId), so that a
    state reconstructed by reconstructPar, decomposed by decomposePar with
    any number of processors, or written serially is read alike.

SourceFiles
    fiberCloud.C            construction, evolve and its phases, write
    fiberCloudStart.C       the dictionary, the sets, the start locate
    fiberCloudSampling.C    the sample phase (and the half-step samples)
    fiberCloudStep.C        the step phase, its checks and fault message
    fiberCloudTracking.C    the locate, patch and migrate phases
    fiberCloudInjection.C   continuous injection
    fiberCloudIO.C          state and VTK output, restart

\*---------------------------------------------------------------------------*/

#ifndef fiberCloud_H
#define fiberCloud_H

#include "volFields.H"
#include "dimensionedScalar.H"
#include "IOdictionary.H"
#include "autoPtr.H"
#include "PtrList.H"
#include "fiberSet.H"
#include "carrierFlow.H"
#include "fiberCloudSettings.H"
#include "fiberExchange.H"
#include "fiberInjector.H"
#include "fiberPatchInteraction.H"
#include "fiberContacts.H"
#include "fiberWallContacts.H"
#include "fvMatricesFwd.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class fiberCoupling;

/*---------------------------------------------------------------------------*\
                         Class fiberCloud Declaration
\*---------------------------------------------------------------------------*/

class fiberCloud
{
public:

    //- What happens when a segment centre reaches a wall patch
    typedef fiberCloudSettings::wallInteraction wallInteraction;

    //- How the fibre time step is chosen
    typedef fiberCloudSettings::timeStepType timeStepType;

private:

    // Private Data

        //- Name of the cloud (lagrangian/<name> on output)
        const word name_;

        //- The mesh
        const fvMesh& mesh_;

        //- The carrier velocity field
        const volVectorField& U_;

        //- Kinematic viscosity of the carrier fluid [m2/s]
        const scalar nu_;

        //- constant/<name>Properties, when present
        autoPtr<IOdictionary> dictPtr_;

        //- Whether the cloud moves fibres at all
        bool active_;

        //- The flow at the segment centres
        autoPtr<carrierFlow> flow_;

        //- Everything of the dictionary that needs no mesh (the time step
        //  rules among it)
        autoPtr<fiberCloudSettings> settings_;

        //- The model of each boundary patch and the counts per set and
        //  patch (docs/model.md section 11)
        autoPtr<fiberPatchInteraction> patchInteraction_;

        //- Contacts between segments (contacts { type frictional; });
        //  null unless selected (docs/model.md section 12)
        autoPtr<fiberContacts> contacts_;

        //- Segment-wall contacts of the patches of model contact; null
        //  unless one is selected (docs/model.md section 11.2)
        autoPtr<fiberWallContacts> wallContacts_;

        //- Output switches
        bool writeVTK_;
        bool writeLog_;

        //- The fibre sets
        PtrList<fiberSet> sets_;

        //- Whether any set needs Omega and E
        bool needGradient_;

        //- Whether any set carries frames (elasticJoints), has equilibrium
        //  initial, has a pinned start point
        bool anyFrames_;
        bool anyTheta0_;
        bool anyPinned_;

        //- The mesh's locator (face planes per cell, tetrahedra): the
        //  locate walk and the sampling weights
        const meshLocator* locator_;

        //- Work arrays of one set, fibre-major as the set: grown when
        //  fibres migrate here or are injected, never shrunk (no allocation
        //  per step in the steady state)
        struct setWork
        {
            //- The flow at the segment centres (the sample phase)
            std::vector<foamfiber::SegmentFlow> flow;

            //- The state before the step (a fibre kept at a wall is put
            //  back to it)
            std::vector<foamfiber::Vec3> rOld;
            std::vector<foamfiber::Vec3> zOld;
            std::vector<foamfiber::Vec3> yOld;      //!< sets with frames

            //- stepBlock: fibres not stepped (stuck), diagnostics per fibre
            std::vector<unsigned char> skip;
            std::vector<foamfiber::StepDiagnostics> diag;

            //- With contacts: each segment's external force and torque of
            //  the step (the contacts' plus the set's externalForce and
            //  externalTorque), fibre-major; else empty
            std::vector<foamfiber::Vec3> Fload, Tload;

            //- Scheme extrapolated (docs/model.md 7.1): the start state of
            //  the two-phase step (consumed by its full step), the
            //  diagnostics of the first half step per fibre, and the flow
            //  at the half-step centres with their cells, processors and
            //  tetrahedra (apart from the centres' own, which the step and
            //  the locate phase keep)
            std::vector<foamfiber::Vec3> r0, z0, v0, w0, y0;
            std::vector<foamfiber::StepDiagnostics> diagHalf;
            std::vector<foamfiber::SegmentFlow> flowMid;
            std::vector<label> cellMid;
            std::vector<label> procMid;
            std::vector<segmentLocation> locMid;

            //- One fibre's cells, processors, locations before the locate
            std::vector<label> fibreCells;
            std::vector<label> fibreProcs;
            std::vector<segmentLocation> fibreHints;

            //- With dispersion stochastic: per fibre the time mean of the
            //  eddy velocity over the sub-step (docs/model.md 15), added to
            //  the sampled u of its segments (and half-step centres)
            std::vector<foamfiber::Vec3> eddyMean;

            //- The locate phase's result for the patch phase: the fibres
            //  with a segment not located by the local walks (queued for
            //  another processor, or out of the domain), in ascending
            //  order; for each the first segment that left the domain (N:
            //  none), the patch it left by (-1: unknown), the face's unit
            //  normal, and where its segments were before the locate
            DynamicList<label> pend;
            DynamicList<label> pendOut;
            DynamicList<label> pendPatch;
            DynamicList<vector> pendNormal;
            DynamicList<label> cellsPrev;
            DynamicList<label> procsPrev;
            std::vector<segmentLocation> hintsPrev;
        };

        //- Work arrays of every set
        std::vector<setWork> work_;

        //- Flow steps since the fibres were last put in mesh order
        label stepsSinceSort_;

        //- The flow's largest speed (carrierFlow::maxSpeed; -1: not yet)
        scalar maxFlowSpeed_;

        //- The diagonal of the mesh's bounding box (global) [m]: no segment
        //  moves farther in one step (fiberCloud::physical)
        const scalar meshExtent_;

        //- speedLimit of set boundSet_ at dt boundDt_ (and its settling
        //  speed), computed once per set and sub-step (-1: none yet)
        label boundSet_;
        scalar boundDt_;
        scalar boundDyn_;
        scalar boundSettle_;

        //- What made the last fibre step non-physical (empty: non-finite)
        std::string stepFault_;

        //- Wall-clock time of the phases of the last evolve() [s]
        double timeSample_;
        double timeStep_;
        double timeLocate_;

        //- Parallel runs only: the exchanges with the other processors
        autoPtr<fiberExchange> exchange_;

        //- Segments sampled, and sampled on another processor, in the
        //  last evolve() (this processor)
        label nSampled_;
        label nRemote_;

        //- Per set: its continuous injection (null without)
        PtrList<fiberInjector> injectors_;

        //- Whether some set injects (inject() and the per-set log line)
        bool anyInjection_;

        //- Per set: the regime warning was given (checkRegime)
        mutable std::vector<bool> regimeWarned_;

        //- Fibres injected in the last evolve(), per set (global)
        labelList nInjectedStep_;

        //- The kinematicCloud view of the cloud for OpenFOAM's cloud
        //  function objects (cloudInfo), registered under the cloud's name
        autoPtr<regIOobject> kinematicView_;

        //- k and epsilon of the eddies (some set with dispersion
        //  stochastic; else null: nothing allocated, docs/model.md 15)
        autoPtr<fiberTurbulence> turbulence_;

        //- Two-way coupling (coupling { type twoWay; }): the source of the
        //  U equation, registered as <name>:coupling; null one-way
        //  (docs/model.md section 13)
        autoPtr<fiberCoupling> coupling_;


    // Private Member Functions

        //- Read the dictionary
        void read(const dictionary& dict);

        //- Cell containing p, walking from cell `start` (-1: octree
        //  search). Returns -1 when p is outside the mesh; then exitFace
        //  is the boundary face the walk left through (or -1 if unknown).
        label locate(const point& p, const label start, label& exitFace) const;

        //- Locate every segment of every set at the start or a restart
        //  (segment 0 walking from start0(p), segment i from segment i-1's
        //  cell; locateStart): FatalIOError naming the set, fibre, segment
        //  and point when one lies outside the mesh; in parallel the fibres
        //  then sent to the owner of their segment 0 (collective)
        void locateAtStart
        (
            const bool restart,
            const std::function<label(const point&)>& start0
        );

        //- The work arrays of set s, sized for its segments now
        setWork& work(const fiberSet& s);

        // The phases of a fibre sub-step (evolve, fiberCloud.C), each over
        // every set in order; the collective ones take every processor
        // through the same exchanges

            //- Sample: the flow at every segment centre (collective)
            void samplePhase();

            //- Interactions between fibres: the contacts of all sets at
            //  one time level, into each set's loads of the step of dt
            //  (nothing without contacts)
            void interactionPhase(const scalar dt);

            //- Contacts: the model when selected (serial only so far), the
            //  sets' steps given per-fibre loads, the step limit warned
            void startContacts();

            //- Wall contacts: when a patch's model is contact (serial
            //  only), the sets' steps given per-fibre loads, the step limit
            //  warned (fiberCloudWallContacts.C)
            void startWallContacts();

            //- Dispersion (docs/model.md 15, fiberCloudDispersion.C): the
            //  turbulence fields when some set selects it; per sub-step
            //  the eddies of every fibre advanced over dt and their time
            //  mean added to the sampled fluid velocity; the same mean
            //  added to the half-step centres' flow (scheme extrapolated)
            void startDispersion();
            void dispersionPhase(const scalar dt);
            void addEddies
            (
                fiberSet& s,
                std::vector<foamfiber::SegmentFlow>& flow
            );

            //- Whether the step takes per-fibre loads (interactionPhase)
            bool perFibreLoads() const
            {
                return contacts_.valid() || wallContacts_.valid();
            }
            //- Restart: the contacts' friction history from the state of
            //  timeName, if it has one (fiberCloudContacts.C, model.md 12.6)
            void readContactHistory(const word& timeName);

            //- Step: every free fibre advanced by dt (collective for scheme
            //  extrapolated: its half-step centres are sampled between the
            //  two phases of its step). False at the first non-finite or
            //  non-physical fibre (badSet, badFiber; the caller stops the
            //  run: stepFailed)
            bool stepPhase
            (
                const scalar dt,
                foamfiber::StepDiagnostics& diag,
                scalar& maxRe,
                label& badSet,
                label& badFiber
            );

            //- Locate: every new centre, its cell (and processor) and for
            //  cellPoint its tetrahedron and weights (collective)
            void locatePhase();

            //- Patch interaction: the fibres that left the domain, removed
            //  or kept at the wall by the model of their patch, counted
            void patchPhase();

            //- Migrate: each fibre whose segment 0 changed part sent whole
            //  to its new owner (parallel runs; collective)
            void migratePhase();

            //- Coupling of the fibres back to the flow (coupling twoWay,
            //  docs/model.md 13; nothing one-way): after the step of
            //  sub-step sub of nSub, before the locate, each stepped
            //  segment's -F_h dt/DT into the cell it was sampled in (and
            //  after the last, the next step's prediction)
            void couplePhase(const label sub, const label nSub);

        //- Advance the fibres of one set by dt; returns false and names the
        //  fibre when a step gave a non-finite or non-physical state (the
        //  fibre is left as the step left it; nothing is written)
        bool stepSet
        (
            fiberSet& s,
            const scalar dt,
            foamfiber::StepDiagnostics& diag,
            scalar& maxRe,
            label& badFiber
        );

        //- stepSet for free chains: laneWidth fibres at a time
        //  (FiberStepper::stepBlock, each fibre exactly as step)
        bool stepSetBlock
        (
            fiberSet& s,
            const foamfiber::FiberStepInput& in,
            const scalar dt,
            foamfiber::StepDiagnostics& diag,
            scalar& maxRe,
            label& badFiber
        );

        //- stepSet for scheme extrapolated with the flow sampled at the
        //  half-step centres (docs/model.md 7.1): the first half step of
        //  every fibre, the half-step centres located from the fibres'
        //  cells and sampled (collective), then the rest of every step
        bool stepSetExtrapolated
        (
            fiberSet& s,
            foamfiber::FiberStepInput& in,
            const scalar dt,
            foamfiber::StepDiagnostics& diag,
            scalar& maxRe,
            label& badFiber
        );

        //- After fibre f of s was stepped (fibre by fibre) with the
        //  diagnostics d: false when its state is not finite or not
        //  physical; else its diagnostics and per-segment outputs (Re_s,
        //  joint forces and moments, anchor force) from the stepper
        bool fiberStepped
        (
            fiberSet& s,
            const label f,
            const scalar dt,
            const foamfiber::StepDiagnostics& d,
            foamfiber::StepDiagnostics& diag,
            scalar& maxRe
        );

        //- The run stopped by the non-finite or non-physical fibre f of s
        //  in sub-step sub of nSub (FatalError naming the set, fibre,
        //  time, sub-step, dt and the likely cause; nothing written)
        void stepFailed
        (
            const fiberSet& s,
            const label f,
            const label sub,
            const label nSub,
            const scalar dt
        );

        //- The fibre f of s, a segment of which left the domain through
        //  patch patchi (-1: unknown): removed and counted (true) when the
        //  patch's model does not keep it (escape, remove), else false
        bool leaveThroughPatch
        (
            fiberSet& s,
            const label f,
            const label patchi
        );

        //- The fibre f of s, kept by the model of patch patchi (rebound,
        //  stick) through a face of unit normal n: put back where it was
        //  before the step (the set's rOld, zOld, yOld from oOld; the
        //  caller restores the cells), its velocities set by the model,
        //  counted
        void keepAtWall
        (
            fiberSet& s,
            const label f,
            const label oOld,
            const label patchi,
            const vector& n
        );

        //- The flow at the n points x (cells, locations and processors
        //  procs: null in serial) into flow: the runs held here sampled by
        //  the carrier flow, the others on the processor holding them
        //  (fiberExchange::evaluate; collective in parallel). Counted in
        //  nSampled_, nRemote_ when count
        void samplePoints
        (
            const label n,
            const foamfiber::Vec3* x,
            const label* cells,
            segmentLocation* locs,
            const label* procs,
            foamfiber::SegmentFlow* flow,
            const bool count
        );

        //- The flow at every segment centre of s (of the fibres from
        //  firstFiber on) into the set's work flow; in a parallel run the
        //  segments in another processor's part are sampled there
        //  (collective)
        void sampleSet(fiberSet& s, const label firstFiber = 0);

        //- Scheme extrapolated: the half-step centres of the free fibres
        //  of s (the set's centres after the first half step) located by
        //  walks from the segments' cells (continued across processors),
        //  into the set's cellMid, procMid, locMid (the segment's own cell
        //  for a centre outside the domain), and the flow there into its
        //  flowMid; the fibres' cells and locations are not changed
        //  (collective)
        void sampleHalfSteps(fiberSet& s);

        //- The fibres injected over the flow step just solved, each set's
        //  count(t) - count(t - deltaT) (fiberInjector): created alike on
        //  every processor, kept by the owner of segment 0, located, at
        //  the fluid velocity (collective)
        void inject();

        //- Locate every segment of the fibres firstFiber.. of s as at a
        //  start: segment 0 walking from its claimed cell (parallel) or
        //  from start0(p) (-1: an octree search), segment i from segment
        //  i-1's cell, walks continued across processors (collective in
        //  parallel). Returns the first fibre of this processor with a
        //  segment outside the mesh and that segment, or (-1, -1): the
        //  caller stops the run with its own words
        labelPair locateStart
        (
            fiberSet& s,
            const label firstFiber,
            const std::function<label(const point&)>& start0
        );

        //- The locate phase of one set, serial and parallel alike: every
        //  segment of the free fibres of s walked from its cell (walks
        //  continued across processors in parallel; no exchange in serial),
        //  the fibres that left recorded for patchSet (collective)
        void locateSet(fiberSet& s);

        //- The patch phase of one set: the fibres locateSet found outside,
        //  in order, removed or kept where they were by the model of their
        //  patch
        void patchSet(fiberSet& s);

        //- Send the fibres of s whose segment 0 lies in another
        //  processor's part to that processor, whole (collective)
        void migrateSet(fiberSet& s);

        //- The log lines of the flow step just done (global counts and
        //  maxima, the times of the phases; collective in parallel): it
        //  took seconds, nSub sub-steps of dt, with this processor's
        //  diagnostics and largest Re_s, bytesBefore received before it,
        //  and the global counts per set and patch pc
        void logStep
        (
            const double seconds,
            const label nSub,
            const scalar dt,
            foamfiber::StepDiagnostics diag,
            scalar maxRe,
            const double bytesBefore,
            const List<List<fiberPatchInteraction::counts>>& pc
        ) const;

        //- The regime of a set (docs/model.md section 16): largest Re_s,
        //  Stokes number tau_max |E|_max, dt/tau_min, bending ratio (-1:
        //  not defined); collective in parallel
        struct regime
        {
            scalar maxRe, tauMax, strain, stokes, dtOverTau, bending;
        };
        regime setRegime(const fiberSet& s, const scalar dt) const;

        //- Log the regime of every set with viscousDrag (report) and warn,
        //  once per set, where its drag model is used outside its range
        //  (fiberCloudRegime.C; collective in parallel)
        void checkRegime(const scalar dt, const bool report) const;

        //- Put the fibres of every set in the order of the cell of their
        //  middle segment (stable), or (byId) of their fibre ids
        void sortFibers(const bool byId);

        //- Fibre time step for a flow step of deltaT
        scalar fiberDeltaT(const scalar flowDeltaT) const;

        //- Whether time timeName holds a complete cloud state (a restart).
        //  FatalError when it was written by a run (uniform/time) or holds
        //  a partial cloud state but no complete one; false otherwise
        bool stateExists(const word& timeName) const;

        //- Read the state written at time timeName: every field checked
        //  for its length, the dictionary compared with the state's
        void readState(const word& timeName);

        //- Compare the dictionary with the one the state at timeName was
        //  computed with: FatalError on a change of what the state fixes,
        //  a warning naming each other change
        void checkInput(const dictionary& stateInput, const word& timeName)
            const;

        //- The restart's checks of the state read (docs/model.md section
        //  10): the decomposition it was written by against the one read
        //  (a warning for fibre fields that OpenFOAM's reconstructPar or
        //  decomposePar rewrote at writePrecision; FatalError for a
        //  reconstructed time whose processor pieces are incomplete)
        //  asWritten: whether the values read have the state's digest (1),
        //  not (0), or the state has none (-1)
        void checkDecomposition
        (
            const dictionary& state,
            const word& timeName,
            const label asWritten
        ) const;

        //- OpenFOAM's vtkCloud function objects that select this cloud
        //  (which they cannot write): one warning each, naming the
        //  cloud's own VTK output
        void warnVtkCloud() const;

        //- Write VTK/<name>/<name>_<timeName>.vtp and the .series file
        void writeVTK(const word& timeName) const;

        //- The small likely-cause text of a non-finite step of set s
        string faultCause(const fiberSet& s, const scalar dt) const;

        //- The largest physical speed of a fibre of s in a step dt
        //  [m/s]: speedFactor x (the flow's largest speed + the settling
        //  speed of its forces vSettle) + a fibre length per step; -1
        //  without drag (nothing bounds the speed)
        scalar speedLimit
        (
            const fiberSet& s,
            const scalar dt,
            scalar& vSettle
        ) const;

        //- Whether fibre f of s after its step is physical: its joint gaps
        //  below maxJointGap, its segment speeds below speedLimit and below
        //  the mesh's extent per step; else false with the cause in
        //  stepFault_ (every step: one squared norm per segment)
        bool physical
        (
            const fiberSet& s,
            const label f,
            const scalar dt,
            const foamfiber::StepDiagnostics& d
        );

        //- When the flow sampled at a segment of fibre f of s is not
        //  finite: the text naming the segment and cell; else empty
        string flowFaultText(const fiberSet& s, const label f) const;


public:

    // Static Data

        //- Flow steps between two sorts of the fibres into mesh order
        //  (benchmarks/moving_fibres.py: the per-step cost stays flat)
        static const label sortInterval = 20;

        //- A fibre faster than speedFactor x (the flow's largest speed +
        //  its settling speed) + a fibre length per step stops the run as
        //  non-physical (fiberCloud::physical)
        static constexpr double speedFactor = 10;

        //- A joint gap above this many segment lengths stops the run as
        //  non-physical (the projected schemes keep it near 1e-10)
        static constexpr double maxJointGap = 0.1;


    // Constructors

        //- Construct from the cloud name, the flow velocity and viscosity
        fiberCloud
        (
            const word& cloudName,
            const volVectorField& U,
            const dimensionedScalar& nu
        );

        //- No copy construct
        fiberCloud(const fiberCloud&) = delete;

        //- No copy assignment
        void operator=(const fiberCloud&) = delete;


    //- Destructor (fiberCloud.C: the coupling's type is complete there)
    ~fiberCloud();


    // Member Functions

        //- Cloud name
        const word& name() const
        {
            return name_;
        }

        //- True when the case selects fibres
        bool active() const
        {
            return active_;
        }

        //- Whether the solver must solve the flow (false for a frozen or
        //  an analytic flow)
        bool solveFlow() const
        {
            return !active_ || !flow_.valid() || flow_->solveFlow();
        }

        //- Number of fibres in all sets (on this processor)
        label nFibers() const;

        //- Whether the fibres act on the flow (coupling twoWay)
        bool coupled() const
        {
            return coupling_.valid();
        }

        //- The fibres' source of the kinematic U equation of the next flow
        //  solve (coupled clouds only; fiberCoupling::SU)
        tmp<fvVectorMatrix> SU(const volVectorField& U);

        //- Number of fibre sets
        label nSets() const
        {
            return sets_.size();
        }

        //- The cloud dictionary constant/<name>Properties (active clouds)
        const dictionary& dict() const
        {
            return dictPtr_();
        }

        //- The fibre sets (this processor's fibres)
        const PtrList<fiberSet>& sets() const
        {
            return sets_;
        }

        //- The dictionary of fibre set setName in the cloud dictionary
        //  cloudDict: fiberDefaults merged with fiberSets.<setName>
        static dictionary setDictionary
        (
            const dictionary& cloudDict,
            const word& setName
        );

        //- The cloud state of time timeName of a decomposed case (every
        //  processor's processorP/<time>/lagrangian/<cloudName>) written
        //  into the case's time folder exactly as a serial run writes it:
        //  the serial order (set, fibre id, segment), 17 digits, the
        //  cells of the undecomposed mesh (cellProcAddressing), the state
        //  dictionary last. reconstructPar writes the fields at the
        //  case's writePrecision, so a restart from its output would not
        //  continue the trajectory (the reconstructFiberCloud utility)
        static void reconstructState
        (
            const Time& runTime,
            const PtrList<Time>& procTimes,
            const word& cloudName,
            const word& timeName
        );

        //- The inverse: the cloud state of time timeName of the case,
        //  split into every processorP/<time>/lagrangian/<cloudName> by the
        //  cell of each segment (cellProcAddressing of decomposePar), in
        //  the serial order, exactly (decomposePar writes the fields at
        //  writePrecision); the decomposeFiberCloud utility
        static void decomposeState
        (
            const Time& runTime,
            const PtrList<Time>& procTimes,
            const word& cloudName,
            const word& timeName
        );

        //- Advance the fibres over the flow time step just solved (writes
        //  nothing)
        void evolve();

        //- At a write time, write the cloud state into the time folder and
        //  the VTK file (call after runTime.write(), so that the cloud's
        //  state dictionary is the last file of the folder)
        void write() const;

        //- Write the cloud state as a time folder does: timeDir/lagrangian/
        //  <name>/* and, last (marking the state complete),
        //  timeDir/uniform/<name>State. FatalError on any write failure.
        //  Used for every written time and by checkFiberCloud
        //  -writeInitialState (timeDir need not be under the case's root)
        void writeStateTo(const fileName& timeDir) const;

        //- checkFiberCloud -writeInitialState (docs/model.md 12.5): with
        //  contacts, the contacts of the placement counted (the selected
        //  contact outputs filled) and one line on os giving the segment
        //  pairs that overlap and the smallest gap; call before writeStateTo
        void countPlacementContacts(Ostream& os);

        //- After writeStateTo(timeDir) of the placement: contacts and
        //  contactsSelf written there if output.fields did not select them
        void writePlacementContacts(const fileName& timeDir) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
