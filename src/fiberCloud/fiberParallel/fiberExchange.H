/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberExchange

Description
    The exchanges a fibre cloud needs under domain decomposition
    (docs/parallel.md), on OpenFOAM's parallel layer only (Pstream,
    PstreamBuffers, reductions): no process management of its own.

    A fibre is owned whole by one processor (the one whose part of the mesh
    holds its segment 0); its other segments may lie in other parts. This
    class provides, for the owner:
      claim       which processor owns each of a list of points known on
                  every processor (the start from a dictionary: lowest
                  processor whose part holds the point)
      locate      the processor and cell of points that left the local part:
                  the caller's own walk (locateFunction) is continued on
                  the neighbour across the processor face it left by, as
                  often as needed, so that the cell and the boundary exit
                  face found are those of the same walk in serial; points
                  without a walk start are searched (findCell) on the
                  processors whose bounding box holds them
      evaluate    values computed on the processor holding each point (the
                  flow sample of a remote segment): one round trip
      migrate     records (a whole fibre each) sent to their new owners
      regroup     whole fibres from per-segment records as decomposePar
                  splits a state (by the cell of each segment): rendezvous
                  on a processor chosen by the fibre's id, then to the
                  processor that holds segment 0

    Every function is collective (all processors call it, with possibly
    empty lists) and works unchanged without -parallel (one processor).

SourceFiles
    fiberExchange.C

\*---------------------------------------------------------------------------*/

#ifndef fiberExchange_H
#define fiberExchange_H

#include "polyMesh.H"
#include "treeBoundBox.H"
#include "labelList.H"
#include "scalarList.H"

#include <functional>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class fiberExchange Declaration
\*---------------------------------------------------------------------------*/

class fiberExchange
{
public:

    //- The caller's walk: the cell holding p, walking from cell start
    //  (-1: search); -1 when p is outside the local part, then exitFace is
    //  the boundary (or processor) face the walk left by, -1 if unknown.
    //  A walk reaching a processor face should return at once (-1 and the
    //  face), without an octree search of its own part: that search costs
    //  about 50 us a point (measured in benchmarks/parallel.py)
    typedef std::function<label(const point&, label, label&)>
        locateFunction;

    //- Values at n points held by this processor: fn(n, points, cells,
    //  hints (2 per point, updated), values (width per point))
    typedef std::function
    <
        void(label, const point*, const label*, label*, scalar*)
    > evaluateFunction;

    //- Where a located point is
    struct location
    {
        //- Processor holding the point, -1 outside the domain
        label proc;
        //- Cell on that processor (-1 outside the domain)
        label cell;
        //- Outside the domain: the patch of the boundary face the walk left
        //  by (-1 if unknown) and its unit normal
        label patch;
        bool wall;
        vector normal;
    };


private:

    // Private Data

        //- The (processor part of the) mesh
        const polyMesh& mesh_;

        //- Bounding box of every processor's part, slightly inflated
        List<treeBoundBox> procBb_;

        //- For each neighbour processor, the index of the processor patch
        //  to it (-1: no common face)
        labelList procPatch_;

        //- Bytes this processor received in the exchanges so far
        mutable double bytesReceived_;


    // Private Member Functions

        //- Processors (other than this one) whose box holds p
        labelList candidates(const point& p) const;


public:

    // Constructors

        //- Gather the processors' bounding boxes (collective)
        explicit fiberExchange(const polyMesh& mesh);

        //- No copy construct
        fiberExchange(const fiberExchange&) = delete;

        //- No copy assignment
        void operator=(const fiberExchange&) = delete;


    // Member Functions

        //- The mesh
        const polyMesh& mesh() const
        {
            return mesh_;
        }

        //- Bounding boxes of the processors' parts
        const List<treeBoundBox>& procBoxes() const
        {
            return procBb_;
        }

        //- Bytes this processor received in the exchanges since
        //  construction (PstreamBuffers' receive sizes: the traffic)
        double bytesReceived() const
        {
            return bytesReceived_;
        }

        //- The owner of each of the points p, which every processor gives
        //  in the same order: the lowest processor whose part holds it,
        //  -1 outside the domain; cell is the local cell on the owner, -1
        //  elsewhere. Found by find (the caller's walk, -1 when p is not in
        //  this part), or findCell: the points no processor's find found
        //  are searched again with findCell (an octree search costs tens of
        //  microseconds a point, a short walk far less). O(p.size()) on
        //  every processor: the start from the dictionary and injection
        labelList claim
        (
            const UList<point>& p,
            labelList& cell,
            const std::function<label(const point&)>& find = nullptr
        ) const;

        //- Locate points anywhere in the decomposed mesh. For every point
        //  i, where its walk starts:
        //    startFace[i] >= 0: the walk (on this processor) left by this
        //        face of a processor patch: it goes on from the
        //        neighbour's cell across that face;
        //    else startCell[i] >= 0: from that cell of processor
        //        startProc[i] (a segment's last cell, on any processor);
        //    else: this processor's part is searched, then the processors
        //        whose box holds p[i] (lowest processor finding it wins).
        //  A walk goes on with the same locateFunction on every processor,
        //  across processor faces, until it ends in a cell or leaves the
        //  domain through a boundary face that is not a processor face
        //  (location::patch, wall, normal), so that it ends where the same
        //  walk ends in serial
        List<location> locate
        (
            const UList<point>& p,
            const labelUList& startFace,
            const labelUList& startProc,
            const labelUList& startCell,
            const locateFunction& walk
        ) const;

        //- Values at points held by other processors: point i is in cell
        //  cell[i] of processor proc[i]; fn computes width values per point
        //  there (and updates its 2 hints). Returns width*p.size() values
        //  in the order of p (one round trip)
        scalarField evaluate
        (
            const UList<point>& p,
            const labelUList& proc,
            const labelUList& cell,
            labelList& hints,
            const label width,
            const evaluateFunction& fn
        ) const;

        //- Send record i (labels[i], scalars[i]) to processor dest[i]
        //  (records with dest[i] == this processor are not sent: the caller
        //  keeps them); returns the records received, by sending processor
        //  and in the order sent
        void migrate
        (
            const labelUList& dest,
            const UList<labelList>& labels,
            const UList<scalarList>& scalars,
            List<labelList>& labelsIn,
            List<scalarList>& scalarsIn
        ) const;

        //- Whole fibres from per-segment records: labels[k] starts with
        //  (setId, fiberId, segmentId), the rest and scalars[k] are the
        //  caller's; record k was read by this processor (the processor
        //  whose part holds the segment, as decomposePar splits a state).
        //  nSegments[setId] is N of each set. Returns, on the owner of each
        //  fibre (the processor that read its segment 0), the records of
        //  its fibres sorted by (setId, fiberId, segmentId): N consecutive
        //  records per fibre. A fibre with a missing or doubled segment is
        //  a FatalError naming the set index and the fibre id
        void regroup
        (
            const labelUList& nSegments,
            const UList<labelList>& labels,
            const UList<scalarList>& scalars,
            List<labelList>& labelsOut,
            List<scalarList>& scalarsOut
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
