/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Geometry of segment-wall contacts (docs/model.md section 11.2), free of
    OpenFOAM types: the closest points of a segment's axis segment and a
    triangle, of an axis segment and a wall face (a polygon, decomposed into
    the triangles of its edges and its centre), and a uniform grid of the
    wall faces for the search.

    closestSegmentTriangle: the minimum of |a0 + s (a1 - a0) - q| over s in
    [0, 1] and q in the triangle. Where the axis pierces the triangle the
    distance is 0 at the piercing point; otherwise the minimum is attained
    with p an end of the axis (then q is the closest point of the triangle to
    that end, Ericson, Real-Time Collision Detection, 2005, 5.1.5) or with q
    on an edge of the triangle (the closest points of two segments, 5.1.9):
    where neither, p - q is normal to both the axis and the triangle, so the
    axis is parallel to the triangle and an end attains the same distance.
    The five candidates are compared in a fixed order (ends, then edges),
    the first strictly smallest kept: a segment parallel to a face has its
    end a0 as the closest point (the wall law of 11.2 puts the contact point
    at the centre of the depth profile instead).

    A face of n vertices v_k with centre c is the n triangles (c, v_k,
    v_k+1); the closest point is interior to the face when its barycentric
    weight of c is positive (above 1e-12), on the face's edge or a vertex
    otherwise.

SourceFiles
    wallGeometry.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_wallGeometry_hpp
#define foamfiber_wallGeometry_hpp

#include "fiberTypes.hpp"

#include <algorithm>
#include <vector>

namespace foamfiber
{

//- The closest points of an axis segment [a0, a1] and a triangle
//  (p0, p1, p2): p = a0 + s (a1 - a0), q = w0 p0 + w1 p1 + w2 p2
struct TriangleClosest
{
    double s;           //!< on the axis, in [0, 1]
    Vec3 q;             //!< on the triangle
    double w[3];        //!< barycentric weights of q
    double distance;    //!< |p - q|
};


//- The closest point of the triangle (p0, p1, p2) to the point x (Ericson
//  2005, 5.1.5: the Voronoi regions of the vertices, edges and face), with
//  its barycentric weights
Vec3 closestPointTriangle
(
    const Vec3& x,
    const Vec3& p0,
    const Vec3& p1,
    const Vec3& p2,
    double w[3]
);


//- The closest points of the axis segment [a0, a1] and the triangle
//  (p0, p1, p2): piercing point, else the least of the two ends and the
//  three edges (see above)
TriangleClosest closestSegmentTriangle
(
    const Vec3& a0,
    const Vec3& a1,
    const Vec3& p0,
    const Vec3& p1,
    const Vec3& p2
);


//- The wall faces of the contact patches: per face its centre, its unit
//  normal pointing into the domain, its patch (index of the caller's
//  list), and its vertices (flat, pointStart_[f] .. pointStart_[f + 1])
struct WallFaces
{
    std::vector<Vec3> centre;
    std::vector<Vec3> normal;
    std::vector<int> patch;
    std::vector<int> pointStart;    //!< nFaces + 1
    std::vector<Vec3> points;

    WallFaces() : pointStart(1, 0) {}

    int size() const { return static_cast<int>(centre.size()); }

    //- Append a face: its vertices, centre, inward unit normal and patch
    void append
    (
        const std::vector<Vec3>& vertices,
        const Vec3& c,
        const Vec3& n,
        int patchi
    );
};


//- The closest points of an axis segment and face f of faces
struct FaceClosest
{
    double s;           //!< on the axis, in [0, 1]
    Vec3 q;             //!< on the face
    double distance;    //!< |p - q|
    bool interior;      //!< q inside the face (not on its edge or a vertex)
};


//- The closest points of the axis segment [a0, a1] and face f: the least
//  over the face's triangles (c, v_k, v_k+1), the first strictly smallest
FaceClosest closestSegmentFace
(
    const Vec3& a0,
    const Vec3& a1,
    const WallFaces& faces,
    int f
);


//- Uniform grid of the wall faces' bounding boxes (docs/model.md 11.2):
//  built once (the mesh is static); a query visits every face whose box
//  overlaps the query box, once, without allocating
class WallGrid
{
public:

    WallGrid() : h_(0), nx_(0), ny_(0), nz_(0), origin_(Vec3::Zero()),
        boxHi_(Vec3::Zero()), stamp_(0) {}

    //- Bin the faces in cubic cells of side h >= minCell [m] over the
    //  faces' bounding box (h grown until there are at most 8 n + 64 cells)
    void build(const WallFaces& faces, double minCell);

    //- f(face) for every face whose bounding box overlaps [lo, hi], each
    //  once, in increasing face index
    template<class F>
    void query(const Vec3& lo, const Vec3& hi, F&& f) const;

    double cellSize() const { return h_; }
    int nCells() const { return nx_*ny_*nz_; }

private:

    double h_;
    int nx_, ny_, nz_;
    Vec3 origin_;

    //- The upper corner of the faces' bounding box
    Vec3 boxHi_;

    //- Faces' bounding boxes
    std::vector<Vec3> lo_, hi_;

    //- Faces of each cell: cellFaces_[cellStart_[c] .. cellStart_[c + 1]]
    std::vector<int> cellStart_;
    std::vector<int> cellFaces_;

    //- Per face the last query that visited it (no duplicates), and the
    //  faces of the current query (sorted before visiting)
    mutable std::vector<unsigned> seen_;
    mutable unsigned stamp_;
    mutable std::vector<int> found_;

    int cellIndex(double x, int d, int n) const;
};


// * * * * * * * * * * * * * * * Template code * * * * * * * * * * * * * * * //

template<class F>
void WallGrid::query(const Vec3& lo, const Vec3& hi, F&& f) const
{
    // Nothing beyond the faces' bounding box (a segment far from every
    // wall costs this test only)
    if
    (
        nx_ == 0
     || (lo.array() > boxHi_.array()).any()
     || (hi.array() < origin_.array()).any()
    )
    {
        return;
    }
    const int i0 = cellIndex(lo(0), 0, nx_), i1 = cellIndex(hi(0), 0, nx_);
    const int j0 = cellIndex(lo(1), 1, ny_), j1 = cellIndex(hi(1), 1, ny_);
    const int k0 = cellIndex(lo(2), 2, nz_), k1 = cellIndex(hi(2), 2, nz_);
    if (++stamp_ == 0)
    {
        std::fill(seen_.begin(), seen_.end(), 0u);
        stamp_ = 1;
    }
    found_.clear();
    for (int k = k0; k <= k1; ++k)
    {
        for (int j = j0; j <= j1; ++j)
        {
            for (int i = i0; i <= i1; ++i)
            {
                const int c = i + nx_*(j + ny_*k);
                for (int p = cellStart_[c]; p < cellStart_[c + 1]; ++p)
                {
                    const int fi = cellFaces_[p];
                    if (seen_[fi] == stamp_)
                    {
                        continue;
                    }
                    seen_[fi] = stamp_;
                    if
                    (
                        (lo_[fi].array() <= hi.array()).all()
                     && (hi_[fi].array() >= lo.array()).all()
                    )
                    {
                        found_.push_back(fi);
                    }
                }
            }
        }
    }
    std::sort(found_.begin(), found_.end());
    for (const int fi : found_)
    {
        f(fi);
    }
}

} // End namespace foamfiber

#endif

// ************************************************************************* //
