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
    using foamfiber::Vec3;
    const label N = s.nSegments();
    Vec3* v = &s.v()[f*N];
    Vec3* w = &s.w()[f*N];

    if (s.options().startEnd != foamfiber::StartEnd::free)
    {
        // A fixed start end (pinned, clamped): a uniform velocity change
        // would move the fixed point, so the fibre is stopped where it was
        // (an inelastic stop, not stuck)
        for (label i = 0; i < N; ++i)
        {
            v[i] = Vec3::Zero();
            w[i] = Vec3::Zero();
        }
        return outcome::rebound;
    }

    //- v_c = sum m_i v_i/sum m_i, v_n = v_c . n (docs/model.md 11.1)
    const Vec3 n(nf.x(), nf.y(), nf.z());
    Vec3 vc = Vec3::Zero();
    scalar mTot = 0;
    for (label i = 0; i < N; ++i)
    {
        vc += s.constants()[i].m*v[i];
        mTot += s.constants()[i].m;
    }
    const scalar vn = vc.dot(n)/mTot;
    if (!(vn > 0))
    {
        return outcome::rebound;    // moving away already: unchanged
    }

    //- dv = -(1 + e) v_n n - min(mu (1 + e) v_n, |v_t|) v_t/|v_t|,
    //  v_t = v_c - v_n n (11.1); e = 1, mu = 0: v -= 2 v_n n exactly
    for (label i = 0; i < N; ++i)
    {
        v[i] -= ((1 + e_)*vn)*n;
    }
    if (mu_ > 0)
    {
        const Vec3 vt = vc/mTot - vn*n;
        const scalar vtMag = vt.norm();
        if (vtMag > 0)
        {
            const Vec3 dvt = (min(mu_*(1 + e_)*vn, vtMag)/vtMag)*vt;
            for (label i = 0; i < N; ++i)
            {
                v[i] -= dvt;
            }
        }
    }
    return outcome::rebound;
}


Foam::string Foam::fiberPatchModels::reboundInteraction::description() const
{
    OStringStream os;
    os << "rebound (e " << e_ << ", mu " << mu_ << ")";
    return os.str();
}


// ************************************************************************* //
