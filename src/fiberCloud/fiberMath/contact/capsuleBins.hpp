/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    An incremental bin grid of capsules for random sequential addition
    (docs/model.md section 12.7): capsules are inserted one fibre at a
    time, and a candidate fibre is tested against the capsules already
    inserted, in the 27 cells about each of its segment centres.

    Two capsules (axis lengths l_a, l_b, diameters d_a, d_b) can overlap
    only if their centres are closer than (l_a + l_b)/2 + (d_a + d_b)/2 <=
    max(l + d) (the segments' half-lengths plus their radii): with cubic
    cells of side h >= max(l + d) the two centres lie in the same or
    neighbouring cells. Centres beyond the grid are clamped to its edge
    cells (clamping keeps two centres closer than h in neighbouring
    cells). The number of cells is kept below 8 n + 64 for n capsules to
    come (h grown where needed), so that the memory and the work per query
    are bounded: the placement of F fibres is O(F) for a bounded density,
    no O(F^2).

    The overlap test is the capsule gap of segmentGeometry.hpp (12.1):
    closest distance of the axis segments minus (d_a + d_b)/2, overlap
    where it is below 0.

SourceFiles
    capsuleBins.hpp (header only)

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_capsuleBins_hpp
#define foamfiber_capsuleBins_hpp

#include "segmentGeometry.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace foamfiber
{

//- Capsules inserted one at a time, tested for overlaps (12.7)
class CapsuleBins
{
public:

    CapsuleBins() : h_(1), nx_(1), ny_(1), nz_(1), origin_(Vec3::Zero()) {}

    //- Grid over the box [lo, hi] that (nearly) all centres will lie in,
    //  of cubic cells of side >= cutoff > 0 (the largest l + d), at most
    //  8 nCapsules + 64 cells; removes every capsule
    void reset
    (
        const Vec3& lo,
        const Vec3& hi,
        const double cutoff,
        const long nCapsules
    )
    {
        origin_ = lo;
        const Vec3 span = (hi - lo).cwiseMax(Vec3::Constant(0.0));
        const double maxCells = 8.0*double(nCapsules) + 64.0;
        h_ = cutoff;
        for (;;)
        {
            const double n =
                std::floor(span(0)/h_ + 1)*std::floor(span(1)/h_ + 1)
               *std::floor(span(2)/h_ + 1);
            if (n <= maxCells)
            {
                break;
            }
            h_ *= 1.25;
        }
        nx_ = int(std::floor(span(0)/h_)) + 1;
        ny_ = int(std::floor(span(1)/h_)) + 1;
        nz_ = int(std::floor(span(2)/h_)) + 1;
        head_.assign(std::size_t(nx_)*ny_*nz_, -1);
        next_.clear();
        capsules_.clear();
        next_.reserve(std::size_t(nCapsules));
        capsules_.reserve(std::size_t(nCapsules));
    }

    //- Whether the capsule of centre r, unit axis z, length l and diameter
    //  d overlaps (gap < 0) any inserted capsule: the pairs whose centres
    //  are farther apart than the sum of their half-lengths and radii are
    //  skipped (they cannot touch), the others get the capsule gap
    bool overlaps
    (
        const Vec3& r,
        const Vec3& z,
        const double l,
        const double d
    ) const
    {
        const Vec3 b0 = r - 0.5*l*z;
        const Vec3 b1 = r + 0.5*l*z;
        const double reach = 0.5*(l + d);
        int c[3];
        cellOf(r, c);
        for (int k = std::max(c[2] - 1, 0); k <= std::min(c[2] + 1, nz_ - 1); ++k)
        for (int j = std::max(c[1] - 1, 0); j <= std::min(c[1] + 1, ny_ - 1); ++j)
        for (int i = std::max(c[0] - 1, 0); i <= std::min(c[0] + 1, nx_ - 1); ++i)
        {
            for (int m = head_[index(i, j, k)]; m >= 0; m = next_[m])
            {
                const Capsule& a = capsules_[m];
                const double far = a.reach + reach;
                if ((a.r - r).squaredNorm() >= far*far)
                {
                    continue;
                }
                if (capsuleGap(a.a0, a.a1, a.d, b0, b1, d) < 0)
                {
                    return true;
                }
            }
        }
        return false;
    }

    //- Insert the capsule of centre r, unit axis z, length l, diameter d
    void insert
    (
        const Vec3& r,
        const Vec3& z,
        const double l,
        const double d
    )
    {
        int c[3];
        cellOf(r, c);
        const int cell = index(c[0], c[1], c[2]);
        next_.push_back(head_[cell]);
        head_[cell] = int(capsules_.size());
        Capsule a;
        a.r = r;
        a.a0 = r - 0.5*l*z;
        a.a1 = r + 0.5*l*z;
        a.d = d;
        a.reach = 0.5*(l + d);
        capsules_.push_back(a);
    }

    //- Number of capsules inserted
    long size() const { return long(capsules_.size()); }

    //- Side of the cells [m]
    double cellSize() const { return h_; }


private:

    double h_;
    int nx_, ny_, nz_;
    Vec3 origin_;

    //- First capsule of each cell (-1: none), next capsule of its cell
    std::vector<int> head_;
    std::vector<int> next_;

    //- One inserted capsule: centre, end points of the axis, diameter,
    //  half of l + d (its reach from the centre)
    struct Capsule
    {
        Vec3 r, a0, a1;
        double d, reach;
    };

    std::vector<Capsule> capsules_;

    int index(const int i, const int j, const int k) const
    {
        return (k*ny_ + j)*nx_ + i;
    }

    void cellOf(const Vec3& r, int c[3]) const
    {
        const int n[3] = {nx_, ny_, nz_};
        for (int a = 0; a < 3; ++a)
        {
            const double x = std::floor((r(a) - origin_(a))/h_);
            c[a] = x < 0 ? 0 : (x >= n[a] ? n[a] - 1 : int(x));
        }
    }
};

} // End namespace foamfiber

#endif

// ************************************************************************* //
