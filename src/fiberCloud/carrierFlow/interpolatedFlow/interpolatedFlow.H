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
    selected term needs it. With cellPoint for both (the default), the point
    values of U and grad U are interpolated once per flow step, and each
    centre's tetrahedron and barycentric weights (those of OpenFOAM's
    cellPointWeight) are computed once per fibre step where the centre is
    located (meshLocator): sampling is one weighted sum of four values of U
    and of grad U. With cell for both, the cell values are read directly.
    fastCellPoint false (or any other scheme): OpenFOAM's interpolation
    classes, the independent reference of the fast paths.

    With `frozen true` the solver does not solve the flow: U stays as read
    from the start time (as icoUncoupledKinematicParcelFoam does for
    parcels, thesis 3.1).

Usage
    \verbatim
    flow
    {
        type        interpolated;
        frozen      false;              // optional, default false
        fastCellPoint true;             // optional, default true: cellPoint
                                        // with each centre's tetrahedron and
                                        // weights from where it is located,
                                        // cell with the cell values read
                                        // directly (false: OpenFOAM's
                                        // classes; the same values to
                                        // round-off, slower)
        interpolationSchemes
        {
            U       cellPoint;          // optional, default cellPoint; a
                                        // name of interpolation<vector>'s
                                        // selection table (checked
                                        // without a mesh)
            grad(U) cellPoint;          // optional, default as U; a name
                                        // of interpolation<tensor>'s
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
#include "pointFields.H"
#include "barycentric.H"
#include "triFace.H"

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

        //- Interpolators (any scheme)
        autoPtr<interpolation<vector>> UInterp_;
        autoPtr<interpolation<tensor>> gradUInterp_;

        //- cellPoint for U and grad(U) (fastCellPoint): point values of the
        //  fields, read with the tetrahedron and weights of each centre
        bool cellPoint_;

        //- cell for U and grad(U): the cell values read directly
        bool cell_;

        //- The mesh's locator (cellPoint): weights where not given
        const meshLocator* locator_;

        autoPtr<pointVectorField> pointU_;
        autoPtr<pointTensorField> pointGradU_;


    // Private Member Functions

        //- Check dict (keywords, switches, the scheme names against
        //  OpenFOAM's selection tables of interpolation<vector> and
        //  interpolation<tensor>) and return the scheme names
        static void readSchemes
        (
            const dictionary& dict,
            word& UScheme,
            word& gradUScheme
        );


public:

    //- Runtime type information
    TypeName("interpolated");


    // Constructors

        interpolated(const dictionary& dict, const volVectorField& U);


    // Static Functions

        //- Every rule of the dictionary that needs no mesh
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~interpolated() = default;


    // Member Functions

        virtual bool solveFlow() const
        {
            return !frozen_;
        }

        virtual void update(const bool needGradient);

        //- cellPoint (fastCellPoint) reads the weights of the locations
        virtual bool usesWeights() const
        {
            return cellPoint_;
        }

        virtual void sample
        (
            const label n,
            const foamfiber::Vec3* x,
            const label* cells,
            segmentLocation* locs,
            foamfiber::SegmentFlow* flow
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace carrierFlows
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
