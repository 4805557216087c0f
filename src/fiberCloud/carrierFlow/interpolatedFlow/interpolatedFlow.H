/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::carrierFlows::interpolated

Description
    The flow of the solver's velocity field U, interpolated at the segment
    centres with the scheme chosen the way OpenFOAM's clouds choose it
    (thesis 3.1-3.2):
        u     = interp(U)
        Omega = 1/2 curl U    from interp(grad U): ((G32-G23), (G13-G31),
                              (G21-G12))/2 with G_ab = dU_a/dx_b
        E     = symm(interp(grad U))
    grad U = fvc::grad(U) is computed once per flow step, and only when a
    selected term needs it.

    With `frozen true` the solver does not solve the flow: U stays as read
    from the start time (as icoUncoupledKinematicParcelFoam does for
    parcels, thesis 3.1).

Usage
    \verbatim
    flow
    {
        type        interpolated;
        frozen      false;              // optional, default false
        interpolationSchemes
        {
            U       cellPoint;          // optional, default cellPoint
            grad(U) cellPoint;          // optional, default as U
        }
    }
    \endverbatim

SourceFiles
    interpolatedFlow.C

\*---------------------------------------------------------------------------*/

#ifndef interpolatedFlow_H
#define interpolatedFlow_H

#include "carrierFlow.H"
#include "interpolation.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace carrierFlows
{

/*---------------------------------------------------------------------------*\
                       Class interpolated Declaration
\*---------------------------------------------------------------------------*/

class interpolated
:
    public carrierFlow
{
    // Private Data

        //- Whether the flow is frozen (not solved)
        bool frozen_;

        //- Interpolation scheme names for U and grad(U)
        word UScheme_;
        word gradUScheme_;

        //- Whether the interpolators have been built
        bool built_;

        //- grad(U), when needed
        autoPtr<volTensorField> gradUPtr_;

        //- Interpolators
        autoPtr<interpolation<vector>> UInterp_;
        autoPtr<interpolation<tensor>> gradUInterp_;


public:

    //- Runtime type information
    TypeName("interpolated");


    // Constructors

        interpolated(const dictionary& dict, const volVectorField& U);


    //- Destructor
    virtual ~interpolated() = default;


    // Member Functions

        virtual bool solveFlow() const
        {
            return !frozen_;
        }

        virtual void update(const bool needGradient);

        virtual void sample
        (
            const label n,
            const foamfiber::Vec3* x,
            const label* cells,
            foamfiber::SegmentFlow* flow
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace carrierFlows
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
