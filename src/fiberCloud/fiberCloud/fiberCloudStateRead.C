/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The read of a written fibre state at a restart (readState; the rules
    in fiberCloudState.C): the fields of the registry with flag restart,
    put in the serial order (or regrouped by fibre in parallel), checked
    (counters, ids, status, frames, unit axes, closed joints) and given to
    the sets.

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

//- The restart's tolerance on a state's geometry: | |z| - 1 | and each
//  joint gap relative to the mean length of its two segments. The cloud
//  writes both to round-off (docs/model.md section 7); 1 % leaves room for
//  a state written at 6 digits (reconstructPar) and for scheme thesis's
//  drift of |z| (below 0.2 % before it blows up), and refuses any state
//  whose segments do not form chains of unit axes
const Foam::scalar stateTolerance = 1e-2;

// Every field of a state (but the selected outputs, which a restart does
// not read) at <time>/<local>, each with nValues values (the same number in
// every field of a processor): FatalError naming the file when the state
// is incomplete or damaged
void readStateFields
(
    const Foam::fvMesh& mesh,
    const Foam::IOdictionary& state,
    const word& timeName,
    const Foam::fileName& local,
    Foam::HashPtrTable<Foam::IOField<Foam::vector>>& vectors,
    Foam::HashPtrTable<Foam::IOField<label>>& labels,
    Foam::HashPtrTable<Foam::IOField<Foam::scalar>>& scalars
)
{
    using namespace Foam;
    const fileName dir = mesh.time().path()/timeName/local;
    const label n = state.get<label>("nValues");
    const wordList fields(state.get<wordList>("fields"));

    auto io = [&](const word& field)
    {
        return IOobject
        (
            field, timeName, local, mesh,
            IOobject::MUST_READ, IOobject::NO_WRITE, false
        );
    };
    auto damaged = [&](const word& f, const string& what)
    {
        FatalErrorInFunction
            << "Start time " << timeName << ": " << dir/f << " " << what.c_str()
            << ": the state is incomplete or damaged" << nl
            << "    Remove the folder (rm -r " << mesh.time().path()/timeName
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
        // The selected outputs (output.fields) are not read back
        if (f == "positions" || outputFieldNames().found(f))
        {
            continue;
        }
        if (empty)
        {
            // No segment in this processor's part
            IOobject noRead(io(f));
            noRead.readOpt() = IOobject::NO_READ;
            if (labelFieldNames().found(f))
            {
                labels.set(f, new IOField<label>(noRead, label(0)));
            }
            else if (scalarFieldNames().found(f))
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
            if (labelFieldNames().found(f))
            {
                labels.set(f, new IOField<label>(io(f)));
                size = labels[f]->size();
            }
            else if (scalarFieldNames().found(f))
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
}


// The fibre ids of set s (index si in the state): unique, and below
// nextId, the next injected fibre's id (whole fibres are held by one
// processor here; collective). FatalIOError naming the entry
void checkFibreIds
(
    const Foam::IOdictionary& state,
    const word& timeName,
    const Foam::fileName& dir,
    const Foam::fiberSet& s,
    const label si,
    const Foam::labelUList& setId,
    const Foam::labelUList& fiberId,
    const Foam::labelUList& segmentId
)
{
    using namespace Foam;
    const dictionary& sd = state.subDict(s.name());
    const label nLocal = setId.size();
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


// The chains of set s as read: unit axes and closed joints, as the cloud
// writes them (to round-off; docs/model.md section 7), within
// stateTolerance (room for a state written at 6 digits, and for scheme
// thesis, whose |z| drifts); FatalIOError naming the file, fibre, segment
void checkChains
(
    const Foam::IOdictionary& state,
    const word& timeName,
    const Foam::fileName& dir,
    const Foam::fiberSet& s,
    const Foam::labelUList& ids,
    const std::vector<foamfiber::Vec3>& r,
    const std::vector<foamfiber::Vec3>& z
)
{
    using namespace Foam;
    const label N = s.nSegments();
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
}


// The fields a restart reads, in the registry's order (fiberSet::
// forEachField, flag restart): the labels and the vectors of the state
struct restartFields
{
    Foam::DynamicList<word> labelNames, vectorNames, scalarNames;
    Foam::PtrList<Foam::labelField> labels;
    Foam::PtrList<Foam::vectorField> vectors;
    Foam::PtrList<Foam::scalarField> scalars;

    //- The label and scalar fields, or nullptr when not read
    const Foam::labelField* findLabel(const word& name) const
    {
        const Foam::label i = labelNames.find(name);
        return i < 0 ? nullptr : &labels[i];
    }
    const Foam::scalarField* findScalar(const word& name) const
    {
        const Foam::label i = scalarNames.find(name);
        return i < 0 ? nullptr : &scalars[i];
    }

    const Foam::labelField& label(const word& name) const
    {
        return labels[labelNames.find(name)];
    }

    const Foam::vectorField& vector(const word& name) const
    {
        return vectors[vectorNames.find(name)];
    }

    //- The vector field, or nullptr when not read
    const Foam::vectorField* findVector(const word& name) const
    {
        const Foam::label i = vectorNames.find(name);
        return i < 0 ? nullptr : &vectors[i];
    }
};


// Takes the fields of the state that a restart reads from the fields read
// (readStateFields): FatalIOError naming one that every set has and the
// state lacks; one that some sets have (y, theta0) when written and used
struct restartFieldsOp
{
    const Foam::PtrList<Foam::fiberSet>& sets;
    const Foam::HashPtrTable<Foam::IOField<Foam::vector>>& vectors;
    const Foam::HashPtrTable<Foam::IOField<label>>& labels;
    const Foam::IOdictionary& state;
    const word& timeName;
    restartFields& out;
    const Foam::HashPtrTable<Foam::IOField<Foam::scalar>>& scalars;

    template<class Type>
    void take
    (
        const Foam::fiberSetField::info& x,
        const Foam::HashPtrTable<Foam::IOField<Type>>& table,
        Foam::DynamicList<word>& names,
        Foam::PtrList<Foam::Field<Type>>& fields
    ) const
    {
        using namespace Foam;
        if (!x.restarted())
        {
            return;
        }
        if (!table.found(x.name))
        {
            if (x.alloc != fiberSetField::when::always)
            {
                return;
            }
            FatalIOErrorInFunction(state)
                << "Restart from " << timeName << ": the state has no field "
                << x.name << nl << exit(FatalIOError);
        }
        bool used = false;
        for (const fiberSet& s : sets)
        {
            used = used || s.allocated(x);
        }
        if (used)
        {
            names.append(x.name);
            fields.append(new Field<Type>(*table[x.name]));
        }
    }

    void operator()
    (
        const Foam::fiberSetField::derived d,
        const Foam::fiberSetField::info& x
    ) const
    {
        using Foam::fiberSetField::derived;
        if (d == derived::setId || d == derived::segmentId)
        {
            take(x, labels, out.labelNames, out.labels);
        }
    }

    template<class C>
    void operator()(C Foam::fiberSet::*, const Foam::fiberSetField::info& x)
        const
    {
        typedef typename C::value_type T;
        if (std::is_same<T, label>::value)
        {
            take(x, labels, out.labelNames, out.labels);
        }
        else if (std::is_same<T, foamfiber::Vec3>::value)
        {
            take(x, vectors, out.vectorNames, out.vectors);
        }
        else if (std::is_same<T, double>::value)
        {
            // Per-fibre scalars read back (the eddy lives, model.md 15)
            take(x, scalars, out.scalarNames, out.scalars);
        }
    }
};


// The segments by (setId, fiberId, segmentId): the order of a serial
// write. A reconstructed or decomposed state holds them in another order
// (split by processor part); in parallel, whole fibres are regrouped on the
// processor that read their segment 0 (fiberExchange::regroup: per segment
// a record of its labels and of the components of its vectors, in the
// registry's order)
void orderRestartFields
(
    const Foam::fvMesh& mesh,
    const Foam::labelList& nSegments,
    restartFields& in
)
{
    using namespace Foam;
    const label n = in.labels[0].size();
    if (!Pstream::parRun())
    {
        const labelList order
        (
            segmentKeyOrder
            (
                in.label("setId"), in.label("fiberId"), in.label("segmentId")
            )
        );
        for (labelField& f : in.labels)
        {
            permuted(f, order);
        }
        for (vectorField& f : in.vectors)
        {
            permuted(f, order);
        }
        for (scalarField& f : in.scalars)
        {
            permuted(f, order);
        }
        return;
    }
    const fiberExchange exchange(mesh);
    List<labelList> L(n);
    List<scalarList> S(n);
    forAll(L, k)
    {
        L[k].setSize(in.labels.size());
        forAll(in.labels, i)
        {
            L[k][i] = in.labels[i][k];
        }
        S[k].setSize(3*in.vectors.size() + in.scalars.size());
        forAll(in.vectors, i)
        {
            for (direction c = 0; c < 3; ++c)
            {
                S[k][3*i + c] = in.vectors[i][k][c];
            }
        }
        forAll(in.scalars, i)
        {
            S[k][3*in.vectors.size() + i] = in.scalars[i][k];
        }
    }
    List<labelList> Lout;
    List<scalarList> Sout;
    exchange.regroup(nSegments, L, S, Lout, Sout);
    const label nk = Lout.size();
    forAll(in.labels, i)
    {
        labelField& f = in.labels[i];
        f.setSize(nk);
        forAll(Lout, k)
        {
            f[k] = Lout[k][i];
        }
    }
    forAll(in.vectors, i)
    {
        vectorField& f = in.vectors[i];
        f.setSize(nk);
        forAll(Sout, k)
        {
            const scalarList& v = Sout[k];
            f[k] = vector(v[3*i], v[3*i + 1], v[3*i + 2]);
        }
    }
    forAll(in.scalars, i)
    {
        scalarField& f = in.scalars[i];
        f.setSize(nk);
        forAll(Sout, k)
        {
            f[k] = Sout[k][3*in.vectors.size() + i];
        }
    }
}


// The segments of a set as read at a restart, in order, and the ids and
// status of its fibres
struct setSegments
{
    std::vector<foamfiber::Vec3> r, z, v, w, y, th0;
    Foam::DynamicList<label> ids, st;
};


// The segments of set s (index si in the state) among those read (in the
// serial order): centres, axes, velocities, the frames y (yIn) and theta0
// (theta0In) when read for the set. FatalIOError naming the entry for a
// segment out of order, a status not FREE or STUCK, a frame axis that is
// not a unit vector perpendicular to the axis
void gatherSet
(
    const Foam::IOdictionary& state,
    const word& timeName,
    const Foam::fileName& dir,
    const Foam::fiberSet& s,
    const label si,
    const restartFields& in,
    const Foam::vectorField* yIn,
    const Foam::vectorField* theta0In,
    setSegments& g
)
{
    using namespace Foam;
    const labelField& setId = in.label("setId");
    const labelField& fiberId = in.label("fiberId");
    const labelField& segmentId = in.label("segmentId");
    const labelField& status = in.label("status");
    const vectorField& centre = in.vector("centre");
    const vectorField& axis = in.vector("axis");
    const vectorField& U = in.vector("U");
    const vectorField& omega = in.vector("omega");
    const label N = s.nSegments();
    const label nLocal = setId.size();
    for (label k = 0; k < nLocal; ++k)
    {
        if (setId[k] != si)
        {
            continue;
        }
        const label i = segmentId[k];
        if (i != label(g.r.size() % N))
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
            g.ids.append(fiberId[k]);
            g.st.append(status[k]);
        }
        g.r.push_back(toVec3(centre[k]));
        g.z.push_back(toVec3(axis[k]));
        g.v.push_back(toVec3(U[k]));
        g.w.push_back(toVec3(omega[k]));
        if (yIn)
        {
            // A frame axis: unit and perpendicular to z (section 9.1)
            const foamfiber::Vec3 yk = toVec3((*yIn)[k]);
            if
            (
                !(mag(yk.norm() - 1) < 1e-6)
             || !(mag(yk.dot(g.z.back())) < 1e-6)
            )
            {
                FatalIOErrorInFunction(state)
                    << "Restart from " << timeName << ", set " << s.name()
                    << ", fibre " << fiberId[k] << ", segment " << i
                    << ": y = " << (*yIn)[k] << " is not a unit vector"
                    << " perpendicular to the axis " << axis[k] << nl
                    << exit(FatalIOError);
            }
            g.y.push_back(yk);
        }
        if (theta0In)
        {
            g.th0.push_back(toVec3((*theta0In)[k]));
        }
    }
}


} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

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

    // Every field of the state (but the selected outputs), each with
    // nValues values
    HashPtrTable<IOField<vector>> vectors;
    HashPtrTable<IOField<label>> labels;
    HashPtrTable<IOField<scalar>> scalars;
    readStateFields(mesh_, state, timeName, local, vectors, labels, scalars);
    // The fields a restart reads (the registry's with flag restart): those
    // every set has must be there; frames and equilibrium rotations
    // (section 9) when written and used by some set
    restartFields in;
    {
        restartFieldsOp op
        {
            sets_, vectors, labels, state, timeName, in, scalars
        };
        fiberSet::forEachField(op);
    }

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
    orderRestartFields(mesh_, nSegments, in);
    const labelField& setId = in.label("setId");
    const labelField& fiberId = in.label("fiberId");
    const labelField& segmentId = in.label("segmentId");
    const vectorField& centre = in.vector("centre");
    const vectorField& axis = in.vector("axis");
    const vectorField& U = in.vector("U");
    const vectorField& omega = in.vector("omega");
    const vectorField* yF = in.findVector("y");
    const vectorField* theta0F = in.findVector("theta0");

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

        // The fibre ids of the set: unique, and below nextId
        checkFibreIds(state, timeName, dir, s, si, setId, fiberId, segmentId);

        // y and theta0 of this set: written for it and used by the set
        const vectorField* yIn =
            s.hasFrames() && sd.get<bool>("frames") ? yF : nullptr;
        const vectorField* theta0In =
            s.initialEquilibrium() && sd.get<bool>("theta0") ? theta0F : nullptr;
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

        setSegments g;
        gatherSet(state, timeName, dir, s, si, in, yIn, theta0In, g);
        std::vector<foamfiber::Vec3>& r = g.r;
        std::vector<foamfiber::Vec3>& z = g.z;
        const DynamicList<label>& ids = g.ids;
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
        // The geometry: unit axes and closed joints
        checkChains(state, timeName, dir, s, ids, r, z);

        // The counters are global: held by the master in a parallel run
        const bool master = Pstream::master();
        s.setState
        (
            g.ids, g.st, std::move(g.r), std::move(g.z), std::move(g.v),
            std::move(g.w), std::move(g.y), std::move(g.th0),
            master ? sd.get<label>("nRemoved") : 0,
            master ? sd.get<label>("nEscaped") : 0,
            sd.get<label>("nextId")
        );
        patchInteraction_->readState(s.index(), sd, s.name());

        // The eddies of a set with dispersion (docs/model.md 15): per fibre
        // from its segment 0, in the order the fibres were gathered
        if (s.dispersion().active())
        {
            const vectorField* eu = in.findVector("eddyVelocity");
            const scalarField* el = in.findScalar("eddyLife");
            const labelField* en = in.findLabel("eddyNumber");
            if (!eu || !el || !en)
            {
                Info<< "    Restart: the state of " << timeName << " has no"
                    << " eddy state: the eddies of set " << s.name()
                    << " start anew (docs/model.md 15)" << endl;
            }
            else
            {
                label f = 0;
                forAll(setId, k)
                {
                    if (setId[k] == si && segmentId[k] == 0)
                    {
                        s.eddyU()[f] = toVec3((*eu)[k]);
                        s.eddyLife()[f] = (*el)[k];
                        s.eddyN()[f] = (*en)[k];
                        ++f;
                    }
                }
            }
        }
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
                {&centre[k], &axis[k], &U[k], &omega[k]}
            );
        }
        asWritten = digest.reduced() == state.get<word>("digest") ? 1 : 0;
    }
    checkDecomposition(state, timeName, asWritten);

    Info<< "    Restart: read " << returnReduce(nFibers(), sumOp<label>())
        << " fibres from "
        << (timeName/local).c_str() << endl;
}


// ************************************************************************* //
