/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Output, start and restart of the fibre cloud (docs/model.md, "Case life
    cycle: start, restart, faults").

    A written state is <time>/lagrangian/<cloudName>/ (one value per
    segment in every field file, 17 significant digits whatever
    writePrecision so that a restart continues bit for bit, the time's
    writeFormat and writeCompression; the legacy positions file, read by
    ParaView only, ascii at writePrecision with writeCompression) and,
    written last, the state dictionary <time>/uniform/<cloudName>State
    (ascii, uncompressed, put in place by a rename so that it is either
    whole or absent):
    \verbatim
    stateVersion    2;
    sets            (horizontal vertical);  // set names, in setId order
    nValues         119;                    // values in every field file
    nProcessors     1;                      // the decomposition written for
    digest          x0123456789abcdef;      // of the values (stateDigest)
    fields          (centre axis ... positions);   // the field files
    horizontal                              // per set
    {
        fibers      17;         // fibres in the state (after removals)
        segments    7;
        nRemoved    0;          // removed at walls
        nEscaped    0;          // left through an outlet
        nextId      17;         // the next fibre id
        frames      false;      // y written for the set (restart reads it)
        theta0      false;      // theta0 written for the set
    }
    inputDictionary { ... }     // constant/<cloudName>Properties as run
    \endverbatim
    A state is complete when that dictionary exists, every file of
    `fields` exists and every field has nValues values; only a complete
    state is restarted from. Before a time folder is (re)written, its old
    state dictionary and the optional fields not written now are removed,
    so a write cut short (SIGKILL, full disk) leaves an incomplete state.

    With elastic joints (docs/model.md section 9) the fields y, jointMoment
    and, for equilibrium initial, theta0 are written for every segment of
    the cloud (zero on the segments of sets without them) and anchorForce
    with a pinned start; per set the state dictionary records whether y
    ("frames") and theta0 were written for it, and a restart reads them
    back: y continues the frames bit for bit, theta0 keeps the equilibrium
    of the original initial shape. A set with elastic joints restarted from
    a state without its frames gets parallel-transported frames (section
    9.1), as in foamfiber's reference; one with equilibrium initial
    restarted from a state without its theta0 is an error.

    The state read, at a restart (readState, checkDecomposition): the
    counters of each set >= 0, its fibre ids unique and below nextId, every
    status FREE or STUCK, unit axes and closed joints within
    stateTolerance (1e-2: | |z| - 1 |, and each joint gap relative to the
    mean length of its segments), each a FatalIOError naming the file and
    the entry; values whose digest differs from the state's (fields that
    reconstructPar or decomposePar rewrote at writePrecision, or edited) a
    warning naming reconstructFiberCloud or decomposeFiberCloud; a serial
    restart from a time that reconstructPar merged from processors whose
    pieces are incomplete (processorN/<time> still there) a FatalIOError.

    Dictionary against state, at a restart (checkInput): a change of the
    set names, or in a set (after merging fiberDefaults) of segments, l,
    shape, direction, angle, normal, file, placement or initialVelocity is
    a FatalError listing every such change with the fix; any other changed
    entry gets one warning line naming it, and the run uses the new value.

    VTK/<cloudName>/<cloudName>_<time>.vtp: XML PolyData with the arrays
    as raw appended binary data (Float64 values as computed, Int32 labels,
    Int64 connectivity, UInt64 block headers), one polyline cell per fibre
    through the 2N end points of its segments in order (start r - l/2 z
    and end r + l/2 z of each segment), every per-segment field of the
    lagrangian output as point data under its lagrangian name (both end
    points of a segment carry the segment's value; setId, fiberId and
    status are cell data); <cloudName>.vtp.series lists the files by time.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "FlatOutput.H"
#include "IOField.H"
#include "OFstream.H"
#include "OSspecific.H"
#include "OStringStream.H"
#include "HashPtrTable.H"
#include "dictionaryChecks.H"
#include "IFstream.H"
#include "labelIOList.H"
#include "polyMesh.H"
#include "ListListOps.H"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using Foam::label;
using Foam::word;

// Sets the default precision for its lifetime
class precisionGuard
{
    unsigned old_;

public:

    explicit precisionGuard(const unsigned p)
    :
        old_(Foam::IOstream::defaultPrecision())
    {
        Foam::IOstream::defaultPrecision(std::max(p, old_));
    }

    //- The default precision before the guard (the case's writePrecision)
    unsigned previous() const
    {
        return old_;
    }

    ~precisionGuard()
    {
        Foam::IOstream::defaultPrecision(old_);
    }
};


inline Foam::vector toVector(const foamfiber::Vec3& a)
{
    return Foam::vector(a(0), a(1), a(2));
}

inline foamfiber::Vec3 toVec3(const Foam::vector& a)
{
    return foamfiber::Vec3(a.x(), a.y(), a.z());
}


//- The version of the state dictionary's format (header of this file)
const label stateVersion = 2;

//- Label and scalar fields of the state (the others are vectors)
const Foam::wordList labelFieldNames({"setId", "fiberId", "segmentId", "status"});
const Foam::wordList scalarFieldNames({"d", "l", "Re"});

//- Fields written only when some set needs them
const Foam::wordList optionalFieldNames
({
    "y", "jointMoment", "theta0", "anchorForce"
});

//- The restart's tolerance on a state's geometry: | |z| - 1 | and each
//  joint gap relative to the mean length of its two segments. The cloud
//  writes both to round-off (docs/model.md section 7); 1 % leaves room for
//  a state written at 6 digits (reconstructPar) and for scheme thesis's
//  drift of |z| (below 0.2 % before it blows up), and refuses any state
//  whose segments do not form chains of unit axes
const Foam::scalar stateTolerance = 1e-2;

//- Set entries a restart cannot change: they define the state
const Foam::wordList stateDefiningEntries
({
    "segments", "l", "shape", "direction", "angle", "normal", "file",
    "placement", "initialVelocity"
});


// Every per-segment field of the cloud, in write order: the one list the
// lagrangian output and the VTK output are written from
struct segmentFields
{
    std::vector<std::pair<word, Foam::vectorField>> vectors;
    std::vector<std::pair<word, Foam::scalarField>> scalars;
    std::vector<std::pair<word, Foam::labelField>> labels;
    Foam::labelList cells;
    //- The processor holding each segment (parallel runs)
    Foam::labelList procs;

    Foam::wordList names() const
    {
        Foam::DynamicList<word> n;
        for (const auto& f : vectors) n.append(f.first);
        for (const auto& f : labels) n.append(f.first);
        for (const auto& f : scalars) n.append(f.first);
        return Foam::wordList(std::move(n));
    }
};


segmentFields collect
(
    const Foam::PtrList<Foam::fiberSet>& sets,
    const bool anyFrames,
    const bool anyTheta0,
    const bool anyPinned
)
{
    using namespace Foam;

    label n = 0;
    for (const fiberSet& s : sets)
    {
        n += s.r().size();
    }

    segmentFields out;
    auto vec = [&](const char* name)
    {
        out.vectors.emplace_back(word(name), vectorField(n, Zero));
        return out.vectors.size() - 1;
    };
    const std::size_t iCentre = vec("centre");
    const std::size_t iAxis = vec("axis");
    const std::size_t iU = vec("U");
    const std::size_t iOmega = vec("omega");
    const std::size_t iX = vec("jointForce");
    const std::size_t iY = anyFrames ? vec("y") : 0;
    const std::size_t iYm = anyFrames ? vec("jointMoment") : 0;
    const std::size_t iTh = anyTheta0 ? vec("theta0") : 0;
    const std::size_t iAnchor = anyPinned ? vec("anchorForce") : 0;
    for (const word& name : labelFieldNames)
    {
        out.labels.emplace_back(name, labelField(n, 0));
    }
    for (const word& name : scalarFieldNames)
    {
        out.scalars.emplace_back(name, scalarField(n, 0));
    }
    out.cells.setSize(n);
    out.procs.setSize(n, Pstream::myProcNo());

    label k = 0;
    for (const fiberSet& s : sets)
    {
        const label N = s.nSegments();
        for (label f = 0; f < s.nFibers(); ++f)
        {
            for (label i = 0; i < N; ++i, ++k)
            {
                const label j = f*N + i;
                out.vectors[iCentre].second[k] = toVector(s.r()[j]);
                out.vectors[iAxis].second[k] = toVector(s.z()[j]);
                out.vectors[iU].second[k] = toVector(s.v()[j]);
                out.vectors[iOmega].second[k] = toVector(s.w()[j]);
                out.vectors[iX].second[k] = toVector(s.Xend()[j]);
                if (anyFrames && s.hasFrames())
                {
                    out.vectors[iY].second[k] = toVector(s.y()[j]);
                    out.vectors[iYm].second[k] = toVector(s.jointMoment()[j]);
                }
                if (anyTheta0 && s.initialEquilibrium())
                {
                    out.vectors[iTh].second[k] = toVector(s.theta0()[j]);
                }
                if (anyPinned && s.pinned() && i == 0)
                {
                    out.vectors[iAnchor].second[k] =
                        toVector(s.anchorForce()[f]);
                }
                out.labels[0].second[k] = s.index();
                out.labels[1].second[k] = s.fiberIds()[f];
                out.labels[2].second[k] = i;
                out.labels[3].second[k] = s.status()[f];
                out.scalars[0].second[k] = s.params()[i].d;
                out.scalars[1].second[k] = s.params()[i].l;
                out.scalars[2].second[k] = s.Re()[j];
                out.cells[k] = s.cells()[j];
                if (!s.procs().empty())
                {
                    out.procs[k] = s.procs()[j];
                }
            }
        }
    }
    return out;
}


// Parallel runs: every segment to the processor whose part holds it (its
// cell there is the one the owner keeps), so that each processor writes
// the segments of its part with its own cells, as decomposePar splits a
// state (docs/parallel.md section 4). Collective
void redistribute(segmentFields& f)
{
    using namespace Foam;
    const label me = Pstream::myProcNo();
    const label nProcs = Pstream::nProcs();
    List<DynamicList<label>> send(nProcs);
    forAll(f.procs, k)
    {
        send[f.procs[k]].append(k);
    }

    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
    for (label proci = 0; proci < nProcs; ++proci)
    {
        if (proci == me || send[proci].empty())
        {
            continue;
        }
        const labelList& idx = send[proci];
        UOPstream os(proci, pBufs);
        for (const auto& v : f.vectors)
        {
            os << vectorField(UIndirectList<vector>(v.second, idx));
        }
        for (const auto& v : f.scalars)
        {
            os << scalarField(UIndirectList<scalar>(v.second, idx));
        }
        for (const auto& v : f.labels)
        {
            os << labelField(UIndirectList<label>(v.second, idx));
        }
        os << labelList(UIndirectList<label>(f.cells, idx));
    }
    labelList recvSizes;
    pBufs.finishedSends(recvSizes);

    // The segments held here first (in the owner's order), then those
    // received, by sending processor
    const labelList& keep = send[me];
    for (auto& v : f.vectors)
    {
        v.second = vectorField(UIndirectList<vector>(v.second, keep));
    }
    for (auto& v : f.scalars)
    {
        v.second = scalarField(UIndirectList<scalar>(v.second, keep));
    }
    for (auto& v : f.labels)
    {
        v.second = labelField(UIndirectList<label>(v.second, keep));
    }
    f.cells = labelList(UIndirectList<label>(f.cells, keep));
    for (label proci = 0; proci < nProcs; ++proci)
    {
        if (proci == me || recvSizes[proci] == 0)
        {
            continue;
        }
        UIPstream is(proci, pBufs);
        for (auto& v : f.vectors)
        {
            v.second.append(vectorField(is));
        }
        for (auto& v : f.scalars)
        {
            v.second.append(scalarField(is));
        }
        for (auto& v : f.labels)
        {
            v.second.append(labelField(is));
        }
        f.cells.append(labelList(is));
    }
    f.procs.setSize(f.cells.size(), me);
}


// The serial order of segment values: by (setId, fiberId, segmentId),
// stable (the order of a restart's reading and of the utilities' writing)
Foam::labelList segmentKeyOrder
(
    const Foam::labelUList& setId,
    const Foam::labelUList& fiberId,
    const Foam::labelUList& segmentId
)
{
    Foam::labelList order(Foam::identity(setId.size()));
    std::stable_sort
    (
        order.begin(), order.end(),
        [&](const label a, const label b)
        {
            return setId[a] != setId[b] ? setId[a] < setId[b]
                : fiberId[a] != fiberId[b] ? fiberId[a] < fiberId[b]
                : segmentId[a] < segmentId[b];
        }
    );
    return order;
}


// a[k] = a[order[k]] (empty: nothing)
template<class Type>
void permuted(Foam::Field<Type>& a, const Foam::labelList& order)
{
    if (a.size())
    {
        a = Foam::Field<Type>(Foam::UIndirectList<Type>(a, order));
    }
}


// Stops the run: a file could not be written
void writeFailed(const Foam::fileName& file)
{
    FatalErrorInFunction
        << "Cannot write " << file << Foam::nl
        << "    Check that the folder is writable (and is a folder) and that"
        << " the disk is not full; the state of this time is incomplete and"
        << " is not restarted from" << Foam::nl << Foam::exit(Foam::FatalError);
}


// Checks a stream after writing: flushed and good, else FatalError
void checkWritten(Foam::OFstream& os, const Foam::fileName& file)
{
    if (os.good())
    {
        os.flush();
    }
    // The std stream too: raw writes (VTK) go to it directly
    if (!os.good() || !os.stdStream().good())
    {
        writeFailed(file);
    }
}


// x + 0 (a negative zero becomes +0; every other value is unchanged):
// OpenFOAM's ascii reader reads "-0" as the integer 0, so a -0 would not
// survive a restart or a reconstruction; written as 0, every written value
// reads back as written
inline Foam::scalar noNegativeZero(const Foam::scalar x)
{
    return x + 0.0;
}

inline Foam::vector noNegativeZero(const Foam::vector& v)
{
    return Foam::vector(v.x() + 0.0, v.y() + 0.0, v.z() + 0.0);
}

inline Foam::label noNegativeZero(const Foam::label i)
{
    return i;
}


// The digest of a state's values: per segment a hash of (setId, fiberId,
// segmentId) and the bits of centre, axis, U and omega as written (no
// negative zero), combined by XOR, so independent of the order of the
// segments and of how they are split over processors. A state whose fields
// read back with another digest holds other values than those it was
// written with (e.g. reconstructPar's at writePrecision)
class stateDigest
{
    std::uint64_t h_ = 0;

    static std::uint64_t mix(std::uint64_t z)
    {
        // splitmix64's finaliser
        z = (z ^ (z >> 30))*0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27))*0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    static std::uint64_t bits(const double x)
    {
        const double y = x + 0.0;
        std::uint64_t b;
        std::memcpy(&b, &y, sizeof(b));
        return b;
    }

public:

    void add
    (
        const label setId,
        const label fiberId,
        const label segmentId,
        std::initializer_list<const Foam::vector*> values
    )
    {
        std::uint64_t z = mix
        (
            0x9E3779B97F4A7C15ull
          ^ std::uint64_t(std::uint32_t(setId))
          ^ (std::uint64_t(std::uint32_t(fiberId)) << 32)
        );
        z = mix(z ^ std::uint64_t(std::uint32_t(segmentId)));
        for (const Foam::vector* v : values)
        {
            for (int c = 0; c < 3; ++c)
            {
                z = mix(z ^ bits((*v)[c]));
            }
        }
        h_ ^= z;
    }

    //- The digest of every processor's values, as a word (collective)
    word reduced() const
    {
        using namespace Foam;
        // Two 32-bit halves (a label is written as 32 bits)
        const auto xorOp = [](const label a, const label b) { return a ^ b; };
        label lo = label(std::int32_t(std::uint32_t(h_)));
        label hi = label(std::int32_t(std::uint32_t(h_ >> 32)));
        reduce(lo, xorOp);
        reduce(hi, xorOp);
        char buf[24];
        std::snprintf
        (
            buf, sizeof(buf), "x%08x%08x",
            unsigned(std::uint32_t(hi)), unsigned(std::uint32_t(lo))
        );
        return word(buf);
    }
};


// Writes one field file as regIOobject::writeObject does (header, data,
// end divider) into dir, with the given format and compression
template<class Type>
void writeFieldFile
(
    const Foam::IOobject& io,
    const Foam::Field<Type>& values,
    const Foam::fileName& dir,
    const Foam::IOstream::streamFormat fmt,
    const Foam::IOstream::compressionType cmp
)
{
    using namespace Foam;
    IOField<Type> fld(io, values);
    for (Type& x : fld)
    {
        x = noNegativeZero(x);
    }
    const fileName file(dir/io.name());
    OFstream os(file, fmt, IOstream::currentVersion, cmp);
    if (!os.good() || !fld.writeHeader(os))
    {
        writeFailed(file);
    }
    fld.writeData(os);
    IOobject::writeEndDivider(os);
    checkWritten(os, file);
}


// Writes text to file through file.tmp and a rename: whole or absent
template<class Writer>
void writeWhole(const Foam::fileName& file, Writer writer)
{
    using namespace Foam;
    const fileName tmp(file + ".tmp");
    {
        OFstream os(tmp);
        if (!os.good())
        {
            writeFailed(tmp);
        }
        writer(os);
        checkWritten(os, tmp);
    }
    if (!mv(tmp, file))
    {
        writeFailed(file);
    }
}


// Parallel runs: whether the processor's part holds no segment of the state
// (none of its field files: decomposePar writes nothing for an empty part)
bool emptyPart(const Foam::fileName& lagDir, const Foam::wordList& fields)
{
    if (!Foam::Pstream::parRun())
    {
        return false;
    }
    for (const word& f : fields)
    {
        if (f != "positions" && Foam::isFile(lagDir/f))
        {
            return false;
        }
    }
    return true;
}


// The legacy positions file "(x y z) celli" at the given precision
void writePositions
(
    const Foam::IOobject& io,
    const Foam::fileName& dir,
    const Foam::vectorField& centre,
    const Foam::labelUList& cells,
    const unsigned precision,
    const Foam::IOstream::compressionType cmp
)
{
    using namespace Foam;
    const fileName file(dir/"positions");
    OFstream os(file, IOstream::ASCII, IOstream::currentVersion, cmp);
    os.precision(precision);
    if (!os.good() || !io.writeHeader(os, "Cloud<passiveParticle>"))
    {
        writeFailed(file);
    }
    os << centre.size() << nl << token::BEGIN_LIST << nl;
    forAll(centre, i)
    {
        os << centre[i] << token::SPACE << cells[i] << nl;
    }
    os << token::END_LIST << nl;
    IOobject::writeEndDivider(os);
    checkWritten(os, file);
}


// uniform/lagrangian/<name>/cloudProperties: the legacy positions format,
// without which decomposePar and reconstructPar skip the cloud
void writeCloudProperties
(
    const Foam::objectRegistry& obr,
    const word& instance,
    const word& name,
    const Foam::fileName& uniformDir
)
{
    using namespace Foam;
    const fileName cpDir = uniformDir/"lagrangian"/name;
    if (!mkDir(cpDir) || !isDir(cpDir))
    {
        writeFailed(cpDir);
    }
    const IOobject cpIO
    (
        "cloudProperties", instance, fileName("uniform")/"lagrangian"/name,
        obr, IOobject::NO_READ, IOobject::NO_WRITE, false
    );
    writeWhole
    (
        cpDir/"cloudProperties",
        [&](OFstream& os)
        {
            cpIO.writeHeader(os, "dictionary");
            os.writeEntry("geometry", word("positions"));
            IOobject::writeEndDivider(os);
        }
    );
}


// The state dictionary <time>/uniform/<cloud>State of db (a processor of a
// decomposed case, or the case); FatalError when there is none (a write
// cut short)
Foam::dictionary readStateDict
(
    const Foam::Time& db,
    const word& cloudName,
    const word& timeName
)
{
    using namespace Foam;
    const word stateName = cloudName + "State";
    const fileName f = db.path()/timeName/"uniform"/stateName;
    if (!isFile(f, false))
    {
        FatalErrorInFunction
            << "Time " << timeName << ": no " << f << ": the fibre state there"
            << " is incomplete (a run stopped during its write); nothing"
            << " converted for this time" << nl << exit(FatalError);
    }
    const IOdictionary d
    (
        IOobject
        (
            stateName, timeName, "uniform", db,
            IOobject::MUST_READ, IOobject::NO_WRITE, false
        )
    );
    return dictionary(d);
}


// The per-segment fields of one or more written states (reconstruction and
// decomposition of a state: fiberCloud::reconstructState, decomposeState)
struct stateTable
{
    Foam::HashTable<Foam::vectorField> vectors;
    Foam::HashTable<Foam::scalarField> scalars;
    Foam::HashTable<Foam::labelField> labels;
    //- The cell of each segment (positions), through addressing if given
    Foam::labelList cells;

    //- Append the fields written at <time>/lagrangian/<cloud> of db
    void append
    (
        const Foam::Time& db,
        const word& timeName,
        const word& cloudName,
        const Foam::wordList& fields,
        const Foam::labelList* addressing
    )
    {
        using namespace Foam;
        const fileName local = fileName("lagrangian")/cloudName;
        const fileName dir = db.path()/timeName/local;
        auto io = [&](const word& f)
        {
            return IOobject
            (
                f, timeName, local, db, IOobject::MUST_READ,
                IOobject::NO_WRITE, false
            );
        };
        bool any = false;
        for (const word& f : fields)
        {
            any = any || (f != "positions" && isFile(dir/f));
        }
        if (!any)
        {
            return;     // a processor without segments (decomposePar)
        }
        for (const word& f : fields)
        {
            if (f == "positions")
            {
                continue;
            }
            if (labelFieldNames.found(f))
            {
                labels(f).append(IOField<label>(io(f)));
            }
            else if (scalarFieldNames.found(f))
            {
                scalars(f).append(IOField<scalar>(io(f)));
            }
            else
            {
                vectors(f).append(IOField<vector>(io(f)));
            }
        }
        // The cells of the legacy positions "(x y z) celli"
        const fileName posFile = dir/"positions";
        IFstream is(posFile);
        IOobject posIO(io("positions"));
        if (!is.good() || !posIO.readHeader(is))
        {
            FatalErrorInFunction
                << "Cannot read " << posFile << " (the cell of every segment,"
                << " written by the fibre cloud)" << exit(FatalError);
        }
        const label m = readLabel(is);
        is.readBegin("positions");
        for (label i = 0; i < m; ++i)
        {
            point p;
            label c;
            is >> p >> c;
            cells.append(addressing ? (*addressing)[c] : c);
        }
        is.readEnd("positions");
    }

    //- The serial order (set, fibre id, segment), after checking the
    //  number of values against the state's nValues
    Foam::labelList keyOrder
    (
        const Foam::dictionary& state,
        const word& timeName
    ) const
    {
        using namespace Foam;
        const label n = state.get<label>("nValues");
        const labelField& setId = labels["setId"];
        const labelField& fiberId = labels["fiberId"];
        const labelField& segmentId = labels["segmentId"];
        if (setId.size() != n || cells.size() != n)
        {
            FatalErrorInFunction
                << "Time " << timeName << ": the fields hold " << setId.size()
                << " segments (" << cells.size() << " positions), the state "
                << "has nValues " << n << exit(FatalError);
        }
        return segmentKeyOrder(setId, fiberId, segmentId);
    }

    //- Write the segments sub (in that order) with the cells given into
    //  <time> of db as a run writes a state: the same writers, db's format
    //  and compression, 17 digits (the caller's precisionGuard), positions
    //  at the case's precision, the state dictionary last. What was there
    //  (reconstructPar's or decomposePar's fields at writePrecision,
    //  coordinates) is replaced
    void write
    (
        const Foam::Time& db,
        const word& timeName,
        const word& cloudName,
        const Foam::wordList& fields,
        const Foam::dictionary& state,
        const Foam::labelUList& sub,
        const Foam::labelUList& subCells,
        const unsigned positionsPrecision
    ) const
    {
        using namespace Foam;
        const fileName local = fileName("lagrangian")/cloudName;
        const fileName timeDir = db.path()/timeName;
        const fileName dir = timeDir/local;
        const fileName uniformDir = timeDir/"uniform";
        const word stateName = cloudName + "State";
        rm(uniformDir/stateName);
        rmDir(dir, true);
        if (!mkDir(dir) || !mkDir(uniformDir))
        {
            writeFailed(dir);
        }
        auto wio = [&](const word& f)
        {
            return IOobject
            (
                f, timeName, local, db, IOobject::NO_READ,
                IOobject::NO_WRITE, false
            );
        };
        const IOstream::streamFormat fmt = db.writeFormat();
        const IOstream::compressionType cmp = db.writeCompression();
        for (const word& f : fields)
        {
            if (f == "positions")
            {
                continue;
            }
            if (labelFieldNames.found(f))
            {
                const labelField a(UIndirectList<label>(labels[f], sub));
                writeFieldFile(wio(f), a, dir, fmt, cmp);
            }
            else if (scalarFieldNames.found(f))
            {
                const scalarField a(UIndirectList<scalar>(scalars[f], sub));
                writeFieldFile(wio(f), a, dir, fmt, cmp);
            }
            else
            {
                const vectorField a(UIndirectList<vector>(vectors[f], sub));
                writeFieldFile(wio(f), a, dir, fmt, cmp);
            }
        }
        writePositions
        (
            wio("positions"), dir,
            vectorField(UIndirectList<vector>(vectors["centre"], sub)),
            subCells, positionsPrecision, cmp
        );
        writeCloudProperties(db, timeName, cloudName, uniformDir);
        writeWhole
        (
            uniformDir/stateName,
            [&](OFstream& os)
            {
                const IOobject stateIO
                (
                    stateName, timeName, "uniform", db,
                    IOobject::NO_READ, IOobject::NO_WRITE, false
                );
                stateIO.writeHeader(os, "dictionary");
                state.write(os, false);
                IOobject::writeEndDivider(os);
            }
        );
    }
};


// The value of an entry as one line of text, numbers with the given
// significant digits (17: exact)
Foam::string entryText(const Foam::entry& e, const unsigned digits = 17)
{
    Foam::OStringStream os;
    os.precision(digits);
    if (e.isDict())
    {
        e.dict().write(os, false);
    }
    else
    {
        const Foam::ITstream& is = e.stream();
        forAll(is, i)
        {
            os << (i ? " " : "") << is[i];
        }
    }
    Foam::string s(os.str());
    s.replaceAll("\n", " ");
    return s;
}


// Every entry path below which a and b differ: "path: was A, now B"
void differences
(
    const Foam::dictionary& a,
    const Foam::dictionary& b,
    const Foam::string& path,
    Foam::DynamicList<std::pair<Foam::string, Foam::string>>& out
)
{
    using namespace Foam;
    wordList keys(a.toc());
    for (const word& k : b.toc())
    {
        if (!keys.found(k))
        {
            keys.append(k);
        }
    }
    for (const word& k : keys)
    {
        const entry* ea = a.findEntry(k, keyType::LITERAL);
        const entry* eb = b.findEntry(k, keyType::LITERAL);
        const string p(path.empty() ? string(k) : string(path + "." + k));
        if (ea && eb && ea->isDict() && eb->isDict())
        {
            differences(ea->dict(), eb->dict(), p, out);
            continue;
        }
        const string ta(ea ? entryText(*ea) : string("(absent)"));
        const string tb(eb ? entryText(*eb) : string("(absent)"));
        if (ta != tb)
        {
            // Shown with 6 digits where these differ
            const string sa(ea ? entryText(*ea, 6) : ta);
            const string sb(eb ? entryText(*eb, 6) : tb);
            const bool shortOk = sa != sb;
            out.append
            (
                std::make_pair
                (
                    p,
                    string
                    (
                        "was " + (shortOk ? sa : ta) + ", now "
                      + (shortOk ? sb : tb)
                    )
                )
            );
        }
    }
}

// The arrays of a VTK XML PolyData file, written as raw appended binary data
// (each block: a UInt64 byte count, then the values; native byte order)
class appendedArrays
{
    struct array
    {
        int group;              // the element it belongs to
        std::string xml;        // the DataArray element
        std::string pxml;       // its PDataArray (a .pvtp)
        std::string bytes;      // header and values
    };

    //- Every array, in the order of the appended data
    std::vector<array> arrays_;

    std::size_t offset_ = 0;

    //- One element of the arrays of a group: DataArray (a piece) or
    //  PDataArray (parallel) entries
    void section
    (
        std::ostream& out,
        const char* tag,
        const char* attr,
        const int group,
        const bool parallel
    ) const
    {
        out << "<" << tag << attr << ">\n";
        for (const array& x : arrays_)
        {
            if (x.group == group)
            {
                out << (parallel ? x.pxml : x.xml) << "\n";
            }
        }
        out << "</" << tag << ">\n";
    }

public:

    enum { pointData, cellData, points, lines };

    template<class T>
    void add
    (
        const int group,
        const std::string& name,
        const char* type,
        const int nComponents,
        const std::vector<T>& values
    )
    {
        array a;
        a.group = group;
        a.xml = std::string("<DataArray type=\"") + type + "\" Name=\"" + name
          + "\" NumberOfComponents=\"" + std::to_string(nComponents)
          + "\" format=\"appended\" offset=\"" + std::to_string(offset_)
          + "\"/>";
        a.pxml = std::string("<PDataArray type=\"") + type + "\" Name=\""
          + name + "\" NumberOfComponents=\"" + std::to_string(nComponents)
          + "\"/>";
        const uint64_t n = values.size()*sizeof(T);
        a.bytes.resize(sizeof(n) + n);
        std::memcpy(&a.bytes[0], &n, sizeof(n));
        if (n)
        {
            std::memcpy(&a.bytes[sizeof(n)], values.data(), n);
        }
        offset_ += a.bytes.size();
        arrays_.push_back(std::move(a));
    }

    void write(Foam::OFstream& os, const std::size_t nPoints, const std::size_t nLines) const
    {
        const uint16_t one = 1;
        const bool little = *reinterpret_cast<const char*>(&one) == 1;
        std::ostream& out = os.stdStream();
        out << "<?xml version=\"1.0\"?>\n"
            << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\""
            << (little ? "LittleEndian" : "BigEndian")
            << "\" header_type=\"UInt64\">\n<PolyData>\n"
            << "<Piece NumberOfPoints=\"" << nPoints << "\" NumberOfVerts=\"0\""
            << " NumberOfLines=\"" << nLines << "\" NumberOfStrips=\"0\""
            << " NumberOfPolys=\"0\">\n";
        section(out, "PointData", " Scalars=\"Re\" Vectors=\"U\"", pointData, false);
        section(out, "CellData", " Scalars=\"fiberId\"", cellData, false);
        section(out, "Points", "", points, false);
        section(out, "Lines", "", lines, false);
        out << "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
        for (const array& x : arrays_)
        {
            out.write(x.bytes.data(), x.bytes.size());
        }
        out << "\n</AppendedData>\n</VTKFile>\n";
    }

    //- The .pvtp of a parallel write: the arrays (of any piece: every
    //  processor writes the same arrays) and the pieces' file names
    void writeParallel
    (
        Foam::OFstream& os,
        const std::vector<std::string>& pieces
    ) const
    {
        std::ostream& out = os.stdStream();
        out << "<?xml version=\"1.0\"?>\n"
            << "<VTKFile type=\"PPolyData\" version=\"1.0\">\n"
            << "<PPolyData GhostLevel=\"0\">\n";
        section(out, "PPointData", " Scalars=\"Re\" Vectors=\"U\"", pointData, true);
        section(out, "PCellData", " Scalars=\"fiberId\"", cellData, true);
        section(out, "PPoints", "", points, true);
        for (const std::string& p : pieces)
        {
            out << "<Piece Source=\"" << p << "\"/>\n";
        }
        out << "</PPolyData>\n</VTKFile>\n";
    }
};

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

bool Foam::fiberCloud::stateExists(const word& timeName) const
{
    const fileName timeDir = mesh_.time().path()/timeName;
    const fileName lagDir = timeDir/"lagrangian"/name_;
    const fileName stateFile = timeDir/"uniform"/(name_ + "State");
    const bool written = isFile(timeDir/"uniform"/"time");

    // Why the state is not complete, empty when it is
    string missing;
    bool noFibreOutput = false;
    if (isFile(stateFile, false))
    {
        const IOdictionary state
        (
            IOobject
            (
                name_ + "State", timeName, "uniform", mesh_,
                IOobject::MUST_READ, IOobject::NO_WRITE, false
            )
        );
        if
        (
            state.getOrDefault<label>("stateVersion", 0) != stateVersion
         || !state.found("fields")
         || !state.found("nValues")
        )
        {
            missing =
                "its " + stateFile.name() + " has no stateVersion "
              + Foam::name(stateVersion) + " with nValues and fields (not"
                " written by this version of the solver)";
        }
        else if (!emptyPart(lagDir, state.get<wordList>("fields")))
        {
            // positions is for display only (decomposePar writes
            // coordinates instead): the restart reads centre
            for (const word& f : state.get<wordList>("fields"))
            {
                if (f != "positions" && !isFile(lagDir/f))
                {
                    missing = "no field file " + lagDir/f;
                    break;
                }
            }
        }
        if (missing.empty())
        {
            return true;
        }
    }
    else
    {
        const bool partial = isDir(lagDir)
            && !readDir(lagDir, fileName::FILE).empty();
        if (!written && !partial)
        {
            // The user's initial conditions: the sets come from the
            // dictionary
            return false;
        }
        missing = "no " + stateFile;
        noFibreOutput = !partial;
    }

    FatalErrorInFunction
        << "Start time " << timeName << ": the folder " << timeDir
        << (written ? " was written by a run" : " holds fibre output")
        << " but has no complete state of the fibre cloud " << name_
        << " (" << missing.c_str() << "): a run stopped during its write,"
        << " or files were removed" << nl
        << "    Remove the folder (rm -r " << timeDir << "), or start from an"
        << " earlier written time or from the initial conditions"
        << " (startFrom/startTime in system/controlDict)" << nl
        << (
               noFibreOutput
             ? "    To add fibres to a flow computed without them, copy its"
               " fields (U, p, phi) into a time folder without uniform/ and"
               " start from it\n"
             : ""
           )
        << exit(FatalError);
    return false;
}


void Foam::fiberCloud::checkInput
(
    const dictionary& stateInput,
    const word& timeName
) const
{
    const dictionary& dict = dictPtr_();
    const fileName stateFile = timeName/"uniform"/(name_ + "State");
    DynamicList<string> errors;
    DynamicList<string> warnings;

    // Entries outside the sets: warnings
    {
        dictionary a(stateInput), b(dict);
        for (dictionary* d : {&a, &b})
        {
            d->remove("fiberSets");
            d->remove("fiberDefaults");
        }
        DynamicList<std::pair<string, string>> diff;
        differences(a, b, "", diff);
        for (const auto& d : diff)
        {
            warnings.append(d.first + ": " + d.second);
        }
    }

    // The sets, merged with fiberDefaults
    const wordList before(stateInput.subDict("fiberSets").toc());
    const wordList now(dict.subDict("fiberSets").toc());
    if (before != now)
    {
        OStringStream a, b;
        a << flatOutput(before);
        b << flatOutput(now);
        errors.append
        (
            "fiberSets: the sets were " + a.str() + ", now " + b.str()
        );
    }
    for (const word& name : now)
    {
        if (!before.found(name))
        {
            continue;
        }
        DynamicList<std::pair<string, string>> diff;
        differences
        (
            setDictionary(stateInput, name), setDictionary(dict, name),
            "fiberSets." + name, diff
        );
        for (const auto& d : diff)
        {
            // fiberSets.<set>.<entry>...: the entry decides
            const string rest(d.first.substr(11 + name.size()));
            const word key(rest.substr(0, rest.find('.')));
            (stateDefiningEntries.found(key) ? errors : warnings).append
            (
                d.first + ": " + d.second
            );
        }
    }

    for (const string& w : warnings)
    {
        fiberInput::warning
        (
            dict,
            "Restart from " + timeName + ": the dictionary changed since the"
            " state was written, " + w + "; the run uses the new value"
        );
    }
    if (errors.size())
    {
        OStringStream list;
        for (const string& e : errors)
        {
            list<< "    " << e.c_str() << nl;
        }
        FatalIOErrorInFunction(dict)
            << "Restart from " << timeName << ": the fibre sets of "
            << dict.name() << " no longer match the state written at "
            << timeName << " (" << stateFile << "):" << nl
            << list.str().c_str()
            << "    Set names, segments, l and the initial conditions (shape,"
            << " direction, angle, normal, file, placement, initialVelocity)"
            << " define the written state. Restore these entries to continue"
            << " from " << timeName << ", or start the edited case from the"
            << " initial conditions (startFrom startTime; with a start time"
            << " without fibre state, e.g. 0; the later times are"
            << " overwritten)" << nl << exit(FatalIOError);
    }
}


void Foam::fiberCloud::checkDecomposition
(
    const dictionary& state,
    const word& timeName,
    const label asWritten
) const
{
    // A state written before nProcessors and digest: nothing to compare
    label written = 0;
    if (!state.readIfPresent("nProcessors", written))
    {
        return;
    }
    const label reading = Pstream::nProcs();
    const fileName root = mesh_.time().rootPath()/mesh_.time().globalCaseName();
    const word stateName = name_ + "State";

    // An undecomposed time made by reconstructPar from a parallel write:
    // reconstructPar copies processor0's state dictionary whatever the
    // other processors wrote, so every processor's piece must be complete
    // (its state dictionary written last, and its field files)
    if (!Pstream::parRun() && written > 1 && isDir(root/"processor0"/timeName))
    {
        const wordList fields(state.get<wordList>("fields"));
        for (label proci = 0; proci < written; ++proci)
        {
            const fileName dir =
                root/("processor" + Foam::name(proci))/timeName;
            string missing;
            if (!isDir(dir))
            {
                missing = "no folder " + dir;
            }
            else if (!isFile(dir/"uniform"/stateName, false))
            {
                missing = "no " + dir/"uniform"/stateName;
            }
            else
            {
                const fileName lag = dir/"lagrangian"/name_;
                bool any = false;
                for (const word& f : fields)
                {
                    any = any || (f != "positions" && isFile(lag/f));
                }
                for (const word& f : fields)
                {
                    if (any && f != "positions" && !isFile(lag/f))
                    {
                        missing = "no field file " + lag/f;
                        break;
                    }
                }
            }
            if (!missing.empty())
            {
                FatalIOErrorInFunction(state)
                    << "Restart from " << timeName << ": the fibre state "
                    << state.name() << " was written by " << written
                    << " processors and merged by reconstructPar, but the"
                    << " piece of processor" << proci << " is incomplete ("
                    << missing.c_str() << "): a run stopped during its write"
                    << " (reconstructPar copies processor0's state dictionary"
                    << " whatever the others wrote)" << nl
                    << "    Remove the time (rm -r " << root/timeName << " "
                    << root/"processor*"/timeName << "), or restart from an"
                    << " earlier written time" << nl << exit(FatalIOError);
            }
        }
    }

    // Values other than those written: fields that reconstructPar or
    // decomposePar rewrote at writePrecision (or that were edited). The
    // state is complete and consistent, so a warning: the run continues
    // from the values read, not on the written trajectory bit for bit
    if (asWritten != 0)
    {
        return;
    }
    OStringStream msg;
    msg << "Restart from " << timeName << ": the fibre fields of "
        << (mesh_.time().path()/timeName/"lagrangian"/name_).c_str()
        << " are not the values the state " << timeName << "/uniform/"
        << stateName << " was written with (its digest differs); the state"
        << " was written by " << written << " processor"
        << (written == 1 ? "" : "s") << " and is read by " << reading
        << (reading == 1 ? " (serial)" : "") << ": ";
    if (reading == 1 && written > 1)
    {
        msg << "the fields were merged by reconstructPar, which writes them"
            << " at the case's writePrecision";
    }
    else if (reading > 1 && written != reading)
    {
        msg << "the fields were split by decomposePar, which writes them at"
            << " the case's writePrecision";
    }
    else
    {
        msg << "the fields were rewritten since (by reconstructPar and"
            << " decomposePar at the case's writePrecision, or edited)";
    }
    msg << " (" << IOstream::defaultPrecision() << " significant digits here,"
        << " the cloud writes 17), so the run does not continue the"
        << " trajectory bit for bit (docs/parallel.md). ";
    if (reading == 1 && written > 1)
    {
        msg << "To continue it, run reconstructFiberCloud -time " << timeName
            << " (it rewrites them exactly from the processors' state), then"
            << " restart";
    }
    else if (reading > 1 && written != reading)
    {
        msg << "To continue it, run decomposeFiberCloud -time " << timeName
            << " (it rewrites them exactly from the case's state), then"
            << " restart";
    }
    else
    {
        msg << "To continue it, rewrite them exactly from a complete state:"
            << " reconstructFiberCloud -time " << timeName << " from the"
            << " processors' state, decomposeFiberCloud -time " << timeName
            << " from the case's";
    }
    fiberInput::warning(state, msg.str());
}


void Foam::fiberCloud::writeStateTo(const fileName& timeDir) const
{
    // 17 significant digits: a restart continues the same trajectory
    precisionGuard guard(17);

    const Time& runTime = mesh_.time();
    const word instance = timeDir.name();
    const fileName local = fileName("lagrangian")/name_;
    const fileName dir = timeDir/local;
    const fileName uniformDir = timeDir/"uniform";
    const fileName stateFile = uniformDir/(name_ + "State");

    if (!mkDir(dir) || !isDir(dir))
    {
        writeFailed(dir);
    }
    if (!mkDir(uniformDir) || !isDir(uniformDir))
    {
        writeFailed(uniformDir);
    }
    // The old state of this folder is gone before the new one is written:
    // the state is complete only once its dictionary is back
    rm(stateFile);
    rm(stateFile + ".gz");

    segmentFields fields =
        collect(sets_, anyFrames_, anyTheta0_, anyPinned_);
    if (Pstream::parRun())
    {
        redistribute(fields);
    }
    const label n = fields.cells.size();
    const wordList names = fields.names();
    for (const word& f : optionalFieldNames)
    {
        if (!names.found(f))
        {
            rm(dir/f);
            rm(dir/f + ".gz");
        }
    }

    auto io = [&](const word& field)
    {
        return IOobject
        (
            field, instance, local, mesh_, IOobject::NO_READ,
            IOobject::NO_WRITE, false
        );
    };
    const IOstream::streamFormat fmt = runTime.writeFormat();
    const IOstream::compressionType cmp = runTime.writeCompression();
    for (const auto& f : fields.vectors)
    {
        writeFieldFile(io(f.first), f.second, dir, fmt, cmp);
    }
    for (const auto& f : fields.labels)
    {
        writeFieldFile(io(f.first), f.second, dir, fmt, cmp);
    }
    for (const auto& f : fields.scalars)
    {
        writeFieldFile(io(f.first), f.second, dir, fmt, cmp);
    }

    // Legacy positions "(x y z) celli", which ParaView's reader needs: for
    // display only (a restart reads centre), so ascii at the case's
    // writePrecision and with its writeCompression (positions.gz)
    writePositions
    (
        io("positions"), dir, fields.vectors[0].second, fields.cells,
        guard.previous(), cmp
    );

    writeCloudProperties(mesh_, instance, name_, uniformDir);

    // Last: the state dictionary, which makes the state complete. Global
    // counts (the same dictionary on every processor of a parallel run:
    // reconstructPar copies processor0's)
    dictionary state;
    state.add("stateVersion", stateVersion);
    wordList setNames(sets_.size());
    forAll(sets_, si)
    {
        setNames[si] = sets_[si].name();
    }
    state.add("sets", setNames);
    state.add("nValues", returnReduce(n, sumOp<label>()));
    // The decomposition the fields are written for (1: serial) and the
    // digest of their values: a restart from fields that another tool
    // rewrote (reconstructPar, decomposePar) is told apart
    // (checkDecomposition)
    state.add("nProcessors", Pstream::nProcs());
    {
        stateDigest digest;
        for (label k = 0; k < n; ++k)
        {
            digest.add
            (
                fields.labels[0].second[k], fields.labels[1].second[k],
                fields.labels[2].second[k],
                {
                    &fields.vectors[0].second[k], &fields.vectors[1].second[k],
                    &fields.vectors[2].second[k], &fields.vectors[3].second[k]
                }
            );
        }
        state.add("digest", digest.reduced());
    }
    wordList fileNames(names);
    fileNames.append("positions");
    state.add("fields", fileNames);
    for (const fiberSet& s : sets_)
    {
        dictionary sd;
        sd.add("fibers", returnReduce(s.nFibers(), sumOp<label>()));
        sd.add("segments", s.nSegments());
        sd.add("nRemoved", returnReduce(s.nRemoved(), sumOp<label>()));
        sd.add("nEscaped", returnReduce(s.nEscaped(), sumOp<label>()));
        sd.add("nextId", returnReduce(s.nextId(), maxOp<label>()));
        // Which per-segment state the restart reads back (section 9)
        sd.add("frames", s.hasFrames());
        sd.add("theta0", s.initialEquilibrium());
        // Counts per patch, with patchInteraction (docs/model.md 11)
        patchInteraction_->writeState(s.index(), sd);
        state.add(s.name(), sd);
    }
    state.add
    (
        "inputDictionary", static_cast<const dictionary&>(dictPtr_())
    );

    const IOobject stateIO
    (
        name_ + "State", instance, "uniform", mesh_,
        IOobject::NO_READ, IOobject::NO_WRITE, false
    );
    writeWhole
    (
        stateFile,
        [&](OFstream& os)
        {
            stateIO.writeHeader(os, "dictionary");
            state.write(os, false);
            IOobject::writeEndDivider(os);
        }
    );
}


void Foam::fiberCloud::readState(const word& timeName)
{
    const fileName local = fileName("lagrangian")/name_;
    const fileName dir = mesh_.time().path()/timeName/local;

    const IOdictionary state
    (
        IOobject
        (
            name_ + "State", timeName, "uniform", mesh_,
            IOobject::MUST_READ, IOobject::NO_WRITE, false
        )
    );

    // The dictionary against the one the state was computed with
    checkInput(state.subDict("inputDictionary"), timeName);

    const wordList names(state.get<wordList>("sets"));
    const label n = state.get<label>("nValues");
    const wordList fields(state.get<wordList>("fields"));

    // Every field of the state, each with nValues values
    auto io = [&](const word& field)
    {
        return IOobject
        (
            field, timeName, local, mesh_,
            IOobject::MUST_READ, IOobject::NO_WRITE, false
        );
    };
    HashPtrTable<IOField<vector>> vectors;
    HashPtrTable<IOField<label>> labels;
    HashPtrTable<IOField<scalar>> scalars;
    auto damaged = [&](const word& f, const string& what)
    {
        FatalErrorInFunction
            << "Start time " << timeName << ": " << dir/f << " " << what.c_str()
            << ": the state is incomplete or damaged" << nl
            << "    Remove the folder (rm -r " << mesh_.time().path()/timeName
            << "), or start from an earlier written time or from the"
            << " initial conditions (startFrom/startTime in"
            << " system/controlDict)" << nl << exit(FatalError);
    };
    // The values of this processor (all of them in serial): the same number
    // in every field, nValues in all
    label m = -1;
    word mField;
    const bool empty = emptyPart(dir, fields);
    for (const word& f : fields)
    {
        if (f == "positions")
        {
            continue;
        }
        if (empty)
        {
            // No segment in this processor's part
            IOobject noRead(io(f));
            noRead.readOpt() = IOobject::NO_READ;
            if (labelFieldNames.found(f))
            {
                labels.set(f, new IOField<label>(noRead, label(0)));
            }
            else if (scalarFieldNames.found(f))
            {
                scalars.set(f, new IOField<scalar>(noRead, label(0)));
            }
            else
            {
                vectors.set(f, new IOField<vector>(noRead, label(0)));
            }
            m = 0;
            mField = f;
            continue;
        }
        // A truncated file is a parse error: reported as a damaged state
        label size = n;
        const bool throwingIO = FatalIOError.throwExceptions();
        const bool throwing = FatalError.throwExceptions();
        string failure;
        try
        {
            if (labelFieldNames.found(f))
            {
                labels.set(f, new IOField<label>(io(f)));
                size = labels[f]->size();
            }
            else if (scalarFieldNames.found(f))
            {
                scalars.set(f, new IOField<scalar>(io(f)));
                size = scalars[f]->size();
            }
            else
            {
                vectors.set(f, new IOField<vector>(io(f)));
                size = vectors[f]->size();
            }
        }
        catch (const Foam::error& err)
        {
            failure = "cannot be read (" + err.message() + ")";
            failure.replaceAll("\n", " ");
        }
        FatalIOError.throwExceptions(throwingIO);
        FatalError.throwExceptions(throwing);
        if (!failure.empty())
        {
            damaged(f, failure);
        }
        if (!Pstream::parRun() && size != n)
        {
            damaged
            (
                f,
                "has " + Foam::name(size) + " values, the state "
              + state.objectPath() + " has nValues " + Foam::name(n)
            );
        }
        if (m >= 0 && size != m)
        {
            damaged
            (
                f,
                "has " + Foam::name(size) + " values, " + mField + " "
              + Foam::name(m)
            );
        }
        if (m < 0)
        {
            m = size;
            mField = f;
        }
    }
    if (Pstream::parRun())
    {
        const label total = returnReduce(max(m, label(0)), sumOp<label>());
        if (total != n)
        {
            damaged
            (
                mField,
                "and the same field of the other processors have "
              + Foam::name(total) + " values, the state "
              + state.objectPath() + " has nValues " + Foam::name(n)
            );
        }
    }
    for (const word f : {"centre", "axis", "U", "omega"})
    {
        if (!vectors.found(f))
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ": the state has no field "
                << f << nl << exit(FatalIOError);
        }
    }
    for (const word& f : labelFieldNames)
    {
        if (!labels.found(f))
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ": the state has no field "
                << f << nl << exit(FatalIOError);
        }
    }
    // Frames and equilibrium rotations (section 9), when written
    const IOField<vector>* yPtr =
        anyFrames_ && vectors.found("y") ? vectors["y"] : nullptr;
    const IOField<vector>* theta0Ptr =
        anyTheta0_ && vectors.found("theta0") ? vectors["theta0"] : nullptr;

    if (names.size() != sets_.size())
    {
        FatalIOErrorInFunction(state)
            << "Restart from " << timeName << ": the state has the fibre sets "
            << flatOutput(names) << " but fiberSets has " << sets_.size()
            << " sets" << nl << exit(FatalIOError);
    }
    labelList nSegments(names.size(), 1);
    for (const fiberSet& s : sets_)
    {
        const label si = names.find(s.name());
        if (si < 0)
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ": fibre set " << s.name()
                << " is not in the written state (sets "
                << flatOutput(names) << ")" << nl << exit(FatalIOError);
        }
        nSegments[si] = s.nSegments();
    }

    // The segments by (setId, fiberId, segmentId): the order of a serial
    // write. A reconstructed or decomposed state holds them in another
    // order (split by processor part); in parallel, whole fibres are
    // regrouped on the processor that read their segment 0
    // (fiberExchange::regroup)
    vectorField centreIn(*vectors["centre"]);
    vectorField axisIn(*vectors["axis"]);
    vectorField UIn(*vectors["U"]);
    vectorField omegaIn(*vectors["omega"]);
    labelField setId(*labels["setId"]);
    labelField fiberId(*labels["fiberId"]);
    labelField segmentId(*labels["segmentId"]);
    labelField status(*labels["status"]);
    vectorField yF(yPtr ? vectorField(*yPtr) : vectorField());
    vectorField theta0F(theta0Ptr ? vectorField(*theta0Ptr) : vectorField());

    if (!Pstream::parRun())
    {
        const labelList order(segmentKeyOrder(setId, fiberId, segmentId));
        permuted(centreIn, order); permuted(axisIn, order);
        permuted(UIn, order); permuted(omegaIn, order);
        permuted(setId, order); permuted(fiberId, order);
        permuted(segmentId, order); permuted(status, order);
        permuted(yF, order); permuted(theta0F, order);
    }
    else
    {
        const fiberExchange exchange(mesh_);
        const bool hasY = yPtr, hasTh = theta0Ptr;
        List<labelList> L(setId.size());
        List<scalarList> S(setId.size());
        forAll(L, k)
        {
            L[k] = labelList({setId[k], fiberId[k], segmentId[k], status[k]});
            DynamicList<scalar> v(18);
            for (const vector* a : {&centreIn[k], &axisIn[k], &UIn[k], &omegaIn[k]})
            {
                v.append(a->x()); v.append(a->y()); v.append(a->z());
            }
            if (hasY)
            {
                v.append(yF[k].x()); v.append(yF[k].y()); v.append(yF[k].z());
            }
            if (hasTh)
            {
                v.append(theta0F[k].x()); v.append(theta0F[k].y());
                v.append(theta0F[k].z());
            }
            S[k].transfer(v);
        }
        List<labelList> Lout;
        List<scalarList> Sout;
        exchange.regroup(nSegments, L, S, Lout, Sout);
        const label nk = Lout.size();
        centreIn.setSize(nk); axisIn.setSize(nk); UIn.setSize(nk);
        omegaIn.setSize(nk); setId.setSize(nk); fiberId.setSize(nk);
        segmentId.setSize(nk); status.setSize(nk);
        yF.setSize(hasY ? nk : 0);
        theta0F.setSize(hasTh ? nk : 0);
        forAll(Lout, k)
        {
            setId[k] = Lout[k][0];
            fiberId[k] = Lout[k][1];
            segmentId[k] = Lout[k][2];
            status[k] = Lout[k][3];
            const scalarList& v = Sout[k];
            auto vec = [&v](const label j) { return vector(v[j], v[j+1], v[j+2]); };
            centreIn[k] = vec(0);
            axisIn[k] = vec(3);
            UIn[k] = vec(6);
            omegaIn[k] = vec(9);
            if (hasY)
            {
                yF[k] = vec(12);
            }
            if (hasTh)
            {
                theta0F[k] = vec(hasY ? 15 : 12);
            }
        }
    }
    const vectorField& centre = centreIn;
    const vectorField& axis = axisIn;
    const vectorField& U = UIn;
    const vectorField& omega = omegaIn;
    const label nLocal = setId.size();

    for (fiberSet& s : sets_)
    {
        const label si = names.find(s.name());   // found: checked above
        const label N = s.nSegments();
        const dictionary& sd = state.subDict(s.name());
        if (sd.get<label>("segments") != N)
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ", fibre set " << s.name()
                << ": the state has " << sd.get<label>("segments")
                << " segments per fibre, the set " << N << nl
                << exit(FatalIOError);
        }

        // The counters of the set: counts of fibres and an id, >= 0
        for (const word key : {"fibers", "nRemoved", "nEscaped", "nextId"})
        {
            const label c = sd.get<label>(key);
            if (c < 0)
            {
                FatalIOErrorInFunction(state)
                    << "Restart from " << timeName << ": "
                    << state.objectPath() << ": entry " << s.name() << "."
                    << key << " = " << c << ": must be >= 0 (a count of"
                    << " fibres" << (key == "nextId" ? ", the next id" : "")
                    << "): the state is damaged" << nl << exit(FatalIOError);
            }
        }

        // The fibre ids of the set: unique, and below nextId (the next
        // injected fibre's id). Whole fibres are held by one processor here
        {
            DynamicList<label> local;
            for (label k = 0; k < nLocal; ++k)
            {
                if (setId[k] == si && segmentId[k] == 0)
                {
                    local.append(fiberId[k]);
                }
            }
            List<labelList> all(Pstream::nProcs());
            all[Pstream::myProcNo()] = local;
            Pstream::gatherList(all);
            Pstream::scatterList(all);
            labelList ids
            (
                ListListOps::combine<labelList>(all, accessOp<labelList>())
            );
            Foam::sort(ids);
            forAll(ids, j)
            {
                label n = 1;
                while (j + n < ids.size() && ids[j + n] == ids[j])
                {
                    ++n;
                }
                if (n > 1 || ids[j] < 0)
                {
                    FatalIOErrorInFunction(state)
                        << "Restart from " << timeName << ": "
                        << dir/"fiberId" << ": set " << s.name()
                        << ": fibre id " << ids[j] << " is held by " << n
                        << " fibres (ids are unique and >= 0 in a set): the"
                        << " state is damaged" << nl << exit(FatalIOError);
                }
            }
            const label maxId = ids.empty() ? -1 : ids.last();
            if (sd.get<label>("nextId") <= maxId)
            {
                FatalIOErrorInFunction(state)
                    << "Restart from " << timeName << ": "
                    << state.objectPath() << ": entry " << s.name()
                    << ".nextId = " << sd.get<label>("nextId") << ": must be > "
                    << maxId << ", the largest fibre id of the set (the next"
                    << " injected fibre takes nextId): the state is damaged"
                    << nl << exit(FatalIOError);
            }
        }

        // y and theta0 of this set: written for it and used by the set
        const vectorField* yIn =
            s.hasFrames() && sd.get<bool>("frames") && yPtr ? &yF : nullptr;
        const vectorField* theta0In =
            s.initialEquilibrium() && sd.get<bool>("theta0") && theta0Ptr
          ? &theta0F : nullptr;
        if (s.initialEquilibrium() && !theta0In)
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ", fibre set " << s.name()
                << ": 'equilibrium initial' needs the equilibrium rotations"
                << " theta0 of the fibres' initial shapes, which the state"
                << " does not have (no field " << local/"theta0" << " for"
                << " this set)" << nl
                << "    Restart from a state written with equilibrium"
                << " initial, or start from the initial shapes" << nl
                << exit(FatalIOError);
        }
        if (s.hasFrames() && !yIn)
        {
            Info<< "    Restart: fibre set " << s.name() << " has no frames y"
                << " in the state: parallel-transported frames (docs/model.md"
                << " 9.1)" << endl;
        }

        std::vector<foamfiber::Vec3> r, z, v, w, y, th0;
        DynamicList<label> ids, st;
        for (label k = 0; k < nLocal; ++k)
        {
            if (setId[k] != si)
            {
                continue;
            }
            const label i = segmentId[k];
            if (i != label(r.size() % N))
            {
                FatalIOErrorInFunction(state)
                    << "Restart from " << timeName << ", set " << s.name()
                    << ", fibre " << fiberId[k] << ": segment " << i
                    << " out of order (" << N << " segments per fibre)"
                    << nl << exit(FatalIOError);
            }
            if (i == 0)
            {
                if
                (
                    status[k] != fiberSet::FREE
                 && status[k] != fiberSet::STUCK
                )
                {
                    FatalIOErrorInFunction(state)
                        << "Restart from " << timeName << ": "
                        << dir/"status" << ": set " << s.name() << ", fibre "
                        << fiberId[k] << ": status " << status[k]
                        << "; allowed: " << label(fiberSet::FREE) << " (free)"
                        << " or " << label(fiberSet::STUCK) << " (stuck):"
                        << " the state is damaged" << nl << exit(FatalIOError);
                }
                ids.append(fiberId[k]);
                st.append(status[k]);
            }
            r.push_back(toVec3(centre[k]));
            z.push_back(toVec3(axis[k]));
            v.push_back(toVec3(U[k]));
            w.push_back(toVec3(omega[k]));
            if (yIn)
            {
                // A frame axis: unit and perpendicular to z (section 9.1)
                const foamfiber::Vec3 yk = toVec3((*yIn)[k]);
                if
                (
                    !(mag(yk.norm() - 1) < 1e-6)
                 || !(mag(yk.dot(z.back())) < 1e-6)
                )
                {
                    FatalIOErrorInFunction(state)
                        << "Restart from " << timeName << ", set " << s.name()
                        << ", fibre " << fiberId[k] << ", segment " << i
                        << ": y = " << (*yIn)[k] << " is not a unit vector"
                        << " perpendicular to the axis " << axis[k] << nl
                        << exit(FatalIOError);
                }
                y.push_back(yk);
            }
            if (theta0In)
            {
                th0.push_back(toVec3((*theta0In)[k]));
            }
        }
        const label nSegRead =
            returnReduce(label(r.size()), sumOp<label>());
        if
        (
            nSegRead % N != 0
         || nSegRead/N != sd.get<label>("fibers")
        )
        {
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ", set " << s.name()
                << ": the fields hold " << nSegRead << " segments,"
                << " the state " << sd.get<label>("fibers") << " fibres of "
                << N << " segments: the state is damaged" << nl
                << exit(FatalIOError);
        }
        // The geometry: unit axes and closed joints, as the cloud writes
        // them (to round-off; docs/model.md section 7), within
        // stateTolerance (room for a state written at 6 digits, and for
        // scheme thesis, whose |z| drifts)
        for (std::size_t f = 0; f*N < r.size(); ++f)
        {
            const label id = ids[f];
            for (label i = 0; i < N; ++i)
            {
                const scalar len = z[f*N + i].norm();
                if (!(mag(len - 1) <= stateTolerance))
                {
                    FatalIOErrorInFunction(state)
                        << "Restart from " << timeName << ": " << dir/"axis"
                        << ": set " << s.name() << ", fibre " << id
                        << ", segment " << i << ": the axis has length "
                        << len << ", not a unit vector (tolerance "
                        << stateTolerance << "): the state is damaged" << nl
                        << exit(FatalIOError);
                }
            }
            for (label i = 0; i + 1 < N; ++i)
            {
                const scalar la = s.params()[i].l, lb = s.params()[i+1].l;
                const foamfiber::Vec3 E =
                    r[f*N + i] + 0.5*la*z[f*N + i].normalized();
                const foamfiber::Vec3 P =
                    r[f*N + i + 1] - 0.5*lb*z[f*N + i + 1].normalized();
                const scalar gap = (P - E).norm();
                const scalar lMean = 0.5*(la + lb);
                if (!(gap <= stateTolerance*lMean))
                {
                    FatalIOErrorInFunction(state)
                        << "Restart from " << timeName << ": "
                        << dir/"centre" << ": set " << s.name() << ", fibre "
                        << id << ": joint " << i << " (between segments " << i
                        << " and " << i + 1 << ") is open by " << gap
                        << " m = " << gap/lMean << " segment lengths"
                        << " (tolerance " << stateTolerance << " of the mean"
                        << " segment length): the centres and axes do not"
                        << " form a chain; the state is damaged" << nl
                        << exit(FatalIOError);
                }
            }
        }

        // The counters are global: held by the master in a parallel run
        const bool master = Pstream::master();
        s.setState
        (
            ids, st, std::move(r), std::move(z), std::move(v), std::move(w),
            std::move(y), std::move(th0),
            master ? sd.get<label>("nRemoved") : 0,
            master ? sd.get<label>("nEscaped") : 0,
            sd.get<label>("nextId")
        );
        patchInteraction_->readState(s.index(), sd, s.name());
    }

    // The values read against the digest of those written (a state
    // written before the digest: not known); the segments of every
    // processor, each once, in any order
    label asWritten = -1;
    if (state.found("digest"))
    {
        stateDigest digest;
        forAll(setId, k)
        {
            digest.add
            (
                setId[k], fiberId[k], segmentId[k],
                {&centreIn[k], &axisIn[k], &UIn[k], &omegaIn[k]}
            );
        }
        asWritten = digest.reduced() == state.get<word>("digest") ? 1 : 0;
    }
    checkDecomposition(state, timeName, asWritten);

    Info<< "    Restart: read " << returnReduce(nFibers(), sumOp<label>())
        << " fibres from "
        << (timeName/local).c_str() << endl;
}


Foam::string Foam::fiberCloud::faultCause
(
    const fiberSet& s,
    const scalar dt
) const
{
    OStringStream os;
    os.precision(4);
    const scalar tau = s.minResponseTime();
    if (tau > 0)
    {
        // tau = m/A, the smallest translational response time (fiberSet)
        os  << "dt = " << dt << " s is " << dt/tau << " x the smallest"
            << " translational response time of set " << s.name()
            << " (tau = m/A = " << tau << " s)";
        if (dt > tau)
        {
            os  << ": reduce the fibre time step below tau (timeStep {"
                << " type responseTime; factor 0.5; } or type fixed with a"
                << " smaller deltaT)";
        }
        else
        {
            os  << ": the step is within the response time; check the"
                << " state written before and the set's parameters (forces,"
                << " external force, velocities of an edited state)";
        }
    }
    else
    {
        os  << "set " << s.name() << " has no viscousDrag, so no response"
            << " time limits dt = " << dt << " s; check its forces and"
            << " parameters, or reduce the fibre time step (timeStep)";
    }
    // Explicit elastic moments: 2/omega_max (fiberSet::explicitStableDeltaT)
    const scalar dtEl = s.explicitStableDeltaT();
    if (dtEl > 0)
    {
        os  << "; dt is " << dt/dtEl << " x the stability limit of explicit"
            << " elastic moments 2/omega_max = " << dtEl << " s (docs/model.md"
            << " 9.9)" << (dt > dtEl ? ": use elasticJoints { moments"
            " implicit; } or a smaller fixed deltaT" : "");
    }
    return os.str();
}


void Foam::fiberCloud::writeVTK(const word& timeName) const
{
    // A parallel run: each processor writes its own fibres whole as a
    // piece <name>_<time>_<processor>.vtp in the case's VTK folder, the
    // master the <name>_<time>.pvtp naming them (docs/parallel.md 5)
    const bool parallel = Pstream::parRun();
    const fileName dir =
        (parallel ? mesh_.time().globalPath() : mesh_.time().path())
       /"VTK"/name_;
    if (!mkDir(dir) || !isDir(dir))
    {
        writeFailed(dir);
    }
    const word base = name_ + "_" + timeName;
    const word fName =
        parallel ? base + "_" + Foam::name(Pstream::myProcNo()) + ".vtp"
      : base + ".vtp";

    const segmentFields fields =
        collect(sets_, anyFrames_, anyTheta0_, anyPinned_);
    const std::size_t nSeg = fields.cells.size();
    std::size_t nFib = 0;
    for (const fiberSet& s : sets_)
    {
        nFib += s.nFibers();
    }

    // Start and end point of every segment, in order
    std::vector<double> points;
    points.reserve(6*nSeg);
    for (const fiberSet& s : sets_)
    {
        const label N = s.nSegments();
        for (label k = 0; k < s.nFibers()*N; ++k)
        {
            const scalar half = s.params()[k % N].l/2;
            const foamfiber::Vec3 a = s.r()[k] - half*s.z()[k];
            const foamfiber::Vec3 b = s.r()[k] + half*s.z()[k];
            points.insert(points.end(), {a(0), a(1), a(2), b(0), b(1), b(2)});
        }
    }

    // One polyline per fibre through its 2N points
    std::vector<int64_t> connectivity(2*nSeg), offsets;
    for (std::size_t p = 0; p < 2*nSeg; ++p)
    {
        connectivity[p] = static_cast<int64_t>(p);
    }
    offsets.reserve(nFib);
    int64_t offset = 0;
    for (const fiberSet& s : sets_)
    {
        for (label f = 0; f < s.nFibers(); ++f)
        {
            offset += 2*s.nSegments();
            offsets.push_back(offset);
        }
    }

    appendedArrays arrays;

    // Per-segment fields on both end points of the segment
    for (const auto& f : fields.vectors)
    {
        std::vector<double> v;
        v.reserve(6*nSeg);
        for (const vector& a : f.second)
        {
            v.insert(v.end(), {a.x(), a.y(), a.z(), a.x(), a.y(), a.z()});
        }
        arrays.add(appendedArrays::pointData, f.first, "Float64", 3, v);
    }
    for (const auto& f : fields.scalars)
    {
        std::vector<double> v;
        v.reserve(2*nSeg);
        for (const scalar a : f.second)
        {
            v.insert(v.end(), {a, a});
        }
        arrays.add(appendedArrays::pointData, f.first, "Float64", 1, v);
    }
    for (const auto& f : fields.labels)
    {
        std::vector<int32_t> v;
        if (f.first == "segmentId")
        {
            for (const label a : f.second)
            {
                v.insert(v.end(), {int32_t(a), int32_t(a)});
            }
            arrays.add(appendedArrays::pointData, f.first, "Int32", 1, v);
            continue;
        }
        // Per fibre (setId, fiberId, status): the value on its first segment
        label k = 0;
        for (const fiberSet& s : sets_)
        {
            for (label fi = 0; fi < s.nFibers(); ++fi)
            {
                v.push_back(int32_t(f.second[k]));
                k += s.nSegments();
            }
        }
        arrays.add(appendedArrays::cellData, f.first, "Int32", 1, v);
    }
    arrays.add(appendedArrays::points, "Points", "Float64", 3, points);
    arrays.add(appendedArrays::lines, "connectivity", "Int64", 1, connectivity);
    arrays.add(appendedArrays::lines, "offsets", "Int64", 1, offsets);

    writeWhole
    (
        dir/fName,
        [&](OFstream& os)
        {
            arrays.write(os, 2*nSeg, nFib);
        }
    );
    if (parallel)
    {
        if (!Pstream::master())
        {
            return;
        }
        std::vector<std::string> pieces;
        for (label proci = 0; proci < Pstream::nProcs(); ++proci)
        {
            pieces.push_back(base + "_" + Foam::name(proci) + ".vtp");
        }
        writeWhole
        (
            dir/(base + ".pvtp"),
            [&](OFstream& os)
            {
                arrays.writeParallel(os, pieces);
            }
        );
    }

    // The time series: every <name>_<time>.vtp or .pvtp in the folder (not
    // the pieces <name>_<time>_<processor>.vtp), by time
    const word prefix = name_ + "_";
    std::vector<std::pair<scalar, word>> series;
    for (const fileName& f : readDir(dir, fileName::FILE))
    {
        const word base = f.name();
        if
        (
            base.startsWith(prefix)
         && (base.hasExt("vtp") || base.hasExt("pvtp"))
        )
        {
            const word t
            (
                base.substr
                (
                    prefix.size(),
                    base.size() - prefix.size() - base.ext().size() - 1
                )
            );
            scalar value;
            if (readScalar(t, value))
            {
                series.push_back(std::make_pair(value, base));
            }
        }
    }
    std::sort(series.begin(), series.end());
    writeWhole
    (
        dir/(name_ + ".vtp.series"),
        [&](OFstream& js)
        {
            js.precision(12);
            js  << "{" << nl << "  \"file-series-version\" : \"1.0\"," << nl
                << "  \"files\" : [" << nl;
            for (std::size_t i = 0; i < series.size(); ++i)
            {
                js  << "    { \"name\" : \"" << series[i].second.c_str()
                    << "\", \"time\" : " << series[i].first << " }"
                    << (i + 1 < series.size() ? "," : "") << nl;
            }
            js  << "  ]" << nl << "}" << nl;
        }
    );
}


void Foam::fiberCloud::reconstructState
(
    const Time& runTime,
    const PtrList<Time>& procTimes,
    const word& cloudName,
    const word& timeName
)
{
    precisionGuard guard(17);
    dictionary state(readStateDict(procTimes[0], cloudName, timeName));
    // The fields are written for the undecomposed case now, as a serial run
    // writes them
    state.set("nProcessors", label(1));
    for (label proci = 1; proci < procTimes.size(); ++proci)
    {
        readStateDict(procTimes[proci], cloudName, timeName);
    }
    const wordList fields(state.get<wordList>("fields"));

    // The fields of every processor, concatenated in processor order; the
    // cells of the undecomposed mesh through cellProcAddressing
    stateTable t;
    forAll(procTimes, proci)
    {
        const labelIOList addressing
        (
            IOobject
            (
                "cellProcAddressing", "constant", polyMesh::meshSubDir,
                procTimes[proci], IOobject::MUST_READ, IOobject::NO_WRITE,
                false
            )
        );
        t.append(procTimes[proci], timeName, cloudName, fields, &addressing);
    }
    const labelList order = t.keyOrder(state, timeName);
    t.write
    (
        runTime, timeName, cloudName, fields, state, order,
        labelList(UIndirectList<label>(t.cells, order)), guard.previous()
    );
}


void Foam::fiberCloud::decomposeState
(
    const Time& runTime,
    const PtrList<Time>& procTimes,
    const word& cloudName,
    const word& timeName
)
{
    precisionGuard guard(17);
    dictionary state(readStateDict(runTime, cloudName, timeName));
    // The fields are written for the decomposition now
    state.set("nProcessors", label(procTimes.size()));
    const wordList fields(state.get<wordList>("fields"));

    stateTable t;
    t.append(runTime, timeName, cloudName, fields, nullptr);
    const labelList order = t.keyOrder(state, timeName);

    // Every cell of the undecomposed mesh: its processor and its cell there
    labelList cellProc, cellLocal;
    forAll(procTimes, proci)
    {
        const labelIOList addressing
        (
            IOobject
            (
                "cellProcAddressing", "constant", polyMesh::meshSubDir,
                procTimes[proci], IOobject::MUST_READ, IOobject::NO_WRITE,
                false
            )
        );
        forAll(addressing, c)
        {
            const label g = addressing[c];
            if (g >= cellProc.size())
            {
                cellProc.setSize(g + 1, -1);
                cellLocal.setSize(g + 1, -1);
            }
            cellProc[g] = proci;
            cellLocal[g] = c;
        }
    }

    // Each processor: the segments in its cells, in the serial order, as
    // decomposePar splits a state (by the cell of each position)
    forAll(procTimes, proci)
    {
        DynamicList<label> sub, cells;
        for (const label k : order)
        {
            const label g = t.cells[k];
            if (g < 0 || g >= cellProc.size() || cellProc[g] < 0)
            {
                FatalErrorInFunction
                    << "Time " << timeName << ": a segment in cell " << g
                    << ", which no processor holds (cellProcAddressing of"
                    << " another decomposition?)" << exit(FatalError);
            }
            if (cellProc[g] == proci)
            {
                sub.append(k);
                cells.append(cellLocal[g]);
            }
        }
        t.write
        (
            procTimes[proci], timeName, cloudName, fields, state, sub, cells,
            guard.previous()
        );
    }
}


// ************************************************************************* //
