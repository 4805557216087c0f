/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Neighbour search for segment contacts (docs/model.md section 12.2): the
    segment centres binned in a uniform grid of cubic cells of side h >=
    the cutoff (the largest l + d of the segments plus the contact range),
    so that two segments whose capsules come within the range have centres
    in the same or neighbouring cells. Each cell is paired with itself and
    its 13 forward neighbours: every candidate pair once, O(n) work for a
    bounded number of centres per cell, no O(n^2) anywhere.

    The grid covers the bounding box of the centres; where that would take
    more than 8 n + 64 cells (a sparse cloud), h is grown until it does not.
    The arrays are kept between calls: after the first call with a given n
    (and bounding box) nothing is allocated.

    findContacts refines the candidates to the pairs whose capsule gap
    (segmentGeometry.hpp) is below the contact range, excluding a segment's
    neighbours in its own fibre (|i - j| < 2: they meet at a joint).

    Usage:
    \verbatim
        foamfiber::SegmentGrid grid;
        std::vector<foamfiber::SegmentContact> contacts;
        foamfiber::SegmentSet s;       // n segments: centre, axis, l, d, ids
        foamfiber::findContacts(s, range, grid, contacts);
    \endverbatim

SourceFiles
    segmentGrid.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_segmentGrid_hpp
#define foamfiber_segmentGrid_hpp

#include "fiberTypes.hpp"

#include <vector>

namespace foamfiber
{

//- Uniform grid of the centres x[n] (12.2)
class SegmentGrid
{
public:

    SegmentGrid() : n_(0), h_(0), cutoff2_(0), nx_(0), ny_(0), nz_(0),
        origin_(Vec3::Zero()), x_(nullptr) {}

    //- Bin the n centres x (kept by pointer until the next build) in cells
    //  of side h >= cutoff > 0
    void build(int n, const Vec3* x, double cutoff);

    //- f(i, j) for every pair i != j of centres with |x_i - x_j| <= cutoff,
    //  each pair once (i and j in the order of the cells, not sorted)
    template<class F>
    void forEachPair(F&& f) const;

    //- The same pairs as positions p < q... in the order of the cells
    //  (sorted()[p] is the centre at position p)
    template<class F>
    void forEachPosition(F&& f) const;

    //- The centres' indices in the order of the cells
    const std::vector<int>& sorted() const { return sorted_; }

    //- Side of the cells [m]
    double cellSize() const { return h_; }

    //- Number of cells
    int nCells() const { return nx_*ny_*nz_; }

private:

    int n_;
    double h_;
    double cutoff2_;
    int nx_, ny_, nz_;
    Vec3 origin_;
    const Vec3* x_;

    //- Cell of each centre, and the centres sorted by cell with the start
    //  of each cell in sorted_ (nCells + 1)
    std::vector<int> cellOf_;
    std::vector<int> sorted_;

    //- The centres in the order of sorted_ (contiguous reads in the pair
    //  loops)
    std::vector<Vec3> xs_;
    std::vector<int> cellStart_;
};


//- The segments to search, n of them (arrays of n): centre r [m], unit
//  axis z, length l [m], diameter d [m], and per segment its fibre's
//  global id and its index in the fibre (to exclude joint neighbours)
struct SegmentSet
{
    int n;
    const Vec3* r;
    const Vec3* z;
    const double* l;
    const double* d;
    const long* fibre;
    const int* index;

    SegmentSet()
    : n(0), r(nullptr), z(nullptr), l(nullptr), d(nullptr), fibre(nullptr),
      index(nullptr) {}
};


//- One contact: segments a, b (indices into the SegmentSet; a the first by
//  global id (fibre, index)), the
//  parameters of the closest points along their axes (sa, sb in [-l/2, l/2]
//  from the centre, as r + s z), the gap [m] and the unit normal from a's
//  closest point to b's (zero where the axes cross)
struct SegmentContact
{
    int a;
    int b;
    double sa;
    double sb;
    double gap;
    Vec3 normal;
};


//- Unit contact normal from a to b: pq/|pq| for the vector pq between the
//  closest points, |pq| = dist; where the axes cross (dist below 1e-12 of
//  the scale) the unit common perpendicular z_a x z_b, oriented towards
//  b's centre (rab = r_b - r_a)
Vec3 contactNormal
(
    const Vec3& pq,
    double dist,
    const Vec3& za,
    const Vec3& zb,
    const Vec3& rab
);


//- The pairs of s whose capsule gap is below range (12.1-12.2), excluding
//  segments of one fibre less than two apart, sorted by the indices (a, b);
//  grid and
//  contacts are reused (no allocation once their sizes are reached)
void findContacts
(
    const SegmentSet& s,
    double range,
    SegmentGrid& grid,
    std::vector<SegmentContact>& contacts
);


//- The contacts of s (as findContacts) from a Verlet list (12.2): the pairs
//  whose capsule gap is below range + skin when the list is built are kept
//  and only they are tested, until a point of a segment's axis has moved
//  by half the skin since (|r - r_0| + (l/2)|z - z_0| > skin/2 for some
//  segment: a gap then has changed by less than the skin) or the segments
//  are not the same ones in the same order (fibres sorted, removed,
//  migrated, other referred segments), when it is built again. The
//  contacts found are those of findContacts, in the same order, to the
//  last bit: only the work differs. The tests read the segments copied
//  into the grid's order of cells, so that neighbours in space are near
//  in memory
class ContactSearch
{
public:

    //- skinFraction: the skin as a fraction of the largest diameter
    explicit ContactSearch(double skinFraction = 1)
    :
        skinFraction_(skinFraction), skin_(0), range_(-1), builds_(0),
        calls_(0)
    {}

    void find
    (
        const SegmentSet& s,
        double range,
        std::vector<SegmentContact>& contacts
    );

    //- Lists built and searches done since construction
    long builds() const { return builds_; }
    long calls() const { return calls_; }

    //- Candidate pairs in the list
    std::size_t nCandidates() const { return pairs_.size(); }

private:

    bool valid(const SegmentSet& s, double range) const;

    double skinFraction_;
    double skin_;
    double range_;
    long builds_;
    long calls_;
    SegmentGrid grid_;

    //- The candidates as positions in the grid's order (cells), and the
    //  segment at each position: the tests read the segments' data copied
    //  into that order (neighbours in space near in memory)
    std::vector<std::pair<int, int>> pairs_;
    std::vector<int> order_;

    //- At the build: centres and axes (by segment), ids (by segment and in
    //  order), the pairs then within range + skin
    std::vector<Vec3> r0_, z0_;
    std::vector<SegmentContact> buildContacts_;
    std::vector<long> fibre0_;
    std::vector<int> index0_;
    std::vector<long> fibreS_;
    std::vector<int> indexS_;
    std::vector<double> lS_, dS_;

    //- Each search: centres and axes in order
    std::vector<Vec3> rS_, zS_;
};


// * * * * * * * * * * * * * * * Template code * * * * * * * * * * * * * * * //

template<class F>
void SegmentGrid::forEachPosition(F&& f) const
{
    // The cell itself and its 13 forward neighbours: offsets (dx, dy, dz)
    // with dz > 0, or dz = 0 and dy > 0, or dz = dy = 0 and dx > 0
    static const int off[13][3] =
    {
        {1, 0, 0},
        {-1, 1, 0}, {0, 1, 0}, {1, 1, 0},
        {-1, -1, 1}, {0, -1, 1}, {1, -1, 1},
        {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
        {-1, 1, 1}, {0, 1, 1}, {1, 1, 1}
    };
    for (int iz = 0; iz < nz_; ++iz)
    {
        for (int iy = 0; iy < ny_; ++iy)
        {
            for (int ix = 0; ix < nx_; ++ix)
            {
                const int c = ix + nx_*(iy + ny_*iz);
                const int b0 = cellStart_[c], b1 = cellStart_[c + 1];
                if (b0 == b1)
                {
                    continue;
                }
                for (int p = b0; p < b1; ++p)
                {
                    const Vec3& xp = xs_[p];
                    for (int q = p + 1; q < b1; ++q)
                    {
                        if ((xp - xs_[q]).squaredNorm() <= cutoff2_)
                        {
                            f(p, q);
                        }
                    }
                }
                for (const auto& o : off)
                {
                    const int jx = ix + o[0], jy = iy + o[1], jz = iz + o[2];
                    if
                    (
                        jx < 0 || jx >= nx_ || jy < 0 || jy >= ny_
                     || jz >= nz_
                    )
                    {
                        continue;
                    }
                    const int d = jx + nx_*(jy + ny_*jz);
                    const int e0 = cellStart_[d], e1 = cellStart_[d + 1];
                    for (int p = b0; p < b1; ++p)
                    {
                        const Vec3& xp = xs_[p];
                        for (int q = e0; q < e1; ++q)
                        {
                            if ((xp - xs_[q]).squaredNorm() <= cutoff2_)
                            {
                                f(p, q);
                            }
                        }
                    }
                }
            }
        }
    }
}


template<class F>
void SegmentGrid::forEachPair(F&& f) const
{
    forEachPosition([&](const int p, const int q)
    {
        f(sorted_[p], sorted_[q]);
    });
}

} // End namespace foamfiber

#endif

// ************************************************************************* //
