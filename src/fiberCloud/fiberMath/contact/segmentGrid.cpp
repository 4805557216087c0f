/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Uniform-grid neighbour search and capsule contacts (docs/model.md
    sections 12.1-12.2).

SourceFiles
    segmentGrid.cpp

\*---------------------------------------------------------------------------*/

#include "segmentGrid.hpp"
#include "segmentGeometry.hpp"

#include <Eigen/Geometry>

#include "gridCellSize.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace foamfiber
{

void SegmentGrid::build(const int n, const Vec3* x, const double cutoff)
{
    if (!(cutoff > 0) || !std::isfinite(cutoff))
    {
        throw std::invalid_argument("contact search: cutoff must be positive");
    }
    n_ = n;
    x_ = x;
    cutoff2_ = cutoff*cutoff;
    if (n == 0)
    {
        nx_ = ny_ = nz_ = 0;
        cellStart_.assign(1, 0);
        return;
    }

    // Bounding box of the centres
    Vec3 lo = x[0], hi = x[0];
    for (int i = 1; i < n; ++i)
    {
        lo = lo.cwiseMin(x[i]);
        hi = hi.cwiseMax(x[i]);
    }
    if (!lo.allFinite() || !hi.allFinite())
    {
        throw std::invalid_argument("contact search: a centre is not finite");
    }
    const Vec3 ext = hi - lo;

    const double h = gridCellSize(ext, cutoff, n);     // 12.2
    h_ = h;
    origin_ = lo;
    nx_ = static_cast<int>(std::floor(ext(0)/h)) + 1;
    ny_ = static_cast<int>(std::floor(ext(1)/h)) + 1;
    nz_ = static_cast<int>(std::floor(ext(2)/h)) + 1;
    const int nc = nx_*ny_*nz_;

    // Counting sort of the centres by cell
    cellOf_.resize(static_cast<std::size_t>(n));
    sorted_.resize(static_cast<std::size_t>(n));
    cellStart_.assign(static_cast<std::size_t>(nc) + 1, 0);
    for (int i = 0; i < n; ++i)
    {
        const Vec3 q = (x[i] - lo)/h;
        const int ix = std::min(nx_ - 1, static_cast<int>(q(0)));
        const int iy = std::min(ny_ - 1, static_cast<int>(q(1)));
        const int iz = std::min(nz_ - 1, static_cast<int>(q(2)));
        const int c = ix + nx_*(iy + ny_*iz);
        cellOf_[i] = c;
        ++cellStart_[c + 1];
    }
    for (int c = 0; c < nc; ++c)
    {
        cellStart_[c + 1] += cellStart_[c];
    }
    // Fill, keeping the order of the indices within a cell
    for (int i = 0; i < n; ++i)
    {
        sorted_[cellStart_[cellOf_[i]]++] = i;
    }
    for (int c = nc; c > 0; --c)
    {
        cellStart_[c] = cellStart_[c - 1];
    }
    cellStart_[0] = 0;
    xs_.resize(static_cast<std::size_t>(n));
    for (int p = 0; p < n; ++p)
    {
        xs_[p] = x[sorted_[p]];
    }
}


Vec3 contactNormal
(
    const Vec3& pq,
    const double dist,
    const Vec3& za,
    const Vec3& zb,
    const Vec3& rab
)
{
    const double scale = std::max(pq.norm(), rab.norm());
    if (dist > 1e-12*scale && dist > 0)
    {
        return pq/dist;
    }
    // Axes that cross: the common perpendicular z_a x z_b, towards b's
    // centre; parallel axes on one line: any perpendicular of z_a, towards
    // b's centre where it can
    Vec3 n = za.cross(zb);
    if (!(n.squaredNorm() > 1e-24))
    {
        const Vec3 e = std::abs(za(0)) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
        n = za.cross(e);
    }
    n.normalize();
    return n.dot(rab) < 0 ? Vec3(-n) : n;
}


namespace
{

//- The test of one candidate pair (i, j) of findContacts: the contact
//  appended where the capsule gap is below range
inline void testPair
(
    const SegmentSet& s,
    const double range,
    int i,
    int j,
    std::vector<SegmentContact>& contacts
)
{
    // a: the segment first by global id (fibre, index), so that the
    // geometry is computed in one order whatever the memory order (bit
    // for bit the same contact on every processor and after a sort)
    if
    (
        s.fibre[j] < s.fibre[i]
     || (s.fibre[j] == s.fibre[i] && s.index[j] < s.index[i])
    )
    {
        std::swap(i, j);
    }
    if
    (
        s.fibre[i] == s.fibre[j]
     && std::abs(s.index[i] - s.index[j]) < 2
    )
    {
        return;     // neighbours at a joint
    }
    // A cheap bound first: the two axes' lines are at least the
    // distance |(r_j - r_i).(z_i x z_j)|/|z_i x z_j| apart, and the
    // segments no nearer; most candidates of the grid are rejected so
    // (the bound is loosened by 1e-9 relative, so that round-off never
    // drops a contact that closestPoints would find). Near-parallel
    // axes (sin^2 below 1e-6) go to closestPoints
    {
        const Vec3 zc = s.z[i].cross(s.z[j]);
        const double c2 = zc.squaredNorm();
        const double lim = 0.5*(s.d[i] + s.d[j]) + range;
        const double e = zc.dot(s.r[j] - s.r[i]);
        if (c2 > 1e-6 && e*e > c2*lim*lim*(1 + 1e-9))
        {
            return;
        }
    }
    const double hi = 0.5*s.l[i], hj = 0.5*s.l[j];
    const Vec3 a0 = s.r[i] - hi*s.z[i], a1 = s.r[i] + hi*s.z[i];
    const Vec3 b0 = s.r[j] - hj*s.z[j], b1 = s.r[j] + hj*s.z[j];
    const SegmentClosest c = closestPoints(a0, a1, b0, b1);
    const double gap = c.distance - 0.5*(s.d[i] + s.d[j]);
    if (!(gap < range))
    {
        return;
    }
    SegmentContact k;
    k.a = i;
    k.b = j;
    k.sa = (c.s - 0.5)*s.l[i];
    k.sb = (c.t - 0.5)*s.l[j];
    k.gap = gap;
    const Vec3 pq = (b0 + c.t*(b1 - b0)) - (a0 + c.s*(a1 - a0));
    k.normal = contactNormal(pq, c.distance, s.z[i], s.z[j], s.r[j] - s.r[i]);
    contacts.push_back(k);
}

//- The contacts in the order of the indices (a, b)
inline void sortContacts(std::vector<SegmentContact>& contacts)
{
    std::sort
    (
        contacts.begin(), contacts.end(),
        [](const SegmentContact& x, const SegmentContact& y)
        {
            return x.a < y.a || (x.a == y.a && x.b < y.b);
        }
    );
}

//- Two capsules within the range have centres at most
//  (l_a + l_b)/2 + (d_a + d_b)/2 + range <= max(l + d) + range apart
inline double reachOf(const SegmentSet& s)
{
    double reach = 0;
    for (int i = 0; i < s.n; ++i)
    {
        reach = std::max(reach, s.l[i] + s.d[i]);
    }
    return reach;
}

} // End anonymous namespace


void findContacts
(
    const SegmentSet& s,
    const double range,
    SegmentGrid& grid,
    std::vector<SegmentContact>& contacts
)
{
    contacts.clear();
    if (s.n == 0)
    {
        return;
    }
    if (!(range >= 0) || !std::isfinite(range))
    {
        throw std::invalid_argument("contact range must be non-negative");
    }
    grid.build(s.n, s.r, reachOf(s) + range);
    grid.forEachPair([&](int i, int j)
    {
        testPair(s, range, i, j, contacts);
    });
    sortContacts(contacts);
}


bool ContactSearch::valid(const SegmentSet& s, const double range) const
{
    if
    (
        range != range_ || static_cast<std::size_t>(s.n) != r0_.size()
     || !std::equal(fibre0_.begin(), fibre0_.end(), s.fibre)
     || !std::equal(index0_.begin(), index0_.end(), s.index)
    )
    {
        return false;
    }
    // A point r + s z of an axis (|s| <= l/2) has moved by at most
    // |r - r_0| + (l/2)|z - z_0|: two capsules' gap by at most twice that
    const double half = 0.5*skin_;
    for (int i = 0; i < s.n; ++i)
    {
        if
        (
            (s.r[i] - r0_[i]).norm() + 0.5*s.l[i]*(s.z[i] - z0_[i]).norm()
          > half
        )
        {
            return false;
        }
    }
    return true;
}


void ContactSearch::find
(
    const SegmentSet& s,
    const double range,
    std::vector<SegmentContact>& contacts
)
{
    ++calls_;
    contacts.clear();
    if (s.n == 0)
    {
        return;
    }
    if (!(range >= 0) || !std::isfinite(range))
    {
        throw std::invalid_argument("contact range must be non-negative");
    }
    const std::size_t n = static_cast<std::size_t>(s.n);
    const bool build = !valid(s, range);
    if (build)
    {
        // The grid's candidates (the cutoff bounds the centres' distance
        // of a pair within range + skin), in the cells' order
        double dMax = 0;
        for (int i = 0; i < s.n; ++i)
        {
            dMax = std::max(dMax, s.d[i]);
        }
        skin_ = skinFraction_*dMax;
        grid_.build(s.n, s.r, reachOf(s) + range + skin_);
        order_ = grid_.sorted();
        r0_.assign(s.r, s.r + n);
        z0_.assign(s.z, s.z + n);
        fibre0_.assign(s.fibre, s.fibre + n);
        index0_.assign(s.index, s.index + n);
        fibreS_.resize(n); indexS_.resize(n); lS_.resize(n); dS_.resize(n);
        for (std::size_t p = 0; p < n; ++p)
        {
            const int k = order_[p];
            fibreS_[p] = s.fibre[k];
            indexS_[p] = s.index[k];
            lS_[p] = s.l[k];
            dS_[p] = s.d[k];
        }
        range_ = range;
        ++builds_;
    }

    // The segments in the cells' order (neighbours in space near in memory)
    rS_.resize(n);
    zS_.resize(n);
    for (std::size_t p = 0; p < n; ++p)
    {
        rS_[p] = s.r[order_[p]];
        zS_[p] = s.z[order_[p]];
    }
    SegmentSet o;
    o.n = s.n;
    o.r = rS_.data(); o.z = zS_.data(); o.l = lS_.data(); o.d = dS_.data();
    o.fibre = fibreS_.data(); o.index = indexS_.data();

    if (build)
    {
        // The list: the pairs within range + skin now, which no pair
        // within the range later misses while the list is valid
        buildContacts_.clear();
        grid_.forEachPosition([&](int p, int q)
        {
            testPair(o, range + skin_, p, q, buildContacts_);
        });
        pairs_.clear();
        for (const SegmentContact& c : buildContacts_)
        {
            pairs_.emplace_back(c.a, c.b);
        }
    }
    for (const std::pair<int, int>& p : pairs_)
    {
        testPair(o, range, p.first, p.second, contacts);
    }
    for (SegmentContact& c : contacts)
    {
        c.a = order_[c.a];
        c.b = order_[c.b];
    }
    sortContacts(contacts);
}

} // End namespace foamfiber

// ************************************************************************* //
