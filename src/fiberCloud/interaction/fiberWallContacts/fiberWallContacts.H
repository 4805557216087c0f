/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberWallContacts

Description
    The segment-wall contacts of the patches whose model is `contact`
    (docs/model.md section 11.2), part of the cloud's interaction phase:
    the faces of those patches are binned once at start (the mesh is
    static) in a uniform grid (foamfiber::WallGrid); at each sub-step every
    segment of every set is searched against them with its capsule's
    bounding box grown by the range, and the frictional law of the core
    (fiberMath/contact/wallContact) gives each segment a force and a torque,
    added to the step's per-fibre external loads with those of the segment
    contacts (if selected).

    The law of a patch: the entries of its patchInteraction entry, else
    those of the cloud's `contacts` dictionary (whatever its type), else the
    defaults of contacts (12.3); kn is required in one of the two.

    The friction history is keyed by (fibre global key, segment, patch,
    face), the fibre's key as in fiberContacts (set index * 2^40 + id).

SourceFiles
    fiberWallContacts.C

\*---------------------------------------------------------------------------*/

#ifndef fiberWallContacts_H
#define fiberWallContacts_H

#include "wallContact.hpp"

#include "dictionary.H"
#include "polyBoundaryMesh.H"
#include "PtrList.H"

#include <vector>

namespace Foam
{

class fiberSet;
class fiberPatchInteraction;

/*---------------------------------------------------------------------------*\
                      Class fiberWallContacts Declaration
\*---------------------------------------------------------------------------*/

class fiberWallContacts
{
    // Private data

        //- The contact patches (mesh patch indices) and their laws
        labelList patches_;
        std::vector<foamfiber::ContactParameters> laws_;

        // The faces and their grid
        foamfiber::WallFaces faces_;
        foamfiber::WallGrid grid_;

        // Gathered segments of all sets
        std::vector<foamfiber::Vec3> r_, z_, v_, w_;
        std::vector<double> l_, d_, m_;
        std::vector<long> fibre_;
        std::vector<int> index_;
        std::vector<label> offset_;

        foamfiber::WallHistory history_, historyNew_;
        foamfiber::WallContactWork work_;
        std::vector<foamfiber::Vec3> F_, T_;

        foamfiber::WallContactStatistics last_, step_;


public:

    // Constructors

        //- For the patches of patchInteraction whose model is contact;
        //  the grid's cells sized for the largest segment of sets
        fiberWallContacts
        (
            const polyBoundaryMesh& patches,
            const dictionary& cloudDict,
            const fiberPatchInteraction& pi,
            const PtrList<fiberSet>& sets
        );


    // Static Functions

        //- Whether any entry of patchInteraction is of type contact
        static bool selected(const dictionary& cloudDict);

        //- Check the law of every contact entry of patchInteraction with
        //  its defaults from contacts (checkFiberCloud and the solver:
        //  FatalIOError naming the patch entry and the keyword)
        static void check(const dictionary& cloudDict);

        //- The law of one contact entry (pd) with the defaults of the
        //  cloud's contacts; name: the entry's keyword (for the errors)
        static foamfiber::ContactParameters readLaw
        (
            const dictionary& pd,
            const dictionary& cloudDict,
            const word& name
        );


    // Member Functions

        //- Number of contact patches
        label nPatches() const { return patches_.size(); }

        //- Number of wall faces searched
        label nFaces() const { return faces_.size(); }

        //- The interaction phase: the wall forces on every segment for a
        //  step of dt [s]
        void compute(const PtrList<fiberSet>& sets, scalar dt);

        //- Force and torque on the segments of set si from the last compute
        const foamfiber::Vec3* force(const label si) const
        {
            return F_.data() + offset_[si];
        }
        const foamfiber::Vec3* torque(const label si) const
        {
            return T_.data() + offset_[si];
        }

        //- Start a flow step: the totals over its sub-steps from nothing
        void resetStep();

        //- Over the sub-steps since resetStep: the most contacts and
        //  sliding contacts of a sub-step and the smallest gap
        const foamfiber::WallContactStatistics& stepTotals() const
        {
            return step_;
        }

        //- The friction history
        const foamfiber::WallHistory& history() const { return history_; }

        //- The largest step of the explicit law for the lightest segment
        //  against the stiffest patch
        scalar stableDeltaT(const PtrList<fiberSet>& sets) const;

        //- The laws, one line (the log at start)
        void report(Ostream& os, const polyBoundaryMesh& patches) const;
};


} // End namespace Foam

#endif

// ************************************************************************* //
