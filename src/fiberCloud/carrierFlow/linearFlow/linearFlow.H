/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::carrierFlows::linear

Description
    An imposed linear flow u(x) = U0 + G x evaluated exactly at the segment
    centres (thesis 3.1): no interpolation and no flow solve. G is the
    velocity gradient G_ab = du_a/dx_b, given row by row, so that
    u = (y, 0, 0) is G = (0 1 0 0 0 0 0 0 0).
        E     = (G + G^T)/2
        Omega = (G32 - G23, G13 - G31, G21 - G12)/2
    (docs/model.md section 2).

Usage
    \verbatim
    flow
    {
        type    linear;
        U0      (0 0 0);                    // optional, default 0 [m/s]
        G       (0 100 0  0 0 0  0 0 0);    // [1/s], row-major
    }
    \endverbatim

SourceFiles
    linearFlow.C

\*---------------------------------------------------------------------------*/

#ifndef carrierFlows_linearFlow_H
#define carrierFlows_linearFlow_H

#include "carrierFlow.H"
#include "linearFlow.hpp"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace carrierFlows
{

/*---------------------------------------------------------------------------*\
                          Class linear Declaration
\*---------------------------------------------------------------------------*/

class linear
:
    public carrierFlow
{
    // Private Data

        //- The flow
        foamfiber::LinearFlow flow_;

        //- The largest |U0 + G x| over the mesh (at a corner of its
        //  bounding box: |u| is convex in x)
        scalar maxSpeed_;


public:

    //- Runtime type information
    TypeName("linear");


    // Constructors

        linear(const dictionary& dict, const volVectorField& U);


    // Static Functions

        //- Every rule of the dictionary (none needs a mesh)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~linear() = default;


    // Member Functions

        virtual bool solveFlow() const
        {
            return false;
        }

        virtual void update(const bool)
        {}

        virtual scalar maxSpeed() const
        {
            return maxSpeed_;
        }

        //- u = U0 + G x, Omega and E constant (always all three)
        virtual void sample
        (
            const label n,
            const foamfiber::Vec3* x,
            const label* cells,
            segmentLocation* locs,
            foamfiber::SegmentFlow* flow
        ) const
        {
            flow_.evaluate(static_cast<int>(n), x, flow);
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace carrierFlows
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
