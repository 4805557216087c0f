/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    fiberWallTest

Description
    Unit tests of the segment-wall contact geometry, search and law of the
    fibre core (src/fiberCloud/fiberMath/contact/wall*, docs/model.md 11.2),
    free of OpenFOAM, and a driver for the Python tests:

        fiberWallTest                       the unit tests (exit 1 on a
                                            failure)
        fiberWallTest triangles IN OUT      per line of IN (a0 a1 p0 p1 p2,
                                            15 numbers: an axis segment and
                                            a triangle) one line to OUT:
                                            s qx qy qz distance

\*---------------------------------------------------------------------------*/

#include "wallContact.hpp"
#include "wallGeometry.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace foamfiber;

namespace
{

int failures = 0;

void check(const bool ok, const std::string& what)
{
    if (!ok)
    {
        ++failures;
        std::cout << "FAIL: " << what << std::endl;
    }
}

bool near(const double a, const double b, const double tol)
{
    return std::abs(a - b) <= tol;
}


//- A flat wall y = 0 of nx x nz unit squares (inward normal +y), patch 0
WallFaces floor(const int nx, const int nz, const double h = 1)
{
    WallFaces w;
    for (int k = 0; k < nz; ++k)
    {
        for (int i = 0; i < nx; ++i)
        {
            const double x = i*h, z = k*h;
            std::vector<Vec3> v
            {
                Vec3(x, 0, z), Vec3(x, 0, z + h), Vec3(x + h, 0, z + h),
                Vec3(x + h, 0, z)
            };
            w.append(v, Vec3(x + h/2, 0, z + h/2), Vec3(0, 1, 0), 0);
        }
    }
    return w;
}


//- Hand-worked cases of the segment-triangle closest points
void testTriangle()
{
    const Vec3 p0(0, 0, 0), p1(2, 0, 0), p2(0, 2, 0);
    // Above the interior, oblique: the lower end (0.5, 0.5, 1) is closest
    {
        const TriangleClosest c = closestSegmentTriangle
        (
            Vec3(0.5, 0.5, 1), Vec3(0.5, 0.5, 3), p0, p1, p2
        );
        check(near(c.distance, 1, 1e-15) && near(c.s, 0, 0), "end above face");
        check((c.q - Vec3(0.5, 0.5, 0)).norm() < 1e-15, "end above face: q");
    }
    // Piercing the face at (0.5, 0.5, 0)
    {
        const TriangleClosest c = closestSegmentTriangle
        (
            Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 3), p0, p1, p2
        );
        check(near(c.distance, 0, 0) && near(c.s, 0.25, 1e-15), "piercing");
    }
    // Parallel to the face, beyond its hypotenuse x + y = 2 at height 1:
    // the segment x + y = 3 (z = 1) from (3, 0, 1) to (0, 3, 1); closest to
    // the edge (2, 0)-(0, 2) at distance sqrt(1/2 + 1)
    {
        const TriangleClosest c = closestSegmentTriangle
        (
            Vec3(3, 0, 1), Vec3(0, 3, 1), p0, p1, p2
        );
        check(near(c.distance, std::sqrt(1.5), 1e-15), "parallel beyond edge");
    }
    // Beyond a vertex: the segment along y at x = -1, z = 1 over y in
    // [-2, -1]: its end (-1, -1, 1) closest to p0, distance sqrt 3
    {
        const TriangleClosest c = closestSegmentTriangle
        (
            Vec3(-1, -2, 1), Vec3(-1, -1, 1), p0, p1, p2
        );
        check(near(c.distance, std::sqrt(3.0), 1e-15), "vertex");
        check(near(c.w[0], 1, 1e-15), "vertex: weight");
    }
}


//- A segment lying on a flat wall of several faces: one contact, at the
//  middle of the segment, gap = height - d/2; across the edge of two faces
//  too; in the corner of the floor and a side wall: two
void testFlatWallAndCorner()
{
    WallFaces w = floor(4, 4);
    WallGrid grid;
    grid.build(w, 1.0);
    ContactParameters p;
    p.kn = 1; p.range = 0.05; p.restitution = 0.5; p.muStatic = 0.3;
    p.muKinetic = 0.3;
    const std::vector<ContactParameters> params(1, p);

    // Centre (1, 0.04, 1.3) on the edge x = 1 between faces, axis along x,
    // d = 0.06: gap 0.01
    Vec3 r(1.0, 0.04, 1.3), z(1, 0, 0), v(0, -0.1, 0), wv(0, 0, 0);
    double l = 1.2, d = 0.06, m = 1;
    long fib = 7;
    int idx = 0;
    SegmentSet s;
    s.n = 1; s.r = &r; s.z = &z; s.l = &l; s.d = &d; s.fibre = &fib;
    s.index = &idx;
    SegmentMotion mo;
    mo.v = &v; mo.w = &wv; mo.m = &m;
    WallHistory h0, h1;
    WallContactWork work;
    Vec3 F, T;
    const WallContactStatistics st =
        wallContactForces(s, mo, w, grid, params, 1e-3, h0, h1, work, &F, &T);
    // One plane (the two faces are coplanar), carried at both axis ends
    check(st.nContacts == 2, "flat wall: one plane over two faces, two ends");
    check(near(st.minGap, 0.01, 1e-15), "flat wall: gap");
    // Normal force per end k_n (h0 - h) - c_n v_n with v_n = -0.1 and
    // m_eff = m/2, along +y; no torque about the centre (symmetric ends)
    const double cn = p.normalDamping(m/2, p.dampingRatio());
    check(near(F(1), 2*(1*(0.05 - 0.01) + cn*0.1), 1e-15), "flat wall: force");
    check(std::abs(F(0)) < 1e-15 && std::abs(F(2)) < 1e-15, "flat wall: normal");
    check(T.norm() < 1e-15, "flat wall: no torque");

    // Tilted: the end x = 1.6 deeper: the contact point moves towards it
    // and the torque (about +z) lifts it
    z = Vec3(std::cos(0.02), -std::sin(0.02), 0);
    wallContactForces(s, mo, w, grid, params, 1e-3, h0, h1, work, &F, &T);
    check(T(2) > 0, "tilted: the torque lifts the deeper end");

    // The corner of the floor and a wall x = 0 (inward normal +x) of the
    // same patch: a segment along z at x = y = 0.04
    WallFaces c = floor(2, 2);
    for (int k = 0; k < 2; ++k)
    {
        for (int j = 0; j < 2; ++j)
        {
            std::vector<Vec3> v4
            {
                Vec3(0, j, k), Vec3(0, j + 1, k), Vec3(0, j + 1, k + 1),
                Vec3(0, j, k + 1)
            };
            c.append(v4, Vec3(0, j + 0.5, k + 0.5), Vec3(1, 0, 0), 0);
        }
    }
    WallGrid gc;
    gc.build(c, 0.5);
    r = Vec3(0.04, 0.04, 1.0);
    z = Vec3(0, 0, 1);
    v = Vec3::Zero();
    const WallContactStatistics sc =
        wallContactForces(s, mo, c, gc, params, 1e-3, h0, h1, work, &F, &T);
    check(sc.nContacts == 4, "corner: two walls, two ends each");
    check(near(F(0), 0.08, 1e-15) && near(F(1), 0.08, 1e-15), "corner: forces");

    // No allocation on a second call: the buffers keep their storage
    const void* b0 = work.candidates.data();
    const void* b1 = h1.entries.data();
    WallHistory h2;
    h2.entries.reserve(8);
    wallContactForces(s, mo, c, gc, params, 1e-3, h1, h2, work, &F, &T);
    wallContactForces(s, mo, c, gc, params, 1e-3, h2, h1, work, &F, &T);
    check(work.candidates.data() == b0 && h1.entries.data() == b1, "reuse");
}


//- A segment sliding from face to face keeps its spring
void testHistoryAcrossFaces()
{
    WallFaces w = floor(4, 1);
    WallGrid grid;
    grid.build(w, 1.0);
    ContactParameters p;
    p.kn = 1; p.range = 0.05; p.restitution = 0.5; p.muStatic = 10;
    p.muKinetic = 10;
    const std::vector<ContactParameters> params(1, p);
    // A short segment (l = 0.2) across z, sliding along x at 1 m/s through
    // x = 1 (the edge of faces 0 and 1)
    Vec3 r(0.9, 0.02, 0.5), z(0, 0, 1), v(1, 0, 0), wv(0, 0, 0);
    double l = 0.2, d = 0.02, m = 1;
    long fib = 1;
    int idx = 0;
    SegmentSet s;
    s.n = 1; s.r = &r; s.z = &z; s.l = &l; s.d = &d; s.fibre = &fib;
    s.index = &idx;
    SegmentMotion mo;
    mo.v = &v; mo.w = &wv; mo.m = &m;
    WallHistory h0, h1;
    WallContactWork work;
    Vec3 F, T;
    const double dt = 0.01;
    for (int k = 0; k < 20; ++k)
    {
        wallContactForces(s, mo, w, grid, params, dt, h0, h1, work, &F, &T);
        std::swap(h0, h1);
        r(0) += v(0)*dt;
    }
    // 20 steps of v dt = 0.01: the spring is 0.2 long, the face changed
    // two ends (keys 3 face + 0, 1) on face 1 now, each spring 0.2
    check(h0.size() == 2 && h0.entries[0].key.face == 3, "history: new face");
    check(h0.size() == 2 && h0.entries[1].key.face == 4, "history: new face");
    check(near(h0.entries[0].xi(0), 0.2, 1e-12), "history: spring kept");
    check(near(h0.entries[1].xi(0), 0.2, 1e-12), "history: spring kept");
}


//- The grid finds the faces the brute force finds
void testGrid()
{
    WallFaces w = floor(20, 20, 0.1);
    WallGrid grid;
    grid.build(w, 0.05);
    std::mt19937 gen(5);
    std::uniform_real_distribution<double> u(-0.2, 2.2);
    int total = 0;
    for (int q = 0; q < 200; ++q)
    {
        Vec3 lo(u(gen), u(gen) - 1, u(gen)), hi = lo;
        hi += Vec3(0.3*std::abs(u(gen)), 2, 0.3*std::abs(u(gen)));
        std::vector<int> got, want;
        grid.query(lo, hi, [&](const int f) { got.push_back(f); });
        for (int f = 0; f < w.size(); ++f)
        {
            Vec3 flo = w.points[w.pointStart[f]], fhi = flo;
            for (int k = w.pointStart[f]; k < w.pointStart[f + 1]; ++k)
            {
                flo = flo.cwiseMin(w.points[k]);
                fhi = fhi.cwiseMax(w.points[k]);
            }
            if
            (
                (flo.array() <= hi.array()).all()
             && (fhi.array() >= lo.array()).all()
            )
            {
                want.push_back(f);
            }
        }
        check(got == want, "grid = brute force");
        total += static_cast<int>(got.size());
    }
    check(total > 100, "grid: the queries find faces");
}


int trianglesDriver(const char* in, const char* out)
{
    std::ifstream is(in);
    FILE* o = std::fopen(out, "w");
    if (!is || !o)
    {
        std::cerr << "cannot open " << in << " or " << out << std::endl;
        return 1;
    }
    double x[15];
    for (;;)
    {
        for (int k = 0; k < 15; ++k)
        {
            is >> x[k];
        }
        if (!is)
        {
            break;
        }
        const TriangleClosest c = closestSegmentTriangle
        (
            Vec3(x[0], x[1], x[2]), Vec3(x[3], x[4], x[5]),
            Vec3(x[6], x[7], x[8]), Vec3(x[9], x[10], x[11]),
            Vec3(x[12], x[13], x[14])
        );
        std::fprintf
        (
            o, "%.17g %.17g %.17g %.17g %.17g\n",
            c.s, c.q(0), c.q(1), c.q(2), c.distance
        );
    }
    std::fclose(o);
    return 0;
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    if (argc == 4 && std::string(argv[1]) == "triangles")
    {
        return trianglesDriver(argv[2], argv[3]);
    }
    if (argc != 1)
    {
        std::cerr << "usage: fiberWallTest [triangles IN OUT]" << std::endl;
        return 2;
    }
    testTriangle();
    testFlatWallAndCorner();
    testHistoryAcrossFaces();
    testGrid();
    if (failures)
    {
        std::cout << failures << " failed" << std::endl;
        return 1;
    }
    std::cout << "fiberWallTest: all passed" << std::endl;
    return 0;
}

// ************************************************************************* //
