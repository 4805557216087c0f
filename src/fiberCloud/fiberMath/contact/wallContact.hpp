/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The segment-wall contacts of the patch-interaction model `contact`
    (docs/model.md section 11.2), free of OpenFOAM types: the contact law of
    the segment pairs (12.3) applied to each segment capsule against the
    faces of the contact patches, the wall being the contact's body a, at
    rest and of infinite mass.

    Geometry of a segment (axis [a0, a1], diameter d) and a face within the
    search box (wallContactGeometry):
    - the closest point q of the face is interior to it: the contact is
      with the face's plane (inward unit normal n, through its centre c):
      the gaps of the axis ends h_k = n . (a_k - c) - d/2 (signed: negative
      once an end is behind the plane), the segment's gap min(h_0, h_1);
    - q on the face's edge or a vertex: the point contact of the closest
      points p (on the axis), q: n = (p - q)/|p - q|, h = |p - q| - d/2.
    Per segment and patch the contacts with h < h0 are taken by increasing
    gap (an interior contact before an edge one of the same gap, then by
    face index); one is kept when its normal makes more than 25 degrees
    with the normal of every contact kept before (wallCoplanarCos): a
    segment over several faces of one flat wall (or a gently curved one)
    feels one wall, in the corner of two walls meeting at more than 25
    degrees one per wall.

    Contact points: a plane contact acts at each axis end whose gap h_k is
    below the range, each end a contact of the law with the effective mass
    m/2: the line contact of a capsule with a plane discretised at the two
    ends, exact for a plane (the depth is linear along the axis, so every
    point's depth is a mix of the ends'), conservative and continuous in
    the tilt, so that a fibre lying on a wall is carried at both ends (with
    twice the stiffness of one point: a flat impact still rebounds with e,
    the two halves of the mass each on their spring). An edge or vertex
    contact acts at its closest point with m_eff = m.

    Law (12.3, a = the wall, b = the segment, n from the wall to the
    segment), at a contact point p on the axis of gap h: cp = p - (d/2 +
    h/2) n (the middle of the gap), v_rel = v + w x (cp - r),
    v_n = n . v_rel, v_t = v_rel - v_n n;
        F_rep = max(0, k_n (h0 - h) - c_n v_n),  F_n = F_rep - f_c,
        xi = |xi_old| P_t xi_old/|P_t xi_old| + v_t dt,
        F_t = -k_t xi - c_t v_t, capped at mu_k F_rep beyond mu_s F_rep
        (xi = -(F_t + c_t v_t)/k_t), F = F_n n + F_t, T = (cp - r) x F,
    with c_n = 2 zeta sqrt(m_eff k_n) (the wall's mass infinite).

    History: the spring xi of each contact point is keyed by (fibre,
    segment, patch, 3 face + k), k = 0, 1 the ends of a plane contact, 2 an
    edge or vertex contact, with its normal; a contact point without one
    takes over the spring of the same fibre, segment, patch and k whose
    normal is nearest to its own within the 25 degrees (a fibre sliding from
    face to face of a wall keeps its springs, turned into the new tangent
    plane).

SourceFiles
    wallContact.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_wallContact_hpp
#define foamfiber_wallContact_hpp

#include "contactLaw.hpp"
#include "segmentGrid.hpp"
#include "wallGeometry.hpp"

#include <vector>

namespace foamfiber
{

//- Two contacts of one segment and patch are one where their normals make
//  less than 25 degrees (cos 25 deg)
const double wallCoplanarCos = 0.90630778703665;


//- The contact geometry of a segment and a face (see above)
struct WallContactGeometry
{
    double s;           //!< the closest point on the axis, a0 + s (a1 - a0)
    double gap;         //!< h [m] (negative: overlap)
    double endGap[2];   //!< plane contact: the gaps of the axis ends [m]
    Vec3 normal;        //!< unit, from the wall to the segment
    bool interior;      //!< with the face's plane (else edge or vertex)
    int face;
};


//- The contact geometry of the axis [a0, a1] (diameter d) and face f
WallContactGeometry wallContactGeometry
(
    const Vec3& a0,
    const Vec3& a1,
    double d,
    const WallFaces& faces,
    int f
);


//- Identity of a wall contact point: fibre (global key), segment, patch,
//  3 face + k (k = 0, 1: the ends of a plane contact, 2: edge or vertex)
struct WallKey
{
    long fibre;
    int index;
    int patch;
    int face;

    bool operator<(const WallKey& o) const
    {
        if (fibre != o.fibre) return fibre < o.fibre;
        if (index != o.index) return index < o.index;
        if (patch != o.patch) return patch < o.patch;
        return face < o.face;
    }
};


//- The springs of the open wall contacts, sorted by key
struct WallHistory
{
    struct Entry
    {
        WallKey key;
        Vec3 xi;        //!< tangential elongation [m]
        Vec3 normal;    //!< the contact's normal when it was written
    };
    std::vector<Entry> entries;

    //- The spring of key, else that of the same fibre, segment and patch
    //  whose normal is nearest to n within the 25 degrees, else zero
    Vec3 find(const WallKey& k, const Vec3& n) const;

    void clear() { entries.clear(); }
    int size() const { return static_cast<int>(entries.size()); }
};


//- Per-step totals of the wall contacts
struct WallContactStatistics
{
    int nContacts;
    int nSliding;
    double minGap;      //!< +inf without contacts

    WallContactStatistics();
};


//- Work buffers of wallContactForces (reused: no allocation in the steady
//  state)
struct WallContactWork
{
    std::vector<WallContactGeometry> candidates;
    std::vector<int> kept;
    std::vector<double> zeta;   //!< per patch
};


//- The wall contact forces and torques on every segment of s, added to
//  F[s.n] and T[s.n] (zeroed first): the faces found by grid within the
//  capsule's bounding box grown by the largest range, the law of the
//  patch of each face (params[faces.patch[f]]), the springs before the
//  step (read) and after it (written)
WallContactStatistics wallContactForces
(
    const SegmentSet& s,
    const SegmentMotion& motion,
    const WallFaces& faces,
    const WallGrid& grid,
    const std::vector<ContactParameters>& params,
    double dt,
    const WallHistory& before,
    WallHistory& after,
    WallContactWork& work,
    Vec3* F,
    Vec3* T
);


//- The largest step of the explicit law against a wall: T_c/10 with
//  T_c = 2 pi sqrt(m_eff/k_n), m_eff = mMin/4 (a segment of mass mMin [kg]
//  turning about its centre, struck at its end)
double wallContactStableDeltaT(const ContactParameters& p, double mMin);

} // End namespace foamfiber

#endif

// ************************************************************************* //
