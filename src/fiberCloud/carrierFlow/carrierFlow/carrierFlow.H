/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::carrierFlow

Description
    Run-time selectable source of the flow seen by the fibres at their
    segment centres: fluid velocity u, fluid angular velocity
    Omega = 1/2 curl u and strain rate E = symm(grad u) (thesis 2.5-2.6,
    docs/model.md section 2).

    Selected in constant/fiberCloudProperties by
    \verbatim
    flow
    {
        type    interpolated;   // or linear
        ...
    }
    \endverbatim

    The gradient is asked for only when a selected term needs it (strain
    torque, or the fluid rotation of a rotational drag).

    Every type has a static check(dict) holding every rule of its
    dictionary that needs no mesh (keywords, values, scheme names), in a
    member-function selection table: carrierFlow::check(dict) runs it
    without a mesh (fiberCloudSettings, checkFiberCloud), and each type's
    constructor calls its own check first.

SourceFiles
    carrierFlow.C

\*---------------------------------------------------------------------------*/

#ifndef carrierFlow_H
#define carrierFlow_H

#include "volFields.H"
#include "runTimeSelectionTables.H"
#include "memberFunctionSelectionTables.H"
#include "autoPtr.H"
#include "fiberTypes.hpp"
#include "meshLocator.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class carrierFlow Declaration
\*---------------------------------------------------------------------------*/

class carrierFlow
{
protected:

    // Protected Data

        //- The flow dictionary
        const dictionary dict_;

        //- The velocity field of the solver (may be unused)
        const volVectorField& U_;


public:

    //- Runtime type information
    TypeName("carrierFlow");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            carrierFlow,
            dictionary,
            (
                const dictionary& dict,
                const volVectorField& U
            ),
            (dict, U)
        );

        //- The static check(dict) of every type, by type name
        declareMemberFunctionSelectionTable
        (
            void,
            carrierFlow,
            check,
            dictionary,
            (const dictionary& dict),
            (dict)
        );


    // Constructors

        //- Construct from the flow dictionary and the velocity field
        carrierFlow(const dictionary& dict, const volVectorField& U);

        //- No copy construct
        carrierFlow(const carrierFlow&) = delete;


    // Static Functions

        //- Check the flow dictionary without a mesh: dict.type (FatalIOError
        //  listing the valid types), then that type's check(dict)
        static void check(const dictionary& dict);


    // Selectors

        //- Select by dict.type (FatalIOError listing the valid types)
        static autoPtr<carrierFlow> New
        (
            const dictionary& dict,
            const volVectorField& U
        );


    //- Destructor
    virtual ~carrierFlow() = default;


    // Member Functions

        //- Whether the solver must solve the flow equations
        virtual bool solveFlow() const = 0;

        //- Prepare for sampling after the flow has changed (once per flow
        //  step): needGradient says whether Omega and E are needed
        virtual void update(const bool needGradient) = 0;

        //- The flow's largest speed over the domain [m/s] at the last
        //  update() (global): here the largest |U| of the solver's field
        //  (cells and boundary faces), which the interpolated flow samples;
        //  the fibre cloud's bound on a physical fibre speed
        //  (fiberCloud::stepSet)
        virtual scalar maxSpeed() const;

        //- Whether sample() reads the tetrahedra and barycentric weights
        //  of the locations (cellPoint): then the cloud computes them
        //  where it locates the centres (meshLocator::weights)
        virtual bool usesWeights() const
        {
            return false;
        }

        //- Flow at n segment centres x[0..n-1] lying in cells[0..n-1]
        //  (cells may be -1 for a flow that needs no mesh). Omega and E
        //  are filled only when needGradient was true in update().
        //  locs[0..n-1]: per centre, its tetrahedron and weights when
        //  usesWeights() (computed here where locs[i].face < 0)
        virtual void sample
        (
            const label n,
            const foamfiber::Vec3* x,
            const label* cells,
            segmentLocation* locs,
            foamfiber::SegmentFlow* flow
        ) const = 0;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
