/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "meshLocator.H"
#include "polyMeshTetDecomposition.H"
#include "processorPolyPatch.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(meshLocator, 0);
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

inline Foam::scalar Foam::meshLocator::barycentric
(
    const point& p,
    const point& c0,
    const point& a,
    const point& b,
    const point& c,
    scalar w[4]
)
{
    // Cramer's rule for p - c0 = m1 (a - c0) + m2 (b - c0) + m3 (c - c0):
    // m1 = det[p', b', c']/det, m2 = det[a', p', c']/det,
    // m3 = det[a', b', p']/det, det = a'.(b' x c'); w = (1 - sum m, m)
    const vector ea(a - c0), eb(b - c0), ec(c - c0), ep(p - c0);
    const vector bc(eb ^ ec);
    const scalar det = ea & bc;
    if (mag(det) < SMALL)
    {
        // Degenerate (as tetrahedron::pointToBarycentric)
        w[0] = w[1] = w[2] = w[3] = 0.25;
        return det;
    }
    const scalar inv = 1/det;
    w[1] = (ep & bc)*inv;
    w[2] = (ep & (ec ^ ea))*inv;
    w[3] = (ep & (ea ^ eb))*inv;
    w[0] = 1 - w[1] - w[2] - w[3];
    return det;
}


bool Foam::meshLocator::tryTet
(
    const point& p,
    const label celli,
    const label facei,
    const label tetPt,
    segmentLocation& loc
) const
{
    const polyMesh& mesh = this->mesh_;
    const face& f = mesh.faces()[facei];
    const label base = max(mesh.tetBasePtIs()[facei], label(0));
    label a = (tetPt + base) % f.size();
    label b = f.fcIndex(a);
    if (mesh.faceOwner()[facei] != celli)
    {
        std::swap(a, b);
    }
    const pointField& pts = mesh.points();
    const label t0 = f[base], t1 = f[a], t2 = f[b];
    scalar w[4];
    const scalar det = barycentric
    (
        p, mesh.cellCentres()[celli], pts[t0], pts[t1], pts[t2], w
    );
    // The tolerances of cellPointWeight::findTetrahedron
    const scalar tol = SMALL;
    if
    (
        mag(det/mesh.cellVolumes()[celli]) > tol
     && w[0] + tol > 0 && w[1] + tol > 0 && w[2] + tol > 0 && w[3] + tol > 0
    )
    {
        loc.w[0] = w[0]; loc.w[1] = w[1]; loc.w[2] = w[2]; loc.w[3] = w[3];
        loc.tri[0] = t0; loc.tri[1] = t1; loc.tri[2] = t2;
        loc.face = facei;
        loc.tetPt = tetPt;
        return true;
    }
    return false;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::meshLocator::meshLocator(const polyMesh& mesh)
:
    MeshObject<polyMesh, GeometricMeshObject, meshLocator>(mesh),
    start_(mesh.nCells() + 1, 0),
    faces_()
{
    const cellList& cells = mesh.cells();
    const labelUList& own = mesh.faceOwner();
    const labelUList& nei = mesh.faceNeighbour();
    const vectorField& Cf = mesh.faceCentres();
    const vectorField& Sf = mesh.faceAreas();
    const vectorField& Cc = mesh.cellCentres();
    const polyBoundaryMesh& patches = mesh.boundaryMesh();

    label n = 0;
    forAll(cells, c)
    {
        start_[c] = n;
        n += cells[c].size();
    }
    start_[cells.size()] = n;
    faces_.resize(n);

    forAll(cells, c)
    {
        label k = start_[c];
        for (const label facei : cells[c])
        {
            const bool owner = own[facei] == c;
            const vector nf = (owner ? 1 : -1)*Sf[facei]/mag(Sf[facei]);
            const scalar offset = nf & Cf[facei];
            const scalar h = offset - (nf & Cc[c]);
            cellFace& cf = faces_[k++];
            cf.nx = nf.x(); cf.ny = nf.y(); cf.nz = nf.z();
            cf.offset = offset;
            cf.invH = h > 0 ? 1/h : 0;
            cf.face = facei;
            if (mesh.isInternalFace(facei))
            {
                cf.across = owner ? nei[facei] : own[facei];
            }
            else
            {
                cf.across =
                    isA<processorPolyPatch>
                    (
                        patches[patches.whichPatch(facei)]
                    )
                  ? acrossProcessor : acrossBoundary;
            }
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::meshLocator::locate
(
    const point& p,
    const label start,
    label& exitFace,
    label& pyramidFace
) const
{
    exitFace = -1;
    pyramidFace = -1;
    const polyMesh& mesh = this->mesh_;
    if (start < 0)
    {
        return mesh.findCell(p);
    }

    const scalar px = p.x(), py = p.y(), pz = p.z();

    // Walk through the face the point is furthest outside of until no face
    // has the point outside (exact for convex cells)
    label c = start;
    for (label iter = 0; iter < 1000; ++iter)
    {
        scalar best = 0;
        const cellFace* bestFace = nullptr;
        scalar bestRatio = -GREAT;
        label pyr = -1;
        const cellFace* cf = faces_.data() + start_[c];
        const cellFace* end = faces_.data() + start_[c + 1];
        for (; cf != end; ++cf)
        {
            const scalar s = cf->nx*px + cf->ny*py + cf->nz*pz - cf->offset;
            if (s > best)
            {
                best = s;
                bestFace = cf;
            }
            const scalar ratio = s*cf->invH;
            if (ratio > bestRatio)
            {
                bestRatio = ratio;
                pyr = cf->face;
            }
        }
        if (!bestFace)
        {
            pyramidFace = pyr;
            return c;
        }
        if (bestFace->across >= 0)
        {
            c = bestFace->across;
        }
        else if (bestFace->across == acrossProcessor)
        {
            // Into another processor's part: at once, no octree search (the
            // point is not in this part unless the cells are non-convex);
            // fiberExchange::locate goes on from this face there
            exitFace = bestFace->face;
            return -1;
        }
        else
        {
            // Outside the domain, unless a non-convex boundary fooled the
            // walk: the octree decides
            const label c2 = mesh.findCell(p);
            if (c2 < 0)
            {
                exitFace = bestFace->face;
            }
            return c2;
        }
    }
    return mesh.findCell(p);
}


Foam::label Foam::meshLocator::pyramidFace
(
    const point& p,
    const label celli
) const
{
    scalar bestRatio = -GREAT;
    label pyr = -1;
    const cellFace* cf = faces_.data() + start_[celli];
    const cellFace* end = faces_.data() + start_[celli + 1];
    for (; cf != end; ++cf)
    {
        const scalar s =
            cf->nx*p.x() + cf->ny*p.y() + cf->nz*p.z() - cf->offset;
        const scalar ratio = s*cf->invH;
        if (ratio > bestRatio)
        {
            bestRatio = ratio;
            pyr = cf->face;
        }
    }
    return pyr;
}


void Foam::meshLocator::weights
(
    const point& p,
    const label celli,
    const label pyramidFace,
    segmentLocation& loc
) const
{
    const polyMesh& mesh = this->mesh_;
    const faceList& faces = mesh.faces();

    // The triangles of the pyramid face
    if (pyramidFace >= 0)
    {
        const label nTet = faces[pyramidFace].size() - 2;
        // The last call's triangle first when it is on this face
        const label first =
            loc.face == pyramidFace && loc.tetPt >= 1 && loc.tetPt <= nTet
          ? loc.tetPt : 1;
        if (tryTet(p, celli, pyramidFace, first, loc))
        {
            return;
        }
        for (label t = 1; t <= nTet; ++t)
        {
            if (t != first && tryTet(p, celli, pyramidFace, t, loc))
            {
                return;
            }
        }
    }

    // The last call's tetrahedron, if of this cell
    const labelUList& own = mesh.faceOwner();
    const labelUList& nei = mesh.faceNeighbour();
    const label facei = loc.face;
    if
    (
        facei >= 0 && facei != pyramidFace
     && (
            own[facei] == celli
         || (mesh.isInternalFace(facei) && nei[facei] == celli)
        )
     && loc.tetPt >= 1 && loc.tetPt <= faces[facei].size() - 2
     && tryTet(p, celli, facei, loc.tetPt, loc)
    )
    {
        return;
    }

    // Every tetrahedron of the cell (cellPointWeight::findTetrahedron)
    for (const label fi : mesh.cells()[celli])
    {
        const label nTet = faces[fi].size() - 2;
        for (label t = 1; t <= nTet; ++t)
        {
            if (tryTet(p, celli, fi, t, loc))
            {
                return;
            }
        }
    }

    // None (round-off at a boundary): the nearest tetrahedron, its weights
    const List<tetIndices> cellTets =
        polyMeshTetDecomposition::cellTetIndices(mesh, celli);
    scalar minDist = VGREAT;
    label nearest = 0;
    forAll(cellTets, t)
    {
        const scalar dist = cellTets[t].tet(mesh).nearestPoint(p).distance();
        if (dist < minDist)
        {
            minDist = dist;
            nearest = t;
        }
    }
    const tetIndices& tetIs = cellTets[nearest];
    const triFace tri = tetIs.faceTriIs(mesh);
    const pointField& pts = mesh.points();
    barycentric
    (
        p, mesh.cellCentres()[celli], pts[tri[0]], pts[tri[1]], pts[tri[2]],
        loc.w
    );
    loc.tri[0] = tri[0]; loc.tri[1] = tri[1]; loc.tri[2] = tri[2];
    loc.face = tetIs.face();
    loc.tetPt = tetIs.tetPt();
}


// ************************************************************************* //
