/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberPatchInteraction.H"
#include "wallPolyPatch.H"
#include "dictionaryChecks.H"
#include "Pstream.H"
#include "OSspecific.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- The patchInteraction dictionary of a cloud dictionary, or null
const Foam::dictionary* patchDict(const Foam::dictionary& cloudDict)
{
    const Foam::entry* e =
        cloudDict.findEntry("patchInteraction", Foam::keyType::LITERAL);
    if (e && !e->isDict())
    {
        FatalIOErrorInFunction(cloudDict)
            << "Entry 'patchInteraction' must be a dictionary of patch"
            << " names or regular expressions, each with a type: "
            << "patchInteraction { outlet { type escape; } } (valid types: "
            << Foam::fiberPatchModel::
                dictionaryConstructorTablePtr_->sortedToc()
            << ")" << Foam::nl << Foam::exit(Foam::FatalIOError);
    }
    return e ? &e->dict() : nullptr;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchInteraction::check(const dictionary& cloudDict)
{
    const dictionary* pd = patchDict(cloudDict);
    if (!pd)
    {
        return;
    }
    for (const entry& e : *pd)
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(*pd)
                << "Entry 'patchInteraction." << e.keyword()
                << "' must be a dictionary with a type, e.g. "
                << e.keyword() << " { type rebound; e 0.5; mu 0.3; }"
                << " (valid types: "
                << fiberPatchModel::dictionaryConstructorTablePtr_->sortedToc()
                << ")" << nl << exit(FatalIOError);
        }
        fiberPatchModel::check(e.dict());
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchInteraction::fiberPatchInteraction
(
    const polyBoundaryMesh& patches,
    const dictionary& cloudDict,
    const fiberCloudSettings::wallInteraction wallDefault,
    const label nSets
)
:
    patches_(patches),
    nPatch_(patches.nNonProcessor()),
    selected_(false),
    models_(nPatch_ + 1),
    counts_(nSets, List<counts>(nPatch_ + 1, counts(Zero)))
{
    // The entries' types and coefficients: checked by fiberCloudSettings
    // (check) before the cloud is built, and by each model's constructor
    const dictionary* pd = patchDict(cloudDict);
    selected_ = pd != nullptr;

    // Every entry names at least one patch (of the case, not a processor's)
    if (pd)
    {
        for (const entry& e : *pd)
        {
            bool found = false;
            for (label patchi = 0; patchi < nPatch_; ++patchi)
            {
                if (e.keyword().match(patches[patchi].name()))
                {
                    found = true;
                    break;
                }
            }
            if (!found)
            {
                wordList names(nPatch_);
                for (label patchi = 0; patchi < nPatch_; ++patchi)
                {
                    names[patchi] = patches[patchi].name();
                }
                FatalIOErrorInFunction(*pd)
                    << "Entry 'patchInteraction." << e.keyword()
                    << "' matches no patch of the mesh (patches: "
                    << names << ")" << nl << exit(FatalIOError);
            }
        }
    }

    const word wallType
    (
        fiberCloudSettings::wallInteractionNames[wallDefault]
    );
    // Processor patches (from nPatch_ on) are inside the domain: never an
    // exit; the last slot is a centre lost without a face
    for (label patchi = 0; patchi < nPatch_; ++patchi)
    {
        const polyPatch& pp = patches[patchi];
        const dictionary* d =
            pd ? pd->findDict(pp.name(), keyType::REGEX) : nullptr;
        if (d)
        {
            models_.set(patchi, fiberPatchModel::New(*d));
        }
        else
        {
            models_.set
            (
                patchi,
                fiberPatchModel::New(isA<wallPolyPatch>(pp) ? wallType : "escape")
            );
        }
    }
    models_.set(nPatch_, fiberPatchModel::New(word("escape")));
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::List<Foam::List<Foam::fiberPatchInteraction::counts>>
Foam::fiberPatchInteraction::summed(const List<List<counts>>& local)
{
    List<List<counts>> c(local);
    if (Pstream::parRun())
    {
        // One exchange for every set and patch: flattened, summed, back
        const label K = fiberPatchModel::nOutcomes;
        labelList flat;
        for (const List<counts>& set : c)
        {
            for (const counts& p : set)
            {
                for (label k = 0; k < K; ++k)
                {
                    flat.append(p[k]);
                }
            }
        }
        Pstream::listCombineGather(flat, plusEqOp<label>());
        Pstream::listCombineScatter(flat);
        label i = 0;
        for (List<counts>& set : c)
        {
            for (counts& p : set)
            {
                for (label k = 0; k < K; ++k)
                {
                    p[k] = flat[i++];
                }
            }
        }
    }
    return c;
}


Foam::List<Foam::List<Foam::fiberPatchInteraction::counts>>
Foam::fiberPatchInteraction::globalCounts() const
{
    return summed(counts_);
}


Foam::List<Foam::fiberPatchInteraction::counts>
Foam::fiberPatchInteraction::globalCounts(const label seti) const
{
    return summed(List<List<counts>>(1, counts_[seti]))[0];
}


Foam::word Foam::fiberPatchInteraction::slotName(const label patchi) const
{
    return patchi < nPatch_ ? patches_[patchi].name() : word("none");
}


Foam::string Foam::fiberPatchInteraction::summary
(
    const List<counts>& c
) const
{
    OStringStream os;
    bool first = true;
    forAll(c, patchi)
    {
        bool any = false;
        for (label k = 0; k < fiberPatchModel::nOutcomes; ++k)
        {
            if (c[patchi][k] == 0)
            {
                continue;
            }
            os  << (any ? ", " : (first ? "" : "; "));
            if (!any)
            {
                os  << slotName(patchi) << ' ';
            }
            os  << fiberPatchModel::outcomeNames
                   [static_cast<fiberPatchModel::outcome>(k)]
                << ' ' << c[patchi][k];
            any = true;
            first = false;
        }
    }
    return os.str();
}


void Foam::fiberPatchInteraction::writeState
(
    const label seti,
    dictionary& sd
) const
{
    if (!selected_)
    {
        return;
    }
    const List<counts> c(globalCounts(seti));
    dictionary pd;
    forAll(c, patchi)
    {
        if (patchi == nPatch_ && c[patchi] == counts(Zero))
        {
            continue;
        }
        dictionary one;
        for (label k = 0; k < fiberPatchModel::nOutcomes; ++k)
        {
            one.add
            (
                fiberPatchModel::outcomeNames
                [
                    static_cast<fiberPatchModel::outcome>(k)
                ],
                c[patchi][k]
            );
        }
        pd.add(slotName(patchi), one);
    }
    sd.add("patches", pd);
}


void Foam::fiberPatchInteraction::readState
(
    const label seti,
    const dictionary& sd,
    const word& setName
)
{
    counts_[seti] = counts(Zero);
    const dictionary* pd = sd.findDict("patches", keyType::LITERAL);
    if (!pd)
    {
        const label n =
            sd.getOrDefault<label>("nRemoved", 0)
          + sd.getOrDefault<label>("nEscaped", 0);
        if (selected_ && n > 0)
        {
            fiberInput::warning
            (
                sd,
                "Set " + setName + ": the state has no counts per patch (it"
                " was written without patchInteraction): the counts per"
                " patch start at zero at this restart, so they do not sum to"
                " the set's nRemoved and nEscaped"
            );
        }
        return;
    }
    if (!Pstream::master())
    {
        return;     // the master carries the counts read
    }
    const label none = nPatch_;
    for (const entry& e : *pd)
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(*pd)
                << "Entry 'patches." << e.keyword() << "' of set " << setName
                << " must be a dictionary of counts ("
                << fiberPatchModel::outcomeNames.names() << ")" << nl
                << exit(FatalIOError);
        }
        label patchi = patches_.findPatchID(e.keyword());
        if (patchi < 0 || patchi >= nPatch_)
        {
            patchi = none;  // not a patch of this mesh: kept in the sums
        }
        for (label k = 0; k < fiberPatchModel::nOutcomes; ++k)
        {
            const word key
            (
                fiberPatchModel::outcomeNames
                [
                    static_cast<fiberPatchModel::outcome>(k)
                ]
            );
            const label n = e.dict().getOrDefault<label>(key, 0);
            if (n < 0)
            {
                FatalIOErrorInEntry(e.dict(), key)
                    << "Entry 'patches." << e.keyword() << '.' << key
                    << "' of set " << setName << " = " << n
                    << ": a count must be >= 0" << nl << exit(FatalIOError);
            }
            counts_[seti][patchi][k] += n;
        }
    }
}


void Foam::fiberPatchInteraction::writeSeries
(
    const fileName& dir,
    const word& timeName,
    const wordList& setNames,
    const List<List<counts>>& all
)
{
    if (!Pstream::master())
    {
        return;
    }
    if (!file_.valid())
    {
        mkDir(dir);
        file_.reset(new OFstream(dir/"patchInteraction.dat"));
        OFstream& os = file_();
        os  << "# Fibre-patch interactions per set and patch, cumulative"
            << " (docs/model.md section 11)" << nl
            << "# Time\tset\tpatch";
        for (label k = 0; k < fiberPatchModel::nOutcomes; ++k)
        {
            os  << '\t' << fiberPatchModel::outcomeNames
                [
                    static_cast<fiberPatchModel::outcome>(k)
                ];
        }
        os  << nl;
    }
    OFstream& os = file_();
    forAll(setNames, seti)
    {
        forAll(all[seti], patchi)
        {
            if (patchi == nPatch_ && all[seti][patchi] == counts(Zero))
            {
                continue;
            }
            os  << timeName << '\t' << setNames[seti] << '\t' << slotName(patchi);
            for (label k = 0; k < fiberPatchModel::nOutcomes; ++k)
            {
                os  << '\t' << all[seti][patchi][k];
            }
            os  << nl;
        }
    }
    os.flush();
}


void Foam::fiberPatchInteraction::report(Ostream& os) const
{
    os  << "    Patch interaction"
        << (selected_ ? " (patchInteraction)" : " (wallInteraction)") << ":";
    for (label patchi = 0; patchi < nPatch_; ++patchi)
    {
        os  << ' ' << patches_[patchi].name() << ' '
            << models_[patchi].description().c_str() << ';';
    }
    os  << nl;
}


// ************************************************************************* //
