/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberPatchModel.H"
#include "fiberSet.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(fiberPatchModel, 0);
    defineRunTimeSelectionTable(fiberPatchModel, dictionary);
    defineMemberFunctionSelectionTable(fiberPatchModel, check, dictionary);
}

const Foam::Enum<Foam::fiberPatchModel::outcome>
Foam::fiberPatchModel::outcomeNames
({
    { outcome::escaped, "escaped" },
    { outcome::removed, "removed" },
    { outcome::stuck, "stuck" },
    { outcome::rebound, "rebound" },
});


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModel::fiberPatchModel(const dictionary& dict)
:
    dict_(dict)
{}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModel::check(const dictionary& dict)
{
    const word modelType(dict.get<word>("type"));

    auto iter = checkdictionaryMemberFunctionTablePtr_->cfind(modelType);

    if (!iter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "patch interaction (entry 'type' of a patchInteraction entry)",
            modelType,
            *checkdictionaryMemberFunctionTablePtr_
        ) << exit(FatalIOError);
    }

    (*iter())(dict);
}


// * * * * * * * * * * * * * * * * * Selectors * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::fiberPatchModel> Foam::fiberPatchModel::New
(
    const dictionary& dict
)
{
    // Each type's constructor checks its own dictionary first
    const word modelType(dict.get<word>("type"));
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);
    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "patch interaction (entry 'type' of a patchInteraction entry)",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }
    return autoPtr<fiberPatchModel>(cstrIter()(dict));
}


Foam::autoPtr<Foam::fiberPatchModel> Foam::fiberPatchModel::New
(
    const word& type
)
{
    dictionary dict(type);
    dict.add("type", type);
    return New(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::string Foam::fiberPatchModel::description() const
{
    return dict_.get<word>("type");
}


// * * * * * * * * * * * * * Protected Member Functions  * * * * * * * * * * //

Foam::fiberPatchModel::outcome Foam::fiberPatchModel::reflect
(
    fiberSet& s,
    const label f,
    const vector& nf,
    const scalar e,
    const scalar mu
)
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
        v[i] -= ((1 + e)*vn)*n;
    }
    if (mu > 0)
    {
        const Vec3 vt = vc/mTot - vn*n;
        const scalar vtMag = vt.norm();
        if (vtMag > 0)
        {
            const Vec3 dvt = (min(mu*(1 + e)*vn, vtMag)/vtMag)*vt;
            for (label i = 0; i < N; ++i)
            {
                v[i] -= dvt;
            }
        }
    }
    return outcome::rebound;
}


// ************************************************************************* //
