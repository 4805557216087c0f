/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberInjector.H"
#include "Pstream.H"
#include "FlatOutput.H"
#include "ListListOps.H"
#include "boundBox.H"
#include "emptyPolyPatch.H"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <cstdint>
#include <numeric>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

// splitmix64 (Steele, Lea, Flood 2014): the stream of fibre k of an
// injection is seeded with (seed, k) only
class streamRng
{
    std::uint64_t x_;

public:

    streamRng(const Foam::label seed, const Foam::label k)
    :
        x_
        (
            std::uint64_t(seed)*0x9E3779B97F4A7C15ull
          ^ (std::uint64_t(k) + 1)*0xD1B54A32D192ED03ull
        )
    {}

    std::uint64_t next()
    {
        std::uint64_t z = (x_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30))*0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27))*0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    //- Uniform in [0, 1)
    double uniform()
    {
        return double(next() >> 11)/9007199254740992.0;   // 2^53
    }

    //- Standard normal (Box-Muller)
    double normal()
    {
        const double u = 1 - uniform();     // (0, 1]
        const double v = uniform();
        return std::sqrt(-2*std::log(u))*std::cos(2*M_PI*v);
    }
};


typedef Eigen::Matrix3d Mat3;

// The minimal rotation taking unit vector a onto unit vector b (Rodrigues)
Mat3 rotationOnto(const foamfiber::Vec3& a, const foamfiber::Vec3& b)
{
    const foamfiber::Vec3 v = a.cross(b);
    const double c = a.dot(b);
    if (c < -1 + 1e-12)
    {
        // Opposite: a half turn about any axis normal to a
        foamfiber::Vec3 n = a.cross(foamfiber::Vec3(1, 0, 0));
        if (n.norm() < 1e-6)
        {
            n = a.cross(foamfiber::Vec3(0, 1, 0));
        }
        n.normalize();
        return 2*n*n.transpose() - Mat3::Identity();
    }
    Mat3 K;
    K << 0, -v(2), v(1),
         v(2), 0, -v(0),
         -v(1), v(0), 0;
    return Mat3::Identity() + K + K*K/(1 + c);
}


//- The number of draws of a point of the patch before the patch is found
//  too narrow for the fibres
const Foam::label maxDraws = 10000;


// A point p uniform over the part of the patch at least Rf from its
// perimeter (distance: edgeDistance), its triangle t: rejection, the draws
// going on in the fibre's stream. In a 2D case (empty direction e >= 0)
// the point is moved to the mid-plane midE before its distance is taken,
// so that only the perimeter in the plane counts. False after maxDraws
template<class Distance>
bool drawPatchPoint
(
    streamRng& rng,
    const Foam::scalarField& cumArea,
    const Foam::List<Foam::point>& a,
    const Foam::List<Foam::point>& b,
    const Foam::List<Foam::point>& c,
    const int e,
    const Foam::scalar midE,
    const Foam::scalar Rf,
    const Distance& distance,
    Foam::point& p,
    Foam::label& t
)
{
    using namespace Foam;
    for (label attempt = 0; attempt < maxDraws; ++attempt)
    {
        const scalar u = rng.uniform();
        const label ti = min
        (
            label(std::upper_bound(cumArea.begin(), cumArea.end(), u)
          - cumArea.begin()),
            cumArea.size() - 1
        );
        const scalar s = std::sqrt(rng.uniform());
        const scalar w = rng.uniform();
        p = (1 - s)*a[ti] + s*(1 - w)*b[ti] + s*w*c[ti];
        if (e >= 0)
        {
            p[e] = midE;
        }
        if (distance(p) >= Rf)
        {
            t = ti;
            return true;
        }
    }
    return false;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberInjector::fiberInjector
(
    const polyMesh& mesh,
    const fiberSet& set,
    const dictionary& setDict
)
:
    set_(set)
{
    const fiberSet::injectionSpec& spec = set.injection();
    const polyBoundaryMesh& patches = mesh.boundaryMesh();
    const label patchi = patches.findPatchID(spec.patch);
    if (patchi < 0)
    {
        wordList names;
        for (const polyPatch& pp : patches)
        {
            if (!pp.coupled())
            {
                names.append(pp.name());
            }
        }
        FatalIOErrorInFunction(setDict)
            << "Entry 'fiberSets." << set.name() << ".injection.patch' = "
            << spec.patch << " is not a patch of the mesh; patches: "
            << flatOutput(names) << nl << exit(FatalIOError);
    }

    // A 2D case (one cell deep, an empty direction): the fibres are
    // injected in its mid-plane, in the plane, and only the patch's
    // perimeter in the plane counts (its edges along the empty direction)
    const Vector<label>& geomD = mesh.geometricD();
    const boundBox meshBb(mesh.points(), true);
    for (int d = 0; d < 3; ++d)
    {
        if (geomD[d] < 0 && emptyDir_ < 0)
        {
            emptyDir_ = d;
            midE_ = 0.5*(meshBb.min()[d] + meshBb.max()[d]);
        }
    }
    if (mesh.nGeometricD() < 2 || isA<emptyPolyPatch>(patches[patchi]))
    {
        FatalIOErrorInFunction(setDict)
            << "Entry 'fiberSets." << set.name() << ".injection.patch' = "
            << spec.patch << ": "
            << (
                   mesh.nGeometricD() < 2
                 ? "the mesh is one-dimensional: fibres are injected in 2D"
                   " and 3D cases only"
                 : "an empty patch (the front and back of a 2D case), which"
                   " no fibre crosses; inject through a patch in the plane's"
                   " boundary (an inlet)"
               )
            << nl << exit(FatalIOError);
    }
    if (emptyDir_ >= 0)
    {
        check2D(setDict);
    }

    // This processor's triangles (face centre, two consecutive points):
    // independent of where the face's point list starts, so of the
    // decomposition
    const polyPatch& pp = patches[patchi];
    const pointField& pts = mesh.points();
    List<DynamicList<point>> A(Pstream::nProcs()), B(Pstream::nProcs()),
        C(Pstream::nProcs());
    List<DynamicList<vector>> Nf(Pstream::nProcs());
    const label me = Pstream::myProcNo();
    forAll(pp, i)
    {
        const label facei = pp.start() + i;
        const face& f = mesh.faces()[facei];
        const point& fc = mesh.faceCentres()[facei];
        const vector n = -mesh.faceAreas()[facei]/mag(mesh.faceAreas()[facei]);
        forAll(f, j)
        {
            A[me].append(fc);
            B[me].append(pts[f[j]]);
            C[me].append(pts[f.nextLabel(j)]);
            Nf[me].append(n);
        }
    }
    List<pointField> Ag(Pstream::nProcs()), Bg(Pstream::nProcs()),
        Cg(Pstream::nProcs());
    List<vectorField> Ng(Pstream::nProcs());
    Ag[me] = A[me];
    Bg[me] = B[me];
    Cg[me] = C[me];
    Ng[me] = Nf[me];
    Pstream::gatherList(Ag);
    Pstream::scatterList(Ag);
    Pstream::gatherList(Bg);
    Pstream::scatterList(Bg);
    Pstream::gatherList(Cg);
    Pstream::scatterList(Cg);
    Pstream::gatherList(Ng);
    Pstream::scatterList(Ng);
    const pointField a(ListListOps::combine<pointField>(Ag, accessOp<pointField>()));
    const pointField b(ListListOps::combine<pointField>(Bg, accessOp<pointField>()));
    const pointField c(ListListOps::combine<pointField>(Cg, accessOp<pointField>()));
    const vectorField n(ListListOps::combine<vectorField>(Ng, accessOp<vectorField>()));
    if (a.empty())
    {
        FatalIOErrorInFunction(setDict)
            << "Entry 'fiberSets." << set.name() << ".injection.patch' = "
            << spec.patch << ": the patch has no faces" << nl
            << exit(FatalIOError);
    }

    // Geometric order: face centre, then the triangle's points, each
    // rounded to 1e-9 of the patch's size (a mesh written at another
    // precision moves its points by round-off: the same order)
    const boundBox bb(a, false);
    const scalar q = 1e-9*max(mag(bb.span()), VSMALL);
    auto key = [q](const point& x)
    {
        return std::array<long long, 3>
        {{
            std::llround(x.x()/q), std::llround(x.y()/q),
            std::llround(x.z()/q)
        }};
    };
    labelList order(identity(a.size()));
    std::sort
    (
        order.begin(), order.end(),
        [&](const label i, const label j)
        {
            const auto ai = key(a[i]), aj = key(a[j]);
            if (ai != aj) return ai < aj;
            const auto bi = key(b[i]), bj = key(b[j]);
            if (bi != bj) return bi < bj;
            return key(c[i]) < key(c[j]);
        }
    );
    a_ = UIndirectList<point>(a, order);
    b_ = UIndirectList<point>(b, order);
    c_ = UIndirectList<point>(c, order);
    normal_ = UIndirectList<vector>(n, order);
    cumArea_.setSize(a_.size());
    scalar sum = 0;
    forAll(a_, i)
    {
        sum += 0.5*mag((b_[i] - a_[i]) ^ (c_[i] - a_[i]));
        cumArea_[i] = sum;
    }
    cumArea_ /= sum;

    // The patch's perimeter: the face edges (b, c of the triangles) that
    // only one face of the patch has, over all processors (the points of a
    // decomposed mesh are the serial points)
    std::map<std::pair<std::array<long long, 3>, std::array<long long, 3>>, label>
        edgeCount;
    std::vector<std::pair<point, point>> edges(b_.size());
    forAll(b_, i)
    {
        auto kb = key(b_[i]), kc = key(c_[i]);
        edges[i] = kb < kc ? std::make_pair(b_[i], c_[i])
          : std::make_pair(c_[i], b_[i]);
        ++edgeCount[kb < kc ? std::make_pair(kb, kc) : std::make_pair(kc, kb)];
    }
    DynamicList<point> e0, e1;
    forAll(b_, i)
    {
        auto kb = key(b_[i]), kc = key(c_[i]);
        if
        (
            edgeCount[kb < kc ? std::make_pair(kb, kc) : std::make_pair(kc, kb)]
         == 1
        )
        {
            // 2D: the edges in the front and back planes (across the
            // empty direction) are no walls; those along it are
            const vector d = edges[i].second - edges[i].first;
            if (emptyDir_ >= 0 && !(mag(d[emptyDir_]) > 0.5*mag(d)))
            {
                continue;
            }
            e0.append(edges[i].first);
            e1.append(edges[i].second);
        }
    }
    edge0_.transfer(e0);
    edge1_.transfer(e1);

    // Room for the fibres, at start (so checkFiberCloud sees it too): the
    // first fibre's point, drawn as the injection draws it
    {
        streamRng rng(spec.seed, 0);
        point p;
        label t = -1;
        if
        (
            !drawPatchPoint
            (
                rng, cumArea_, a_, b_, c_, emptyDir_, midE_,
                set.shapeRadius(),
                [this](const point& x) { return edgeDistance(x); }, p, t
            )
        )
        {
            FatalIOErrorInFunction(setDict)
                << "Entry 'fiberSets." << set.name() << ".injection.patch' = "
                << spec.patch << ": no point of the patch found at the"
                << " fibre's bounding radius " << set.shapeRadius() << " m"
                << " (of the sphere about its centre of mass that holds it)"
                << " from its edges in " << maxDraws
                << " draws: the patch is too narrow for these fibres, whose"
                << " whole sphere must enter next to the patch without"
                << " crossing the walls along its edges" << nl
                << "    Inject shorter fibres (segments, l) or through a wider"
                << " patch" << nl << exit(FatalIOError);
        }
    }
}


void Foam::fiberInjector::check2D(const dictionary& setDict) const
{
    // The shape about its centre of mass: in the plane of the case (every
    // centre and axis across the empty direction), or straight (then any
    // direction: the injection turns it into the plane) unless the
    // orientation is fixed
    const std::vector<foamfiber::Vec3>& q = set_.shapeCentres();
    const std::vector<foamfiber::Vec3>& z0 = set_.shapeAxes();
    const label N = q.size();
    const int e = emptyDir_;
    const scalar L = 2*set_.shapeRadius();
    bool inPlane = true, straight = true;
    for (label i = 0; i < N; ++i)
    {
        inPlane = inPlane && mag(q[i](e)) <= 1e-9*L && mag(z0[i](e)) <= 1e-9;
        straight = straight && z0[i].cross(z0[0]).norm() <= 1e-9;
    }
    const fiberSet::injectionSpec& spec = set_.injection();
    if
    (
        !inPlane
     && !(straight && spec.orientation != fiberSet::injectionOrientation::fixed)
    )
    {
        const char xyz[] = "xyz";
        FatalIOErrorInFunction(setDict)
            << "Fibre set " << set_.name() << ": injection into a 2D case"
            << " (one cell deep, empty direction " << xyz[e] << "): the"
            << " fibres are injected in the plane of the case, but the shape"
            << " does not lie in it"
            << (
                   straight
                 ? " (orientation fixed: the direction as given)"
                 : ""
               )
            << nl << "    Give the shape in the plane: a direction normal to "
            << xyz[e] << " (entry direction), a zigzag whose normal is the "
            << xyz[e] << " axis (entry normal); or a straight shape with"
            << " orientation random or normal" << nl << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::scalar Foam::fiberInjector::edgeDistance(const point& p) const
{
    scalar d2 = GREAT;
    forAll(edge0_, i)
    {
        const vector e = edge1_[i] - edge0_[i];
        const scalar ee = magSqr(e);
        const scalar s =
            ee > 0 ? min(max(((p - edge0_[i]) & e)/ee, scalar(0)), scalar(1)) : 0;
        d2 = min(d2, magSqr(p - (edge0_[i] + s*e)));
    }
    return std::sqrt(d2);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberInjector::fiber
(
    const label k,
    std::vector<foamfiber::Vec3>& r,
    std::vector<foamfiber::Vec3>& z
) const
{
    using foamfiber::Vec3;
    const fiberSet::injectionSpec& spec = set_.injection();
    streamRng rng(spec.seed, k);

    // A point uniform over the part of the patch at least R_f from its
    // perimeter (rejection: the draws go on in the fibre's stream), so that
    // the fibre's sphere does not cross the walls along the patch's edges
    const scalar Rf = set_.shapeRadius();
    point p;
    label t = -1;
    if
    (
        !drawPatchPoint
        (
            rng, cumArea_, a_, b_, c_, emptyDir_, midE_, Rf,
            [this](const point& x) { return edgeDistance(x); }, p, t
        )
    )
    {
        FatalErrorInFunction
            << "Fibre set " << set_.name() << ", injection through patch "
            << spec.patch << ": no point of the patch found at the"
            << " fibre's bounding radius " << Rf << " m from its edges in "
            << maxDraws << " draws: the patch is too narrow for these fibres"
            << exit(FatalError);
    }
    const Vec3 n(normal_[t].x(), normal_[t].y(), normal_[t].z());

    // The orientation
    const std::vector<Vec3>& q = set_.shapeCentres();
    const std::vector<Vec3>& z0 = set_.shapeAxes();
    const label N = q.size();
    Mat3 R = Mat3::Identity();
    switch (spec.orientation)
    {
        case fiberSet::injectionOrientation::fixed:
            break;
        case fiberSet::injectionOrientation::normal:
        {
            // The shape's end-to-end direction (its axis for one segment)
            Vec3 d = N > 1 ? Vec3(q[N-1] - q[0]) : z0[0];
            d.normalize();
            R = rotationOnto(d, n);
            break;
        }
        case fiberSet::injectionOrientation::random:
        {
            if (emptyDir_ >= 0)
            {
                // 2D: the end-to-end direction uniform over the directions
                // of the plane (a shape in the plane turns about the empty
                // direction)
                Vec3 d = N > 1 ? Vec3(q[N-1] - q[0]) : z0[0];
                d.normalize();
                const int e1 = (emptyDir_ + 1) % 3, e2 = (emptyDir_ + 2) % 3;
                const scalar phi = 2*M_PI*rng.uniform();
                Vec3 u(Vec3::Zero());
                u(e1) = std::cos(phi);
                u(e2) = std::sin(phi);
                R = rotationOnto(d, u);
                break;
            }
            // Uniform over rotations: a unit quaternion of 4 normals
            Eigen::Quaterniond h
            (
                rng.normal(), rng.normal(), rng.normal(), rng.normal()
            );
            h.normalize();
            R = h.toRotationMatrix();
            break;
        }
    }

    const Vec3 centre = Vec3(p.x(), p.y(), p.z()) + set_.shapeRadius()*n;
    r.resize(N);
    z.resize(N);
    for (label i = 0; i < N; ++i)
    {
        r[i] = centre + R*q[i];
        z[i] = (R*z0[i]).normalized();
        if (emptyDir_ >= 0)
        {
            // 2D: exactly in the mid-plane (check2D: in it to round-off)
            r[i](emptyDir_) = midE_;
            z[i](emptyDir_) = 0;
            z[i].normalize();
        }
    }
}


// ************************************************************************* //
