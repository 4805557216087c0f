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
    using foamfiber::Vec3;
    const label N = s.nSegments();
    Vec3* v = &s.v()[f*N];
    Vec3* w = &s.w()[f*N];
    if (s.options().startEnd != foamfiber::StartEnd::free)
    {
        for (label i = 0; i < N; ++i)
        {
            v[i] = Vec3::Zero();
            w[i] = Vec3::Zero();
        }
        return outcome::rebound;
    }
    //- v_n = (sum m_i v_i/sum m_i) . n; where v_n > 0 (towards the wall)
    //  every segment loses v_n n (docs/model.md 11.2)
    const Vec3 n(nf.x(), nf.y(), nf.z());
    Vec3 vc = Vec3::Zero();
    scalar mTot = 0;
    for (label i = 0; i < N; ++i)
    {
        vc += s.constants()[i].m*v[i];
        mTot += s.constants()[i].m;
    }
    const scalar vn = vc.dot(n)/mTot;
    if (vn > 0)
    {
        for (label i = 0; i < N; ++i)
        {
            v[i] -= vn*n;
        }
    }
    return outcome::rebound;
}


// ************************************************************************* //
