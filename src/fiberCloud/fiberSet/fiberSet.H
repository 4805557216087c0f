/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberSet

Description
    A set of fibres that share the number of segments N, the segment
    geometry and material (d, l, rho per segment index), the force terms
    and the numerical options: one entry of `fiberSets` in
    constant/fiberCloudProperties. Holds the state of all its fibres in
    contiguous arrays, fibre-major (segment i of fibre f at f*N + i), so a
    fibre is always one unit of data.

    The mathematics is the OpenFOAM-free core foamfiber::FiberStepper
    (fiberMath/, docs/model.md); this class reads the dictionary, builds the
    initial fibres and turns the core's exceptions into FatalIOErrors that
    name the entry.

    With elastic joints (docs/model.md section 9) the set also holds the
    frame axis y of every segment (section 9.1; only then), the joint
    stiffness (computed once, section 9.3), the equilibrium rotations theta0
    (per set for straight and curvature, per fibre for initial, section 9.2)
    and, as output, the joint moments of the last step; with startEnd
    pinned the reaction X_0 at the start point of each fibre (9.5).

Usage
    \verbatim
    horizontal                      // name of the set
    {
        segments        7;          // N >= 1
        d               50e-6;      // [m], one value or a list of N
        l               1e-3;       // [m], one value or a list of N
        rho             1380;       // [kg/m3], one value or a list of N

        shape           straight;   // straight | zigzag | file
        direction       (1 0 0);    // fibre axis (straight, zigzag)
        angle           90;         // zigzag: angle between neighbouring
                                    // segment axes [deg], in (0, 180)
                                    // exclusive
        normal          (0 0 1);    // zigzag: normal of its plane
        file            "<constant>/fibres.dat";  // shape file: per fibre
                                    // N lines "rx ry rz zx zy zz" or, with
                                    // the frame axis, "rx .. zz yx yy yz"
                                    // (y orthonormalised against z; without
                                    // it: parallel transport, model.md 9.1);
                                    // blank lines and lines starting with
                                    // '#' or '//' are skipped (numpy.savetxt
                                    // headers); errors name file and line

        placement                   // not with shape file
        {
            type        box;        // box | points
            count       10;         // box: number of fibres
            min         (0.01 0.01 0.05);
            max         (0.09 0.09 0.05);
            seed        1;          // optional, default 1
            orientation random;     // box: fixed (default) | random (a
                                    // uniform random rotation of the
                                    // shape per fibre, model.md 12.7)
            overlap     none;       // box: allowed (default) | none
                                    // (random sequential addition: no
                                    // capsule of the set overlaps another
                                    // or one of the sets before it)
            maxAttempts 1000;       // overlap none: draws per fibre
            points      ((0.05 0.05 0.05));   // points: centres of mass
        }

        initialVelocity zero;       // zero | fluid (u and Omega at the
                                    // segment centres)

        forces          (viscousDrag dynamicDrag strainTorque gravity);
                                    // any of viscousDrag dynamicDrag
                                    // strainTorque gravity externalForce
                                    // elasticJoints externalTorque
        cD              1;          // dynamicDrag: cross-flow C_D
        externalForce   (0 0 0);    // [N] per segment: one or N vectors
        externalTorque  (0 0 0);    // [N m] per segment: one or N vectors
        rotationalInertia cylinder; // cylinder | thinRod | none
        solver          direct;     // direct | tikhonov
        tikhonovAlpha   1e-8;       // tikhonov: alpha / max|A_ab|
        scheme          projected;  // projected | thesis | extrapolated

        elasticJoints               // with the term elasticJoints only
        {                           // (docs/model.md 9.2-9.4)
            E           1e10;       // Young's modulus [Pa] >= 0, required
            G           3.85e9;     // shear modulus [Pa] >= 0, default
                                    // E/(2 (1 + 0.3))
            dampingTime 0;          // Kelvin-Voigt tau_d [s] >= 0, default 0
            equilibrium straight;   // straight | initial | curvature
                                    // (theta0_j = 0 | the initial shape's
                                    // joint rotations, per fibre |
                                    // l_joint,j (kappa_x, kappa_y, tau))
            curvature   (0 0 0);    // equilibrium curvature only, required
                                    // there: (kappa_x, kappa_y [1/m],
                                    // tau [rad/m])
            moments     implicit;   // implicit | explicit
        }
        startEnd        free;       // free | pinned | clamped (model.md
                                    // 9.5); elasticJoints and startEnd
                                    // pinned/clamped need solver direct and
                                    // scheme projected or extrapolated
    \endverbatim

    Which solver and scheme the coupled system (elasticJoints, startEnd
    pinned or clamped) needs is decided by the core (FiberStepper's
    constructor, the one place of that rule); a segment constant that is
    not finite (mass, inertia, drag: e.g. rho 1e300 with a large d, l) is a
    FatalIOError naming d, l and rho.

    The per-segment and per-fibre arrays are listed once, in the registry
    forEachField (name in the state files, per segment or per fibre, when
    allocated, whether written, read at restart, migrated, placed); every
    loop over the arrays (copy, reorder, truncation, migration records,
    memory planning, the state and VTK output) goes over it.

SourceFiles
    fiberSet.C
    fiberSetFields.C
    fiberSetPlacement.C
    fiberSetMemory.C

\*---------------------------------------------------------------------------*/

#ifndef fiberSet_H
#define fiberSet_H

#include "dictionary.H"
#include "Enum.H"
#include "boolList.H"
#include "pointField.H"

#include <functional>
#include "labelList.H"
#include "DynamicList.H"
#include "scalarList.H"
#include "vectorList.H"
#include "fiberStepper.hpp"
#include "meshLocator.H"
#include "fiberDispersion.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class Time;

//- The registry of a fibre set's per-segment and per-fibre arrays: what
//  each array is (fiberSet::forEachField lists them, one line each)
namespace fiberSetField
{
    //- Per segment (f*N + i) or per fibre (f); fibreStart: per fibre,
    //  written in the state and VTK on segment 0 of the fibre (zero on the
    //  others), fibre: written on every segment of the fibre
    enum class level { segment, fibre, fibreStart };

    //- When the array is allocated (else empty): always, in parallel runs,
    //  with frames (elasticJoints), with equilibrium initial, with startEnd
    //  pinned, or when selected in output.fields (optional step outputs),
    //  with dispersion stochastic (the per-fibre eddy state, model.md 15)
    enum class when
    {
        always, parallel, frames, theta0, pinned, selected, dispersion
    };

    //- The value of an element that is not given (placement, migration):
    //  zero (a label 0, a segmentLocation not computed), -1, this processor
    enum class fill { zero, minusOne, myProc };

    //- A value of the state computed from the set, not an array of it
    enum class derived { setId, segmentId, d, l };

    //- What is done with an array (info::flags)
    enum flag : unsigned
    {
        written = 1,    //!< written in the state (and VTK)
        restart = 2,    //!< read back at a restart
        packed = 4,     //!< in the record of a fibre that migrates
        placed = 8      //!< given by placement and setState, else filled
    };

    //- What an array is
    struct info
    {
        //- Name in the state files and VTK (empty: neither)
        const char* name;
        level per;
        when alloc;
        fill value;
        //- The flags (flag) that apply
        unsigned flags;

        bool state() const { return flags & written; }
        bool restarted() const { return flags & restart; }
        bool inRecord() const { return flags & packed; }
        bool isPlaced() const { return flags & placed; }
        bool perSegment() const { return per == level::segment; }
    };
}


/*---------------------------------------------------------------------------*\
                          Class fiberSet Declaration
\*---------------------------------------------------------------------------*/

class fiberSet
{
public:

    //- Equilibrium rotations of the elastic joints (docs/model.md 9.2)
    enum class equilibriumType
    {
        straight,   //!< theta0_j = 0
        initial,    //!< the joint rotations of each fibre's initial shape
        curvature   //!< theta0_j = l_joint,j (kappa_x, kappa_y, tau)
    };

    //- Orientation of an injected fibre (injection.orientation)
    enum class injectionOrientation
    {
        random,     //!< uniformly random rotation of the shape
        fixed,      //!< the shape as given (direction, normal)
        normal      //!< direction along the patch normal, into the domain
    };

    static const Enum<injectionOrientation> injectionOrientationNames;

    //- Continuous injection through a patch (sub-dictionary injection;
    //  type none or absent: inactive). The mesh part (the patch) is the
    //  cloud's (fiberInjector)
    struct injectionSpec
    {
        bool active = false;
        word patch;
        scalar rate = 0;        //!< fibres per second
        scalar start = 0;       //!< [s]
        scalar end = GREAT;     //!< [s]
        injectionOrientation orientation = injectionOrientation::random;
        label seed = 1;

        //- Fibres injected from start to time t: floor(rate (min(t, end)
        //  - start)), 0 before start (a function of the time only, so a
        //  restart continues the count)
        label count(const scalar t) const;
    };

    //- A parallel start: which fibres of a set this processor keeps, from
    //  the centres p0 of their segments 0 (ids firstId, firstId + 1, ...):
    //  keep[j] (collective: every processor is given the same fibres)
    typedef std::function
    <
        void
        (
            const fiberSet& set,
            const label firstId,
            const UList<point>& p0,
            boolList& keep
        )
    > startFilter;

    //- The capsules of every segment of the fibres placed by the sets
    //  before (all of them, on every processor), for the random sequential
    //  addition (placement box; overlap none) of a later set, which keeps
    //  its fibres apart from them (docs/model.md 12.7): segment centres,
    //  axes, lengths and diameters
    struct placedCapsules
    {
        std::vector<foamfiber::Vec3> r, z;
        std::vector<double> l, d;
    };

    //- Status of a fibre
    enum fiberStatus : int
    {
        FREE = 0,       //!< moves with the flow
        STUCK = 1       //!< stuck to a wall: not moved any more
    };


private:

    // Private Data

        //- Name of the set (its keyword in fiberSets)
        const word name_;

        //- Index of the set in the cloud
        const label index_;

        //- Number of segments per fibre
        label N_;

        //- Per-segment geometry and material (N)
        std::vector<foamfiber::FiberParams> params_;

        //- Per-segment constants of the core (N)
        std::vector<foamfiber::SegmentConstants> constants_;

        //- External force per segment (N; empty without externalForce)
        std::vector<foamfiber::Vec3> Fext_;

        //- External torque per segment (N; empty without externalTorque)
        std::vector<foamfiber::Vec3> Text_;

        //- Model options of the core
        foamfiber::ModelOptions options_;

        //- The core stepper (owns its work arrays)
        autoPtr<foamfiber::FiberStepper> stepper_;

        //- Start the fibres with the fluid velocity
        bool initialVelocityFluid_;

        //- Joint stiffness k_b, k_t of joints j = 1..N-1 at j-1 (section
        //  9.3; empty without elasticJoints)
        std::vector<foamfiber::JointConstants> joints_;

        //- Equilibrium rotations (section 9.2)
        equilibriumType equilibrium_;

        //- Continuous injection (inactive unless selected)
        injectionSpec injection_;

        //- With injection: the shape's centres relative to its centre of
        //  mass and its axes (N), and the radius of the sphere about the
        //  centre of mass that holds the fibre [m]; else empty
        std::vector<foamfiber::Vec3> shapeQ_;
        std::vector<foamfiber::Vec3> shapeZ_;
        scalar shapeRadius_;

        //- equilibrium curvature: theta0_j = l_joint,j (kappa_x, kappa_y,
        //  tau), l_joint,j = (l_{j-1} + l_j)/2, at j-1 (N-1); else empty
        std::vector<foamfiber::Vec3> theta0Set_;

        // State: fibre-major, size nFibers()*N (segments), nFibers() (fibres)

            std::vector<foamfiber::Vec3> r_;
            std::vector<foamfiber::Vec3> z_;
            std::vector<foamfiber::Vec3> v_;
            std::vector<foamfiber::Vec3> w_;

            //- Frame axis y of every segment (section 9.1); empty without
            //  elasticJoints
            std::vector<foamfiber::Vec3> y_;

            //- equilibrium initial: theta0_j of fibre f at f*N + j (j =
            //  1..N-1; zero at f*N), the joint rotations of the fibre's
            //  initial shape; else empty
            std::vector<foamfiber::Vec3> theta0_;

            //- Cell of each segment centre (on the processor procs_ names);
            //  a DynamicList, so that fibres injected one by one grow it
            //  geometrically (a List grown by one fibre at a time made an
            //  injection of n fibres O(n^2))
            DynamicList<label> cells_;

            //- Parallel runs only (empty in serial): the processor whose
            //  part of the mesh holds each segment centre (docs/parallel.md
            //  section 1); the fibre is this processor's, the centre may
            //  lie in another's part
            DynamicList<label> procs_;

            //- Per segment: its tetrahedron and barycentric weights
            //  (cellPoint sampling; face -1: not computed)
            std::vector<segmentLocation> hints_;

            //- Per segment: Reynolds number and joint force at its end of the
            //  last step (output only)
            std::vector<double> Re_;
            std::vector<foamfiber::Vec3> Xend_;

            //- Per segment j: joint moment Y_j of the last step (zero at
            //  segment 0; output only); empty without elasticJoints
            std::vector<foamfiber::Vec3> Ymom_;

            //- Per fibre: reaction X_0 at a pinned start point in the last
            //  step (output only); empty unless startEnd pinned
            std::vector<foamfiber::Vec3> anchor_;

            //- Per segment: the hydrodynamic force and torque on it from
            //  the fluid in the last step (output only); empty unless
            //  selected in output.fields
            std::vector<foamfiber::Vec3> fluidForce_;
            std::vector<foamfiber::Vec3> fluidTorque_;

            //- Per segment: the contacts of the last step with segments of
            //  other fibres and of its own fibre, and the summed contact
            //  force on it [N]; per fibre: the other fibres it touches
            //  (output only; empty unless selected in output.fields,
            //  docs/model.md 12.5)
            DynamicList<label> contacts_;
            DynamicList<label> contactsSelf_;
            std::vector<foamfiber::Vec3> contactForce_;
            DynamicList<label> contactFibers_;

            //- Per fibre: identifier within the set, and status
            DynamicList<label> fiberIds_;
            DynamicList<label> status_;

            //- Per fibre, with dispersion stochastic (else empty): the
            //  current eddy's velocity u' [m/s], remaining life [s] and the
            //  number of eddies drawn (docs/model.md 15)
            std::vector<foamfiber::Vec3> eddyU_;
            std::vector<double> eddyLife_;
            DynamicList<label> eddyN_;

        //- The entry dispersion (type none: nothing allocated)
        fiberDispersionSettings dispersion_;

        //- The optional outputs selected (output.fields; names of the
        //  registry's fields allocated when selected)
        wordList outputs_;

        //- Fibres removed at walls / escaped through other patches
        label nRemoved_;
        label nEscaped_;

        //- Next fibre identifier
        label nextId_;

        //- Memory planned for the sets constructed before this one, and
        //  for this set's fibres (placed and injected over the run) [bytes]
        scalar bytesBefore_;
        scalar plannedBytes_;

        //- Where the placement appends its capsules, and which capsules a
        //  set with overlap none keeps apart from (null: none, 12.7)
        placedCapsules* placed_;


    // Private Member Functions

        //- Read a per-segment scalar (one value or a list of N)
        scalarList readPerSegment(const dictionary& dict, const word& key) const;

        //- Read a vector per segment: one vector "(x y z)" or N vectors
        std::vector<foamfiber::Vec3> readSegmentVectors
        (
            const dictionary& dict,
            const word& key
        ) const;

        //- Fibre `from` copied into the place of fibre `to` (every
        //  per-segment and per-fibre array)
        void copyFiber(const label from, const label to);

        //- Keep the first n fibres
        void truncate(const label n);

        //- The arrays not placed (the registry's fields without flag
        //  placed) of the set's allocation rule grown to nF fibres, the new
        //  elements filled (cells -1, processors this one, zero); clear:
        //  emptied first (every element filled)
        void growFilled(const label nF, const bool clear = false);

        //- Build the options of the core from the dictionary
        void readOptions(const dictionary& dict, const vector& g);

        //- Read the sub-dictionary injection (every mesh-free rule)
        void readInjection(const dictionary& dict);

        //- FatalIOError (entry injection.rate) when the fibres injected
        //  over [start, min(end, endTime)] do not fit a label
        void checkInjectionCount
        (
            const dictionary& dict,
            const Time& runTime
        ) const;

        //- Before nPlaced fibres are allocated: the memory of them and of
        //  the fibres injected over the rest of the run (as if none left),
        //  with the sets before this one, against the machine's available
        //  memory: FatalIOError naming the entry above it, a warning above
        //  warnMemoryFraction of it, with the numbers
        void checkMemory
        (
            const dictionary& dict,
            const Time& runTime,
            const label nPlaced
        );

        //- "at start-up, placing the fibres of set <name> (fibre f of n)"
        std::string placingText(const label f, const label n) const;

        //- Read the sub-dictionary elasticJoints (and check it is given
        //  exactly when the term is selected); curvature rotations after
        //  the segment lengths are known
        void readElasticJoints(const dictionary& dict);

        //- theta0 of one fibre's joints from its frames (equilibrium
        //  initial): theta0_j = log(R_{j-1}^T R_j), at j of `theta`
        void relativeRotations
        (
            const foamfiber::Vec3* y,
            const foamfiber::Vec3* z,
            foamfiber::Vec3* theta
        ) const;

        //- Build the initial fibres from shape and placement (shapeOnly:
        //  only the shape of the injected fibres, at a restart)
        void createFibers
        (
            const dictionary& dict,
            const Time& runTime,
            const bool shapeOnly,
            const startFilter& keep
        );

        //- The fibres of a shape file (entry file): read, checked (errors
        //  name the file and line) and appended, those `keep` selects
        void placeFromFile
        (
            const dictionary& dict,
            const Time& runTime,
            const startFilter& keep
        );

        //- The centres of mass of the fibres of the placement (box: drawn,
        //  points: given), after their memory is checked; with box
        //  `orientation random` the rotation of each fibre's shape in R
        //  (else R empty), with box `overlap none` drawn again until the
        //  fibre's capsules (shape q, axes about its centre of mass)
        //  overlap none placed before (docs/model.md 12.7)
        List<vector> placementCentres
        (
            const dictionary& dict,
            const Time& runTime,
            const std::vector<foamfiber::Vec3>& q,
            const std::vector<foamfiber::Vec3>& axes,
            std::vector<foamfiber::Mat3>& R
        );

        //- Room for nF fibres in the per-segment and per-fibre arrays
        //  (placement: one allocation each, not a doubling per append)
        void reserveFibers(const label nF);

        //- Append one fibre given its centres and axes, and its frame axes
        //  y (orthonormalised against z) or, if y is empty and the set
        //  has frames, parallel-transported frames (section 9.1); id: the
        //  next id (-1) or the one given (injected fibres)
        void appendFiber
        (
            const std::vector<foamfiber::Vec3>& r,
            const std::vector<foamfiber::Vec3>& z,
            const std::vector<foamfiber::Vec3>& y,
            const label id = -1
        );


public:

    // The registry

        //- Visit every per-segment and per-fibre array of a set, and every
        //  value of the state derived from the set, in the one order of
        //  the state files (per kind: vectors, labels, scalars), of the
        //  migration records (per segment, then per fibre) and of the VTK
        //  arrays: v(&fiberSet::array_, info) or v(derived, info). The
        //  loops of copy, reorder, truncation, migration, memory planning
        //  and output go over this list; a new state field is one line
        //  here (and its array above)
        template<class Visitor>
        static void forEachField(Visitor& v)
        {
            using namespace fiberSetField;
            typedef fiberSet S;
            const level seg = level::segment, fib = level::fibre;
            const when all = when::always, frames = when::frames;
            const when th0 = when::theta0, sel = when::selected;
            const when disp = when::dispersion;
            const fill o = fill::zero;
            const unsigned W = written, R = restart, P = packed, A = placed;
            //  array           name                 per  allocated  fill  flags
            v(&S::r_,         info{"centre",       seg, all,    o, W|R|P|A});
            v(&S::z_,         info{"axis",         seg, all,    o, W|R|P|A});
            v(&S::v_,         info{"U",            seg, all,    o, W|R|P|A});
            v(&S::w_,         info{"omega",        seg, all,    o, W|R|P|A});
            v(derived::d,     info{"d",            seg, all,    o, W});
            v(derived::l,     info{"l",            seg, all,    o, W});
            v(&S::Re_,        info{"Re",           seg, all,    o, W|P});
            v(&S::Xend_,      info{"jointForce",   seg, all,    o, W|P});
            v(&S::y_,         info{"y",            seg, frames, o, W|R|P|A});
            v(&S::Ymom_,      info{"jointMoment",  seg, frames, o, W|P});
            v(&S::theta0_,    info{"theta0",       seg, th0,    o, W|R|P|A});
            v(&S::anchor_,
                info{"anchorForce", level::fibreStart, when::pinned, o, W|P});
            v(&S::fluidForce_,  info{"fluidForce",  seg, sel, o, W|P});
            v(&S::fluidTorque_, info{"fluidTorque", seg, sel, o, W|P});
            v(derived::setId, info{"setId",        fib, all,    o, W|R});
            v(&S::fiberIds_,  info{"fiberId",      fib, all,    o, W|R|P|A});
            v(derived::segmentId, info{"segmentId", seg, all,   o, W|R});
            v(&S::status_,    info{"status",       fib, all,    o, W|R|P|A});
            v(&S::contactForce_, info{"contactForce", seg, sel, o, W|P});
            v(&S::contacts_,  info{"contacts",     seg, sel,    o, W|P});
            v(&S::contactsSelf_, info{"contactsSelf", seg, sel, o, W|P});
            v(&S::contactFibers_, info{"contactFibers", fib, sel, o, W|P});
            v(&S::eddyU_,     info{"eddyVelocity", fib, disp,   o, W|R|P});
            v(&S::eddyLife_,  info{"eddyLife",     fib, disp,   o, W|R|P});
            v(&S::eddyN_,     info{"eddyNumber",   fib, disp,   o, W|R|P});
            v(&S::procs_,     info{"", seg, when::parallel, fill::myProc, P});
            v(&S::cells_,     info{"", seg, all, fill::minusOne, P});
            v(&S::hints_,     info{"", seg, all, o, 0});
        }

        //- Whether this set has the array (its allocation rule)
        bool allocated(const fiberSetField::info& x) const;

        //- The names of the optional outputs (output.fields): the fields
        //  of the registry allocated when selected
        static wordList outputFieldNames();


    // Static Data

        //- Above this fraction of the machine's available memory the
        //  planned fibres are warned about (above all of it refused)
        static constexpr double warnMemoryFraction = 0.5;

        //- Items (fibres) between two looks at the stop flag in the long
        //  loops of placement, injection and stepping (fiberStop.H)
        static const label stopPollInterval = 4096;


    // Constructors

        //- Construct from the set dictionary; creates the initial fibres
        //  unless `restart` (the state is then read by the cloud), those
        //  `keep` selects if given (a parallel start: placed a chunk of
        //  65536 fibres at a time, so that no processor holds them all).
        //  bytesBefore: the memory planned for the sets before it
        //  (checkMemory); placed: the capsules of the sets placed before,
        //  which placement box with overlap none keeps apart from, and to
        //  which this set's placement appends its own (null: none)
        fiberSet
        (
            const word& name,
            const label index,
            const dictionary& dict,
            const Time& runTime,
            const scalar rhoFluid,
            const scalar nu,
            const vector& g,
            const bool restart,
            const startFilter& keep = startFilter(),
            const scalar bytesBefore = 0,
            const wordList& outputs = wordList(),
            placedCapsules* placed = nullptr
        );

        //- No copy construct
        fiberSet(const fiberSet&) = delete;


    // Member Functions

        // Access

            const word& name() const { return name_; }
            label index() const { return index_; }
            label nSegments() const { return N_; }
            label nFibers() const { return fiberIds_.size(); }
            label nRemoved() const { return nRemoved_; }
            label nEscaped() const { return nEscaped_; }
            label nextId() const { return nextId_; }
            const foamfiber::ModelOptions& options() const { return options_; }
            const std::vector<foamfiber::SegmentConstants>& constants() const
            {
                return constants_;
            }
            const std::vector<foamfiber::FiberParams>& params() const
            {
                return params_;
            }

            //- Whether a selected term needs Omega or E of the flow
            bool needsGradient() const;

            //- Continuous injection of the set
            const injectionSpec& injection() const { return injection_; }

            //- With injection: the shape about its centre of mass (centres,
            //  axes) and its bounding radius
            const std::vector<foamfiber::Vec3>& shapeCentres() const
            {
                return shapeQ_;
            }
            const std::vector<foamfiber::Vec3>& shapeAxes() const
            {
                return shapeZ_;
            }
            scalar shapeRadius() const { return shapeRadius_; }

            //- Largest fibre time step at which explicit elastic moments
            //  are stable, 2/omega_max of the highest joint mode (fiberSet.C,
            //  docs/model.md 9.9; a lower bound for non-uniform segments);
            //  -1 unless elasticJoints { moments explicit; }
            scalar explicitStableDeltaT() const;

            //- Memory of one segment and of one fibre of this set in the
            //  cloud [bytes]: the set's state arrays, the cloud's work
            //  arrays of a step and the fields of a write (fiberSet.C)
            scalar bytesPerSegment() const;
            scalar bytesPerFiber() const;

            //- Memory planned for this set's fibres (placed and injected
            //  over the run) [bytes]
            scalar plannedBytes() const { return plannedBytes_; }

            //- The machine's available memory [bytes] (MemAvailable of
            //  /proc/meminfo; FOAMFIBER_MEM_AVAILABLE overrides it, for
            //  tests); -1 when unknown
            static scalar availableMemory();

            //- Smallest translational response time m/(3 pi eta l max(X^A,Y^A))
            //  over the segments [s]; -1 without viscous drag
            scalar minResponseTime() const;

            // State arrays (segment f*N + i)
            std::vector<foamfiber::Vec3>& r() { return r_; }
            std::vector<foamfiber::Vec3>& z() { return z_; }
            std::vector<foamfiber::Vec3>& v() { return v_; }
            std::vector<foamfiber::Vec3>& w() { return w_; }
            const std::vector<foamfiber::Vec3>& r() const { return r_; }
            const std::vector<foamfiber::Vec3>& z() const { return z_; }
            const std::vector<foamfiber::Vec3>& v() const { return v_; }
            const std::vector<foamfiber::Vec3>& w() const { return w_; }
            labelList& cells() { return cells_; }
            const labelList& cells() const { return cells_; }
            labelList& procs() { return procs_; }
            const labelList& procs() const { return procs_; }
            std::vector<segmentLocation>& hints() { return hints_; }
            std::vector<double>& Re() { return Re_; }
            const std::vector<double>& Re() const { return Re_; }
            std::vector<foamfiber::Vec3>& Xend() { return Xend_; }
            const std::vector<foamfiber::Vec3>& Xend() const { return Xend_; }
            const labelList& fiberIds() const { return fiberIds_; }

            //- The entry dispersion, and the per-fibre eddy state (empty
            //  unless dispersion stochastic)
            const fiberDispersionSettings& dispersion() const
            {
                return dispersion_;
            }
            std::vector<foamfiber::Vec3>& eddyU() { return eddyU_; }
            std::vector<double>& eddyLife() { return eddyLife_; }
            DynamicList<label>& eddyN() { return eddyN_; }
            labelList& status() { return status_; }
            const labelList& status() const { return status_; }

            //- External force per segment, or nullptr
            const foamfiber::Vec3* externalForce() const
            {
                return Fext_.empty() ? nullptr : Fext_.data();
            }

            //- External torque per segment, or nullptr
            const foamfiber::Vec3* externalTorque() const
            {
                return Text_.empty() ? nullptr : Text_.data();
            }

            //- Select the terms externalForce and externalTorque in the
            //  step, so that the cloud can hand each fibre its own loads
            //  (the contacts of docs/model.md section 12: the set's own
            //  externalForce/externalTorque, if any, are added to them by
            //  the cloud); the stepper is made anew with the options
            void selectExternalLoads();

            //- Whether the fibres carry frames y (elasticJoints selected)
            bool hasFrames() const { return options_.elastic.active; }

            //- Whether theta0 is per fibre (equilibrium initial)
            bool initialEquilibrium() const
            {
                return hasFrames()
                    && equilibrium_ == equilibriumType::initial;
            }

            //- Whether the start point is pinned (anchorForce output)
            bool pinned() const
            {
                return options_.startEnd == foamfiber::StartEnd::pinned;
            }

            //- Joint stiffness of joints 1..N-1, or nullptr
            const foamfiber::JointConstants* jointConstants() const
            {
                return joints_.empty() ? nullptr : joints_.data();
            }

            //- Equilibrium rotations of the joints 1..N-1 of fibre f (N-1
            //  vectors), or nullptr for straight
            const foamfiber::Vec3* theta0(const label f) const
            {
                return
                    !theta0_.empty() ? &theta0_[f*N_ + 1]
                  : !theta0Set_.empty() ? theta0Set_.data()
                  : nullptr;
            }

            //- Frames (segment f*N + i; empty without frames)
            std::vector<foamfiber::Vec3>& y() { return y_; }
            const std::vector<foamfiber::Vec3>& y() const { return y_; }

            //- equilibrium initial: theta0_j at f*N + j (else empty)
            const std::vector<foamfiber::Vec3>& theta0() const
            {
                return theta0_;
            }

            //- Joint moment Y_j at segment j (empty without frames)
            std::vector<foamfiber::Vec3>& jointMoment() { return Ymom_; }
            const std::vector<foamfiber::Vec3>& jointMoment() const
            {
                return Ymom_;
            }

            //- Hydrodynamic force and torque on each segment from the
            //  fluid in the last step (empty unless selected in
            //  output.fields)
            std::vector<foamfiber::Vec3>& fluidForce() { return fluidForce_; }
            const std::vector<foamfiber::Vec3>& fluidForce() const
            {
                return fluidForce_;
            }
            std::vector<foamfiber::Vec3>& fluidTorque() { return fluidTorque_; }
            const std::vector<foamfiber::Vec3>& fluidTorque() const
            {
                return fluidTorque_;
            }

            //- The contact outputs (empty unless selected in output.fields;
            //  model.md 12.5): per segment the contacts with other fibres
            //  and with its own, the contact force; per fibre the other
            //  fibres touched
            DynamicList<label>& contacts() { return contacts_; }
            DynamicList<label>& contactsSelf() { return contactsSelf_; }
            std::vector<foamfiber::Vec3>& contactForce()
            {
                return contactForce_;
            }
            DynamicList<label>& contactFibers() { return contactFibers_; }

            //- The optional outputs selected (output.fields)
            const wordList& outputs() const { return outputs_; }

            //- Reaction X_0 per fibre (empty unless pinned)
            std::vector<foamfiber::Vec3>& anchorForce() { return anchor_; }
            const std::vector<foamfiber::Vec3>& anchorForce() const
            {
                return anchor_;
            }

            foamfiber::FiberStepper& stepper() { return stepper_(); }


        // Edit

            //- Remove fibre f (escaped: through a non-wall patch)
            void removeFiber(const label f, const bool escaped);

            //- Put the fibres in the order `order` (fibre k is the fibre
            //  order[k] before): every per-segment and per-fibre array
            //  moves with its fibre, fibre ids stay with their fibres (the
            //  memory order of the cloud, fiberCloud::sortFibers). The
            //  fibres not in `order` are dropped (a parallel start keeps
            //  the fibres this processor owns)
            void reorder(const labelUList& order);

            //- Remove the fibres `fibres` (each once, any order) moving the
            //  last fibres into their places: O(N) per fibre removed, not a
            //  copy of the set (fibres that migrate; the order of the
            //  others changes, which changes no result: fiberCloud sorts
            //  them by id before a write)
            void removeFibersUnordered(const labelUList& fibres);

            //- The record of fibre f for migration to another processor
            //  (docs/parallel.md section 2.4): labels (id, status, then
            //  processor and cell of every segment), scalars (r, z, v, w,
            //  Re, jointForce of every segment; y and jointMoment with
            //  frames; theta0 with equilibrium initial; the anchor force
            //  when pinned)
            void packFiber(const label f, labelList& L, scalarList& S) const;

            //- Append a fibre from its record (packFiber); its tetrahedra
            //  and weights are not computed (face -1)
            void appendPacked(const labelUList& L, const scalarUList& S);

            //- Append an injected fibre (centres, axes; frames parallel
            //  transported) with the given id (the cloud numbers injected
            //  fibres alike on every processor, then advanceNextId)
            void appendInjected
            (
                const std::vector<foamfiber::Vec3>& r,
                const std::vector<foamfiber::Vec3>& z,
                const label id
            );

            //- The next n ids are taken (injected fibres)
            void advanceNextId(const label n) { nextId_ += n; }

            //- Replace the state by one read at restart. With frames, y
            //  as read or, if empty, parallel-transported frames (9.1);
            //  with equilibrium initial, theta0 as read (f*N + j; must
            //  not be empty then)
            void setState
            (
                const labelList& fiberIds,
                const labelList& status,
                std::vector<foamfiber::Vec3>&& r,
                std::vector<foamfiber::Vec3>&& z,
                std::vector<foamfiber::Vec3>&& v,
                std::vector<foamfiber::Vec3>&& w,
                std::vector<foamfiber::Vec3>&& y,
                std::vector<foamfiber::Vec3>&& theta0,
                const label nRemoved,
                const label nEscaped,
                const label nextId
            );

            //- Set the initial velocities to the fluid's (initialVelocity
            //  fluid); flow sampled at the current centres
            bool initialVelocityFluid() const { return initialVelocityFluid_; }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
