/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The frictional contact law of segments (docs/model.md section 12.3).

SourceFiles
    contactLaw.cpp

\*---------------------------------------------------------------------------*/

#include "contactLaw.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace foamfiber
{

namespace
{

const double pi = 3.14159265358979323846;

void require(const bool ok, const char* name, const double x, const char* range)
{
    if (!ok || !std::isfinite(x))
    {
        std::ostringstream os;
        os.precision(10);
        os << "contact " << name << " = " << x << " must be " << range;
        throw std::invalid_argument(os.str());
    }
}

} // End anonymous namespace


void ContactParameters::check() const
{
    require(kn > 0, "kn", kn, "positive and finite [N/m]");
    require(range >= 0, "range", range, "non-negative and finite [m]");
    // exp(-2): the restitution at critical damping, the lowest a contact
    // that never pulls reaches underdamped (dampingRatio)
    require
    (
        restitution > std::exp(-2.0) && restitution <= 1, "restitution",
        restitution, "in (exp(-2) = 0.1353, 1]"
    );
    require(ktRatio >= 0, "ktRatio", ktRatio, "non-negative and finite");
    require(muStatic >= 0, "muStatic", muStatic, "non-negative and finite");
    require
    (
        muKinetic >= 0 && muKinetic <= muStatic, "muKinetic", muKinetic,
        "in [0, muStatic]"
    );
    require(cohesion >= 0, "cohesion", cohesion, "non-negative and finite [N]");
}


//- The restitution of a normal impact with the damping ratio zeta when the
//  force never pulls (12.3; Schwager & Poeschel 2007)
double ContactRestitution(const double zeta)
{
    if (zeta <= 0)
    {
        return 1;
    }
    if (zeta >= 1)
    {
        return 0;
    }
    const double beta = zeta, omega = std::sqrt(1 - zeta*zeta);   // omega_0 = 1
    const double te =
        (pi - std::atan2(2*beta*omega, omega*omega - beta*beta))/omega;
    return std::exp(-beta*te)
        *(beta/omega*std::sin(omega*te) - std::cos(omega*te));
}


double ContactParameters::dampingRatio() const
{
    if (restitution >= 1)
    {
        return 0;
    }
    // e(zeta) decreases from 1 at zeta = 0 to exp(-2) at critical damping
    // zeta = 1 (x = v0 t exp(-t): the force is zero at t = 2, where
    // x' = -v0 exp(-2)); check() keeps e above exp(-2)
    double lo = 0, hi = 1;
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it)
    {
        const double mid = 0.5*(lo + hi);
        (ContactRestitution(mid) > restitution ? lo : hi) = mid;
    }
    return 0.5*(lo + hi);
}


Vec3 ContactHistory::find(const ContactKey& k) const
{
    const auto it = std::lower_bound(keys.begin(), keys.end(), k);
    if (it != keys.end() && *it == k)
    {
        return xi[static_cast<std::size_t>(it - keys.begin())];
    }
    return Vec3::Zero();
}


ContactStatistics contactForces
(
    const SegmentSet& s,
    const SegmentMotion& motion,
    const std::vector<SegmentContact>& contacts,
    const ContactParameters& p,
    const double dt,
    const ContactHistory& before,
    ContactHistory& after,
    ContactOrder& work,
    Vec3* F,
    Vec3* T,
    const int nOwned
)
{
    ContactStatistics stats;
    stats.minGap = std::numeric_limits<double>::infinity();
    for (int i = 0; i < s.n; ++i)
    {
        F[i].setZero();
        T[i].setZero();
    }
    after.clear();

    // The contacts within the range, by global key (the order of the sums)
    typedef ContactOrder::Item Item;
    std::vector<Item>& items = work.items;
    items.clear();
    for (int k = 0; k < static_cast<int>(contacts.size()); ++k)
    {
        const SegmentContact& c = contacts[k];
        if (!(c.gap < p.range))
        {
            continue;
        }
        Item it;
        const long fa = s.fibre[c.a], fb = s.fibre[c.b];
        const int ia = s.index[c.a], ib = s.index[c.b];
        it.swap = fb < fa || (fb == fa && ib < ia);
        it.key = it.swap
            ? ContactKey{fb, ib, fa, ia}
            : ContactKey{fa, ia, fb, ib};
        it.k = k;
        items.push_back(it);
    }
    std::sort
    (
        items.begin(), items.end(),
        [](const Item& x, const Item& y) { return x.key < y.key; }
    );

    const double kt = p.ktRatio*p.kn;
    const double zeta = p.dampingRatio();
    for (const Item& it : items)
    {
        const SegmentContact& c0 = contacts[it.k];
        // In the key's order: a is the key's first segment, n from a to b
        const int a = it.swap ? c0.b : c0.a;
        const int b = it.swap ? c0.a : c0.b;
        const double sa = it.swap ? c0.sb : c0.sa;
        const Vec3 n = it.swap ? Vec3(-c0.normal) : c0.normal;
        const double h = c0.gap;

        // Contact point: the middle of the gap
        const Vec3 pa = s.r[a] + sa*s.z[a];
        const Vec3 cp = pa + (0.5*s.d[a] + 0.5*h)*n;
        const Vec3 ra = cp - s.r[a];
        const Vec3 rb = cp - s.r[b];
        const Vec3 vRel =
            (motion.v[b] + motion.w[b].cross(rb))
          - (motion.v[a] + motion.w[a].cross(ra));
        const double vn = n.dot(vRel);
        const Vec3 vt = vRel - vn*n;

        const double ma = motion.m[a], mb = motion.m[b];
        const double cn = p.normalDamping(ma*mb/(ma + mb), zeta);
        const double ct = p.ktRatio*cn;

        // Normal: repulsion from the range down, never attracting; cohesion
        const double fRep = std::max(0.0, p.kn*(p.range - h) - cn*vn);
        const double fn = fRep - p.cohesion;

        // Tangential spring: the old elongation turned into the tangent
        // plane with its length kept, plus v_t dt
        Vec3 xi = before.find(it.key);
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
        const bool counted = nOwned < 0 || a < nOwned;
        if (ftNorm > p.muStatic*fRep)
        {
            // Slip: Coulomb at the kinetic coefficient, the spring set back
            // to the force it carries
            stats.nSliding += counted;
            ft *= ftNorm > 0 ? p.muKinetic*fRep/ftNorm : 0.0;
            xi = kt > 0 ? Vec3(-(ft + ct*vt)/kt) : Vec3(Vec3::Zero());
        }

        const Vec3 f = fn*n + ft;       // on b; -f on a
        F[b] += f;
        F[a] -= f;
        T[b] += rb.cross(f);
        T[a] -= ra.cross(f);

        after.keys.push_back(it.key);
        after.xi.push_back(xi);
        stats.nContacts += counted;
        stats.minGap = std::min(stats.minGap, h);
    }
    return stats;
}


double contactStableDeltaT(const ContactParameters& p, const double mMin)
{
    // Two segments meeting at their ends: each moves there with the
    // effective mass m/4 of a rod turning about its centre (a rod of mass m
    // and inertia m l^2/12, struck at l/2: 1/(1/m + (l/2)^2/(m l^2/12))),
    // so the pair's m_eff = (m/4)(m/4)/(m/2) = m/8
    return 0.1*2*pi*std::sqrt(mMin/8/p.kn);
}

} // End namespace foamfiber

// ************************************************************************* //
