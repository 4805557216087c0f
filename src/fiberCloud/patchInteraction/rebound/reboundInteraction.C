/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "reboundInteraction.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(reboundInteraction, 0);
    addToRunTimeSelectionTable(fiberPatchModel, reboundInteraction, dictionary);
    addToMemberFunctionSelectionTable(fiberPatchModel, reboundInteraction, check, dictionary);
}
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::reboundInteraction::check(const dictionary& dict)
{
    fiberInput::checkKeywords(dict, wordList({"type", "e", "mu"}));
    const scalar e = fiberInput::readPositiveOrDefault(dict, "e", 1, true);
    if (e > 1)
    {
        FatalIOErrorInEntry(dict, "e")
            << "Entry 'e' = " << e << " of a patchInteraction rebound"
            << ": the coefficient of restitution must lie in [0, 1]"
            << " (1: elastic, 0: the normal velocity is stopped)" << nl
            << exit(FatalIOError);
    }
    fiberInput::readPositiveOrDefault(dict, "mu", 0, true);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::reboundInteraction::reboundInteraction
(
    const dictionary& dict
)
:
    fiberPatchModel((check(dict), dict)),
    e_(fiberInput::readPositiveOrDefault(dict, "e", 1, true)),
    mu_(fiberInput::readPositiveOrDefault(dict, "mu", 0, true))
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberPatchModel::outcome
Foam::fiberPatchModels::reboundInteraction::interact
(
    fiberSet& s,
    const label f,
    const vector& nf
) const
{
    return reflect(s, f, nf, e_, mu_);     // docs/model.md 11.1
}


Foam::string Foam::fiberPatchModels::reboundInteraction::description() const
{
    OStringStream os;
    os << "rebound (e " << e_ << ", mu " << mu_ << ")";
    return os.str();
}


// ************************************************************************* //
