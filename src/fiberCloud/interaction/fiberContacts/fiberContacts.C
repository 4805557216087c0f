/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberContacts.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"

#include <stdexcept>

// * * * * * * * * * * * * * * * Static Data * * * * * * * * * * * * * * * * //

const Foam::Enum<Foam::fiberContacts::contactType>
Foam::fiberContacts::contactTypeNames
({
    { contactType::none, "none" },
    { contactType::frictional, "frictional" },
});


namespace
{

//- The law's parameters from the dictionary contacts (12.3), defaults as
//  documented in fiberContacts.H; FatalIOError naming the entry
foamfiber::ContactParameters readLaw(const Foam::dictionary& dict)
{
    using namespace Foam;
    foamfiber::ContactParameters p;
    p.kn = fiberInput::readPositive(dict, "kn");
    p.range = fiberInput::readPositiveOrDefault(dict, "range", 0, true);
    p.restitution = fiberInput::getOrDefault<scalar>(dict, "restitution", 0.5);
    p.ktRatio =
        fiberInput::readPositiveOrDefault(dict, "ktRatio", 2.0/7.0, true);
    p.muStatic = fiberInput::readPositiveOrDefault(dict, "muStatic", 0.3, true);
    p.muKinetic =
        fiberInput::readPositiveOrDefault(dict, "muKinetic", p.muStatic, true);
    p.cohesion = fiberInput::readPositiveOrDefault(dict, "cohesion", 0, true);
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
        FatalIOErrorInEntry(dict, key)
            << "Entry '" << key << "' of contacts: " << msg.c_str() << nl
            << exit(FatalIOError);
    }
    return p;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberContacts::fiberContacts(const dictionary& cloudDict)
:
    type_(contactType::none)
{
    resetStep();
    check(cloudDict);
    const dictionary* dict = cloudDict.findDict("contacts");
    if (dict)
    {
        type_ = fiberInput::readEnum
        (
            *dict, "type", contactTypeNames, contactType::none
        );
        if (active())
        {
            law_ = readLaw(*dict);
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberContacts::check(const dictionary& cloudDict)
{
    if (cloudDict.found("contacts") && !cloudDict.isDict("contacts"))
    {
        FatalIOErrorInEntry(cloudDict, "contacts")
            << "Entry 'contacts' must be a dictionary { type none | "
            << "frictional; ... }" << nl << exit(FatalIOError);
    }
    const dictionary* dict = cloudDict.findDict("contacts");
    checkOutputs(cloudDict, dict);
    if (!dict)
    {
        return;
    }
    const contactType t = fiberInput::readEnum
    (
        *dict, "type", contactTypeNames, contactType::none
    );
    fiberInput::checkKeywords
    (
        *dict,
        wordList
        ({
            "type", "kn", "range", "restitution", "ktRatio", "muStatic",
            "muKinetic", "cohesion"
        })
    );
    if (t == contactType::frictional)
    {
        readLaw(*dict);     // type none: the law's entries are not read
    }
}


void Foam::fiberContacts::gather(const PtrList<fiberSet>& sets)
{
    label n = 0;
    offset_.resize(sets.size() + 1);
    forAll(sets, si)
    {
        offset_[si] = n;
        n += sets[si].r().size();
    }
    offset_[sets.size()] = n;
    const std::size_t ns = static_cast<std::size_t>(n);
    r_.resize(ns); z_.resize(ns); v_.resize(ns); w_.resize(ns);
    l_.resize(ns); d_.resize(ns); m_.resize(ns);
    fibre_.resize(ns); index_.resize(ns);
    forAll(sets, si)
    {
        const fiberSet& s = sets[si];
        const label N = s.nSegments();
        const label o = offset_[si];
        const long setKey = static_cast<long>(s.index()) << 40;
        for (label f = 0; f < s.nFibers(); ++f)
        {
            const long key = setKey + static_cast<long>(s.fiberIds()[f]);
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                const foamfiber::SegmentConstants& c =
                    s.constants()[static_cast<std::size_t>(i)];
                r_[o + k] = s.r()[k];
                z_[o + k] = s.z()[k];
                v_[o + k] = s.v()[k];
                w_[o + k] = s.w()[k];
                l_[o + k] = c.l;
                d_[o + k] = c.d;
                m_[o + k] = c.m;
                fibre_[o + k] = key;
                index_[o + k] = static_cast<int>(i);
            }
        }
    }
}


void Foam::fiberContacts::search(const scalar range)
{
    foamfiber::SegmentSet s;
    s.n = static_cast<int>(r_.size());
    s.r = r_.data(); s.z = z_.data(); s.l = l_.data(); s.d = d_.data();
    s.fibre = fibre_.data(); s.index = index_.data();
    foamfiber::findContacts(s, range, grid_, contacts_);

    // Counts per segment: contacts with other fibres, with its own
    nOther_.assign(r_.size(), 0);
    nSelf_.assign(r_.size(), 0);
    for (const foamfiber::SegmentContact& c : contacts_)
    {
        std::vector<label>& cnt = fibre_[c.a] == fibre_[c.b] ? nSelf_ : nOther_;
        ++cnt[c.a];
        ++cnt[c.b];
    }
}


void Foam::fiberContacts::count(const PtrList<fiberSet>& sets)
{
    gather(sets);
    search(law_.range);
}


void Foam::fiberContacts::compute(const PtrList<fiberSet>& sets, const scalar dt)
{
    if (!active())
    {
        return;
    }
    gather(sets);
    search(law_.range);
    foamfiber::SegmentSet s;
    s.n = static_cast<int>(r_.size());
    s.r = r_.data(); s.z = z_.data(); s.l = l_.data(); s.d = d_.data();
    s.fibre = fibre_.data(); s.index = index_.data();
    foamfiber::SegmentMotion mo;
    mo.v = v_.data(); mo.w = w_.data(); mo.m = m_.data();
    F_.resize(r_.size());
    T_.resize(r_.size());
    last_ = foamfiber::contactForces
    (
        s, mo, contacts_, law_, dt, history_, historyNew_, order_,
        F_.data(), T_.data()
    );
    std::swap(history_, historyNew_);
    step_.nContacts = max(step_.nContacts, last_.nContacts);
    step_.nSliding = max(step_.nSliding, last_.nSliding);
    step_.minGap = min(step_.minGap, last_.minGap);
}


void Foam::fiberContacts::resetStep()
{
    step_ = foamfiber::ContactStatistics();
    step_.minGap = GREAT;
}


Foam::fiberContacts::setStatistics Foam::fiberContacts::statistics
(
    const fiberSet& s
) const
{
    setStatistics st;
    const label N = s.nSegments();
    if (offset_.size() <= std::size_t(s.index()) + 1)
    {
        st.nFibers = s.nFibers();
        return st;
    }
    // The fibres of the last search (fibres removed at a patch since are
    // still in its counts)
    const label o = offset_[s.index()];
    const label nF = (offset_[s.index() + 1] - o)/N;
    st.nFibers = nF;
    if (!nF)
    {
        return st;
    }
    scalar sum = 0, sum2 = 0;
    for (label f = 0; f < nF; ++f)
    {
        label c = 0;
        for (label i = 0; i < N; ++i)
        {
            c += nOther_[o + f*N + i];
        }
        sum += c;
        sum2 += scalar(c)*c;
    }
    st.mean = sum/nF;
    st.variance = nF > 1 ? (sum2 - sum*sum/nF)/(nF - 1) : 0;
    return st;
}


Foam::scalar Foam::fiberContacts::stableDeltaT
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
    return active() && mMin < GREAT
      ? foamfiber::contactStableDeltaT(law_, mMin)
      : GREAT;
}


// ************************************************************************* //
