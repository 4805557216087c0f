/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberInjector

Description
    Continuous injection of the fibres of one set through a patch (the
    set's sub-dictionary injection, fiberSet::injectionSpec): fibre k of the
    injection (k = 0, 1, ...; the set injects floor(rate (t - start)) fibres
    by time t) is drawn from a random generator seeded with (seed, k) only:
      - a point p on the patch, uniform over the part of it at least R_f
        from its perimeter (a face triangle chosen by area, a uniform point
        in it, drawn again while it is nearer the perimeter: the walls
        along the patch's edges are not crossed);
      - an orientation R: random (uniform over rotations), fixed (the
        set's shape as given) or normal (the minimal rotation of the
        shape's end-to-end direction onto the inward unit normal n of the
        face);
      - the centre of mass c = p + R_f n, R_f the radius of the sphere about
        the centre of mass that holds the fibre (fiberSet::shapeRadius), so
        that the fibre lies inside the domain whatever its orientation next
        to a plane patch whose side walls are normal to it (a fibre with a
        segment centre outside the mesh stops the run, naming it);
      - segment centres r_i = c + R q_i and axes z_i = R z0_i from the
        set's shape about its centre of mass (q_i, z0_i).
    In a 2D case (one cell deep: an empty direction, mesh.geometricD()) the
    fibres are injected in the case's plane whatever its depth: p is moved
    to the mid-plane, only the perimeter edges along the empty direction
    count (those in the front and back planes are no walls), a random
    orientation turns the end-to-end direction onto a direction uniform in
    the plane, and the segments are put exactly in the mid-plane, axes in
    the plane; the set's shape must lie in the plane (or be straight, with
    orientation random or normal), else a FatalIOError at start. At start,
    the first fibre's point is drawn: a patch too narrow for the fibres is a
    FatalIOError naming the entry (checkFiberCloud sees it).
    The patch's triangles are gathered on every processor and ordered by
    their geometry, so that fibre k is the same fibre in serial and in any
    decomposition, and after a restart.

SourceFiles
    fiberInjector.C

\*---------------------------------------------------------------------------*/

#ifndef fiberInjector_H
#define fiberInjector_H

#include "polyMesh.H"
#include "fiberSet.H"
#include "scalarField.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class fiberInjector Declaration
\*---------------------------------------------------------------------------*/

class fiberInjector
{
    // Private Data

        //- The set (its injection entries and shape)
        const fiberSet& set_;

        //- Triangles of the patch, every processor's, in geometric order:
        //  corners and the inward unit normal of their face
        List<point> a_, b_, c_;
        List<vector> normal_;

        //- Cumulative triangle areas, normalised to end at 1
        scalarField cumArea_;

        //- The patch's perimeter edges (edges of one face of the patch
        //  only), every processor's; in a 2D case those along the empty
        //  direction only
        List<point> edge0_, edge1_;

        //- A 2D case (mesh.geometricD()): its empty direction (-1: 3D)
        //  and the mid-plane coordinate in it
        int emptyDir_ = -1;
        scalar midE_ = 0;


    // Private Member Functions

        //- Distance of p from the patch's perimeter
        scalar edgeDistance(const point& p) const;

        //- 2D: FatalIOError unless the set's shape lies in the plane of
        //  the case, or is straight with orientation random or normal
        void check2D(const dictionary& setDict) const;


public:

    // Constructors

        //- From the mesh and the set; FatalIOError naming the entry when
        //  the patch is not a patch of the mesh (collective)
        fiberInjector
        (
            const polyMesh& mesh,
            const fiberSet& set,
            const dictionary& setDict
        );


    // Member Functions

        //- Fibre k of the injection: segment centres r and axes z (N each)
        void fiber
        (
            const label k,
            std::vector<foamfiber::Vec3>& r,
            std::vector<foamfiber::Vec3>& z
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
