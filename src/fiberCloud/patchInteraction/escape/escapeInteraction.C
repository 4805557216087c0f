/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "escapeInteraction.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(escapeInteraction, 0);
    addToRunTimeSelectionTable(fiberPatchModel, escapeInteraction, dictionary);
    addToMemberFunctionSelectionTable(fiberPatchModel, escapeInteraction, check, dictionary);
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::escapeInteraction::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type"}));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::escapeInteraction::escapeInteraction(const dictionary& dict)
:
    fiberPatchModel(dict)
{
    check(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberPatchModel::outcome Foam::fiberPatchModels::escapeInteraction::interact
(
    fiberSet&,
    const label,
    const vector&
) const
{
    return outcome::escaped;
}


// ************************************************************************* //
