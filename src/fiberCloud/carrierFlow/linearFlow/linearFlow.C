/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "linearFlow.H"
#include "tensor.H"
#include "boundBox.H"
#include <cmath>
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace carrierFlows
{
    defineTypeNameAndDebug(linear, 0);
    addToRunTimeSelectionTable(carrierFlow, linear, dictionary);
    addToMemberFunctionSelectionTable(carrierFlow, linear, check, dictionary);
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::carrierFlows::linear::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type", "U0", "G"}));
    const vector U0 = fiberInput::getOrDefault<vector>(dict, "U0", Zero);
    const tensor G = fiberInput::get<tensor>(dict, "G");
    for (direction k = 0; k < vector::nComponents; ++k)
    {
        if (!std::isfinite(U0[k]))
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'flow.U0' = " << U0 << ": not finite" << nl
                << exit(FatalIOError);
        }
    }
    for (direction k = 0; k < tensor::nComponents; ++k)
    {
        if (!std::isfinite(G[k]))
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'flow.G' = " << G << ": not finite" << nl
                << exit(FatalIOError);
        }
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::carrierFlows::linear::linear
(
    const dictionary& dict,
    const volVectorField& U
)
:
    carrierFlow(dict, U),
    flow_(),
    maxSpeed_(0)
{
    check(dict);

    const vector U0 = fiberInput::getOrDefault<vector>(dict, "U0", Zero);
    const tensor G = fiberInput::get<tensor>(dict, "G");

    foamfiber::Vec3 u0(U0.x(), U0.y(), U0.z());
    foamfiber::Mat3 g;
    g <<
        G.xx(), G.xy(), G.xz(),
        G.yx(), G.yy(), G.yz(),
        G.zx(), G.zy(), G.zz();
    flow_ = foamfiber::LinearFlow(u0, g);

    // |u| is convex: its maximum over the mesh's bounding box is at a corner
    const boundBox bb(U.mesh().points(), true);
    const pointField corners(bb.points());
    for (const point& c : corners)
    {
        maxSpeed_ = max
        (
            maxSpeed_,
            scalar(flow_.velocity(foamfiber::Vec3(c.x(), c.y(), c.z())).norm())
        );
    }

    Info<< "    linear flow u = U0 + G x, U0 " << U0 << ", G " << G << endl;
}


// ************************************************************************* //
