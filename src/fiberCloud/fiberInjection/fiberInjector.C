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

#include <Eigen/Geometry>

#include <algorithm>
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

    // Geometric order: face centre, then the triangle's points
    labelList order(identity(a.size()));
    auto less = [](const point& x, const point& y)
    {
        return x.x() != y.x() ? x.x() < y.x()
            : x.y() != y.y() ? x.y() < y.y()
            : x.z() < y.z();
    };
    std::sort
    (
        order.begin(), order.end(),
        [&](const label i, const label j)
        {
            if (a[i] != a[j]) return less(a[i], a[j]);
            if (b[i] != b[j]) return less(b[i], b[j]);
            return less(c[i], c[j]);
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

    // A point uniform over the patch's area
    const scalar u = rng.uniform();
    const label t = min
    (
        label(std::upper_bound(cumArea_.begin(), cumArea_.end(), u)
      - cumArea_.begin()),
        cumArea_.size() - 1
    );
    const scalar s = std::sqrt(rng.uniform());
    const scalar w = rng.uniform();
    const point p = (1 - s)*a_[t] + s*(1 - w)*b_[t] + s*w*c_[t];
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
