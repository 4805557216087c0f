/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The frictional contact law of segments (docs/model.md section 12.3): a
    short-range linear spring-dashpot repulsion along the contact normal,
    acting from a gap h0 (the range) down, so that at the design load the
    capsules stay apart, plus Coulomb friction with a tangential spring whose
    elongation is the contact's history (Cundall & Strack 1979), static and
    kinetic coefficients, and an optional constant cohesion.

    For a contact of segments a, b (SegmentContact: closest points, gap h,
    unit normal n from a to b) the common contact point is the middle of the
    gap, c = r_a + s_a z_a + (d_a/2 + h/2) n; the velocity of b relative to
    a there is
        v_rel = (v_b + w_b x (c - r_b)) - (v_a + w_a x (c - r_a)),
    v_n = n . v_rel, v_t = v_rel - v_n n. The force on b (minus that on a):
        F_n = max(0, k_n (h0 - h) - c_n v_n) - f_c          (h < h0)
        xi  = P_t xi_old + v_t dt       (P_t = I - n n: the old elongation
                                         turned into the new tangent plane,
                                         its length kept)
        F_t = -k_t xi - c_t v_t, and where |F_t| > mu_s max(F_n + f_c, 0)
              (slip): F_t scaled to mu_k (F_n + f_c), xi = -(F_t + c_t v_t)/k_t
        F   = F_n n + F_t
    with c_n = 2 zeta sqrt(m_eff k_n), m_eff = m_a m_b/(m_a + m_b), k_t =
    ktRatio k_n, c_t = ktRatio c_n. The damping ratio zeta is the one for
    which a normal impact of two free segments rebounds with the restitution
    e: the force never pulls (F_n >= 0), so the contact ends where the force
    returns to zero, at omega t_e = pi - atan2(2 beta omega, omega^2 -
    beta^2) (beta = zeta omega_0, omega = omega_0 sqrt(1 - zeta^2)), and
    e = exp(-beta t_e) (beta/omega sin(omega t_e) - cos(omega t_e))
    (Schwager & Poeschel, Granular Matter 9 (2007) 465); solved for zeta by
    bisection (without the no-pull condition it would be the textbook
    zeta = -ln e/sqrt(pi^2 + ln^2 e), which gives 0.632 for e = 0.6); e
    down to exp(-2) = 0.135, the restitution at critical damping.
    Torques about the centres: T_b = (c - r_b) x F, T_a = -(c - r_a) x F:
    the pair's forces and torques sum to zero about any point (linear and
    angular momentum kept to round-off).

    The history is keyed by the pair's global ids (fibre, segment) of both
    segments, ordered (ContactKey), so that it survives sorting, migration
    between processors and restarts; a contact that opens (h >= h0) drops
    its history. The forces of a segment are summed in the order of the
    keys, so that they do not depend on the order of the segments in memory
    (nor on the decomposition).

    The explicit spring limits the step (docs/model.md 12.4): a contact's
    normal oscillation has the period T_c = 2 pi sqrt(m_eff/k_n) (undamped);
    stableDeltaT returns T_c/10, the largest step the law is used with
    (coarser steps let the penalty spring gain energy), with m_eff = m/8 of
    two segments meeting at their ends.

SourceFiles
    contactLaw.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_contactLaw_hpp
#define foamfiber_contactLaw_hpp

#include "fiberTypes.hpp"
#include "segmentGrid.hpp"

#include <cmath>
#include <vector>

namespace foamfiber
{

//- Parameters of the frictional contact law (12.3); SI
struct ContactParameters
{
    double kn;          //!< normal stiffness k_n [N/m], > 0
    double range;       //!< gap h0 where the repulsion starts [m], >= 0
    double restitution; //!< e of a normal impact, in (exp(-2), 1]
    double ktRatio;     //!< k_t/k_n (and c_t/c_n), >= 0
    double muStatic;    //!< static friction coefficient mu_s >= 0
    double muKinetic;   //!< kinetic coefficient, 0 <= mu_k <= mu_s
    double cohesion;    //!< constant attraction f_c within the range [N], >= 0

    ContactParameters()
    :
        kn(0), range(0), restitution(1), ktRatio(2.0/7.0), muStatic(0),
        muKinetic(0), cohesion(0)
    {}

    //- Throws std::invalid_argument naming the parameter out of range
    void check() const;

    //- The damping ratio zeta giving the restitution e (12.3)
    double dampingRatio() const;

    //- Viscous damping c_n = 2 zeta sqrt(m_eff k_n) for the effective mass
    //  m_eff [kg] and the damping ratio zeta
    double normalDamping(double mEff, double zeta) const
    {
        return 2*zeta*std::sqrt(mEff*kn);
    }
};


//- Global identity of a contact: the two segments' (fibre, segment) ids,
//  (fa, ia) < (fb, ib)
struct ContactKey
{
    long fa;
    int ia;
    long fb;
    int ib;

    bool operator<(const ContactKey& o) const
    {
        if (fa != o.fa) return fa < o.fa;
        if (ia != o.ia) return ia < o.ia;
        if (fb != o.fb) return fb < o.fb;
        return ib < o.ib;
    }
    bool operator==(const ContactKey& o) const
    {
        return fa == o.fa && ia == o.ia && fb == o.fb && ib == o.ib;
    }
};


//- The tangential elongations of the open contacts, sorted by key
struct ContactHistory
{
    std::vector<ContactKey> keys;
    std::vector<Vec3> xi;

    //- The elongation of key, or zero where the pair was not in contact
    Vec3 find(const ContactKey& k) const;

    void clear() { keys.clear(); xi.clear(); }
    int size() const { return static_cast<int>(keys.size()); }
};


//- The kinematic state of the searched segments (arrays of s.n, as the
//  SegmentSet): velocity v [m/s], angular velocity w [1/s], mass m [kg]
struct SegmentMotion
{
    const Vec3* v;
    const Vec3* w;
    const double* m;

    SegmentMotion() : v(nullptr), w(nullptr), m(nullptr) {}
};


//- Per-step totals of the contact law (diagnostics)
struct ContactStatistics
{
    int nContacts;      //!< contacts with h < h0
    int nSliding;       //!< of which sliding
    double minGap;      //!< smallest gap [m] (+inf without contacts)

    ContactStatistics() : nContacts(0), nSliding(0), minGap(0) {}
};


//- The contacts of one step in the order of their keys (a work buffer of
//  contactForces, reused: no allocation once its size is reached)
struct ContactOrder
{
    struct Item
    {
        ContactKey key;
        int k;          //!< index into the contacts
        bool swap;      //!< the key's first segment is the contact's b
    };
    std::vector<Item> items;
};


//- The contact forces and torques (12.3) on every segment of s, added to
//  F[s.n] and T[s.n] (zeroed first), from the contacts found (findContacts
//  with range >= p.range); history: the elongations before the step (read)
//  and after it (written; not the same object); work: reused buffer.
//  nOwned >= 0 (a processor's part of a decomposed cloud: its own segments
//  first, then the read-only copies of other processors' segments): the
//  statistics count a contact only where the key's first segment is one of
//  the first nOwned, so that summed over the processors every contact is
//  counted once; the forces are those of every contact given
ContactStatistics contactForces
(
    const SegmentSet& s,
    const SegmentMotion& motion,
    const std::vector<SegmentContact>& contacts,
    const ContactParameters& p,
    double dt,
    const ContactHistory& before,
    ContactHistory& after,
    ContactOrder& work,
    Vec3* F,
    Vec3* T,
    int nOwned = -1
);


//- The largest step of the explicit law (12.4): T_c/10 with
//  T_c = 2 pi sqrt(m_eff/k_n), for the smallest effective mass m_eff of
//  two segments of mass mMin [kg] meeting at their ends (each turning about
//  its centre moves there with m/4: m_eff = mMin/8)
double contactStableDeltaT(const ContactParameters& p, double mMin);

} // End namespace foamfiber

#endif

// ************************************************************************* //
