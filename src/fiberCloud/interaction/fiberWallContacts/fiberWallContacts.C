/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberWallContacts.H"
#include "fiberContacts.H"
#include "fiberSet.H"
#include "fiberPatchInteraction.H"
#include "contactInteraction.H"
#include "dictionaryChecks.H"
#include "polyPatch.H"
#include "SubField.H"

#include <stdexcept>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- The patchInteraction dictionary of a cloud dictionary, or null
const Foam::dictionary* patchDict(const Foam::dictionary& cloudDict)
{
    const Foam::entry* e =
        cloudDict.findEntry("patchInteraction", Foam::keyType::LITERAL);
    return e && e->isDict() ? &e->dict() : nullptr;
}

bool isContact(const Foam::dictionary& d)
{
    return d.lookupOrDefault<Foam::word>("type", Foam::word::null)
        == Foam::fiberPatchModels::contactInteraction::typeName;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

bool Foam::fiberWallContacts::selected(const dictionary& cloudDict)
{
    const dictionary* pd = patchDict(cloudDict);
    if (pd)
    {
        for (const entry& e : *pd)
        {
            if (e.isDict() && isContact(e.dict()))
            {
                return true;
            }
        }
    }
    return false;
}


foamfiber::ContactParameters Foam::fiberWallContacts::readLaw
(
    const dictionary& pd,
    const dictionary& cloudDict,
    const word& name
)
{
    // Each entry from the patch's dictionary, else from contacts, else the
    // default of contacts (docs/model.md 11.2, 12.3)
    const dictionary* cd = cloudDict.findDict("contacts");
    const string where("patchInteraction." + name + " (type contact)");
    auto from = [&](const word& key) -> const dictionary*
    {
        if (pd.found(key))
        {
            return &pd;
        }
        return cd && cd->found(key) ? cd : nullptr;
    };
    auto read = [&](const word& key, const scalar deflt) -> scalar
    {
        const dictionary* d = from(key);
        return d ? fiberInput::get<scalar>(*d, key) : deflt;
    };
    if (!from("kn"))
    {
        FatalIOErrorInFunction(pd)
            << "Entry 'kn' of " << where.c_str() << " is missing: the"
            << " normal stiffness [N/m] > 0 of the wall contacts is required,"
            << " in the patch's entry or in the cloud's contacts { kn ...; }"
            << nl << exit(FatalIOError);
    }
    foamfiber::ContactParameters p;
    p.kn = read("kn", 0);
    p.range = read("range", 0);
    p.restitution = read("restitution", 0.5);
    p.ktRatio = read("ktRatio", 2.0/7.0);
    p.muStatic = read("muStatic", 0.3);
    p.muKinetic = read("muKinetic", p.muStatic);
    p.cohesion = read("cohesion", 0);
    try
    {
        p.check();
    }
    catch (const std::invalid_argument& e)
    {
        // "contact <name> = <value> must be <range>": name the entry
        const std::string msg(e.what());
        const std::string::size_type a = msg.find(' ') + 1;
        const word key(msg.substr(a, msg.find(' ', a) - a));
        const dictionary& d = from(key) ? *from(key) : pd;
        FatalIOErrorInEntry(d, key)
            << "Entry '" << key << "' of " << where.c_str()
            << (&d == &pd ? "" : ", from contacts") << ": " << msg.c_str()
            << nl << exit(FatalIOError);
    }
    return p;
}


void Foam::fiberWallContacts::check(const dictionary& cloudDict)
{
    const dictionary* pd = patchDict(cloudDict);
    if (!pd)
    {
        return;
    }
    for (const entry& e : *pd)
    {
        if (e.isDict() && isContact(e.dict()))
        {
            readLaw(e.dict(), cloudDict, e.keyword());
        }
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberWallContacts::fiberWallContacts
(
    const polyBoundaryMesh& patches,
    const dictionary& cloudDict,
    const fiberPatchInteraction& pi,
    const PtrList<fiberSet>& sets
)
{
    resetStep();
    const dictionary* pd = patchDict(cloudDict);
    DynamicList<label> ids;
    for (label patchi = 0; patchi < patches.nNonProcessor(); ++patchi)
    {
        const polyPatch& pp = patches[patchi];
        if (!isA<fiberPatchModels::contactInteraction>(pi.model(patchi)) || !pd)
        {
            continue;
        }
        const dictionary* d = pd->findDict(pp.name(), keyType::REGEX);
        if (!d)
        {
            continue;
        }
        const int k = static_cast<int>(ids.size());
        ids.append(patchi);
        laws_.push_back(readLaw(*d, cloudDict, pp.name()));

        // The faces: vertices, centre and the unit normal into the domain
        // (a boundary face's area vector points out of it)
        const pointField& pts = pp.points();
        const vectorField Sf(pp.faceAreas());
        const vectorField Cf(pp.faceCentres());
        std::vector<foamfiber::Vec3> vertices;
        forAll(pp, i)
        {
            const face& f = pp[i];
            vertices.resize(f.size());
            forAll(f, j)
            {
                const point& x = pts[f[j]];
                vertices[j] = foamfiber::Vec3(x.x(), x.y(), x.z());
            }
            const vector n(-Sf[i]/mag(Sf[i]));
            faces_.append
            (
                vertices,
                foamfiber::Vec3(Cf[i].x(), Cf[i].y(), Cf[i].z()),
                foamfiber::Vec3(n.x(), n.y(), n.z()),
                k
            );
        }
    }
    patches_.transfer(ids);

    // Cells of the grid: at least the largest segment reach
    scalar reach = 0;
    for (const fiberSet& s : sets)
    {
        for (const foamfiber::SegmentConstants& c : s.constants())
        {
            reach = max(reach, c.l + c.d);
        }
    }
    scalar range = 0;
    for (const foamfiber::ContactParameters& p : laws_)
    {
        range = max(range, p.range);
    }
    grid_.build(faces_, max(reach + range, SMALL));
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberWallContacts::compute
(
    const PtrList<fiberSet>& sets,
    const scalar dt
)
{
    // Gather every set's segments (as fiberContacts)
    fiberContacts::gatherSegments
    (
        sets, offset_, r_, z_, v_, w_, l_, d_, m_, fibre_, index_
    );
    const std::size_t ns = r_.size();
    F_.resize(ns); T_.resize(ns);
    foamfiber::SegmentSet s;
    s.n = static_cast<int>(ns);
    s.r = r_.data(); s.z = z_.data(); s.l = l_.data(); s.d = d_.data();
    s.fibre = fibre_.data(); s.index = index_.data();
    foamfiber::SegmentMotion mo;
    mo.v = v_.data(); mo.w = w_.data(); mo.m = m_.data();
    last_ = foamfiber::wallContactForces
    (
        s, mo, faces_, grid_, laws_, dt, history_, historyNew_, work_,
        F_.data(), T_.data()
    );
    std::swap(history_, historyNew_);
    step_.nContacts = max(step_.nContacts, last_.nContacts);
    step_.nSliding = max(step_.nSliding, last_.nSliding);
    step_.minGap = min(step_.minGap, last_.minGap);
}


void Foam::fiberWallContacts::resetStep()
{
    step_ = foamfiber::WallContactStatistics();
    step_.minGap = GREAT;
}


Foam::scalar Foam::fiberWallContacts::stableDeltaT
(
    const PtrList<fiberSet>& sets
) const
{
    scalar mMin = GREAT;
    for (const fiberSet& s : sets)
    {
        for (const foamfiber::SegmentConstants& c : s.constants())
        {
            mMin = min(mMin, c.m);
        }
    }
    scalar dt = GREAT;
    if (mMin < GREAT)
    {
        for (const foamfiber::ContactParameters& p : laws_)
        {
            dt = min(dt, foamfiber::wallContactStableDeltaT(p, mMin));
        }
    }
    return dt;
}


void Foam::fiberWallContacts::report
(
    Ostream& os,
    const polyBoundaryMesh& patches
) const
{
    os  << "    Wall contacts (" << faces_.size() << " faces, grid of "
        << grid_.nCells() << " cells):";
    forAll(patches_, k)
    {
        const foamfiber::ContactParameters& p = laws_[k];
        os  << ' ' << patches[patches_[k]].name() << " (kn " << p.kn
            << " N/m, range " << p.range << " m, e " << p.restitution
            << ", mu_s " << p.muStatic << ", mu_k " << p.muKinetic << ");";
    }
    os  << nl;
}


// ************************************************************************* //
