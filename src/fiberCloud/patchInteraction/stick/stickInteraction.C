/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "stickInteraction.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(stickInteraction, 0);
    addToRunTimeSelectionTable(fiberPatchModel, stickInteraction, dictionary);
    addToMemberFunctionSelectionTable(fiberPatchModel, stickInteraction, check, dictionary);
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::stickInteraction::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type"}));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::stickInteraction::stickInteraction
(
    const dictionary& dict
)
:
    fiberPatchModel(dict)
{
    check(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberPatchModel::outcome
Foam::fiberPatchModels::stickInteraction::interact
(
    fiberSet& s,
    const label f,
    const vector&
) const
{
    //- v_i = w_i = 0, status STUCK: the fibre is not stepped again
    const label N = s.nSegments();
    for (label i = 0; i < N; ++i)
    {
        s.v()[f*N + i] = foamfiber::Vec3::Zero();
        s.w()[f*N + i] = foamfiber::Vec3::Zero();
    }
    s.status()[f] = fiberSet::STUCK;
    return outcome::stuck;
}


// ************************************************************************* //
