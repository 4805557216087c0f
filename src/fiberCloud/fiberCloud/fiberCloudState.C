/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The state of the fibre cloud: its write, its checks and its read at a
    restart (docs/model.md, "Case life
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
#include <type_traits>

#include "fiberCloudIOTools.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using namespace Foam::fiberCloudIO;
using Foam::label;
using Foam::word;

//- Set entries a restart cannot change: they define the state
const Foam::wordList stateDefiningEntries
({
    "segments", "l", "shape", "direction", "angle", "normal", "file",
    "placement", "initialVelocity"
});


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
        collect(sets_);
    if (Pstream::parRun())
    {
        redistribute(fields);
    }
    const label n = fields.cells.size();
    const wordList names = fields.names();
    for (const word& f : optionalFieldNames())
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

    // The contacts' friction history, per fibre (docs/model.md 12.6); a
    // history of an earlier run without contacts removed
    if (contacts_.valid())
    {
        contacts_->writeHistory
        (
            sets_, io(fiberContacts::historyName), dir, fmt, cmp
        );
    }
    else
    {
        rm(dir/fiberContacts::historyName);
        rm(dir/fiberContacts::historyName + ".gz");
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
    if (contacts_.valid())
    {
        // The friction history is in the state (12.6)
        state.add("contactHistory", fiberContacts::historyName);
    }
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


// ************************************************************************* //
