/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "removeInteraction.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(removeInteraction, 0);
    addToRunTimeSelectionTable(fiberPatchModel, removeInteraction, dictionary);
    addToMemberFunctionSelectionTable(fiberPatchModel, removeInteraction, check, dictionary);
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::removeInteraction::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type"}));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::removeInteraction::removeInteraction(const dictionary& dict)
:
    fiberPatchModel(dict)
{
    check(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberPatchModel::outcome Foam::fiberPatchModels::removeInteraction::interact
(
    fiberSet&,
    const label,
    const vector&
) const
{
    return outcome::removed;
}


// ************************************************************************* //
