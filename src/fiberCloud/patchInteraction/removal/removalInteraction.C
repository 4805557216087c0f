/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "removalInteraction.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(removalInteraction, 0);

    // One class, two names: the counter is the only difference
    addNamedToRunTimeSelectionTable
    (
        fiberPatchModel, removalInteraction, dictionary, escape
    );
    addNamedToRunTimeSelectionTable
    (
        fiberPatchModel, removalInteraction, dictionary, remove
    );
    addNamedToMemberFunctionSelectionTable
    (
        fiberPatchModel, removalInteraction, check, dictionary, escape
    );
    addNamedToMemberFunctionSelectionTable
    (
        fiberPatchModel, removalInteraction, check, dictionary, remove
    );
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::removalInteraction::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type"}));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::removalInteraction::removalInteraction
(
    const dictionary& dict
)
:
    fiberPatchModel((check(dict), dict)),
    outcome_
    (
        dict.get<word>("type") == "remove" ? outcome::removed : outcome::escaped
    )
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberPatchModel::outcome
Foam::fiberPatchModels::removalInteraction::interact
(
    fiberSet&,
    const label,
    const vector&
) const
{
    return outcome_;
}


// ************************************************************************* //
