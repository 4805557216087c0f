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
                                    // segment axes [deg]
        normal          (0 0 1);    // zigzag: normal of its plane
        file            "<constant>/fibres.dat";  // shape file: per fibre
                                    // N lines "rx ry rz zx zy zz"

        placement                   // not with shape file
        {
            type        box;        // box | points
            count       10;         // box: number of fibres
            min         (0.01 0.01 0.05);
            max         (0.09 0.09 0.05);
            seed        1;          // optional, default 1
            points      ((0.05 0.05 0.05));   // points: centres of mass
        }

        initialVelocity zero;       // zero | fluid (u and Omega at the
                                    // segment centres)

        forces          (viscousDrag dynamicDrag strainTorque gravity);
                                    // any of viscousDrag dynamicDrag
                                    // strainTorque gravity externalForce
        cD              1;          // dynamicDrag: cross-flow C_D
        externalForce   (0 0 0);    // [N] per segment: one or N vectors
        rotationalInertia cylinder; // cylinder | thinRod | none
        solver          direct;     // direct | tikhonov
        tikhonovAlpha   1e-8;       // tikhonov: alpha / max|A_ab|
        scheme          projected;  // projected | thesis
    }
    \endverbatim

SourceFiles
    fiberSet.C

\*---------------------------------------------------------------------------*/

#ifndef fiberSet_H
#define fiberSet_H

#include "dictionary.H"
#include "labelList.H"
#include "DynamicList.H"
#include "scalarList.H"
#include "vectorList.H"
#include "fiberStepper.hpp"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class Time;

/*---------------------------------------------------------------------------*\
                          Class fiberSet Declaration
\*---------------------------------------------------------------------------*/

class fiberSet
{
public:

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

        //- Model options of the core
        foamfiber::ModelOptions options_;

        //- The core stepper (owns its work arrays)
        autoPtr<foamfiber::FiberStepper> stepper_;

        //- Start the fibres with the fluid velocity
        bool initialVelocityFluid_;

        // State: fibre-major, size nFibers()*N (segments), nFibers() (fibres)

            std::vector<foamfiber::Vec3> r_;
            std::vector<foamfiber::Vec3> z_;
            std::vector<foamfiber::Vec3> v_;
            std::vector<foamfiber::Vec3> w_;

            //- Cell of each segment centre
            labelList cells_;

            //- Two labels per segment kept by the carrier flow to find the
            //  centre faster (its tetrahedron for cellPoint); -1: none
            labelList hints_;

            //- Per segment: Reynolds number and joint force at its end of the
            //  last step (output only)
            std::vector<double> Re_;
            std::vector<foamfiber::Vec3> Xend_;

            //- Per fibre: identifier within the set, and status
            DynamicList<label> fiberIds_;
            DynamicList<label> status_;

        //- Fibres removed at walls / escaped through other patches
        label nRemoved_;
        label nEscaped_;

        //- Next fibre identifier
        label nextId_;


    // Private Member Functions

        //- Read a per-segment scalar (one value or a list of N)
        scalarList readPerSegment(const dictionary& dict, const word& key) const;

        //- Build the options of the core from the dictionary
        void readOptions(const dictionary& dict, const vector& g);

        //- Build the initial fibres from shape and placement
        void createFibers(const dictionary& dict, const Time& runTime);

        //- Append one fibre given its centres and axes
        void appendFiber
        (
            const std::vector<foamfiber::Vec3>& r,
            const std::vector<foamfiber::Vec3>& z
        );


public:

    // Constructors

        //- Construct from the set dictionary; creates the initial fibres
        //  unless `restart` (the state is then read by the cloud)
        fiberSet
        (
            const word& name,
            const label index,
            const dictionary& dict,
            const Time& runTime,
            const scalar rhoFluid,
            const scalar nu,
            const vector& g,
            const bool restart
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
            labelList& hints() { return hints_; }
            std::vector<double>& Re() { return Re_; }
            const std::vector<double>& Re() const { return Re_; }
            std::vector<foamfiber::Vec3>& Xend() { return Xend_; }
            const std::vector<foamfiber::Vec3>& Xend() const { return Xend_; }
            const labelList& fiberIds() const { return fiberIds_; }
            labelList& status() { return status_; }
            const labelList& status() const { return status_; }

            //- External force per segment, or nullptr
            const foamfiber::Vec3* externalForce() const
            {
                return Fext_.empty() ? nullptr : Fext_.data();
            }

            foamfiber::FiberStepper& stepper() { return stepper_(); }


        // Edit

            //- Remove fibre f (escaped: through a non-wall patch)
            void removeFiber(const label f, const bool escaped);

            //- Replace the state by one read at restart
            void setState
            (
                const labelList& fiberIds,
                const labelList& status,
                std::vector<foamfiber::Vec3>&& r,
                std::vector<foamfiber::Vec3>&& z,
                std::vector<foamfiber::Vec3>&& v,
                std::vector<foamfiber::Vec3>&& w,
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
