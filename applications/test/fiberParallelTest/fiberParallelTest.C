/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    fiberParallelTest

Description
    Checks the exchange layer of the fibre cloud under domain decomposition
    (fiberExchange, docs/parallel.md) on any case with a 2D or 3D mesh, run
    serially or as `mpirun -np N fiberParallelTest -parallel` on a
    decomposed case:

      1. F straight fibres of N segments are generated on every processor
         from one seed (global ids 0..F-1); each processor keeps those whose
         segment 0 its part holds (fiberExchange::claim).
      2. Every segment is located: a walk from the previous segment's cell,
         continued across processors (fiberExchange::locate).
      3. The flow (u, Omega, E of the project's interpolated carrierFlow,
         cellPoint, on the analytic field U written below) is sampled at
         every segment, remote segments on the processor holding them
         (fiberExchange::evaluate).
      4. K times: every fibre is translated by d and located again; a fibre
         with a segment outside the domain is removed and counted (walls and
         other patches apart); a fibre whose segment 0 is now in another
         part migrates whole (fiberExchange::migrate). Every fibre is then
         checked to be whole and owned by the processor holding segment 0.
      5. The flow is sampled again at the final positions.
      6. The fibres are split into per-segment records on the processors
         holding each segment (as decomposePar splits a state), in reversed
         order, and regrouped (fiberExchange::regroup): the result must be
         the fibres held before, bit for bit and in the same order.

    The master writes <case>/fiberParallelTest.dat: the counts and, sorted
    by fibre id and segment, the samples of step 3, the final positions and
    the samples of step 5, with 17 digits. tests/test_parallel.py compares
    the file of each decomposition with the serial one. A failed check is a
    FatalError (non-zero exit).

Usage
    fiberParallelTest [-parallel] [-fibers F] [-segments N] [-moves K]
        [-length l] [-move dx] [-noWrite] [-sampleEveryMove]
        [-dropSegment id]

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "fiberExchange.H"
#include "carrierFlow.H"
#include "meshLocator.H"
#include "OFstream.H"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <numeric>

using namespace Foam;

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- A fixed linear congruential generator (same numbers on every processor
//  and every platform)
class lcg
{
    std::uint64_t s_;

public:

    explicit lcg(const std::uint64_t seed) : s_(seed) {}

    double next()
    {
        s_ = 6364136223846793005ULL*s_ + 1442695040888963407ULL;
        return double(s_ >> 11)/double(1ULL << 53);
    }
};


} // End anonymous namespace


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote("Checks the exchange layer of the fibre cloud in parallel");
    argList::addOption("fibers", "F", "number of fibres (default 60)");
    argList::addOption("segments", "N", "segments per fibre (default 5)");
    argList::addOption("moves", "K", "translations (default 8)");
    argList::addOption
    (
        "length", "l", "segment length / domain width (default 0.035)"
    );
    argList::addOption
    (
        "move", "dx", "translation in x / domain width (default 0.043; in y"
        " 0.72 of it)"
    );
    argList::addBoolOption("noWrite", "no fiberParallelTest.dat (benchmark)");
    argList::addOption
    (
        "dropSegment", "id",
        "drop segment 2 of this fibre from the split records before the"
        " regrouping (a damaged decomposed state: must be a FatalError)"
    );
    argList::addBoolOption
    (
        "sampleEveryMove",
        "sample the flow after every move, as a fibre step does (benchmark)"
    );

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"

    const label F = args.getOrDefault<label>("fibers", 60);
    const label N = args.getOrDefault<label>("segments", 5);
    const label K = args.getOrDefault<label>("moves", 8);
    const scalar lRel = args.getOrDefault<scalar>("length", 0.035);
    const scalar dRel = args.getOrDefault<scalar>("move", 0.043);
    const bool noWrite = args.found("noWrite");
    const bool sampleEveryMove = args.found("sampleEveryMove");
    const label dropId = args.getOrDefault<label>("dropSegment", -1);
    const label me = Pstream::myProcNo();

    // The global mesh extent (the same numbers on every processor)
    boundBox domain(mesh.points(), true);
    const vector span = domain.span();
    const bool twoD = mesh.nSolutionD() == 2;
    const scalar zMid = 0.5*(domain.min().z() + domain.max().z());

    // Analytic flow on the cells and patch faces
    volVectorField U
    (
        IOobject("U", runTime.timeName(), mesh, IOobject::NO_READ),
        mesh,
        dimensionedVector(dimVelocity, Zero),
        calculatedFvPatchVectorField::typeName
    );
    auto field = [&](const point& x)
    {
        const vector s
        (
            (x.x() - domain.min().x())/span.x(),
            (x.y() - domain.min().y())/span.y(),
            0
        );
        return vector
        (
            std::sin(5*s.x())*std::cos(3*s.y()),
            s.x()*s.y() - 0.3*s.y()*s.y(),
            twoD ? 0 : 0.1*s.x()
        );
    };
    forAll(U, celli)
    {
        U[celli] = field(mesh.C()[celli]);
    }
    forAll(U.boundaryField(), patchi)
    {
        fvPatchVectorField& pU = U.boundaryFieldRef()[patchi];
        if (!pU.coupled())
        {
            forAll(pU, i)
            {
                pU[i] = field(mesh.C().boundaryField()[patchi][i]);
            }
        }
    }
    U.correctBoundaryConditions();

    dictionary flowDict;
    flowDict.add("type", "interpolated");
    flowDict.add("frozen", true);
    autoPtr<carrierFlow> flow = carrierFlow::New(flowDict, U);
    flow->update(true);

    fiberExchange exchange(mesh);
    // The walk of fiberCloud::locate (meshLocator::locate: -1 at once at a
    // processor face, the exchange goes on from that face there)
    const meshLocator& locator = meshLocator::New(mesh);
    auto walk = [&](const point& p, const label start, label& exitFace)
    {
        label pyramidFace = -1;
        return locator.locate(p, start, exitFace, pyramidFace);
    };
    const fiberExchange::locateFunction locateFn = walk;

    // 1. All fibres on every processor, then the own ones
    const scalar l = lRel*span.x();
    List<point> all(F*N);
    {
        lcg rng(12345);
        for (label f = 0; f < F; ++f)
        {
            const point c
            (
                domain.min().x() + (0.2 + 0.6*rng.next())*span.x(),
                domain.min().y() + (0.2 + 0.6*rng.next())*span.y(),
                twoD ? zMid : domain.min().z() + (0.2 + 0.6*rng.next())*span.z()
            );
            const scalar phi = 2*constant::mathematical::pi*rng.next();
            const vector z(std::cos(phi), std::sin(phi), 0);
            for (label i = 0; i < N; ++i)
            {
                all[f*N + i] = c + (i - 0.5*(N - 1))*l*z;
            }
        }
    }
    labelList seg0(F);
    for (label f = 0; f < F; ++f)
    {
        seg0[f] = f*N;
    }
    List<point> p0(UIndirectList<point>(all, seg0));
    labelList cell0;
    const labelList owner = exchange.claim(p0, cell0);

    // The own fibres: id, positions, processor and cell of every segment
    DynamicList<label> ids;
    DynamicList<point> r;
    DynamicList<label> proc, cell;
    label nOutside = 0;
    for (label f = 0; f < F; ++f)
    {
        nOutside += (owner[f] < 0);
        if (owner[f] != me)
        {
            continue;
        }
        ids.append(f);
        for (label i = 0; i < N; ++i)
        {
            r.append(all[f*N + i]);
            proc.append(i == 0 ? me : -1);
            cell.append(i == 0 ? cell0[f] : -1);
        }
    }
    if (nOutside)
    {
        FatalErrorInFunction
            << nOutside << " fibres have segment 0 outside the mesh"
            << exit(FatalError);
    }
    {
        const label nOwned = returnReduce(ids.size(), sumOp<label>());
        if (nOwned != F)
        {
            FatalErrorInFunction
                << nOwned << " fibres owned, generated " << F
                << exit(FatalError);
        }
    }

    // 2./4. Locate every segment of the own fibres: the walk from the
    //       segment's last cell (or the previous segment's), across
    //       processors; returns the fibres that left the domain
    label nRemoteLast = 0;
    auto locateAll = [&](labelList& gone, labelList& goneWall)
    {
        const label nF = ids.size();
        gone = labelList(nF, 0);
        goneWall = labelList(nF, 0);
        DynamicList<point> qp;
        DynamicList<label> qFace, qProc, qCell, qk;
        for (label f = 0; f < nF; ++f)
        {
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                // Where the walk starts: the segment's last cell (on any
                // processor), or at the first locate the previous
                // segment's
                const label j =
                    proc[k] < 0 && i > 0 && proc[k - 1] >= 0 ? k - 1 : k;
                const label sProc = proc[j], sCell = cell[j];
                label exitFace = -1;
                const label c = sProc == me
                    ? walk(r[k], sCell, exitFace) : label(-1);
                if (c >= 0)
                {
                    proc[k] = me;
                    cell[k] = c;
                }
                else
                {
                    // The walk goes on across processors: from the face it
                    // left by, or from the (remote) start cell
                    qp.append(r[k]);
                    qFace.append(sProc == me ? exitFace : label(-1));
                    qProc.append(sProc);
                    qCell.append(sProc == me ? label(-1) : sCell);
                    qk.append(k);
                }
            }
        }
        const List<fiberExchange::location> loc =
            exchange.locate(qp, qFace, qProc, qCell, locateFn);
        label nRemote = 0;
        forAll(qk, j)
        {
            const label k = qk[j];
            proc[k] = loc[j].proc;
            cell[k] = loc[j].cell;
            nRemote += (loc[j].proc >= 0);
            if (loc[j].proc < 0)
            {
                gone[k/N] = 1;
                goneWall[k/N] = goneWall[k/N] || loc[j].wall;
            }
        }
        nRemoteLast = returnReduce(nRemote, sumOp<label>());
    };

    // 3./5. The flow at every segment (width 15: u, Omega, E)
    const label width = 15;
    const fiberExchange::evaluateFunction sampleFn =
        [&]
        (
            const label n, const point* x, const label* cells,
            label* hints, scalar* values
        )
        {
            // The tetrahedron and weights are found here, on the
            // processor holding the point (the hints are not used)
            std::vector<foamfiber::Vec3> xv(n);
            std::vector<foamfiber::SegmentFlow> fl(n);
            std::vector<segmentLocation> locs(n);
            for (label i = 0; i < n; ++i)
            {
                xv[i] << x[i].x(), x[i].y(), x[i].z();
            }
            flow->sample(n, xv.data(), cells, locs.data(), fl.data());
            for (label i = 0; i < n; ++i)
            {
                scalar* v = &values[width*i];
                for (int a = 0; a < 3; ++a)
                {
                    v[a] = fl[i].u(a);
                    v[3 + a] = fl[i].Omega(a);
                }
                for (int a = 0; a < 9; ++a)
                {
                    v[6 + a] = fl[i].E(a/3, a%3);
                }
            }
        };
    auto sampleAll = [&]()
    {
        labelList hints(2*r.size(), -1);
        return exchange.evaluate(r, proc, cell, hints, width, sampleFn);
    };

    // Gather (id, segment, values) on the master, sorted by id
    auto gatherSorted = [&](const scalarField& v, const label w)
    {
        List<labelList> allIds(Pstream::nProcs());
        List<scalarField> allV(Pstream::nProcs());
        allIds[me] = ids;
        allV[me] = v;
        Pstream::gatherList(allIds);
        Pstream::gatherList(allV);
        std::map<label, std::vector<scalar>> byId;
        if (Pstream::master())
        {
            forAll(allIds, proci)
            {
                forAll(allIds[proci], f)
                {
                    byId[allIds[proci][f]].assign
                    (
                        allV[proci].begin() + f*N*w,
                        allV[proci].begin() + (f + 1)*N*w
                    );
                }
            }
        }
        return byId;
    };

    // <case>/fiberParallelTest.dat, also in parallel (the case, not
    // processor0)
    autoPtr<OFstream> osPtr;
    if (Pstream::master() && !noWrite)
    {
        osPtr.reset
        (
            new OFstream
            (
                runTime.rootPath()/runTime.globalCaseName()
               /"fiberParallelTest.dat"
            )
        );
        osPtr().precision(17);
    }
    auto writeTable = [&]
    (
        const word& title,
        const std::map<label, std::vector<scalar>>& byId,
        const label w
    )
    {
        if (!osPtr.valid())
        {
            return;
        }
        OFstream& os = osPtr();
        os << title << ' ' << label(byId.size()) << nl;
        for (const auto& kv : byId)
        {
            for (label i = 0; i < N; ++i)
            {
                os << kv.first << ' ' << i;
                for (label c = 0; c < w; ++c)
                {
                    os << ' ' << kv.second[i*w + c];
                }
                os << nl;
            }
        }
    };

    labelList gone, goneWall;
    locateAll(gone, goneWall);
    const label nRemote0 = nRemoteLast;
    if (returnReduce(sum(gone), sumOp<label>()))
    {
        FatalErrorInFunction
            << "generated fibres lie outside the mesh" << exit(FatalError);
    }
    writeTable("samples", gatherSorted(sampleAll(), width), width);

    // 4. Moves
    const vector d(dRel*span.x(), 0.72*dRel*span.y(), 0);
    label nWall = 0, nOther = 0, nMigrated = 0;
    // Wall-clock time of the phases of the moves [s], remote samples and
    // segments sampled
    typedef std::chrono::steady_clock clock;
    double tLocate = 0, tMigrate = 0, tSample = 0;
    label nRemoteSampled = 0, nSampled = 0;
    const double bytesBefore = exchange.bytesReceived();
    for (label move = 0; move < K; ++move)
    {
        forAll(r, k)
        {
            r[k] += d;
        }
        const auto t0 = clock::now();
        locateAll(gone, goneWall);
        const auto t1 = clock::now();
        tLocate += std::chrono::duration<double>(t1 - t0).count();

        // Removal of whole fibres; migration of the others whose segment 0
        // is elsewhere
        DynamicList<label> keepIds, dest;
        DynamicList<point> keepR;
        DynamicList<label> keepProc, keepCell;
        DynamicList<labelList> sendL;
        DynamicList<scalarList> sendS;
        forAll(ids, f)
        {
            if (gone[f])
            {
                if (std::getenv("FIBER_PARALLEL_DEBUG"))
                {
                    Pout<< "gone " << ids[f] << " move " << move << " wall "
                        << goneWall[f] << endl;
                }
                (goneWall[f] ? nWall : nOther) += 1;
                continue;
            }
            if (proc[f*N] == me)
            {
                keepIds.append(ids[f]);
                for (label i = 0; i < N; ++i)
                {
                    keepR.append(r[f*N + i]);
                    keepProc.append(proc[f*N + i]);
                    keepCell.append(cell[f*N + i]);
                }
                continue;
            }
            // The record of a whole fibre: id, processor and cell of each
            // segment; the centres
            labelList lab(1 + 2*N);
            scalarList sc(3*N);
            lab[0] = ids[f];
            for (label i = 0; i < N; ++i)
            {
                lab[1 + 2*i] = proc[f*N + i];
                lab[2 + 2*i] = cell[f*N + i];
                for (label a = 0; a < 3; ++a)
                {
                    sc[3*i + a] = r[f*N + i][a];
                }
            }
            dest.append(proc[f*N]);
            sendL.append(lab);
            sendS.append(sc);
        }
        nMigrated += returnReduce(dest.size(), sumOp<label>());
        const auto t2 = clock::now();
        List<labelList> inL;
        List<scalarList> inS;
        exchange.migrate(dest, sendL, sendS, inL, inS);
        forAll(inL, j)
        {
            keepIds.append(inL[j][0]);
            for (label i = 0; i < N; ++i)
            {
                keepProc.append(inL[j][1 + 2*i]);
                keepCell.append(inL[j][2 + 2*i]);
                keepR.append
                (
                    point(inS[j][3*i], inS[j][3*i + 1], inS[j][3*i + 2])
                );
            }
        }
        // In fibre-id order (as the cloud inserts a migrated fibre)
        labelList order(keepIds.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort
        (
            order.begin(), order.end(),
            [&](const label a, const label b)
            {
                return keepIds[a] < keepIds[b];
            }
        );
        ids.setSize(order.size());
        r.setSize(N*order.size());
        proc.setSize(N*order.size());
        cell.setSize(N*order.size());
        forAll(order, f)
        {
            ids[f] = keepIds[order[f]];
            for (label i = 0; i < N; ++i)
            {
                r[f*N + i] = keepR[order[f]*N + i];
                proc[f*N + i] = keepProc[order[f]*N + i];
                cell[f*N + i] = keepCell[order[f]*N + i];
            }
        }

        tMigrate += std::chrono::duration<double>(clock::now() - t2).count();

        if (sampleEveryMove)
        {
            const auto t3 = clock::now();
            sampleAll();
            tSample += std::chrono::duration<double>(clock::now() - t3).count();
            forAll(proc, k)
            {
                nRemoteSampled += (proc[k] != me);
            }
            nSampled += proc.size();
        }

        // Every fibre whole, owned where segment 0 is
        forAll(ids, f)
        {
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                const bool ok = (i > 0 || proc[k] == me)
                    && (proc[k] != me || mesh.pointInCell(r[k], cell[k]));
                if (!ok)
                {
                    FatalErrorInFunction
                        << "move " << move << ": fibre " << ids[f]
                        << " segment " << i << " at " << r[k]
                        << " is recorded on processor " << proc[k]
                        << " cell " << cell[k] << " (processor " << me << ")"
                        << exit(FatalError);
                }
            }
        }
    }
    // The traffic of the moves only (not of the final sample and regroup)
    const double bytesMoves = returnReduce
    (
        exchange.bytesReceived() - bytesBefore, sumOp<double>()
    );
    const label nWallAll = returnReduce(nWall, sumOp<label>());
    const label nOtherAll = returnReduce(nOther, sumOp<label>());
    const label nLeft = returnReduce(ids.size(), sumOp<label>());
    if (nLeft + nWallAll + nOtherAll != F)
    {
        FatalErrorInFunction
            << nLeft << " fibres left, " << nWallAll << " at walls and "
            << nOtherAll << " elsewhere: " << F << " generated"
            << exit(FatalError);
    }
    {
        scalarField pos(3*r.size());
        forAll(r, k)
        {
            for (label a = 0; a < 3; ++a)
            {
                pos[3*k + a] = r[k][a];
            }
        }
        writeTable("positions", gatherSorted(pos, 3), 3);
    }
    // 5. The flow at the final positions
    writeTable("finalSamples", gatherSorted(sampleAll(), width), width);

    // 6. Split as decomposePar splits a state, then regrouped
    {
        labelList dest(r.size());
        List<labelList> segL(r.size());
        List<scalarList> segS(r.size());
        forAll(r, k)
        {
            const label kk = r.size() - 1 - k;      // reversed order
            const label f = kk/N, i = kk%N;
            dest[k] = proc[kk];
            segL[k] = labelList({0, ids[f], i, cell[kk]});
            segS[k] = scalarList({r[kk].x(), r[kk].y(), r[kk].z()});
        }
        List<labelList> inL;
        List<scalarList> inS;
        exchange.migrate(dest, segL, segS, inL, inS);
        DynamicList<labelList> readL;
        DynamicList<scalarList> readS;
        auto dropped = [&](const labelList& l)
        {
            return l[1] == dropId && l[2] == 2;
        };
        forAll(dest, k)
        {
            if (dest[k] == me && !dropped(segL[k]))
            {
                readL.append(segL[k]);
                readS.append(segS[k]);
            }
        }
        forAll(inL, j)
        {
            if (!dropped(inL[j]))
            {
                readL.append(inL[j]);
                readS.append(inS[j]);
            }
        }
        List<labelList> outL;
        List<scalarList> outS;
        exchange.regroup(labelList({N}), readL, readS, outL, outS);
        bool same = (outL.size() == r.size());
        for (label k = 0; same && k < r.size(); ++k)
        {
            same = outL[k][1] == ids[k/N] && outL[k][2] == k%N
                && outS[k][0] == r[k].x() && outS[k][1] == r[k].y()
                && outS[k][2] == r[k].z();
        }
        if (!returnReduce(same, andOp<bool>()))
        {
            FatalErrorInFunction
                << "regrouped fibres differ from the fibres held"
                << exit(FatalError);
        }
    }

    if (osPtr.valid())
    {
        osPtr() << "counts fibres " << F << " left " << nLeft << " wall "
            << nWallAll << " other " << nOtherAll << nl;
    }
    reduce(tLocate, maxOp<double>());
    reduce(tMigrate, maxOp<double>());
    reduce(tSample, maxOp<double>());
    reduce(nRemoteSampled, sumOp<label>());
    reduce(nSampled, sumOp<label>());
    Info<< "moves: " << K << " per move: locate " << tLocate/max(K, 1)
        << " s, migrate " << tMigrate/max(K, 1) << " s, sample "
        << tSample/max(K, 1) << " s, remote samples "
        << scalar(nRemoteSampled)/max(nSampled, 1) << ", bytes "
        << bytesMoves/max(K, 1) << nl;
    Info<< "fiberParallelTest: " << F << " fibres of " << N << " segments on "
        << Pstream::nProcs() << " processors: remote segments at start "
        << nRemote0 << ", migrations " << nMigrated << ", removed at walls "
        << nWallAll << ", elsewhere " << nOtherAll << ", left " << nLeft
        << "; locate, sample, migrate, regroup checked" << nl
        << "End" << nl << endl;

    return 0;
}


// ************************************************************************* //
