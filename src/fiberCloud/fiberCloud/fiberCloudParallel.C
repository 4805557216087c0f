/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The fibre cloud under domain decomposition (docs/parallel.md): the
    sampling of every segment (remote segments on the processor holding
    them), the locate passes with walks continued across processors, and
    the migration of whole fibres. Without -parallel only sampleSet is
    used (one call of the carrier flow for the set).

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "processorPolyPatch.H"
#include "fiberStop.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloud::sampleSet(fiberSet& s, const label firstFiber)
{
    const label nSeg = s.r().size();
    const label k0 = firstFiber*s.nSegments();
    if (label(flowBuf_.size()) < nSeg)
    {
        // Fibres that migrated here or were injected: room for them
        flowBuf_.resize(nSeg);
    }
    if (!exchange_.valid())
    {
        if (nSeg > k0)
        {
            flow_->sample
            (
                nSeg - k0, &s.r()[k0], &s.cells()[k0], &s.hints()[k0],
                &flowBuf_[k0]
            );
        }
        return;
    }

    // Runs of segments held here, sampled as in serial; the others sent to
    // the processor holding them (fiberExchange::evaluate: one round trip)
    const label me = Pstream::myProcNo();
    const labelList& procs = s.procs();
    DynamicList<label> remote;
    for (label k = k0; k < nSeg; /* below */)
    {
        label e = k;
        while (e < nSeg && procs[e] == me)
        {
            ++e;
        }
        if (e > k)
        {
            flow_->sample
            (
                e - k, &s.r()[k], &s.cells()[k], &s.hints()[k], &flowBuf_[k]
            );
        }
        while (e < nSeg && procs[e] != me)
        {
            remote.append(e++);
        }
        k = e;
    }

    List<point> p(remote.size());
    labelList proc(remote.size()), cell(remote.size());
    forAll(remote, j)
    {
        const foamfiber::Vec3& r = s.r()[remote[j]];
        p[j] = point(r(0), r(1), r(2));
        proc[j] = procs[remote[j]];
        cell[j] = s.cells()[remote[j]];
    }
    labelList hints(2*remote.size(), -1);
    const label width = 15;
    const carrierFlow& flow = flow_();
    const scalarField values = exchange_->evaluate
    (
        p, proc, cell, hints, width,
        [&flow]
        (
            const label n, const point* x, const label* cells, label*,
            scalar* v
        )
        {
            // On the processor holding the points: the tetrahedron and
            // weights are found by the sample itself (face -1), as for a
            // centre located by the walk (the same pyramid face)
            std::vector<foamfiber::Vec3> xv(n);
            std::vector<foamfiber::SegmentFlow> fl(n);
            std::vector<segmentLocation> locs(n);
            for (label i = 0; i < n; ++i)
            {
                xv[i] << x[i].x(), x[i].y(), x[i].z();
            }
            flow.sample(n, xv.data(), cells, locs.data(), fl.data());
            for (label i = 0; i < n; ++i)
            {
                scalar* vi = &v[width*i];
                for (int a = 0; a < 3; ++a)
                {
                    vi[a] = fl[i].u(a);
                    vi[3 + a] = fl[i].Omega(a);
                }
                for (int a = 0; a < 9; ++a)
                {
                    vi[6 + a] = fl[i].E(a/3, a%3);
                }
            }
        }
    );
    forAll(remote, j)
    {
        foamfiber::SegmentFlow& fl = flowBuf_[remote[j]];
        const scalar* vj = &values[width*j];
        for (int a = 0; a < 3; ++a)
        {
            fl.u(a) = vj[a];
            fl.Omega(a) = vj[3 + a];
        }
        for (int a = 0; a < 9; ++a)
        {
            fl.E(a/3, a%3) = vj[6 + a];
        }
    }
    nSampled_ += nSeg - k0;
    nRemote_ += remote.size();
}


Foam::labelPair Foam::fiberCloud::locateStart
(
    fiberSet& s,
    const label firstFiber,
    const std::function<label(const point&)>& start0
)
{
    const label me = Pstream::myProcNo();
    const label N = s.nSegments();
    const label nF = s.nFibers();
    labelPair outside(-1, -1);
    auto setOutside = [&outside](const label f, const label i)
    {
        if (outside.first() < 0 || f < outside.first())
        {
            outside = labelPair(f, i);
        }
    };
    if (!exchange_.valid())
    {
        // Serial: segment 0 from start0, segment i from segment i-1
        for (label f = firstFiber; f < nF && outside.first() < 0; ++f)
        {
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                const foamfiber::Vec3& r = s.r()[k];
                const point p(r(0), r(1), r(2));
                label exitFace = -1;
                const label c = locate
                (
                    p, i == 0 ? start0(p) : s.cells()[k - 1], exitFace
                );
                if (c < 0)
                {
                    setOutside(f, i);
                    break;
                }
                s.cells()[k] = c;
            }
        }
        return outside;
    }
    const fiberExchange::locateFunction walk =
        [this](const point& p, const label start, label& exitFace)
        {
            return locate(p, start, exitFace);
        };

    // Segment by segment: the walk of segment i starts from the cell of
    // segment i-1 (on any processor), as in serial
    for (label i = 0; i < N; ++i)
    {
        DynamicList<point> qp;
        DynamicList<label> qFace, qProc, qCell, qk;
        for (label f = firstFiber; f < nF; ++f)
        {
            const label k = f*N + i;
            const foamfiber::Vec3& r = s.r()[k];
            const point p(r(0), r(1), r(2));
            label sProc = me;
            label sCell = -1;
            if (i == 0)
            {
                // The claimed cell (a start, an injection) or start0 (a
                // restart: this processor read segment 0, so p is in its
                // part)
                sCell = s.cells()[k] >= 0 ? s.cells()[k] : start0(p);
            }
            else
            {
                sProc = s.procs()[k - 1];
                sCell = s.cells()[k - 1];
            }
            if (sProc == me)
            {
                label exitFace = -1;
                const label c = locate(p, sCell, exitFace);
                if (c >= 0)
                {
                    s.procs()[k] = me;
                    s.cells()[k] = c;
                    continue;
                }
                qp.append(p);
                qFace.append(exitFace);
                qProc.append(-1);
                qCell.append(-1);
            }
            else
            {
                qp.append(p);
                qFace.append(-1);
                qProc.append(sProc);
                qCell.append(sCell);
            }
            qk.append(k);
        }
        const List<fiberExchange::location> loc =
            exchange_->locate(qp, qFace, qProc, qCell, walk);
        forAll(qk, j)
        {
            const label k = qk[j];
            if (loc[j].proc < 0)
            {
                setOutside(k/N, i);
                continue;
            }
            s.procs()[k] = loc[j].proc;
            s.cells()[k] = loc[j].cell;
        }
    }
    return outside;
}


void Foam::fiberCloud::locateSetParallel(fiberSet& s)
{
    const label me = Pstream::myProcNo();
    const label N = s.nSegments();
    const label nF = s.nFibers();
    const bool weights = flow_->usesWeights();
    const polyBoundaryMesh& patches = mesh_.boundaryMesh();
    const fiberExchange::locateFunction walk =
        [this](const point& p, const label start, label& exitFace)
        {
            return locate(p, start, exitFace);
        };
    auto setWeights = [&](const point& p, const label k, label pyramidFace)
    {
        // The tetrahedron and weights where the centre is located, read by
        // every sample of the next step (as locateFiber)
        const label c = s.cells()[k];
        if (pyramidFace < 0)
        {
            pyramidFace = locator_->pyramidFace(p, c);
        }
        locator_->weights(p, c, pyramidFace, s.hints()[k]);
    };

    // The fibres not done by the local walks (a segment queued for another
    // processor, or out of the domain here), in ascending order: for each,
    // the first segment that left the domain (N: none), the patch it left
    // by (-1: unknown) and the face's unit normal, and where its segments
    // were before this locate (restored for a fibre the patch keeps). The
    // fibres done
    // locally (most of them) cost nothing here
    DynamicList<label> pend;
    DynamicList<label> pendOut, pendPatch;
    DynamicList<vector> pendNormal;
    DynamicList<label>& oldCells = cellsPrev_;
    DynamicList<label>& oldProcs = procsPrev_;
    std::vector<segmentLocation>& oldHints = hintsPrev_;
    oldCells.clear();
    oldProcs.clear();
    oldHints.clear();
    auto pending = [&](const label f) -> label
    {
        if (pend.size() && pend.last() == f)
        {
            return pend.size() - 1;
        }
        pend.append(f);
        pendOut.append(N);
        pendPatch.append(-1);
        pendNormal.append(Zero);
        return pend.size() - 1;
    };

    DynamicList<point> qp;
    DynamicList<label> qFace, qProc, qCell, qk, qSlot;
    std::vector<segmentLocation> fibreHints(N);
    labelList fibreCells(N), fibreProcs(N);
    for (label f = 0; f < nF; ++f)
    {
        if (s.status()[f] == fiberSet::STUCK)
        {
            continue;
        }
        for (label i = 0; i < N; ++i)
        {
            fibreCells[i] = s.cells()[f*N + i];
            fibreProcs[i] = s.procs()[f*N + i];
            fibreHints[i] = s.hints()[f*N + i];
        }
        const label before = pend.size();
        for (label i = 0; i < N; ++i)
        {
            const label k = f*N + i;
            const foamfiber::Vec3& r = s.r()[k];
            const point p(r(0), r(1), r(2));
            if (s.procs()[k] != me)
            {
                // Walked from its last cell on the processor holding it
                qp.append(p);
                qFace.append(-1);
                qProc.append(s.procs()[k]);
                qCell.append(s.cells()[k]);
                qk.append(k);
                qSlot.append(pending(f));
                continue;
            }
            label exitFace = -1, pyramidFace = -1;
            const label c =
                locator_->locate(p, s.cells()[k], exitFace, pyramidFace);
            if (c >= 0)
            {
                s.cells()[k] = c;
                if (weights)
                {
                    setWeights(p, k, pyramidFace);
                }
                continue;
            }
            const label patchi =
                exitFace >= 0 ? patches.whichPatch(exitFace) : -1;
            if (patchi >= 0 && isA<processorPolyPatch>(patches[patchi]))
            {
                // Into another processor's part: the walk goes on there
                qp.append(p);
                qFace.append(exitFace);
                qProc.append(-1);
                qCell.append(-1);
                qk.append(k);
                qSlot.append(pending(f));
                continue;
            }
            // Left the domain here (as the serial walk)
            const label j = pending(f);
            if (i < pendOut[j])
            {
                pendOut[j] = i;
                pendPatch[j] = patchi;
                if (patchi >= 0)
                {
                    pendNormal[j] = mesh_.faceAreas()[exitFace]
                        /mag(mesh_.faceAreas()[exitFace]);
                }
            }
        }
        if (pend.size() > before)
        {
            // Not done locally: where its segments were
            for (label i = 0; i < N; ++i)
            {
                oldCells.append(fibreCells[i]);
                oldProcs.append(fibreProcs[i]);
                oldHints.push_back(fibreHints[i]);
            }
        }
    }

    const List<fiberExchange::location> loc =
        exchange_->locate(qp, qFace, qProc, qCell, walk);
    forAll(qk, q)
    {
        const label k = qk[q];
        const label j = qSlot[q];
        const label i = k % N;
        if (loc[q].proc >= 0)
        {
            s.procs()[k] = loc[q].proc;
            s.cells()[k] = loc[q].cell;
            if (weights && loc[q].proc == me)
            {
                setWeights(qp[q], k, -1);
            }
        }
        else if (i < pendOut[j])
        {
            pendOut[j] = i;
            pendPatch[j] = loc[q].patch;
            pendNormal[j] = loc[q].normal;
        }
    }

    // The fibres that left, in order (as the serial pass): removed, or
    // kept where they were, by the patch interaction
    label removed = 0;
    forAll(pend, j)
    {
        if (pendOut[j] == N)
        {
            continue;
        }
        const label g = pend[j];        // its index before this pass
        const label f = g - removed;    // now
        if (leaveThroughPatch(s, f, pendPatch[j]))
        {
            ++removed;
            continue;
        }
        for (label i = 0; i < N; ++i)
        {
            s.cells()[f*N + i] = oldCells[j*N + i];
            s.procs()[f*N + i] = oldProcs[j*N + i];
            s.hints()[f*N + i] = oldHints[j*N + i];
        }
        keepAtWall(s, f, g*N, pendPatch[j], pendNormal[j]);
    }
}


namespace
{

// Where a stop in the injection happened
std::string injectingText
(
    const Foam::fiberSet& s,
    const Foam::label j,
    const Foam::label n
)
{
    return "in the fibre injection of set " + s.name() + " (fibre "
        + std::to_string(j) + " of " + std::to_string(n) + " of this step)";
}

} // End anonymous namespace


void Foam::fiberCloud::inject()
{
    const Time& runTime = mesh_.time();
    const scalar t1 = runTime.value();
    const scalar t0 = t1 - runTime.deltaTValue();
    const dictionary& setsDict = dictPtr_->subDict("fiberSets");
    const label me = Pstream::myProcNo();
    nInjectedStep_ = Zero;
    forAll(sets_, si)
    {
        if (!injectors_.set(si))
        {
            continue;
        }
        fiberSet& s = sets_[si];
        const fiberInjector& inj = injectors_[si];
        const label n0 = s.injection().count(t0);
        const label n1 = s.injection().count(t1);
        if (n1 <= n0)
        {
            continue;   // the same on every processor (a function of time)
        }
        const label N = s.nSegments();
        const label f0 = s.nFibers();
        const label id0 = s.nextId();

        // Every processor draws every new fibre; the owner of segment 0
        // keeps it (fiberExchange::claim; in serial all are kept)
        std::vector<std::vector<foamfiber::Vec3>> R(n1 - n0), Z(n1 - n0);
        List<point> p0(n1 - n0);
        for (label k = n0; k < n1; ++k)
        {
            const label j = k - n0;
            if (j > 0 && j % fiberSet::stopPollInterval == 0)
            {
                // Every processor draws every fibre: collective
                // (fiberStop.H)
                fiberStop::pollCollective(runTime, [&]()
                {
                    return injectingText(s, k - n0, n1 - n0);
                });
            }
            inj.fiber(k, R[k - n0], Z[k - n0]);
            const foamfiber::Vec3& r = R[k - n0][0];
            p0[k - n0] = point(r(0), r(1), r(2));
        }
        labelList owner(p0.size(), me), cell0(p0.size(), -1);
        if (exchange_.valid())
        {
            owner = exchange_->claim(p0, cell0);
        }
        forAll(p0, j)
        {
            if (j > 0 && j % fiberSet::stopPollInterval == 0)
            {
                fiberStop::pollLocal(runTime, [&]()
                {
                    return injectingText(s, j, n1 - n0);
                });
            }
            if (owner[j] < 0)
            {
                FatalIOErrorInFunction(setsDict)
                    << "Fibre set " << s.name() << ": injected fibre "
                    << id0 + j << " has segment 0 outside the mesh, at "
                    << p0[j] << " (patch " << s.injection().patch << ")"
                    << nl << "    The domain next to the patch must hold a"
                    << " sphere of the fibre's bounding radius "
                    << s.shapeRadius() << " m" << nl << exit(FatalIOError);
            }
            if (owner[j] == me)
            {
                s.appendInjected(R[j], Z[j], id0 + j);
                s.cells()[(s.nFibers() - 1)*N] = cell0[j];
            }
        }
        s.advanceNextId(n1 - n0);
        nInjectedStep_[si] = n1 - n0;

        // Located as at a start (segment i from segment i-1's cell)
        const labelPair out = locateStart
        (
            s, f0, [](const point&) { return label(-1); }
        );
        if (out.first() >= 0)
        {
            const foamfiber::Vec3& r = s.r()[out.first()*N + out.second()];
            FatalIOErrorInFunction(setsDict)
                << "Fibre set " << s.name() << ": segment " << out.second()
                << " of injected fibre " << s.fiberIds()[out.first()]
                << " is outside the mesh, at " << point(r(0), r(1), r(2))
                << nl << "    The domain next to patch "
                << s.injection().patch << " must hold a sphere of the"
                << " fibre's bounding radius " << s.shapeRadius() << " m"
                << nl << exit(FatalIOError);
        }

        // At the fluid velocity
        sampleSet(s, f0);
        for (std::size_t k = f0*N; k < s.r().size(); ++k)
        {
            s.v()[k] = flowBuf_[k].u;
            s.w()[k] = flowBuf_[k].Omega;
        }
    }
}


void Foam::fiberCloud::migrateSet(fiberSet& s)
{
    const label me = Pstream::myProcNo();
    const label N = s.nSegments();
    const label nF = s.nFibers();

    DynamicList<label> leaving, dest;
    DynamicList<labelList> L;
    DynamicList<scalarList> S;
    for (label f = 0; f < nF; ++f)
    {
        const label owner = s.procs()[f*N];
        if (owner == me)
        {
            continue;
        }
        leaving.append(f);
        dest.append(owner);
        L.append(labelList());
        S.append(scalarList());
        s.packFiber(f, L.last(), S.last());
    }

    List<labelList> Lin;
    List<scalarList> Sin;
    exchange_->migrate(dest, L, S, Lin, Sin);

    if (leaving.size())
    {
        s.removeFibersUnordered(leaving);
    }
    const bool weights = flow_->usesWeights();
    forAll(Lin, j)
    {
        const label f = s.nFibers();
        s.appendPacked(Lin[j], Sin[j]);
        if (!weights)
        {
            continue;
        }
        // The tetrahedra and weights of the segments held here
        for (label i = 0; i < N; ++i)
        {
            const label k = f*N + i;
            if (s.procs()[k] == me)
            {
                const foamfiber::Vec3& r = s.r()[k];
                const point p(r(0), r(1), r(2));
                const label c = s.cells()[k];
                locator_->weights
                (
                    p, c, locator_->pyramidFace(p, c), s.hints()[k]
                );
            }
        }
    }
}


// ************************************************************************* //
