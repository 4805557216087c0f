/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberContacts.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "Pstream.H"
#include "PstreamBuffers.H"
#include "PstreamReduceOps.H"

#include <algorithm>
#include <chrono>
#include <map>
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
    type_(contactType::none),
    nLocal_(0),
    seconds_(0)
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


void Foam::fiberContacts::gatherSegments
(
    const PtrList<fiberSet>& sets,
    std::vector<label>& offset,
    std::vector<foamfiber::Vec3>& r,
    std::vector<foamfiber::Vec3>& z,
    std::vector<foamfiber::Vec3>& v,
    std::vector<foamfiber::Vec3>& w,
    std::vector<double>& l,
    std::vector<double>& d,
    std::vector<double>& m,
    std::vector<long>& fibre,
    std::vector<int>& index
)
{
    label n = 0;
    offset.resize(sets.size() + 1);
    forAll(sets, si)
    {
        offset[si] = n;
        n += sets[si].r().size();
    }
    offset[sets.size()] = n;
    const std::size_t ns = static_cast<std::size_t>(n);
    r.resize(ns); z.resize(ns); v.resize(ns); w.resize(ns);
    l.resize(ns); d.resize(ns); m.resize(ns);
    fibre.resize(ns); index.resize(ns);
    forAll(sets, si)
    {
        const fiberSet& s = sets[si];
        const label N = s.nSegments();
        const label o = offset[si];
        const long setKey = static_cast<long>(s.index()) << 40;
        for (label f = 0; f < s.nFibers(); ++f)
        {
            const long key = setKey + static_cast<long>(s.fiberIds()[f]);
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                const foamfiber::SegmentConstants& c =
                    s.constants()[static_cast<std::size_t>(i)];
                r[o + k] = s.r()[k];
                z[o + k] = s.z()[k];
                v[o + k] = s.v()[k];
                w[o + k] = s.w()[k];
                l[o + k] = c.l;
                d[o + k] = c.d;
                m[o + k] = c.m;
                fibre[o + k] = key;
                index[o + k] = static_cast<int>(i);
            }
        }
    }
}


void Foam::fiberContacts::gather(const PtrList<fiberSet>& sets)
{
    gatherSegments
    (
        sets, offset_, r_, z_, v_, w_, l_, d_, m_, fibre_, index_
    );
    nLocal_ = offset_.back();
}


void Foam::fiberContacts::search(const scalar range)
{
    foamfiber::SegmentSet s;
    s.n = static_cast<int>(r_.size());
    s.r = r_.data(); s.z = z_.data(); s.l = l_.data(); s.d = d_.data();
    s.fibre = fibre_.data(); s.index = index_.data();
    if (active())
    {
        verlet_.find(s, range, contacts_);      // the step: a Verlet list
    }
    else
    {
        foamfiber::findContacts(s, range, grid_, contacts_);
    }
    if (label(r_.size()) > nLocal_)
    {
        // Two referred segments: their owners compute the pair
        const int nl = static_cast<int>(nLocal_);
        contacts_.erase
        (
            std::remove_if
            (
                contacts_.begin(), contacts_.end(),
                [nl](const foamfiber::SegmentContact& c)
                {
                    return c.a >= nl && c.b >= nl;
                }
            ),
            contacts_.end()
        );
    }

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


void Foam::fiberContacts::refer(const scalar range)
{
    if (!Pstream::parRun())
    {
        return;
    }
    const label me = Pstream::myProcNo();
    const label nProcs = Pstream::nProcs();

    // The box of a capsule: centre -+ ((l/2)|z_j| + d/2) in each direction j
    const auto capsuleBox = [this](const label k, const scalar grow, scalar* b)
    {
        for (label j = 0; j < 3; ++j)
        {
            const scalar h =
                0.5*l_[k]*mag(z_[k](j)) + 0.5*d_[k] + grow;
            b[j] = r_[k](j) - h;
            b[3 + j] = r_[k](j) + h;
        }
    };

    // Every processor's box of its own capsules (empty: lo > hi)
    List<scalarList> boxes(nProcs);
    scalarList& mine = boxes[me];
    mine.setSize(6);
    for (label j = 0; j < 3; ++j)
    {
        mine[j] = GREAT;
        mine[3 + j] = -GREAT;
    }
    for (label k = 0; k < nLocal_; ++k)
    {
        scalar b[6];
        capsuleBox(k, 0, b);
        for (label j = 0; j < 3; ++j)
        {
            mine[j] = min(mine[j], b[j]);
            mine[3 + j] = max(mine[3 + j], b[3 + j]);
        }
    }
    Pstream::gatherList(boxes);
    Pstream::scatterList(boxes);

    // To each other processor: the own segments whose capsule, grown by
    // the range, overlaps its box (a pair within the range overlaps so)
    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
    for (label q = 0; q < nProcs; ++q)
    {
        const scalarList& bq = boxes[q];
        if (q == me || bq[0] > bq[3])
        {
            continue;
        }
        DynamicList<label> ids;
        DynamicList<scalar> val;
        for (label k = 0; k < nLocal_; ++k)
        {
            scalar b[6];
            capsuleBox(k, range, b);
            bool overlap = true;
            for (label j = 0; j < 3 && overlap; ++j)
            {
                overlap = b[j] <= bq[3 + j] && bq[j] <= b[3 + j];
            }
            if (!overlap)
            {
                continue;
            }
            const long key = fibre_[k];
            ids.append(label(key >> 40));
            ids.append(label(key - ((key >> 40) << 40)));
            ids.append(index_[k]);
            for (const foamfiber::Vec3* x : {&r_[k], &z_[k], &v_[k], &w_[k]})
            {
                val.append((*x)(0));
                val.append((*x)(1));
                val.append((*x)(2));
            }
            val.append(l_[k]);
            val.append(d_[k]);
            val.append(m_[k]);
        }
        if (ids.size())
        {
            UOPstream os(q, pBufs);
            os << labelList(std::move(ids)) << scalarList(std::move(val));
        }
    }
    labelList recvSizes;
    pBufs.finishedSends(recvSizes);

    // Appended after the own segments, by sending processor
    for (label q = 0; q < nProcs; ++q)
    {
        if (q == me || recvSizes[q] <= 0)
        {
            continue;
        }
        UIPstream is(q, pBufs);
        const labelList ids(is);
        const scalarList val(is);
        const label n = ids.size()/3;
        for (label j = 0; j < n; ++j)
        {
            const scalar* x = val.cdata() + 15*j;
            r_.push_back(foamfiber::Vec3(x[0], x[1], x[2]));
            z_.push_back(foamfiber::Vec3(x[3], x[4], x[5]));
            v_.push_back(foamfiber::Vec3(x[6], x[7], x[8]));
            w_.push_back(foamfiber::Vec3(x[9], x[10], x[11]));
            l_.push_back(x[12]);
            d_.push_back(x[13]);
            m_.push_back(x[14]);
            fibre_.push_back
            (
                (static_cast<long>(ids[3*j]) << 40)
              + static_cast<long>(ids[3*j + 1])
            );
            index_.push_back(static_cast<int>(ids[3*j + 2]));
        }
    }
}


void Foam::fiberContacts::migrateHistory(const PtrList<fiberSet>& sets)
{
    if (!active() || !Pstream::parRun())
    {
        return;
    }
    const label me = Pstream::myProcNo();

    // The new owner of every leaving fibre, by global key
    std::map<long, label> leaving;
    for (const fiberSet& s : sets)
    {
        const label N = s.nSegments();
        const long setKey = static_cast<long>(s.index()) << 40;
        for (label f = 0; f < s.nFibers(); ++f)
        {
            const label owner = s.procs()[f*N];
            if (owner != me)
            {
                leaving[setKey + static_cast<long>(s.fiberIds()[f])] = owner;
            }
        }
    }

    // Each pair with a leaving fibre to its new owner(s)
    List<DynamicList<label>> ids(Pstream::nProcs());
    List<DynamicList<scalar>> val(Pstream::nProcs());
    const auto send = [&](const label q, const label h)
    {
        const foamfiber::ContactKey& k = history_.keys[h];
        for (const long f : {k.fa, k.fb})
        {
            ids[q].append(label(f >> 40));
            ids[q].append(label(f - ((f >> 40) << 40)));
        }
        ids[q].append(k.ia);
        ids[q].append(k.ib);
        const foamfiber::Vec3& xi = history_.xi[h];
        val[q].append(xi(0));
        val[q].append(xi(1));
        val[q].append(xi(2));
    };
    if (!leaving.empty())
    {
        for (label h = 0; h < history_.size(); ++h)
        {
            const foamfiber::ContactKey& k = history_.keys[h];
            const auto a = leaving.find(k.fa);
            const auto b = leaving.find(k.fb);
            if (a != leaving.end())
            {
                send(a->second, h);
            }
            if (b != leaving.end() && (a == leaving.end() || b->second != a->second))
            {
                send(b->second, h);
            }
        }
    }
    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
    forAll(ids, q)
    {
        if (ids[q].size())
        {
            UOPstream os(q, pBufs);
            os << labelList(std::move(ids[q])) << scalarList(std::move(val[q]));
        }
    }
    labelList recvSizes;
    pBufs.finishedSends(recvSizes);

    // Merged into the history, kept sorted by key (a pair known here
    // already has the same elongation: both owners computed it alike)
    bool any = false;
    forAll(recvSizes, q)
    {
        if (q == me || recvSizes[q] <= 0)
        {
            continue;
        }
        UIPstream is(q, pBufs);
        const labelList id(is);
        const scalarList x(is);
        for (label j = 0; j < id.size()/6; ++j)
        {
            const label* i = id.cdata() + 6*j;
            foamfiber::ContactKey k;
            k.fa = (static_cast<long>(i[0]) << 40) + static_cast<long>(i[1]);
            k.fb = (static_cast<long>(i[2]) << 40) + static_cast<long>(i[3]);
            k.ia = static_cast<int>(i[4]);
            k.ib = static_cast<int>(i[5]);
            history_.keys.push_back(k);
            history_.xi.push_back
            (
                foamfiber::Vec3(x[3*j], x[3*j + 1], x[3*j + 2])
            );
            any = true;
        }
    }
    if (any)
    {
        std::vector<label> order(history_.keys.size());
        for (std::size_t j = 0; j < order.size(); ++j)
        {
            order[j] = label(j);
        }
        std::stable_sort
        (
            order.begin(), order.end(),
            [this](const label a, const label b)
            {
                return history_.keys[a] < history_.keys[b];
            }
        );
        foamfiber::ContactHistory sorted;
        for (const label j : order)
        {
            if (sorted.size() && sorted.keys.back() == history_.keys[j])
            {
                continue;       // known here already
            }
            sorted.keys.push_back(history_.keys[j]);
            sorted.xi.push_back(history_.xi[j]);
        }
        std::swap(history_, sorted);
    }
}


void Foam::fiberContacts::count(const PtrList<fiberSet>& sets)
{
    gather(sets);
    refer(law_.range);
    search(law_.range);
}


void Foam::fiberContacts::compute(const PtrList<fiberSet>& sets, const scalar dt)
{
    if (!active())
    {
        return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    gather(sets);
    refer(law_.range);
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
        F_.data(), T_.data(), static_cast<int>(nLocal_)
    );
    std::swap(history_, historyNew_);
    if (Pstream::parRun())
    {
        // Every contact counted once (on the owner of its key's first
        // segment), the gap over all processors
        reduce(last_.nContacts, sumOp<int>());
        reduce(last_.nSliding, sumOp<int>());
        reduce(last_.minGap, minOp<double>());
    }
    step_.nContacts = max(step_.nContacts, last_.nContacts);
    step_.nSliding = max(step_.nSliding, last_.nSliding);
    step_.minGap = min(step_.minGap, last_.minGap);
    seconds_ += std::chrono::duration<double>
    (
        std::chrono::steady_clock::now() - t0
    ).count();
}


void Foam::fiberContacts::resetStep()
{
    step_ = foamfiber::ContactStatistics();
    step_.minGap = GREAT;
    seconds_ = 0;
}


Foam::fiberContacts::setStatistics Foam::fiberContacts::statistics
(
    const fiberSet& s
) const
{
    setStatistics st;
    const label N = s.nSegments();
    const std::size_t si = static_cast<std::size_t>(s.index());
    // The set's fibres at the last search (fibres removed or migrated
    // since are not in the counts)
    const label o = offset_.size() > si + 1 ? offset_[si] : 0;
    const label nF =
        offset_.size() > si + 1 && N ? (offset_[si + 1] - o)/N : 0;
    st.nFibers = nF;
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
    if (Pstream::parRun())
    {
        // Over all processors (collective)
        reduce(st.nFibers, sumOp<label>());
        reduce(sum, sumOp<scalar>());
        reduce(sum2, sumOp<scalar>());
    }
    const label n = st.nFibers;
    st.mean = n ? sum/n : 0;
    st.variance = n > 1 ? (sum2 - sum*sum/n)/(n - 1) : 0;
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
    reduce(mMin, minOp<scalar>());
    return active() && mMin < GREAT
      ? foamfiber::contactStableDeltaT(law_, mMin)
      : GREAT;
}


// ************************************************************************* //
