/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    fiberContactTest

Description
    Unit tests of the contact geometry and neighbour search of the fibre core
    (src/fiberCloud/fiberMath/contact, docs/model.md 12.1-12.2), free of
    OpenFOAM, and a driver for the Python tests:

        fiberContactTest                         the unit tests (exit 1 on a
                                                 failure)
        fiberContactTest contacts RANGE IN OUT   the contacts of the segments
                                                 of IN (one per line:
                                                 rx ry rz zx zy zz l d fibre
                                                 index) with gap < RANGE,
                                                 one per line to OUT:
                                                 a b sa sb gap nx ny nz
        fiberContactTest forces KN RANGE E KT MUS MUK FC DT IN OUT
                                                 the contact forces of the
                                                 segments of IN (as above plus
                                                 vx vy vz wx wy wz m per
                                                 line): two calls, the second
                                                 with the first's history;
                                                 per segment to OUT:
                                                 Fx Fy Fz Tx Ty Tz

\*---------------------------------------------------------------------------*/

#include "contactLaw.hpp"
#include "segmentGeometry.hpp"
#include "segmentGrid.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <utility>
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


//- Analytic cases of the closest points (each worked out by hand)
void testClosestPoints()
{
    // Perpendicular crossing at a distance 2 (a along x at z = 0, b along y
    // at z = 2): distance 2 at the middles
    {
        const SegmentClosest c = closestPoints
        (
            Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 2), Vec3(0, 1, 2)
        );
        check(near(c.distance, 2, 1e-15), "crossing: distance 2");
        check(near(c.s, 0.5, 1e-15) && near(c.t, 0.5, 1e-15), "crossing: middles");
    }
    // Parallel side by side, offset along the axis: a = [0, 2] x-axis,
    // b = [1, 4] at y = 1: overlap of projections [0.5, 1] of a -> s = 0.75
    // (x = 1.5), t = (1.5 - 1)/3 = 1/6, distance 1
    {
        const SegmentClosest c = closestPoints
        (
            Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, 0), Vec3(4, 1, 0)
        );
        check(near(c.distance, 1, 1e-15), "parallel: distance 1");
        check(near(c.s, 0.75, 1e-15), "parallel: middle of the overlap, s");
        check(near(c.t, 1.0/6.0, 1e-15), "parallel: middle of the overlap, t");
    }
    // Antiparallel collinear with a gap: a = [0, 1], b = [3, 2] on the x
    // axis: ends 1 and 2 closest, distance 1
    {
        const SegmentClosest c = closestPoints
        (
            Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, 0, 0), Vec3(2, 0, 0)
        );
        check(near(c.distance, 1, 1e-15), "collinear: distance 1");
        check(near(c.s, 1, 1e-15) && near(c.t, 1, 1e-15), "collinear: ends");
    }
    // End of b against the middle of a: a = [-1, 1] on x, b from (0, 1, 0)
    // to (0, 3, 0): distance 1 at s = 0.5, t = 0
    {
        const SegmentClosest c = closestPoints
        (
            Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 3, 0)
        );
        check(near(c.distance, 1, 1e-15), "T: distance 1");
        check(near(c.s, 0.5, 1e-15) && near(c.t, 0, 1e-15), "T: point");
    }
    // Skew, beyond the ends: a = [0, 1] on x, b along y through x = 3 at
    // z = 1, y in [-1, 1]: closest (1, 0, 0) - (3, 0, 1), distance sqrt 5
    {
        const SegmentClosest c = closestPoints
        (
            Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, -1, 1), Vec3(3, 1, 1)
        );
        check(near(c.distance, std::sqrt(5.0), 1e-15), "skew beyond ends");
    }
    // Symmetry: swapping a and b swaps s and t, same distance (random)
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> u(-1, 1);
    double worst = 0;
    for (int k = 0; k < 10000; ++k)
    {
        const Vec3 a0(u(g), u(g), u(g)), a1(u(g), u(g), u(g));
        const Vec3 b0(u(g), u(g), u(g)), b1(u(g), u(g), u(g));
        const SegmentClosest c = closestPoints(a0, a1, b0, b1);
        const SegmentClosest d = closestPoints(b0, b1, a0, a1);
        worst = std::max(worst, std::abs(c.distance - d.distance));
        // No pair of sampled points is closer than the solution
        for (int m = 0; m <= 10; ++m)
        {
            for (int n = 0; n <= 10; ++n)
            {
                const double dist =
                    ((a0 + 0.1*m*(a1 - a0)) - (b0 + 0.1*n*(b1 - b0))).norm();
                if (dist < c.distance - 1e-12)
                {
                    check(false, "a sampled pair closer than closestPoints");
                    return;
                }
            }
        }
    }
    check(worst < 1e-14, "closestPoints symmetric in a and b");
}


//- The grid finds every pair the brute force finds, and no other
void testGrid()
{
    std::mt19937_64 g(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> nrm(0, 1);
    for (const int n : {1, 2, 50, 400, 2000})
    {
        std::vector<Vec3> r(n), z(n);
        std::vector<double> l(n), d(n);
        std::vector<long> fib(n);
        std::vector<int> idx(n);
        for (int i = 0; i < n; ++i)
        {
            r[i] = Vec3(u(g), u(g), 0.3*u(g))*std::cbrt(n/50.0);
            z[i] = Vec3(nrm(g), nrm(g), nrm(g)).normalized();
            l[i] = 0.05 + 0.1*u(g);
            d[i] = 0.01 + 0.02*u(g);
            fib[i] = i/5;
            idx[i] = i%5;
        }
        SegmentSet s;
        s.n = n; s.r = r.data(); s.z = z.data(); s.l = l.data();
        s.d = d.data(); s.fibre = fib.data(); s.index = idx.data();
        SegmentGrid grid;
        std::vector<SegmentContact> found;
        const double range = 0.01;
        findContacts(s, range, grid, found);

        std::set<std::pair<int, int>> brute;
        for (int i = 0; i < n; ++i)
        {
            for (int j = i + 1; j < n; ++j)
            {
                if (fib[i] == fib[j] && std::abs(idx[i] - idx[j]) < 2)
                {
                    continue;
                }
                const double gap = capsuleGap
                (
                    r[i] - 0.5*l[i]*z[i], r[i] + 0.5*l[i]*z[i], d[i],
                    r[j] - 0.5*l[j]*z[j], r[j] + 0.5*l[j]*z[j], d[j]
                );
                if (gap < range)
                {
                    brute.insert(std::make_pair(i, j));
                }
            }
        }
        std::set<std::pair<int, int>> grid2;
        bool sorted = true;
        for (std::size_t k = 0; k < found.size(); ++k)
        {
            grid2.insert(std::make_pair(found[k].a, found[k].b));
            if (k > 0)
            {
                const SegmentContact& p = found[k - 1];
                const SegmentContact& q = found[k];
                sorted = sorted && (p.a < q.a || (p.a == q.a && p.b < q.b));
            }
            check(std::abs(found[k].normal.norm() - 1) < 1e-12, "unit normal");
        }
        check(grid2 == brute, "grid = brute force, n = " + std::to_string(n));
        check(grid2.size() == found.size(), "each pair once, n = " + std::to_string(n));
        check(sorted, "sorted by (a, b)");
        if (n == 2000)
        {
            std::cout << "grid: " << n << " segments, " << found.size()
                << " contacts, " << grid.nCells() << " cells" << std::endl;
            // A second search of the same segments allocates nothing
            const std::size_t cap = found.capacity();
            findContacts(s, range, grid, found);
            check(found.capacity() == cap, "no reallocation on the second call");
        }
    }
    // A sparse cloud: two far clusters do not make a huge grid
    {
        std::vector<Vec3> r = {Vec3(0, 0, 0), Vec3(1e3, 1e3, 1e3), Vec3(0.01, 0, 0)};
        std::vector<Vec3> z(3, Vec3::UnitX());
        std::vector<double> l(3, 0.02), d(3, 0.005);
        std::vector<long> fib = {0, 1, 2};
        std::vector<int> idx(3, 0);
        SegmentSet s;
        s.n = 3; s.r = r.data(); s.z = z.data(); s.l = l.data();
        s.d = d.data(); s.fibre = fib.data(); s.index = idx.data();
        SegmentGrid grid;
        std::vector<SegmentContact> found;
        findContacts(s, 0, grid, found);
        check(grid.nCells() <= 8*3 + 64, "sparse cloud: bounded number of cells");
        check(found.size() == 1 && found[0].a == 0 && found[0].b == 2, "sparse cloud: one contact");
        // overlapping collinear: centres 0.01 apart, l = 0.02: gap = -d
        check(found.size() == 1 && near(found[0].gap, -0.005, 1e-15), "collinear overlap gap");
    }
}


//- The Verlet list (ContactSearch) gives findContacts' contacts to the last
//  bit at every step of a cloud that moves and turns (reference: the grid
//  search, itself checked against the brute force in testGrid), rebuilding
//  the list only now and then; and again when the segments change
void testVerlet()
{
    std::mt19937_64 g(17);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> nrm(0, 1);
    const int n = 1500;
    std::vector<Vec3> r(n), z(n), v(n), w(n);
    std::vector<double> l(n), d(n);
    std::vector<long> fib(n);
    std::vector<int> idx(n);
    for (int i = 0; i < n; ++i)
    {
        r[i] = Vec3(u(g), u(g), u(g))*0.6;
        z[i] = Vec3(nrm(g), nrm(g), nrm(g)).normalized();
        v[i] = Vec3(nrm(g), nrm(g), nrm(g))*2e-4;
        w[i] = Vec3(nrm(g), nrm(g), nrm(g))*0.005;
        l[i] = 0.05 + 0.1*u(g);
        d[i] = 0.01 + 0.02*u(g);
        fib[i] = i/5;
        idx[i] = i%5;
    }
    SegmentSet s;
    s.n = n; s.r = r.data(); s.z = z.data(); s.l = l.data();
    s.d = d.data(); s.fibre = fib.data(); s.index = idx.data();
    SegmentGrid grid;
    ContactSearch search;
    std::vector<SegmentContact> a, b;
    const double range = 0.002;
    bool same = true;
    std::size_t nMax = 0;
    for (int step = 0; step < 300; ++step)
    {
        for (int i = 0; i < n; ++i)
        {
            r[i] += v[i];
            z[i] = (z[i] + w[i].cross(z[i])).normalized();
        }
        if (step == 150)
        {
            std::swap(fib[3], fib[700]);    // other segments: rebuilt
        }
        findContacts(s, range, grid, a);
        search.find(s, range, b);
        nMax = std::max(nMax, a.size());
        same = same && a.size() == b.size();
        for (std::size_t k = 0; same && k < a.size(); ++k)
        {
            same = a[k].a == b[k].a && a[k].b == b[k].b && a[k].gap == b[k].gap
                && a[k].sa == b[k].sa && a[k].sb == b[k].sb
                && a[k].normal == b[k].normal;
        }
    }
    std::cout << "verlet: " << n << " moving segments, up to " << nMax
        << " contacts, " << search.builds() << " builds in "
        << search.calls() << " searches" << std::endl;
    check(nMax > 50, "verlet: the cloud has contacts");
    check(same, "verlet list = grid search, bit for bit, at every step");
    check(search.builds() > 2 && search.builds() < 100, "verlet: rebuilt now and then");
}


//- forEachPair gives every pair of centres within the cutoff once, on dense
//  and sparse clouds, with the cutoff at and below the cell size
void testPairs()
{
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (const int n : {10, 300, 3000})
    {
        for (const double cutoff : {0.05, 0.2})
        {
            std::vector<Vec3> x(n);
            for (int i = 0; i < n; ++i)
            {
                x[i] = Vec3(u(g), u(g), u(g));
            }
            SegmentGrid grid;
            grid.build(n, x.data(), cutoff);
            std::set<std::pair<int, int>> found;
            long calls = 0;
            grid.forEachPair([&](int i, int j)
            {
                ++calls;
                found.insert(std::make_pair(std::min(i, j), std::max(i, j)));
            });
            std::set<std::pair<int, int>> brute;
            for (int i = 0; i < n; ++i)
            {
                for (int j = i + 1; j < n; ++j)
                {
                    if ((x[i] - x[j]).norm() <= cutoff)
                    {
                        brute.insert(std::make_pair(i, j));
                    }
                }
            }
            const std::string tag =
                "n = " + std::to_string(n) + ", cutoff " + std::to_string(cutoff);
            check(found == brute, "forEachPair = brute force, " + tag);
            check(calls == long(found.size()), "forEachPair: each pair once, " + tag);
            if (n == 3000 && cutoff == 0.05)
            {
                std::cout << "pairs: " << n << " centres, " << brute.size()
                    << " pairs within " << cutoff << ", " << grid.nCells()
                    << " cells" << std::endl;
            }
        }
    }
}


//- Axes that cross: a normal perpendicular to both, towards b
void testNormal()
{
    const Vec3 n = contactNormal
    (
        Vec3::Zero(), 0, Vec3::UnitX(), Vec3::UnitY(), Vec3(0, 0, 1e-3)
    );
    check(near(n(2), 1, 1e-15), "crossing axes: normal z x... towards b");
    const Vec3 m = contactNormal
    (
        Vec3::Zero(), 0, Vec3::UnitX(), Vec3::UnitY(), Vec3(0, 0, -1e-3)
    );
    check(near(m(2), -1, 1e-15), "crossing axes: normal towards b (below)");
}


//- A random cloud of segments with contacts, velocities and masses
struct Cloud
{
    std::vector<Vec3> r, z, v, w;
    std::vector<double> l, d, m;
    std::vector<long> fib;
    std::vector<int> idx;

    SegmentSet set() const
    {
        SegmentSet s;
        s.n = static_cast<int>(r.size());
        s.r = r.data(); s.z = z.data(); s.l = l.data(); s.d = d.data();
        s.fibre = fib.data(); s.index = idx.data();
        return s;
    }
    SegmentMotion motion() const
    {
        SegmentMotion mo;
        mo.v = v.data(); mo.w = w.data(); mo.m = m.data();
        return mo;
    }
};

Cloud randomCloud(const int n, const unsigned seed)
{
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> nrm(0, 1);
    Cloud c;
    for (int i = 0; i < n; ++i)
    {
        c.r.push_back(Vec3(u(g), u(g), u(g))*0.8e-3*std::cbrt(double(n)));
        c.z.push_back(Vec3(nrm(g), nrm(g), nrm(g)).normalized());
        c.v.push_back(Vec3(nrm(g), nrm(g), nrm(g))*1e-2);
        c.w.push_back(Vec3(nrm(g), nrm(g), nrm(g))*10.0);
        c.l.push_back(1e-3);
        c.d.push_back(50e-6);
        c.m.push_back(2.7e-9*(0.5 + u(g)));
        c.fib.push_back(1000 + i/4);
        c.idx.push_back(i%4);
    }
    return c;
}

ContactParameters someParameters()
{
    ContactParameters p;
    p.kn = 1e-2;
    p.range = 5e-6;
    p.restitution = 0.5;
    p.ktRatio = 2.0/7.0;
    p.muStatic = 0.4;
    p.muKinetic = 0.3;
    p.cohesion = 1e-9;
    return p;
}


//- The pair forces sum to zero, and so do their moments about the origin
//  (each contact's force acts at one point on both segments)
void testMomentum()
{
    const Cloud c = randomCloud(3000, 3);
    const SegmentSet s = c.set();
    ContactParameters p = someParameters();
    SegmentGrid grid;
    std::vector<SegmentContact> contacts;
    findContacts(s, p.range, grid, contacts);
    ContactHistory before, after;
    ContactOrder work;
    std::vector<Vec3> F(s.n), T(s.n);
    // a first step makes a history, the second uses it
    contactForces(s, c.motion(), contacts, p, 1e-5, before, after, work, F.data(), T.data());
    const ContactStatistics st = contactForces
    (
        s, c.motion(), contacts, p, 1e-5, after, before, work, F.data(), T.data()
    );
    Vec3 sumF = Vec3::Zero(), sumL = Vec3::Zero();
    double scaleF = 0, scaleL = 0;
    for (int i = 0; i < s.n; ++i)
    {
        sumF += F[i];
        sumL += c.r[i].cross(F[i]) + T[i];
        scaleF += F[i].norm();
        scaleL += c.r[i].cross(F[i]).norm() + T[i].norm();
    }
    std::cout << "momentum: " << st.nContacts << " contacts (" << st.nSliding
        << " sliding), |sum F|/sum|F| = " << sumF.norm()/scaleF
        << ", |sum L|/sum|L| = " << sumL.norm()/scaleL << std::endl;
    check(st.nContacts > 50 && st.nSliding > 0 && st.nSliding < st.nContacts,
        "momentum test has sticking and sliding contacts");
    check(sumF.norm() <= 1e-14*scaleF, "contact forces sum to zero");
    check(sumL.norm() <= 1e-14*scaleL, "contact moments sum to zero");
    check(before.size() == st.nContacts, "one history entry per contact");
}


//- Permuting the segments in memory changes no force, bit for bit (the sums
//  go in the order of the global keys)
void testOrderIndependence()
{
    const Cloud c = randomCloud(2000, 9);
    Cloud q = c;
    std::vector<int> perm(c.r.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
    std::mt19937_64 g(1);
    std::shuffle(perm.begin(), perm.end(), g);
    for (std::size_t i = 0; i < perm.size(); ++i)
    {
        const int j = perm[i];
        q.r[i] = c.r[j]; q.z[i] = c.z[j]; q.v[i] = c.v[j]; q.w[i] = c.w[j];
        q.l[i] = c.l[j]; q.d[i] = c.d[j]; q.m[i] = c.m[j];
        q.fib[i] = c.fib[j]; q.idx[i] = c.idx[j];
    }
    const ContactParameters p = someParameters();
    auto run = [&](const Cloud& x, std::vector<Vec3>& F, std::vector<Vec3>& T)
    {
        const SegmentSet s = x.set();
        SegmentGrid grid;
        std::vector<SegmentContact> contacts;
        findContacts(s, p.range, grid, contacts);
        ContactHistory h0, h1, h2;
        ContactOrder work;
        F.resize(s.n); T.resize(s.n);
        contactForces(s, x.motion(), contacts, p, 1e-5, h0, h1, work, F.data(), T.data());
        contactForces(s, x.motion(), contacts, p, 1e-5, h1, h2, work, F.data(), T.data());
    };
    std::vector<Vec3> F1, T1, F2, T2;
    run(c, F1, T1);
    run(q, F2, T2);
    bool same = true;
    for (std::size_t i = 0; i < perm.size(); ++i)
    {
        same = same && F2[i] == F1[perm[i]] && T2[i] == T1[perm[i]];
    }
    check(same, "forces independent of the order of the segments, bit for bit");
}


//- Two segments side by side (parallel, normal along y): the normal force is
//  k_n (h0 - h) - c_n v_n, by hand; a normal impact rebounds with e
void testNormalLaw()
{
    ContactParameters p;
    p.kn = 1e-2;
    p.range = 0;
    p.restitution = 0.6;
    p.ktRatio = 0;
    const double m = 2.7e-9, d = 50e-6, l = 1e-3;
    // Impact: b moves towards a at 0.1 m/s, translation only (the normal
    // through both centres: no torque); integrate until they part
    const double v0 = 0.1;
    const double tc = 2*3.14159265358979323846*std::sqrt(0.5*m/p.kn);
    const double dt = tc/2000;
    Vec3 ra(0, 0, 0), rb(0, d + 1e-7, 0), va(0, 0, 0), vb(0, -v0, 0);
    std::vector<long> fib = {1, 2};
    std::vector<int> idx = {0, 0};
    std::vector<double> ls = {l, l}, ds = {d, d}, ms = {m, m};
    std::vector<Vec3> z = {Vec3::UnitX(), Vec3::UnitX()};
    ContactHistory h0, h1;
    ContactOrder work;
    SegmentGrid grid;
    std::vector<SegmentContact> contacts;
    bool touched = false;
    double minGap = 1;
    for (int step = 0; step < 100000; ++step)
    {
        std::vector<Vec3> r = {ra, rb}, v = {va, vb}, w(2, Vec3::Zero());
        SegmentSet s;
        s.n = 2; s.r = r.data(); s.z = z.data(); s.l = ls.data(); s.d = ds.data();
        s.fibre = fib.data(); s.index = idx.data();
        SegmentMotion mo;
        mo.v = v.data(); mo.w = w.data(); mo.m = ms.data();
        findContacts(s, p.range, grid, contacts);
        std::vector<Vec3> F(2), T(2);
        contactForces(s, mo, contacts, p, dt, h0, h1, work, F.data(), T.data());
        std::swap(h0, h1);
        if (!contacts.empty())
        {
            touched = true;
            minGap = std::min(minGap, contacts[0].gap);
            // by hand: h = |rb - ra| - d, v_n = (vb - va).y
            const double h = (rb - ra).norm() - d;
            const double vn = (vb - va)(1);
            const double cn = p.normalDamping(0.5*m, p.dampingRatio());
            const double fn = std::max(0.0, p.kn*(0 - h) - cn*vn);
            if (!near(F[1](1), fn, 1e-12*std::max(fn, 1e-12)) || !near(F[0](1), -fn, 1e-12*std::max(fn, 1e-12)))
            {
                check(false, "normal force = k_n (h0 - h) - c_n v_n by hand");
                return;
            }
        }
        else if (touched)
        {
            break;
        }
        // symplectic Euler
        va += dt*F[0]/m; vb += dt*F[1]/m;
        ra += dt*va; rb += dt*vb;
    }
    const double e = ((vb - va)(1))/v0;     // separating / approaching
    std::cout << "impact: restitution " << e << " (set " << p.restitution
        << "), largest overlap " << -minGap << " m" << std::endl;
    check(touched && near(e, p.restitution, 2e-3), "normal impact rebounds with e");
    // the overlap of an undamped spring would be v0 sqrt(m_eff/k_n)
    check(-minGap < v0*std::sqrt(0.5*m/p.kn), "overlap below the undamped one");
}


//- Friction of one contact, by hand: sticking below mu_s F_n (the spring
//  carries the load), sliding above (|F_t| = mu_k F_n)
void testFriction()
{
    ContactParameters p;
    p.kn = 1e-2;
    p.range = 1e-6;
    p.restitution = 1;      // c_n = c_t = 0: the formulas by hand are short
    p.ktRatio = 0.5;
    p.muStatic = 0.5;
    p.muKinetic = 0.25;
    const double d = 50e-6, l = 1e-3, m = 2.7e-9;
    // a along x at the origin, b along z above it at gap 0.5 um: normal +y,
    // F_n = k_n (1e-6 - 0.5e-6) = 5e-9 N
    std::vector<Vec3> r = {Vec3(0, 0, 0), Vec3(0, d + 0.5e-6, 0)};
    std::vector<Vec3> z = {Vec3::UnitX(), Vec3::UnitZ()};
    std::vector<double> ls = {l, l}, ds = {d, d}, ms = {m, m};
    std::vector<long> fib = {1, 2};
    std::vector<int> idx = {0, 0};
    SegmentSet s;
    s.n = 2; s.r = r.data(); s.z = z.data(); s.l = ls.data(); s.d = ds.data();
    s.fibre = fib.data(); s.index = idx.data();
    SegmentGrid grid;
    std::vector<SegmentContact> contacts;
    findContacts(s, p.range, grid, contacts);
    check(contacts.size() == 1, "friction: one contact");
    const double fn = p.kn*(1e-6 - 0.5e-6);
    const double kt = p.ktRatio*p.kn;
    // b slides along x at 1 mm/s for dt = 1 ms from a history of 0.2 um
    // along x: xi = 0.2e-6 + 1e-6 = 1.2e-6, F_t = -kt xi = -6e-9 > mu_s F_n
    // = 2.5e-9: slips, |F_t| = mu_k F_n = 1.25e-9, xi = 1.25e-9/kt
    std::vector<Vec3> v = {Vec3::Zero(), Vec3(1e-3, 0, 0)}, w(2, Vec3::Zero());
    SegmentMotion mo;
    mo.v = v.data(); mo.w = w.data(); mo.m = ms.data();
    ContactHistory h0, h1;
    ContactOrder work;
    h0.keys.push_back(ContactKey{1, 0, 2, 0});
    h0.xi.push_back(Vec3(0.2e-6, 0, 0));
    std::vector<Vec3> F(2), T(2);
    ContactStatistics st = contactForces(s, mo, contacts, p, 1e-3, h0, h1, work, F.data(), T.data());
    check(st.nSliding == 1, "friction: slides above mu_s F_n");
    check(near(F[1](0), -p.muKinetic*fn, 1e-20) && near(F[1](1), fn, 1e-20),
        "friction: sliding force mu_k F_n against the motion, normal k_n (h0 - h)");
    check(near(h1.xi[0](0), p.muKinetic*fn/kt, 1e-18), "friction: spring set back on slip");
    // torque on a: -(c - r_a) x F with c = (0, d/2 + 0.25 um, 0)
    const Vec3 cpt(0, 0.5*d + 0.25e-6, 0);
    const Vec3 Ta = -cpt.cross(F[1]);
    check((T[0] - Ta).norm() < 1e-25, "friction: torque on a at the contact point");

    // At 0.1 mm/s from no history: xi = 1e-7, |F_t| = 5e-10 < 2.5e-9: sticks
    v[1] = Vec3(1e-4, 0, 0);
    ContactHistory e0, e1;
    st = contactForces(s, mo, contacts, p, 1e-3, e0, e1, work, F.data(), T.data());
    check(st.nSliding == 0 && near(F[1](0), -kt*1e-7, 1e-22), "friction: sticks below mu_s F_n");

    // The elongation turned into the new tangent plane, length kept: a
    // history along the normal (0, 1e-7, 0) plus (1e-7, 0, 0) has length
    // sqrt(2) 1e-7 and becomes (sqrt(2) 1e-7, 0, 0)
    v[1] = Vec3::Zero();
    e0.keys.assign(1, ContactKey{1, 0, 2, 0});
    e0.xi.assign(1, Vec3(1e-7, 1e-7, 0));
    contactForces(s, mo, contacts, p, 1e-3, e0, e1, work, F.data(), T.data());
    check(near(e1.xi[0](0), std::sqrt(2.0)*1e-7, 1e-21) && near(e1.xi[0](1), 0, 1e-21),
        "friction: history rotated into the tangent plane");
}


//- Bad parameters name themselves
void testParameterCheck()
{
    ContactParameters p = someParameters();
    p.muKinetic = 0.5;      // > muStatic 0.4
    try
    {
        p.check();
        check(false, "muKinetic > muStatic refused");
    }
    catch (const std::invalid_argument& e)
    {
        check(std::string(e.what()).find("muKinetic") != std::string::npos, "message names muKinetic");
    }
    p = someParameters();
    p.kn = 0;
    try
    {
        p.check();
        check(false, "kn = 0 refused");
    }
    catch (const std::invalid_argument& e)
    {
        check(std::string(e.what()).find("kn") != std::string::npos, "message names kn");
    }
}


int contactsDriver(const double range, const char* in, const char* out)
{
    std::ifstream is(in);
    std::vector<Vec3> r, z;
    std::vector<double> l, d;
    std::vector<long> fib;
    std::vector<int> idx;
    double a[8];
    long f;
    int i;
    while (is >> a[0] >> a[1] >> a[2] >> a[3] >> a[4] >> a[5] >> a[6] >> a[7] >> f >> i)
    {
        r.push_back(Vec3(a[0], a[1], a[2]));
        z.push_back(Vec3(a[3], a[4], a[5]));
        l.push_back(a[6]);
        d.push_back(a[7]);
        fib.push_back(f);
        idx.push_back(i);
    }
    SegmentSet s;
    s.n = static_cast<int>(r.size());
    s.r = r.data(); s.z = z.data(); s.l = l.data(); s.d = d.data();
    s.fibre = fib.data(); s.index = idx.data();
    SegmentGrid grid;
    std::vector<SegmentContact> found;
    findContacts(s, range, grid, found);
    FILE* o = std::fopen(out, "w");
    if (!o)
    {
        std::cerr << "cannot write " << out << std::endl;
        return 1;
    }
    for (const SegmentContact& c : found)
    {
        std::fprintf
        (
            o, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g\n", c.a, c.b, c.sa,
            c.sb, c.gap, c.normal(0), c.normal(1), c.normal(2)
        );
    }
    std::fclose(o);
    return 0;
}

int forcesDriver(char* argv[])
{
    ContactParameters p;
    p.kn = std::atof(argv[2]);
    p.range = std::atof(argv[3]);
    p.restitution = std::atof(argv[4]);
    p.ktRatio = std::atof(argv[5]);
    p.muStatic = std::atof(argv[6]);
    p.muKinetic = std::atof(argv[7]);
    p.cohesion = std::atof(argv[8]);
    const double dt = std::atof(argv[9]);
    p.check();
    std::ifstream is(argv[10]);
    Cloud c;
    double a[15];
    long f;
    int i;
    while
    (
        is >> a[0] >> a[1] >> a[2] >> a[3] >> a[4] >> a[5] >> a[6] >> a[7]
        >> f >> i >> a[8] >> a[9] >> a[10] >> a[11] >> a[12] >> a[13] >> a[14]
    )
    {
        c.r.push_back(Vec3(a[0], a[1], a[2]));
        c.z.push_back(Vec3(a[3], a[4], a[5]));
        c.l.push_back(a[6]);
        c.d.push_back(a[7]);
        c.fib.push_back(f);
        c.idx.push_back(i);
        c.v.push_back(Vec3(a[8], a[9], a[10]));
        c.w.push_back(Vec3(a[11], a[12], a[13]));
        c.m.push_back(a[14]);
    }
    const SegmentSet s = c.set();
    SegmentGrid grid;
    std::vector<SegmentContact> contacts;
    findContacts(s, p.range, grid, contacts);
    ContactHistory h0, h1, h2;
    ContactOrder work;
    std::vector<Vec3> F(s.n), T(s.n);
    contactForces(s, c.motion(), contacts, p, dt, h0, h1, work, F.data(), T.data());
    contactForces(s, c.motion(), contacts, p, dt, h1, h2, work, F.data(), T.data());
    FILE* o = std::fopen(argv[11], "w");
    if (!o)
    {
        std::cerr << "cannot write " << argv[11] << std::endl;
        return 1;
    }
    for (int k = 0; k < s.n; ++k)
    {
        std::fprintf
        (
            o, "%.17g %.17g %.17g %.17g %.17g %.17g\n", F[k](0), F[k](1),
            F[k](2), T[k](0), T[k](1), T[k](2)
        );
    }
    std::fclose(o);
    return 0;
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    if (argc == 12 && std::string(argv[1]) == "forces")
    {
        try
        {
            return forcesDriver(argv);
        }
        catch (const std::exception& e)
        {
            std::cerr << e.what() << std::endl;
            return 1;
        }
    }
    if (argc == 5 && std::string(argv[1]) == "contacts")
    {
        return contactsDriver(std::atof(argv[2]), argv[3], argv[4]);
    }
    if (argc != 1)
    {
        std::cerr << "usage: fiberContactTest [contacts RANGE IN OUT | forces KN"
            " RANGE E KT MUS MUK FC DT IN OUT]" << std::endl;
        return 2;
    }
    testClosestPoints();
    testGrid();
    testVerlet();
    testPairs();
    testNormal();
    testMomentum();
    testOrderIndependence();
    testNormalLaw();
    testFriction();
    testParameterCheck();
    if (failures)
    {
        std::cout << failures << " failure(s)" << std::endl;
        return 1;
    }
    std::cout << "fiberContactTest: all passed" << std::endl;
    return 0;
}
