/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Geometry of segment-wall contacts (docs/model.md section 11.2).

SourceFiles
    wallGeometry.cpp

\*---------------------------------------------------------------------------*/

#include "wallGeometry.hpp"
#include "gridCellSize.hpp"
#include "segmentGeometry.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace foamfiber
{

Vec3 closestPointTriangle
(
    const Vec3& x,
    const Vec3& a,
    const Vec3& b,
    const Vec3& c,
    double w[3]
)
{
    //- Ericson 2005, 5.1.5: d1..d6 the projections of x - a, x - b, x - c
    //  on the edges ab, ac; the vertex, edge and face regions in turn
    const Vec3 ab = b - a, ac = c - a, ax = x - a;
    const double d1 = ab.dot(ax), d2 = ac.dot(ax);
    if (d1 <= 0 && d2 <= 0)
    {
        w[0] = 1; w[1] = 0; w[2] = 0;
        return a;
    }
    const Vec3 bx = x - b;
    const double d3 = ab.dot(bx), d4 = ac.dot(bx);
    if (d3 >= 0 && d4 <= d3)
    {
        w[0] = 0; w[1] = 1; w[2] = 0;
        return b;
    }
    const double vc = d1*d4 - d3*d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
    {
        const double v = d1/(d1 - d3);
        w[0] = 1 - v; w[1] = v; w[2] = 0;
        return a + v*ab;
    }
    const Vec3 cx = x - c;
    const double d5 = ab.dot(cx), d6 = ac.dot(cx);
    if (d6 >= 0 && d5 <= d6)
    {
        w[0] = 0; w[1] = 0; w[2] = 1;
        return c;
    }
    const double vb = d5*d2 - d1*d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
    {
        const double v = d2/(d2 - d6);
        w[0] = 1 - v; w[1] = 0; w[2] = v;
        return a + v*ac;
    }
    const double va = d3*d6 - d5*d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    {
        const double v = (d4 - d3)/((d4 - d3) + (d5 - d6));
        w[0] = 0; w[1] = 1 - v; w[2] = v;
        return b + v*(c - b);
    }
    const double den = 1/(va + vb + vc);
    const double v = vb*den, u = vc*den;
    w[0] = 1 - v - u; w[1] = v; w[2] = u;
    return a + v*ab + u*ac;
}


TriangleClosest closestSegmentTriangle
(
    const Vec3& a0,
    const Vec3& a1,
    const Vec3& p0,
    const Vec3& p1,
    const Vec3& p2
)
{
    TriangleClosest best;
    const Vec3 da = a1 - a0;
    const Vec3 nt = (p1 - p0).cross(p2 - p0);
    const double area2 = nt.squaredNorm();

    // The axis pierces the triangle's plane between its ends: inside?
    if (area2 > 0)
    {
        const double e0 = nt.dot(a0 - p0), e1 = nt.dot(a1 - p0);
        if ((e0 <= 0 && e1 >= 0) || (e0 >= 0 && e1 <= 0))
        {
            if (e0 != e1)
            {
                const double t = e0/(e0 - e1);
                const Vec3 x = a0 + t*da;
                // Barycentric weights by the signed areas of the sub-triangles
                const double w1 = nt.dot((x - p0).cross(p2 - p0))/area2;
                const double w2 = nt.dot((p1 - p0).cross(x - p0))/area2;
                const double w0 = 1 - w1 - w2;
                if (w0 >= 0 && w1 >= 0 && w2 >= 0)
                {
                    best.s = t;
                    best.q = x;
                    best.w[0] = w0; best.w[1] = w1; best.w[2] = w2;
                    best.distance = 0;
                    return best;
                }
            }
        }
    }

    best.distance = -1;
    // The ends against the triangle (a degenerate triangle: its edges only)
    if (area2 > 0)
    {
        for (int e = 0; e < 2; ++e)
        {
            const Vec3& x = e ? a1 : a0;
            double w[3];
            const Vec3 q = closestPointTriangle(x, p0, p1, p2, w);
            const double dist = (x - q).norm();
            if (best.distance < 0 || dist < best.distance)
            {
                best.s = e;
                best.q = q;
                best.w[0] = w[0]; best.w[1] = w[1]; best.w[2] = w[2];
                best.distance = dist;
            }
        }
    }
    // The axis against the three edges
    const Vec3* p[3] = {&p0, &p1, &p2};
    for (int e = 0; e < 3; ++e)
    {
        const int i = e, j = (e + 1) % 3;
        const SegmentClosest c = closestPoints(a0, a1, *p[i], *p[j]);
        if (best.distance < 0 || c.distance < best.distance)
        {
            best.s = c.s;
            best.q = *p[i] + c.t*(*p[j] - *p[i]);
            best.w[0] = best.w[1] = best.w[2] = 0;
            best.w[i] = 1 - c.t;
            best.w[j] = c.t;
            best.distance = c.distance;
        }
    }
    return best;
}


void WallFaces::append
(
    const std::vector<Vec3>& vertices,
    const Vec3& c,
    const Vec3& n,
    const int patchi
)
{
    centre.push_back(c);
    normal.push_back(n);
    patch.push_back(patchi);
    points.insert(points.end(), vertices.begin(), vertices.end());
    pointStart.push_back(static_cast<int>(points.size()));
}


FaceClosest closestSegmentFace
(
    const Vec3& a0,
    const Vec3& a1,
    const WallFaces& faces,
    const int f
)
{
    FaceClosest best;
    best.distance = -1;
    best.s = 0;
    best.interior = false;
    const Vec3& c = faces.centre[f];
    const int b = faces.pointStart[f], e = faces.pointStart[f + 1];
    for (int k = b; k < e; ++k)
    {
        const Vec3& v0 = faces.points[k];
        const Vec3& v1 = faces.points[k + 1 < e ? k + 1 : b];
        const TriangleClosest t = closestSegmentTriangle(a0, a1, c, v0, v1);
        if (best.distance < 0 || t.distance < best.distance)
        {
            best.s = t.s;
            best.q = t.q;
            best.distance = t.distance;
            // Interior of the face: off the face's edge v0 v1 (the other
            // two edges of the triangle are inside the face)
            best.interior = t.w[0] > 1e-12;
        }
    }
    return best;
}


int WallGrid::cellIndex(const double x, const int d, const int n) const
{
    const double u = std::floor((x - origin_(d))/h_);
    return u < 0 ? 0 : (u >= n ? n - 1 : static_cast<int>(u));
}


void WallGrid::build(const WallFaces& faces, const double minCell)
{
    if (!(minCell > 0) || !std::isfinite(minCell))
    {
        throw std::invalid_argument("wall search: the cell size must be positive");
    }
    const int n = faces.size();
    lo_.resize(static_cast<std::size_t>(n));
    hi_.resize(static_cast<std::size_t>(n));
    seen_.assign(static_cast<std::size_t>(n), 0u);
    stamp_ = 0;
    found_.clear();
    found_.reserve(static_cast<std::size_t>(n));
    if (n == 0)
    {
        nx_ = ny_ = nz_ = 0;
        cellStart_.assign(1, 0);
        cellFaces_.clear();
        return;
    }
    Vec3 lo = faces.centre[0], hi = lo;
    for (int f = 0; f < n; ++f)
    {
        Vec3 flo = faces.centre[f], fhi = flo;
        for (int k = faces.pointStart[f]; k < faces.pointStart[f + 1]; ++k)
        {
            flo = flo.cwiseMin(faces.points[k]);
            fhi = fhi.cwiseMax(faces.points[k]);
        }
        lo_[f] = flo;
        hi_[f] = fhi;
        lo = lo.cwiseMin(flo);
        hi = hi.cwiseMax(fhi);
    }
    const Vec3 ext = hi - lo;
    const double h = gridCellSize(ext, minCell, n);     // 12.2
    h_ = h;
    origin_ = lo;
    boxHi_ = hi;
    nx_ = static_cast<int>(std::floor(ext(0)/h)) + 1;
    ny_ = static_cast<int>(std::floor(ext(1)/h)) + 1;
    nz_ = static_cast<int>(std::floor(ext(2)/h)) + 1;
    const int nc = nx_*ny_*nz_;

    // Two passes: count the faces of each cell, then fill
    cellStart_.assign(static_cast<std::size_t>(nc) + 1, 0);
    for (int pass = 0; pass < 2; ++pass)
    {
        std::vector<int> fill;
        if (pass == 1)
        {
            for (int c = 0; c < nc; ++c)
            {
                cellStart_[c + 1] += cellStart_[c];
            }
            cellFaces_.resize(static_cast<std::size_t>(cellStart_[nc]));
            fill.assign(cellStart_.begin(), cellStart_.end() - 1);
        }
        for (int f = 0; f < n; ++f)
        {
            const int i0 = cellIndex(lo_[f](0), 0, nx_);
            const int i1 = cellIndex(hi_[f](0), 0, nx_);
            const int j0 = cellIndex(lo_[f](1), 1, ny_);
            const int j1 = cellIndex(hi_[f](1), 1, ny_);
            const int k0 = cellIndex(lo_[f](2), 2, nz_);
            const int k1 = cellIndex(hi_[f](2), 2, nz_);
            for (int k = k0; k <= k1; ++k)
            {
                for (int j = j0; j <= j1; ++j)
                {
                    for (int i = i0; i <= i1; ++i)
                    {
                        const int c = i + nx_*(j + ny_*k);
                        if (pass == 0)
                        {
                            ++cellStart_[c + 1];
                        }
                        else
                        {
                            cellFaces_[fill[c]++] = f;
                        }
                    }
                }
            }
        }
    }
}

} // End namespace foamfiber

// ************************************************************************* //
