/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberExchange.H"
#include "processorPolyPatch.H"
#include "wallPolyPatch.H"
#include "PstreamBuffers.H"
#include "PstreamReduceOps.H"
#include "ListOps.H"

#include <algorithm>
#include <numeric>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- The records a processor receives in one PstreamBuffers exchange, read by
//  `read` from every processor that sent something
template<class Read>
void receiveAll
(
    Foam::PstreamBuffers& pBufs,
    const Foam::labelList& recvSizes,
    double& bytes,
    const Read& read
)
{
    for (const Foam::label n : recvSizes)
    {
        bytes += n;
    }
    for (Foam::label proci = 0; proci < Foam::Pstream::nProcs(); ++proci)
    {
        if (recvSizes[proci] > 0)
        {
            Foam::UIPstream is(proci, pBufs);
            read(proci, is);
        }
    }
}

//- The order of segment records by their key (set, fibre, segment): the
//  first three labels of each record
Foam::labelList keyOrder(const Foam::UList<Foam::labelList>& records)
{
    Foam::labelList order(records.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort
    (
        order.begin(), order.end(),
        [&](const Foam::label a, const Foam::label b)
        {
            const Foam::labelList& x = records[a];
            const Foam::labelList& y = records[b];
            return x[0] != y[0] ? x[0] < y[0]
                : x[1] != y[1] ? x[1] < y[1]
                : x[2] < y[2];
        }
    );
    return order;
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::labelList Foam::fiberExchange::candidates(const point& p) const
{
    DynamicList<label> procs;
    forAll(procBb_, proci)
    {
        if (proci != Pstream::myProcNo() && procBb_[proci].contains(p))
        {
            procs.append(proci);
        }
    }
    return labelList(std::move(procs));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberExchange::fiberExchange(const polyMesh& mesh)
:
    mesh_(mesh),
    procBb_(Pstream::nProcs()),
    procPatch_(Pstream::nProcs(), -1),
    bytesReceived_(0)
{
    // Bounding box of this part, inflated by 1e-6 of its span so that a
    // point on its faces is inside it (the search tolerance of findCell is
    // far smaller)
    treeBoundBox bb(mesh_.points());
    const vector tol = vector::uniform(1e-6*mag(bb.span()) + VSMALL);
    bb.min() -= tol;
    bb.max() += tol;
    procBb_[Pstream::myProcNo()] = bb;
    Pstream::gatherList(procBb_);
    Pstream::scatterList(procBb_);

    // The tet base points, which findCell builds on its first call, are
    // synchronised across processors (collective): built here by every
    // processor, so that a findCell on some processors only (claim,
    // locate's searches) cannot wait for the others
    (void)mesh_.tetBasePtIs();

    const polyBoundaryMesh& patches = mesh_.boundaryMesh();
    forAll(patches, patchi)
    {
        if (patches[patchi].type() == processorPolyPatch::typeName)
        {
            const processorPolyPatch& pp =
                refCast<const processorPolyPatch>(patches[patchi]);
            procPatch_[pp.neighbProcNo()] = patchi;
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::labelList Foam::fiberExchange::claim
(
    const UList<point>& p,
    labelList& cell,
    const std::function<label(const point&)>& find
) const
{
    const label me = Pstream::myProcNo();
    labelList owner(p.size(), labelMax);
    cell.setSize(p.size());
    auto search = [&](const std::function<label(const point&)>& f)
    {
        forAll(p, i)
        {
            if (owner[i] == labelMax || owner[i] == -2)
            {
                cell[i] = procBb_[me].contains(p[i]) ? f(p[i]) : label(-1);
                owner[i] = cell[i] >= 0 ? me : labelMax;
            }
        }
        Pstream::listCombineGather(owner, minEqOp<label>());
        Pstream::listCombineScatter(owner);
    };
    // The caller's search (a walk), then findCell for the points nobody
    // found (the same on every processor: owner is global)
    search(find ? find : [this](const point& x) { return mesh_.findCell(x); });
    if (find)
    {
        bool again = false;
        forAll(owner, i)
        {
            if (owner[i] == labelMax)
            {
                owner[i] = -2;
                again = true;
            }
        }
        if (again)
        {
            search([this](const point& x) { return mesh_.findCell(x); });
        }
    }
    forAll(p, i)
    {
        if (owner[i] == labelMax || owner[i] == -2)
        {
            owner[i] = -1;
        }
        if (owner[i] != me)
        {
            cell[i] = -1;
        }
    }
    return owner;
}


Foam::List<Foam::fiberExchange::location> Foam::fiberExchange::locate
(
    const UList<point>& p,
    const labelUList& startFace,
    const labelUList& startProc,
    const labelUList& startCell,
    const locateFunction& walk
) const
{
    const label nProcs = Pstream::nProcs();
    const label me = Pstream::myProcNo();
    const polyBoundaryMesh& patches = mesh_.boundaryMesh();

    location none;
    none.proc = -1;
    none.cell = -1;
    none.patch = -1;
    none.wall = false;
    none.normal = Zero;
    List<location> result(p.size(), none);

    // Walks in transit, per destination: (origin, index, processor-patch
    // face index on the patch towards the destination, -1: search) and the
    // point
    List<DynamicList<label>> sendOrig(nProcs), sendIdx(nProcs),
        sendFace(nProcs), sendCell(nProcs);
    List<DynamicList<point>> sendPt(nProcs);
    // Results, per origin: (index, processor, cell, patch, wall) and normal
    List<DynamicList<label>> resIdx(nProcs), resProc(nProcs),
        resCell(nProcs), resPatch(nProcs), resWall(nProcs);
    List<DynamicList<vector>> resN(nProcs);

    // A walk that left this processor's part by face facei (-1: unknown)
    auto forward = [&]
    (
        const label orig, const label idx, const point& pt, const label facei
    )
    {
        const label patchi = facei >= 0 ? patches.whichPatch(facei) : -1;
        if
        (
            patchi >= 0
         && patches[patchi].type() == processorPolyPatch::typeName
        )
        {
            const processorPolyPatch& pp =
                refCast<const processorPolyPatch>(patches[patchi]);
            const label nbr = pp.neighbProcNo();
            sendOrig[nbr].append(orig);
            sendIdx[nbr].append(idx);
            sendFace[nbr].append(facei - pp.start());
            sendCell[nbr].append(-1);
            sendPt[nbr].append(pt);
        }
        else if (patchi >= 0)
        {
            // Left the domain through a boundary face
            const vector n = mesh_.faceAreas()[facei]
                /mag(mesh_.faceAreas()[facei]);
            resIdx[orig].append(idx);
            resProc[orig].append(-1);
            resCell[orig].append(-1);
            resPatch[orig].append(patchi);
            resWall[orig].append
            (
                isA<wallPolyPatch>(patches[patchi]) != nullptr ? 1 : 0
            );
            resN[orig].append(n);
        }
        else
        {
            // No walk: search on the processors whose box holds the point
            // (none of them finding it: outside, exit face unknown)
            const labelList procs = candidates(pt);
            resIdx[orig].append(idx);
            resProc[orig].append(-1);
            resCell[orig].append(-1);
            resPatch[orig].append(-1);
            resWall[orig].append(0);
            resN[orig].append(Zero);
            for (const label proci : procs)
            {
                sendOrig[proci].append(orig);
                sendIdx[proci].append(idx);
                sendFace[proci].append(-1);
                sendCell[proci].append(-1);
                sendPt[proci].append(pt);
            }
        }
    };

    forAll(p, i)
    {
        if (startFace[i] >= 0)
        {
            forward(me, i, p[i], startFace[i]);
        }
        else if (startCell[i] >= 0 && startProc[i] != me)
        {
            // The walk from a cell of another processor
            const label proci = startProc[i];
            sendOrig[proci].append(me);
            sendIdx[proci].append(i);
            sendFace[proci].append(-1);
            sendCell[proci].append(startCell[i]);
            sendPt[proci].append(p[i]);
        }
        else
        {
            // The walk from a cell here, or (no cell) this processor's
            // part searched first, then the others
            label exitFace = -1;
            const label c = walk(p[i], startCell[i], exitFace);
            if (c >= 0)
            {
                result[i].proc = me;
                result[i].cell = c;
                continue;
            }
            forward(me, i, p[i], startCell[i] >= 0 ? exitFace : label(-1));
        }
    }

    // A result for point idx of this processor
    auto take = [&]
    (
        const label idx, const label proc, const label cell,
        const label patch, const bool wall, const vector& n
    )
    {
        location& r = result[idx];
        if (cell >= 0)
        {
            // Found: the lowest processor of a search wins
            if (r.cell < 0 || proc < r.proc)
            {
                r.proc = proc;
                r.cell = cell;
                r.patch = -1;
                r.wall = false;
                r.normal = Zero;
            }
        }
        else if (r.cell < 0 && patch >= 0)
        {
            r.patch = patch;
            r.wall = wall;
            r.normal = n;
        }
    };

    while (true)
    {
        // This processor's own results need no message
        forAll(resIdx[me], j)
        {
            take
            (
                resIdx[me][j], resProc[me][j], resCell[me][j],
                resPatch[me][j], resWall[me][j], resN[me][j]
            );
        }
        resIdx[me].clear(); resProc[me].clear(); resCell[me].clear();
        resPatch[me].clear(); resWall[me].clear(); resN[me].clear();

        label nPending = 0;
        for (label proci = 0; proci < nProcs; ++proci)
        {
            nPending += sendIdx[proci].size() + resIdx[proci].size();
        }
        if (!returnReduce(nPending > 0, orOp<bool>()))
        {
            break;
        }

        PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
        for (label proci = 0; proci < nProcs; ++proci)
        {
            if (sendIdx[proci].size() || resIdx[proci].size())
            {
                UOPstream os(proci, pBufs);
                os  << sendOrig[proci] << sendIdx[proci] << sendFace[proci]
                    << sendCell[proci] << sendPt[proci]
                    << resIdx[proci] << resProc[proci] << resCell[proci]
                    << resPatch[proci] << resWall[proci] << resN[proci];
            }
            sendOrig[proci].clear(); sendIdx[proci].clear();
            sendFace[proci].clear(); sendCell[proci].clear();
            sendPt[proci].clear();
            resIdx[proci].clear(); resProc[proci].clear();
            resCell[proci].clear(); resPatch[proci].clear();
            resWall[proci].clear(); resN[proci].clear();
        }
        labelList recvSizes;
        pBufs.finishedSends(recvSizes);

        receiveAll
        (
            pBufs, recvSizes, bytesReceived_,
            [&](const label from, UIPstream& is)
            {
                labelList orig(is), idx(is), face(is), startc(is);
                pointField pts(is);
                labelList rIdx(is), rProc(is), rCell(is), rPatch(is),
                    rWall(is);
                vectorField rN(is);

                forAll(rIdx, j)
                {
                    take
                    (
                        rIdx[j], rProc[j], rCell[j], rPatch[j],
                        rWall[j], rN[j]
                    );
                }

                forAll(idx, j)
                {
                    label exitFace = -1;
                    label c = -1;
                    if (face[j] >= 0 || startc[j] >= 0)
                    {
                        // Across the processor face (its cell on this side),
                        // or from the cell given
                        const label patchi = procPatch_[from];
                        if (face[j] >= 0 && patchi < 0)
                        {
                            FatalErrorInFunction
                                << "Processor " << me << " has no processor"
                                << " patch to processor " << from
                                << abort(FatalError);
                        }
                        const label start = face[j] >= 0
                          ? patches[patchi].faceCells()[face[j]]
                          : startc[j];
                        c = walk(pts[j], start, exitFace);
                        if (c < 0)
                        {
                            forward(orig[j], idx[j], pts[j], exitFace);
                            continue;
                        }
                    }
                    else
                    {
                        c = walk(pts[j], -1, exitFace);
                        if (c < 0)
                        {
                            continue;   // the origin has "not found"
                        }
                    }
                    resIdx[orig[j]].append(idx[j]);
                    resProc[orig[j]].append(me);
                    resCell[orig[j]].append(c);
                    resPatch[orig[j]].append(-1);
                    resWall[orig[j]].append(0);
                    resN[orig[j]].append(Zero);
                }
            }
        );
    }

    return result;
}


Foam::scalarField Foam::fiberExchange::evaluate
(
    const UList<point>& p,
    const labelUList& proc,
    const labelUList& cell,
    labelList& hints,
    const label width,
    const evaluateFunction& fn
) const
{
    const label nProcs = Pstream::nProcs();
    scalarField values(width*p.size(), Zero);

    // The requests, per processor, in the order of p
    List<DynamicList<label>> idx(nProcs);
    forAll(p, i)
    {
        idx[proc[i]].append(i);
    }

    auto evaluateHere = [&]
    (
        const pointField& pts, const labelList& cells, labelList& h
    )
    {
        scalarField v(width*pts.size(), Zero);
        if (pts.size())
        {
            fn(pts.size(), pts.cdata(), cells.cdata(), h.data(), v.data());
        }
        return v;
    };

    // Round 1: the points, cells and hints to the processors holding them
    PstreamBuffers out(Pstream::commsTypes::nonBlocking);
    for (label proci = 0; proci < nProcs; ++proci)
    {
        if (proci == Pstream::myProcNo() || idx[proci].empty())
        {
            continue;
        }
        const labelList& id = idx[proci];
        pointField pts(id.size());
        labelList cells(id.size()), h(2*id.size());
        forAll(id, j)
        {
            pts[j] = p[id[j]];
            cells[j] = cell[id[j]];
            h[2*j] = hints[2*id[j]];
            h[2*j + 1] = hints[2*id[j] + 1];
        }
        UOPstream os(proci, out);
        os << pts << cells << h;
    }
    labelList recvSizes;
    out.finishedSends(recvSizes);

    // Round 2: evaluated here, sent back
    PstreamBuffers back(Pstream::commsTypes::nonBlocking);
    receiveAll
    (
        out, recvSizes, bytesReceived_,
        [&](const label from, UIPstream& is)
        {
            pointField pts(is);
            labelList cells(is), h(is);
            const scalarField v(evaluateHere(pts, cells, h));
            UOPstream os(from, back);
            os << v << h;
        }
    );

    // Meanwhile the points held here
    {
        const labelList& id = idx[Pstream::myProcNo()];
        pointField pts(id.size());
        labelList cells(id.size()), h(2*id.size());
        forAll(id, j)
        {
            pts[j] = p[id[j]];
            cells[j] = cell[id[j]];
            h[2*j] = hints[2*id[j]];
            h[2*j + 1] = hints[2*id[j] + 1];
        }
        const scalarField v(evaluateHere(pts, cells, h));
        forAll(id, j)
        {
            for (label c = 0; c < width; ++c)
            {
                values[width*id[j] + c] = v[width*j + c];
            }
            hints[2*id[j]] = h[2*j];
            hints[2*id[j] + 1] = h[2*j + 1];
        }
    }

    back.finishedSends(recvSizes);
    receiveAll
    (
        back, recvSizes, bytesReceived_,
        [&](const label from, UIPstream& is)
        {
            scalarField v(is);
            labelList h(is);
            const labelList& id = idx[from];
            forAll(id, j)
            {
                for (label c = 0; c < width; ++c)
                {
                    values[width*id[j] + c] = v[width*j + c];
                }
                hints[2*id[j]] = h[2*j];
                hints[2*id[j] + 1] = h[2*j + 1];
            }
        }
    );

    return values;
}


void Foam::fiberExchange::migrate
(
    const labelUList& dest,
    const UList<labelList>& labels,
    const UList<scalarList>& scalars,
    List<labelList>& labelsIn,
    List<scalarList>& scalarsIn
) const
{
    const label nProcs = Pstream::nProcs();
    List<DynamicList<label>> idx(nProcs);
    forAll(dest, i)
    {
        if (dest[i] != Pstream::myProcNo())
        {
            idx[dest[i]].append(i);
        }
    }

    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
    for (label proci = 0; proci < nProcs; ++proci)
    {
        if (idx[proci].empty())
        {
            continue;
        }
        List<labelList> l(idx[proci].size());
        List<scalarList> s(idx[proci].size());
        forAll(idx[proci], j)
        {
            l[j] = labels[idx[proci][j]];
            s[j] = scalars[idx[proci][j]];
        }
        UOPstream os(proci, pBufs);
        os << l << s;
    }
    labelList recvSizes;
    pBufs.finishedSends(recvSizes);

    DynamicList<labelList> lIn;
    DynamicList<scalarList> sIn;
    receiveAll
    (
        pBufs, recvSizes, bytesReceived_,
        [&](const label, UIPstream& is)
        {
            List<labelList> l(is);
            List<scalarList> s(is);
            forAll(l, j)
            {
                lIn.append(std::move(l[j]));
                sIn.append(std::move(s[j]));
            }
        }
    );
    labelsIn.transfer(lIn);
    scalarsIn.transfer(sIn);
}


void Foam::fiberExchange::regroup
(
    const labelUList& nSegments,
    const UList<labelList>& labels,
    const UList<scalarList>& scalars,
    List<labelList>& labelsOut,
    List<scalarList>& scalarsOut
) const
{
    const label nProcs = Pstream::nProcs();
    const label me = Pstream::myProcNo();

    // 1. Every segment record to the rendezvous processor of its fibre,
    //    with the processor that read it appended
    labelList dest(labels.size());
    List<labelList> tagged(labels.size());
    forAll(labels, k)
    {
        const labelList& l = labels[k];
        if (l.size() < 3)
        {
            FatalErrorInFunction
                << "Segment record " << k << " has " << l.size()
                << " labels, needs (setId fiberId segmentId ...)"
                << abort(FatalError);
        }
        dest[k] = label((7919*l[0] + l[1]) % nProcs);
        tagged[k] = l;
        tagged[k].append(me);
    }
    List<labelList> lRv;
    List<scalarList> sRv;
    migrate(dest, tagged, scalars, lRv, sRv);

    // The rendezvous records: the ones kept here and the ones received
    DynamicList<labelList> lAll(lRv.size());
    DynamicList<scalarList> sAll(sRv.size());
    forAll(dest, k)
    {
        if (dest[k] == me)
        {
            lAll.append(tagged[k]);
            sAll.append(scalars[k]);
        }
    }
    forAll(lRv, j)
    {
        lAll.append(std::move(lRv[j]));
        sAll.append(std::move(sRv[j]));
    }

    // 2. Whole fibres, sorted by (set, fibre, segment); each to the
    //    processor that read its segment 0
    const labelList order(keyOrder(lAll));
    labelList fibreDest(order.size(), -1);
    List<labelList> lFib(order.size());
    List<scalarList> sFib(order.size());
    for (label a = 0; a < order.size(); /* by fibre */)
    {
        const labelList& first = lAll[order[a]];
        const label setId = first[0];
        const label fiberId = first[1];
        if (setId < 0 || setId >= nSegments.size())
        {
            FatalErrorInFunction
                << "Fibre " << fiberId << " has the set index " << setId
                << ", there are " << nSegments.size() << " sets"
                << exit(FatalError);
        }
        const label N = nSegments[setId];
        label b = a;
        while
        (
            b < order.size()
         && lAll[order[b]][0] == setId && lAll[order[b]][1] == fiberId
        )
        {
            ++b;
        }
        bool whole = (b - a == N);
        for (label i = 0; whole && i < N; ++i)
        {
            whole = (lAll[order[a + i]][2] == i);
        }
        if (!whole)
        {
            labelList segs(b - a);
            forAll(segs, i)
            {
                segs[i] = lAll[order[a + i]][2];
            }
            FatalErrorInFunction
                << "Fibre set " << setId << ", fibre " << fiberId
                << ": the decomposed state has the segments " << segs
                << ", a fibre has the segments 0 to " << N - 1
                << " once each: the state is damaged" << exit(FatalError);
        }
        const label owner = first.last();
        for (label i = a; i < b; ++i)
        {
            labelList l(lAll[order[i]]);
            l.setSize(l.size() - 1);    // drop the reading processor
            fibreDest[i] = owner;
            lFib[i] = std::move(l);
            sFib[i] = std::move(sAll[order[i]]);
        }
        a = b;
    }

    // 3. On the owners
    List<labelList> lIn;
    List<scalarList> sIn;
    migrate(fibreDest, lFib, sFib, lIn, sIn);
    DynamicList<labelList> lMine;
    DynamicList<scalarList> sMine;
    forAll(fibreDest, i)
    {
        if (fibreDest[i] == me)
        {
            lMine.append(std::move(lFib[i]));
            sMine.append(std::move(sFib[i]));
        }
    }
    forAll(lIn, j)
    {
        lMine.append(std::move(lIn[j]));
        sMine.append(std::move(sIn[j]));
    }
    const labelList mineOrder(keyOrder(lMine));
    labelsOut.setSize(lMine.size());
    scalarsOut.setSize(sMine.size());
    forAll(mineOrder, i)
    {
        labelsOut[i] = std::move(lMine[mineOrder[i]]);
        scalarsOut[i] = std::move(sMine[mineOrder[i]]);
    }
}


// ************************************************************************* //
