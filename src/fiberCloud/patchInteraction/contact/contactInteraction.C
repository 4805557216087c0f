/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "contactInteraction.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{
    defineTypeNameAndDebug(contactInteraction, 0);
    addToRunTimeSelectionTable(fiberPatchModel, contactInteraction, dictionary);
    addToMemberFunctionSelectionTable(fiberPatchModel, contactInteraction, check, dictionary);
}
}

const Foam::wordList Foam::fiberPatchModels::contactInteraction::lawKeywords
({
    "kn", "range", "restitution", "ktRatio", "muStatic", "muKinetic",
    "cohesion"
});


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModels::contactInteraction::check(const dictionary& dict)
{
    wordList allowed(lawKeywords);
    allowed.append("type");
    fiberInput::checkKeywords(dict, allowed);
    for (const word& key : lawKeywords)
    {
        if (dict.found(key))
        {
            fiberInput::get<scalar>(dict, key);     // a number
        }
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModels::contactInteraction::contactInteraction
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
Foam::fiberPatchModels::contactInteraction::interact
(
    fiberSet& s,
    const label f,
    const vector& nf
) const
{
    //- v_n = (sum m_i v_i/sum m_i) . n; where v_n > 0 (towards the wall)
    //  every segment loses v_n n (docs/model.md 11.2): the rebound of 11.1
    //  with e = 0 and mu = 0
    return reflect(s, f, nf, 0, 0);
}


// ************************************************************************* //
