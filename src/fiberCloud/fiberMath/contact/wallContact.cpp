/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The segment-wall contacts (docs/model.md section 11.2).

SourceFiles
    wallContact.cpp

\*---------------------------------------------------------------------------*/

#include "wallContact.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

namespace foamfiber
{

namespace
{
const double pi = 3.14159265358979323846;
} // End anonymous namespace


WallContactStatistics::WallContactStatistics()
:
    nContacts(0),
    nSliding(0),
    minGap(std::numeric_limits<double>::infinity())
{}


WallContactGeometry wallContactGeometry
(
    const Vec3& a0,
    const Vec3& a1,
    const double d,
    const WallFaces& faces,
    const int f
)
{
    WallContactGeometry g;
    g.face = f;
    const FaceClosest fc = closestSegmentFace(a0, a1, faces, f);
    g.interior = fc.interior;
    if (!g.interior && fc.distance > 0)
    {
        // Closest to the face's edge straight along the face's normal: the
        // axis lies over the edge itself, a plane contact (a fibre sliding
        // from face to face over their common edge)
        const Vec3 p = a0 + fc.s*(a1 - a0);
        g.interior =
            faces.normal[f].dot(p - fc.q) >= (1 - 1e-9)*fc.distance;
    }
    if (g.interior)
    {
        //- The face's plane: the gaps of the axis ends e_k - d/2,
        //  e_k = n . (a_k - c); the segment's gap the smaller (11.2)
        const Vec3& n = faces.normal[f];
        g.endGap[0] = n.dot(a0 - faces.centre[f]) - 0.5*d;
        g.endGap[1] = n.dot(a1 - faces.centre[f]) - 0.5*d;
        g.normal = n;
        g.s = g.endGap[1] < g.endGap[0] ? 1.0 : 0.0;
        g.gap = std::min(g.endGap[0], g.endGap[1]);
    }
    else
    {
        //- A point contact at the face's edge or vertex
        const Vec3 p = a0 + fc.s*(a1 - a0);
        const Vec3 pq = p - fc.q;
        const double scale = (a1 - a0).norm() + d;
        g.normal = fc.distance > 1e-12*scale
            ? Vec3(pq/fc.distance) : faces.normal[f];
        g.gap = fc.distance - 0.5*d;
        g.endGap[0] = g.endGap[1] = g.gap;
        g.s = fc.s;
    }
    return g;
}


Vec3 WallHistory::find(const WallKey& k, const Vec3& n) const
{
    typedef std::vector<Entry>::const_iterator It;
    const auto less = [](const Entry& e, const WallKey& key)
    {
        return e.key < key;
    };
    const It it = std::lower_bound(entries.begin(), entries.end(), k, less);
    if
    (
        it != entries.end() && !(k < it->key) && !(it->key < k)
    )
    {
        return it->xi;
    }
    // Another face of the same fibre, segment and patch: the one of the
    // nearest normal within the 25 degrees
    const WallKey k0{k.fibre, k.index, k.patch, INT_MIN};
    double bestCos = wallCoplanarCos;
    Vec3 xi = Vec3::Zero();
    for
    (
        It e = std::lower_bound(entries.begin(), entries.end(), k0, less);
        e != entries.end() && e->key.fibre == k.fibre
     && e->key.index == k.index && e->key.patch == k.patch;
        ++e
    )
    {
        const double c = e->normal.dot(n);
        if (c > bestCos && e->key.face % 3 == k.face % 3)
        {
            bestCos = c;
            xi = e->xi;
        }
    }
    return xi;
}


WallContactStatistics wallContactForces
(
    const SegmentSet& s,
    const SegmentMotion& motion,
    const WallFaces& faces,
    const WallGrid& grid,
    const std::vector<ContactParameters>& params,
    const double dt,
    const WallHistory& before,
    WallHistory& after,
    WallContactWork& work,
    Vec3* F,
    Vec3* T
)
{
    WallContactStatistics stats;
    after.clear();
    double maxRange = 0;
    for (const ContactParameters& p : params)
    {
        maxRange = std::max(maxRange, p.range);
    }
    // The damping ratio of each patch's restitution (12.3)
    std::vector<double>& zetas = work.zeta;
    zetas.resize(params.size());
    for (std::size_t k = 0; k < params.size(); ++k)
    {
        zetas[k] = params[k].dampingRatio();
    }

    std::vector<WallContactGeometry>& cand = work.candidates;
    for (int i = 0; i < s.n; ++i)
    {
        F[i].setZero();
        T[i].setZero();
        const Vec3 a0 = s.r[i] - 0.5*s.l[i]*s.z[i];
        const Vec3 a1 = s.r[i] + 0.5*s.l[i]*s.z[i];
        const double grow = 0.5*s.d[i] + maxRange;
        const Vec3 lo = a0.cwiseMin(a1).array() - grow;
        const Vec3 hi = a0.cwiseMax(a1).array() + grow;

        // The faces within the range
        cand.clear();
        grid.query(lo, hi, [&](const int f)
        {
            const ContactParameters& p = params[faces.patch[f]];
            const WallContactGeometry g =
                wallContactGeometry(a0, a1, s.d[i], faces, f);
            if (g.gap < p.range)
            {
                cand.push_back(g);
            }
        });
        if (cand.empty())
        {
            continue;
        }

        // Per patch, by increasing gap (interior first, then face): one
        // contact per direction (11.2)
        std::sort
        (
            cand.begin(), cand.end(),
            [&faces](const WallContactGeometry& x, const WallContactGeometry& y)
            {
                const int px = faces.patch[x.face], py = faces.patch[y.face];
                if (px != py) return px < py;
                if (x.gap != y.gap) return x.gap < y.gap;
                if (x.interior != y.interior) return x.interior;
                return x.face < y.face;
            }
        );
        std::vector<int>& kept = work.kept;
        kept.clear();
        for (int c = 0; c < static_cast<int>(cand.size()); ++c)
        {
            bool distinct = true;
            for (const int k : kept)
            {
                if
                (
                    faces.patch[cand[k].face] == faces.patch[cand[c].face]
                 && cand[k].normal.dot(cand[c].normal) >= wallCoplanarCos
                )
                {
                    distinct = false;
                    break;
                }
            }
            if (distinct)
            {
                kept.push_back(c);
            }
        }
        // The forces in the order of the keys (patch, face)
        std::sort
        (
            kept.begin(), kept.end(),
            [&](const int x, const int y)
            {
                const int px = faces.patch[cand[x].face];
                const int py = faces.patch[cand[y].face];
                if (px != py) return px < py;
                return cand[x].face < cand[y].face;
            }
        );
        for (const int c : kept)
        {
            const WallContactGeometry& g = cand[c];
            const int pi_ = faces.patch[g.face];
            const ContactParameters& p = params[pi_];
            const double zeta = zetas[static_cast<std::size_t>(pi_)];
            const Vec3& n = g.normal;
            // A plane contact at each axis end within the range, each with
            // half the mass; an edge or vertex contact at its closest point
            // (11.2)
            const int nPoints = g.interior ? 2 : 1;
            for (int e = 0; e < nPoints; ++e)
            {
                const double h = g.interior ? g.endGap[e] : g.gap;
                if (!(h < p.range))
                {
                    continue;
                }
                const double sc = g.interior ? double(e) : g.s;
                const double mEff = g.interior ? 0.5*motion.m[i] : motion.m[i];

                //- Contact point: the middle of the gap
                const Vec3 pAxis = a0 + sc*(a1 - a0);
                const Vec3 cp = pAxis - (0.5*s.d[i] + 0.5*h)*n;
                const Vec3 rc = cp - s.r[i];
                const Vec3 vRel = motion.v[i] + motion.w[i].cross(rc);
                const double vn = n.dot(vRel);
                const Vec3 vt = vRel - vn*n;

                //- c_n = 2 zeta sqrt(m_eff k_n) (the wall's mass infinite)
                const double cn = p.normalDamping(mEff, zeta);
                const double ct = p.ktRatio*cn;
                const double kt = p.ktRatio*p.kn;

                //- F_rep = max(0, k_n (h0 - h) - c_n v_n), F_n = F_rep - f_c
                const double fRep =
                    std::max(0.0, p.kn*(p.range - h) - cn*vn);
                const double fn = fRep - p.cohesion;

                //- The spring turned into the tangent plane, length kept,
                //  plus v_t dt; Coulomb cap (12.3)
                const WallKey key
                {
                    s.fibre[i], s.index[i], pi_,
                    3*g.face + (g.interior ? e : 2)
                };
                Vec3 xi = before.find(key, n);
                const double xiNorm = xi.norm();
                xi -= n.dot(xi)*n;
                const double xiT = xi.norm();
                if (xiT > 0)
                {
                    xi *= xiNorm/xiT;
                }
                xi += dt*vt;
                Vec3 ft = -kt*xi - ct*vt;
                const double ftNorm = ft.norm();
                if (ftNorm > p.muStatic*fRep)
                {
                    ++stats.nSliding;
                    ft *= ftNorm > 0 ? p.muKinetic*fRep/ftNorm : 0.0;
                    xi = kt > 0 ? Vec3(-(ft + ct*vt)/kt) : Vec3(Vec3::Zero());
                }
                const Vec3 f = fn*n + ft;
                F[i] += f;
                T[i] += rc.cross(f);

                WallHistory::Entry en;
                en.key = key;
                en.xi = xi;
                en.normal = n;
                after.entries.push_back(en);
                ++stats.nContacts;
                stats.minGap = std::min(stats.minGap, h);
            }
        }
    }
    std::sort
    (
        after.entries.begin(), after.entries.end(),
        [](const WallHistory::Entry& x, const WallHistory::Entry& y)
        {
            return x.key < y.key;
        }
    );
    return stats;
}


double wallContactStableDeltaT(const ContactParameters& p, const double mMin)
{
    // A segment struck at its end moves there with m/4 (12.4)
    return 0.1*2*pi*std::sqrt(mMin/4/p.kn);
}

} // End namespace foamfiber

// ************************************************************************* //
