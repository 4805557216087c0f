/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::meshLocator

Description
    Where a point is in the mesh: the cell (a walk through the face the
    point is furthest outside of, from a known cell) and the tetrahedron of
    OpenFOAM's decomposition (cell centre and a triangle of a face, as
    cellPointWeight and the tetrahedral tracking use) with the point's
    barycentric weights, so that cellPoint interpolation of any field is
    one weighted sum of four values (thesis 3.1-3.2).

    Built once per mesh (a GeometricMeshObject: the mesh is static) from
    the face planes of every cell stored cell by cell, outward for that
    cell: the unit normal n, the offset n.C_f, 1/h with h = n.(C_f - C_c)
    the distance of the cell centre from the plane, the face and the cell
    across it. A point p is inside a cell when every s_f = n.p - n.C_f is
    <= 0 (exact for convex cells; the octree search decides otherwise).
    Among the faces of the cell, the pyramid (cell centre, face) holding p
    is the face where the ray from the cell centre through p leaves the
    cell: the largest s_f/h (exact for planar faces); its triangles are
    tried first, then the tetrahedron kept from the last call, then every
    tetrahedron of the cell as OpenFOAM's cellPointWeight::findTetrahedron,
    then the nearest one (a point just outside by round-off).

SourceFiles
    meshLocator.C

\*---------------------------------------------------------------------------*/

#ifndef meshLocator_H
#define meshLocator_H

#include "MeshObject.H"
#include "polyMesh.H"
#include <vector>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

//- Where a segment centre is: its tetrahedron (the cell centre and the
//  points tri[0..2] of a face triangle) and the barycentric weights w
//  (cell centre first); face < 0: not computed
struct segmentLocation
{
    scalar w[4];
    label tri[3];
    label face;
    label tetPt;

    segmentLocation()
    :
        w{0, 0, 0, 0}, tri{-1, -1, -1}, face(-1), tetPt(-1)
    {}
};


/*---------------------------------------------------------------------------*\
                         Class meshLocator Declaration
\*---------------------------------------------------------------------------*/

class meshLocator
:
    public MeshObject<polyMesh, GeometricMeshObject, meshLocator>
{
public:

    //- A face of a cell, oriented outward for that cell
    struct cellFace
    {
        scalar nx, ny, nz;  //!< unit outward normal n
        scalar offset;      //!< n.C_f
        scalar invH;        //!< 1/(n.(C_f - C_c))
        label face;
        label across;       //!< the cell across, or one of the below
    };

    //- across of a face on a boundary patch
    static constexpr label acrossBoundary = -1;

    //- across of a face on a processor patch (another processor's part)
    static constexpr label acrossProcessor = -2;


private:

    // Private Data

        //- Faces of cell c: faces_[start_[c] .. start_[c+1]-1]
        labelList start_;
        std::vector<cellFace> faces_;


    // Private Member Functions

        //- Barycentric weights of p in the tetrahedron (c0, a, b, c);
        //  returns det (six times the signed volume)
        static inline scalar barycentric
        (
            const point& p,
            const point& c0,
            const point& a,
            const point& b,
            const point& c,
            scalar w[4]
        );

        //- Whether p is in tetrahedron tetPt of face facei of cell celli
        //  (OpenFOAM's tolerances of cellPointWeight); fills loc if so
        bool tryTet
        (
            const point& p,
            const label celli,
            const label facei,
            const label tetPt,
            segmentLocation& loc
        ) const;


public:

    //- Runtime type information
    TypeName("meshLocator");


    // Constructors

        //- Build the oriented face planes of every cell
        explicit meshLocator(const polyMesh& mesh);


    //- Destructor
    virtual ~meshLocator() = default;


    // Member Functions

        //- Cell containing p, walking from cell `start` (-1: octree
        //  search). Returns -1 when p is outside the mesh; then exitFace
        //  is the boundary face the walk left through (or -1 if unknown).
        //  At a processor-patch face the walk returns -1 at once with that
        //  face as exitFace (p is in another processor's part: no octree
        //  search, fiberExchange::locate continues there); the octree
        //  search (start < 0) looks in this processor's part only.
        //  pyramidFace: the face of the cell whose pyramid holds p (see
        //  above), -1 after an octree search
        label locate
        (
            const point& p,
            const label start,
            label& exitFace,
            label& pyramidFace
        ) const;

        //- The tetrahedron of celli holding p and p's weights, tried
        //  first among the triangles of pyramidFace (when >= 0), then
        //  loc's own (the last call's), then the whole cell
        void weights
        (
            const point& p,
            const label celli,
            const label pyramidFace,
            segmentLocation& loc
        ) const;

        //- The pyramid face of p in celli (the largest s_f/h)
        label pyramidFace(const point& p, const label celli) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
