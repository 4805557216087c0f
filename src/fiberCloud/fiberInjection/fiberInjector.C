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
            e0.append(edges[i].first);
            e1.append(edges[i].second);
        }
    }
    edge0_.transfer(e0);
    edge1_.transfer(e1);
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
    for (label attempt = 0; t < 0; ++attempt)
    {
        if (attempt == 10000)
        {
            FatalErrorInFunction
                << "Fibre set " << set_.name() << ", injection through patch "
                << spec.patch << ": no point of the patch found at the"
                << " fibre's bounding radius " << Rf << " m from its edges in"
                << " 10000 draws: the patch is too narrow for these fibres"
                << exit(FatalError);
        }
        const scalar u = rng.uniform();
        const label ti = min
        (
            label(std::upper_bound(cumArea_.begin(), cumArea_.end(), u)
          - cumArea_.begin()),
            cumArea_.size() - 1
        );
        const scalar s = std::sqrt(rng.uniform());
        const scalar w = rng.uniform();
        p = (1 - s)*a_[ti] + s*(1 - w)*b_[ti] + s*w*c_[ti];
        if (edgeDistance(p) >= Rf)
        {
            t = ti;
        }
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
    }
}


// ************************************************************************* //
