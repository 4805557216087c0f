/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The contacts in the cloud's state (docs/model.md 12.6): the friction
    history (the tangential spring xi of every open contact) written with
    the state at each write time and read back at a restart, so that a run
    restarted from any written time continues the same trajectory bit for
    bit.

    The file <time>/lagrangian/<cloud>/contactHistory (the time's
    writeFormat and writeCompression, 17 significant digits as the other
    state fields) holds per fibre the open contacts of its segments, one
    record each: the fibre (setId, fiberId), its segment, the partner's
    global fibre key as (setId, fiberId) and its segment, and the spring
    xi [m] of the pair as the history keeps it (for the pair ordered by
    (set, fibre id, segment): the same vector in both records). Each pair
    appears with both fibres (a fibre folding onto itself: twice with that
    fibre), so that a fibre's records move with it (migration, decompose,
    reconstruct); the records are grouped by fibre, in the order of the
    fibre keys:
    \verbatim
    setId           <n labels>;     // the fibre of each record
    fiberId         <n labels>;
    segment         <n labels>;     // its segment
    partnerSetId    <n labels>;     // the partner's fibre and segment
    partnerFiberId  <n labels>;
    partnerSegment  <n labels>;
    xi              <n vectors>;    // the pair's tangential spring [m]
    \endverbatim
    The reader rebuilds the history from the records of the local fibres:
    both copies of a pair must be there (when both fibres are) and agree
    to the last bit, else a FatalError naming the file, the fibres and the
    segments.

\*---------------------------------------------------------------------------*/

#include "fiberContacts.H"

#include <vector>
#include "fiberSet.H"
#include "fiberCloudIOTools.H"
#include "dictionaryChecks.H"
#include "IFstream.H"
#include "OFstream.H"
#include "OSspecific.H"
#include "OStringStream.H"
#include "labelList.H"
#include "vectorField.H"

#include <algorithm>
#include <cstring>

// * * * * * * * * * * * * * * * Static Data * * * * * * * * * * * * * * * * //

const Foam::word Foam::fiberContacts::historyName("contactHistory");


namespace
{

//- The global fibre key of the contacts (fiberContacts.H): set * 2^40 + id
inline long fibreKey(const Foam::label setId, const Foam::label fiberId)
{
    return (static_cast<long>(setId) << 40) + static_cast<long>(fiberId);
}

inline Foam::label keySet(const long key)
{
    return static_cast<Foam::label>(key >> 40);
}

inline Foam::label keyId(const long key)
{
    return static_cast<Foam::label>(key & ((1L << 40) - 1));
}

//- One record: a contact seen from one of its fibres (own), the index h of
//  the pair in the history
struct record
{
    long own;
    int i;
    long partner;
    int j;
    std::size_t h;

    bool operator<(const record& o) const
    {
        if (own != o.own) return own < o.own;
        if (i != o.i) return i < o.i;
        if (partner != o.partner) return partner < o.partner;
        return j < o.j;
    }
};

//- The sorted keys of the local fibres of the sets
std::vector<long> localFibres(const Foam::PtrList<Foam::fiberSet>& sets)
{
    std::vector<long> keys;
    for (const Foam::fiberSet& s : sets)
    {
        for (Foam::label f = 0; f < s.nFibers(); ++f)
        {
            keys.push_back(fibreKey(s.index(), s.fiberIds()[f]));
        }
    }
    std::sort(keys.begin(), keys.end());
    return keys;
}

inline bool isLocal(const std::vector<long>& keys, const long k)
{
    return std::binary_search(keys.begin(), keys.end(), k);
}

inline bool sameBits(const foamfiber::Vec3& a, const foamfiber::Vec3& b)
{
    return std::memcmp(a.data(), b.data(), 3*sizeof(double)) == 0;
}

const char* const listNames[] =
{
    "setId", "fiberId", "segment", "partnerSetId", "partnerFiberId",
    "partnerSegment"
};

//- Reads "name <list>;" from is: empty, or what is wrong
template<class ListType>
Foam::string readEntry(Foam::Istream& is, const Foam::word& name, ListType& list)
{
    using namespace Foam;
    word key;
    is >> key;
    if (key != name)
    {
        return "has '" + key + "' where the list '" + name + "' is expected";
    }
    is >> list;
    token t(is);
    if
    (
        !is.good() || !t.isPunctuation()
     || t.pToken() != token::END_STATEMENT
    )
    {
        return "has no ';' after the list '" + name + "'";
    }
    return string();
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberContacts::checkOutputs
(
    const dictionary& cloudDict,
    const dictionary* contactsDict
)
{
    const dictionary* out = cloudDict.findDict("output");
    if (!out || !out->found("fields"))
    {
        return;
    }
    const bool active = contactsDict
     && fiberInput::readEnum
        (
            *contactsDict, "type", contactTypeNames, contactType::none
        ) != contactType::none;
    if (active)
    {
        return;
    }
    const wordList fields(out->get<wordList>("fields"));
    for (const word f : {"contacts", "contactsSelf", "contactForce", "contactFibers"})
    {
        if (fields.found(f))
        {
            FatalIOErrorInEntry(*out, "fields")
                << "Entry 'output.fields' selects '" << f << "', a contact"
                << " output, but the cloud has no contacts (contacts { type"
                << " none; }): select contacts { type frictional; ... }"
                << " (docs/model.md 12), or remove the contact outputs"
                << " (contacts, contactsSelf, contactForce, contactFibers)"
                << nl << exit(FatalIOError);
        }
    }
}


void Foam::fiberContacts::writeSeries
(
    const fileName& dir,
    const word& timeName,
    const PtrList<fiberSet>& sets
)
{
    // The statistics are collective (reductions in parallel): every
    // processor forms them, the master writes
    std::vector<setStatistics> stats;
    for (const fiberSet& s : sets)
    {
        stats.push_back(statistics(s));
    }
    if (!Pstream::master())
    {
        return;
    }
    if (!series_.valid())
    {
        mkDir(dir);
        series_.reset(new OFstream(dir/"contacts.dat"));
        OFstream& os = series_();
        if (!os.good())
        {
            fiberCloudIO::writeFailed(dir/"contacts.dat");
        }
        os  << "# Contacts per set (docs/model.md 12.5): per fibre the"
            << " contacts with segments of other fibres (last sub-step),"
            << " their mean and variance over the set's fibres, the"
            << " flocculation index variance/mean (1: Poisson); the flow"
            << " step's most contacts and sliding contacts of a sub-step and"
            << " smallest gap [m] (nan: none), for the whole cloud" << nl
            << "# Time\tset\tfibres\tmean\tvariance\tindex\tcontacts"
            << "\tsliding\tminGap" << nl;
    }
    OFstream& os = series_();
    for (const fiberSet& s : sets)
    {
        const setStatistics& st = stats[s.index()];
        os  << timeName << '\t' << s.name() << '\t' << st.nFibers << '\t'
            << st.mean << '\t' << st.variance << '\t' << st.index() << '\t'
            << step_.nContacts << '\t' << step_.nSliding << '\t';
        if (step_.nContacts)
        {
            os  << step_.minGap;
        }
        else
        {
            os  << "nan";
        }
        os  << nl;
    }
    os.flush();
}


void Foam::fiberContacts::searchSummary
(
    label& nOverlap,
    label& nInRange,
    scalar& minGap
) const
{
    nOverlap = 0;
    nInRange = 0;
    minGap = GREAT;
    for (const foamfiber::SegmentContact& c : contacts_)
    {
        nOverlap += c.gap < 0;
        nInRange += c.gap < law_.range;
        minGap = min(minGap, c.gap);
    }
}


void Foam::fiberContacts::fillOutputs(fiberSet& s) const
{
    if (offset_.size() <= std::size_t(s.index()) + 1)
    {
        return;     // no search yet
    }
    const label o = offset_[s.index()];
    const label nSeg = offset_[s.index() + 1] - o;
    const bool forces = F_.size() == r_.size();
    DynamicList<label>& nc = s.contacts();
    DynamicList<label>& ns = s.contactsSelf();
    std::vector<foamfiber::Vec3>& cf = s.contactForce();
    for (label k = 0; k < nSeg && nc.size() == nSeg; ++k)
    {
        nc[k] = nOther_[o + k];
    }
    for (label k = 0; k < nSeg && ns.size() == nSeg; ++k)
    {
        ns[k] = nSelf_[o + k];
    }
    if (label(cf.size()) == nSeg)
    {
        for (label k = 0; k < nSeg; ++k)
        {
            cf[k] = forces ? F_[o + k] : foamfiber::Vec3(foamfiber::Vec3::Zero());
        }
    }
    DynamicList<label>& nf = s.contactFibers();
    if (nf.empty())
    {
        return;
    }
    // The distinct pairs of fibres in contact (fibre, other fibre)
    std::vector<std::pair<long, long>> touch;
    touch.reserve(2*contacts_.size());
    for (const foamfiber::SegmentContact& c : contacts_)
    {
        const long fa = fibre_[c.a], fb = fibre_[c.b];
        if (fa != fb)
        {
            touch.emplace_back(fa, fb);
            touch.emplace_back(fb, fa);
        }
    }
    std::sort(touch.begin(), touch.end());
    touch.erase(std::unique(touch.begin(), touch.end()), touch.end());
    const label N = s.nSegments();
    forAll(nf, f)
    {
        const long key = fibre_[o + f*N];
        const auto lo = std::lower_bound
        (
            touch.begin(), touch.end(), std::make_pair(key, long(-1))
        );
        label n = 0;
        for (auto it = lo; it != touch.end() && it->first == key; ++it)
        {
            ++n;
        }
        nf[f] = n;
    }
}


void Foam::fiberContacts::writeHistory
(
    const PtrList<fiberSet>& sets,
    const IOobject& io,
    const fileName& dir,
    const IOstream::streamFormat fmt,
    const IOstream::compressionType cmp
) const
{
    using namespace fiberCloudIO;

    // Each open contact with each of its fibres that is local
    const std::vector<long> local(localFibres(sets));
    std::vector<record> recs;
    recs.reserve(2*history_.keys.size());
    for (std::size_t h = 0; h < history_.keys.size(); ++h)
    {
        const foamfiber::ContactKey& k = history_.keys[h];
        if (isLocal(local, k.fa))
        {
            recs.push_back(record{k.fa, k.ia, k.fb, k.ib, h});
        }
        if (isLocal(local, k.fb))
        {
            recs.push_back(record{k.fb, k.ib, k.fa, k.ia, h});
        }
    }
    std::sort(recs.begin(), recs.end());

    const label n = recs.size();
    List<labelList> lists(6, labelList(n));
    vectorField xi(n);
    forAll(xi, r)
    {
        const record& x = recs[r];
        lists[0][r] = keySet(x.own);
        lists[1][r] = keyId(x.own);
        lists[2][r] = x.i;
        lists[3][r] = keySet(x.partner);
        lists[4][r] = keyId(x.partner);
        lists[5][r] = x.j;
        xi[r] = noNegativeZero(toVector(history_.xi[x.h]));
    }

    const fileName file(dir/io.name());
    OFstream os(file, fmt, IOstream::currentVersion, cmp);
    if (!os.good() || !io.writeHeader(os, "fiberContactHistory"))
    {
        writeFailed(file);
    }
    if (fmt == IOstream::ASCII)
    {
        os  << "// Per fibre (setId, fiberId) the open contacts of its"
            << " segments: the partner's" << nl
            << "// fibre and segment, the pair's tangential spring xi [m]"
            << " (docs/model.md 12.6)" << nl << nl;
    }
    forAll(lists, l)
    {
        os.writeKeyword(listNames[l]) << lists[l] << token::END_STATEMENT
            << nl;
    }
    os.writeKeyword("xi") << xi << token::END_STATEMENT << nl;
    IOobject::writeEndDivider(os);
    checkWritten(os, file);
}


void Foam::fiberContacts::readHistory
(
    const PtrList<fiberSet>& sets,
    const IOobject& io,
    const fileName& file
)
{
    history_.clear();

    IFstream is(file);
    IOobject hdr(io);
    auto damaged = [&](const string& what)
    {
        FatalErrorInFunction
            << "Restart: the contact history " << is.name() << " " << what.c_str()
            << ": the state is incomplete or damaged" << nl
            << "    Remove the time folder, or restart from an earlier"
            << " written time or from the initial conditions" << nl
            << exit(FatalError);
    };
    if (!is.good() || !hdr.readHeader(is))
    {
        damaged("cannot be read (no FoamFile header)");
    }

    List<labelList> lists(6);
    vectorField xi;
    forAll(lists, l)
    {
        const string err(readEntry(is, listNames[l], lists[l]));
        if (!err.empty())
        {
            damaged(err);
        }
    }
    {
        const string err(readEntry(is, "xi", xi));
        if (!err.empty())
        {
            damaged(err);
        }
    }
    const label n = xi.size();
    forAll(lists, l)
    {
        if (lists[l].size() != n)
        {
            damaged
            (
                "has " + Foam::name(lists[l].size()) + " values in '"
              + listNames[l] + "' and " + Foam::name(n) + " in 'xi'"
            );
        }
    }

    // Each record of a local fibre as the pair's key (ordered) and xi
    const std::vector<long> local(localFibres(sets));
    struct item
    {
        foamfiber::ContactKey key;
        long own;
        int i;
        label r;
    };
    std::vector<item> items;
    items.reserve(n);
    auto where = [&](const label r)
    {
        return
            "record " + Foam::name(r) + " (set " + Foam::name(lists[0][r])
          + ", fibre " + Foam::name(lists[1][r]) + ", segment "
          + Foam::name(lists[2][r]) + "; partner set "
          + Foam::name(lists[3][r]) + ", fibre " + Foam::name(lists[4][r])
          + ", segment " + Foam::name(lists[5][r]) + ")";
    };
    for (label r = 0; r < n; ++r)
    {
        const label sa = lists[0][r], sb = lists[3][r];
        if
        (
            sa < 0 || sa >= sets.size() || sb < 0 || sb >= sets.size()
         || lists[1][r] < 0 || lists[4][r] < 0
         || lists[2][r] < 0 || lists[2][r] >= sets[sa].nSegments()
         || lists[5][r] < 0 || lists[5][r] >= sets[sb].nSegments()
        )
        {
            damaged
            (
                where(r) + ": a set, fibre or segment out of range (sets 0 to "
              + Foam::name(sets.size() - 1) + ")"
            );
        }
        const long own = fibreKey(sa, lists[1][r]);
        const long partner = fibreKey(sb, lists[4][r]);
        if (!isLocal(local, own))
        {
            continue;       // another processor's fibre (or removed)
        }
        const int i = lists[2][r], j = lists[5][r];
        const bool first = own < partner || (own == partner && i < j);
        if (own == partner && i == j)
        {
            damaged(where(r) + ": a segment in contact with itself");
        }
        item it;
        it.key = first
            ? foamfiber::ContactKey{own, i, partner, j}
            : foamfiber::ContactKey{partner, j, own, i};
        it.own = own;
        it.i = i;
        it.r = r;
        items.push_back(it);
    }
    std::sort
    (
        items.begin(), items.end(),
        [](const item& a, const item& b)
        {
            if (!(a.key == b.key)) return a.key < b.key;
            return a.r < b.r;
        }
    );

    // One history entry per pair: both copies where both fibres are local,
    // the same to the last bit
    for (std::size_t k = 0; k < items.size();)
    {
        std::size_t e = k + 1;
        while (e < items.size() && items[e].key == items[k].key)
        {
            ++e;
        }
        const item& a = items[k];
        const foamfiber::ContactKey& key = a.key;
        const bool bothLocal = isLocal(local, key.fa) && isLocal(local, key.fb);
        const foamfiber::Vec3 x(fiberCloudIO::toVec3(xi[a.r]));
        if (e - k > 2)
        {
            damaged(where(a.r) + ": the pair has more than two records");
        }
        if (e - k == 2)
        {
            const item& b = items[k + 1];
            if (a.own == b.own && a.i == b.i)
            {
                damaged(where(a.r) + ": the record is given twice");
            }
            if (!sameBits(x, fiberCloudIO::toVec3(xi[b.r])))
            {
                OStringStream os;
                os.precision(17);
                os  << where(a.r) << ": its xi " << xi[a.r] << " differs from"
                    << " the partner's copy (record " << b.r << ") "
                    << xi[b.r];
                damaged(os.str());
            }
        }
        else if (bothLocal)
        {
            damaged
            (
                where(a.r) + ": the partner's copy of the pair is missing"
                " (each pair is written with both fibres)"
            );
        }
        history_.keys.push_back(key);
        history_.xi.push_back(x);
        k = e;
    }
}


// ************************************************************************* //
