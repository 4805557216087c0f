/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberContacts

Description
    Segment-segment contacts of all the fibre sets of a cloud (docs/model.md
    section 12), the cloud's interaction phase: every segment of every set
    gathered into one search (fibres of different sets touch too), the
    frictional law of the core (src/fiberCloud/fiberMath/contact) applied,
    and the force and torque on each segment handed to the step as a
    per-fibre external load.

    Selected in fiberCloudProperties (default none: nothing is allocated or
    computed):
    \verbatim
    contacts
    {
        type        frictional;     // none | frictional
        kn          1e-2;           // normal stiffness [N/m] (required)
        range       2.5e-6;         // gap where the repulsion starts [m]
                                    // (default 0)
        restitution 0.5;            // of a normal impact, (exp(-2), 1]
        ktRatio     0.2857;         // k_t/k_n (default 2/7)
        muStatic    0.3;            // static friction (default 0.3)
        muKinetic   0.3;            // kinetic friction, <= muStatic
                                    // (default muStatic)
        cohesion    0;              // constant attraction [N] (default 0)
    }
    \endverbatim

    Segments are identified across the sets by (set, fibre id, segment),
    the fibre's global key being set index * 2^40 + fibre id, so that the
    friction history is keyed by global ids.

    In parallel (docs/model.md 12.9, docs/parallel.md 6) every processor
    gathers the segments of its own fibres and, once per sub-step, copies
    of the other processors' segments that can touch them (referred,
    read-only: their capsule grown by the range overlaps the box of the
    processor's own capsules); each processor computes every contact of
    one of its segments, the reaction on the other owner's segment being
    that owner's own computation of the same pair, in the same order of
    global keys: the forces do not depend on the decomposition, bit for
    bit. The friction history of a pair lives on both owners and moves
    with a migrating fibre (migrateHistory).

SourceFiles
    fiberContacts.C
    fiberContactsIO.C

\*---------------------------------------------------------------------------*/

#ifndef fiberContacts_H
#define fiberContacts_H

#include "contactLaw.hpp"
#include "segmentGrid.hpp"

#include "dictionary.H"
#include "Enum.H"
#include "IOobject.H"
#include "OFstream.H"
#include "autoPtr.H"
#include "PtrList.H"

#include <vector>

namespace Foam
{

class fiberSet;

/*---------------------------------------------------------------------------*\
                        Class fiberContacts Declaration
\*---------------------------------------------------------------------------*/

class fiberContacts
{
public:

    //- The contact models
    enum class contactType
    {
        none,
        frictional
    };

    static const Enum<contactType> contactTypeNames;

    //- The file of the friction history in the state (lagrangian/<cloud>/,
    //  fiberContactsIO.C)
    static const word historyName;

    //- Per set: contacts per fibre (with segments of other fibres), their
    //  mean and variance over the set's fibres, and the flocculation index
    //  variance/mean (1 for a random placement: Poisson)
    struct setStatistics
    {
        label nFibers;
        scalar mean;
        scalar variance;

        setStatistics() : nFibers(0), mean(0), variance(0) {}

        scalar index() const { return mean > 0 ? variance/mean : 0; }
    };


private:

    // Private data

        contactType type_;
        foamfiber::ContactParameters law_;

        // Gathered segments of all sets (size: all segments)
        std::vector<foamfiber::Vec3> r_, z_, v_, w_;
        std::vector<double> l_, d_, m_;
        std::vector<long> fibre_;
        std::vector<int> index_;

        //- First segment of each set in the gathered arrays (nSets + 1)
        std::vector<label> offset_;

        //- The segments of this processor's fibres (the first nLocal_ of
        //  the gathered arrays); after them the referred segments, read-only
        //  copies of other processors' segments within the contact range
        label nLocal_;

        // Search and law
        foamfiber::SegmentGrid grid_;
        foamfiber::ContactSearch verlet_;
        std::vector<foamfiber::SegmentContact> contacts_;
        foamfiber::ContactHistory history_, historyNew_;
        foamfiber::ContactOrder order_;

        //- Force and torque on each gathered segment [N, N m]
        std::vector<foamfiber::Vec3> F_, T_;

        //- Contacts of each gathered segment with other fibres / its own
        std::vector<label> nOther_, nSelf_;

        foamfiber::ContactStatistics last_;

        //- Over the sub-steps since resetStep: the most contacts and sliding
        //  contacts of a sub-step and the smallest gap
        foamfiber::ContactStatistics step_;

        //- Wall-clock seconds of compute since resetStep
        double seconds_;
        //- The time series postProcessing/<cloud>/contacts/<start>/
        //  contacts.dat (opened at the first write)
        autoPtr<OFstream> series_;


public:

    // Constructors

        //- From the cloud's dictionary (entry contacts, optional)
        explicit fiberContacts(const dictionary& cloudDict);


    // Member Functions

        //- Check the entry contacts of the cloud's dictionary
        //  (checkFiberCloud and the solver: FatalIOError naming the entry)
        static void check(const dictionary& cloudDict);

        bool active() const { return type_ != contactType::none; }

        const foamfiber::ContactParameters& law() const { return law_; }

        //- The interaction phase: gather every set's segments, find the
        //  contacts and the forces for a step of dt [s]
        void compute(const PtrList<fiberSet>& sets, scalar dt);

        //- Count the contacts only (the placement, checkFiberCloud)
        void count(const PtrList<fiberSet>& sets);

        //- Force and torque on segment k of set si from the last compute
        const foamfiber::Vec3* force(const label si) const
        {
            return F_.data() + offset_[si];
        }
        const foamfiber::Vec3* torque(const label si) const
        {
            return T_.data() + offset_[si];
        }

        //- Contacts of segment k of set si with other fibres, with its own
        const label* nOther(const label si) const
        {
            return nOther_.data() + offset_[si];
        }
        const label* nSelf(const label si) const
        {
            return nSelf_.data() + offset_[si];
        }

        //- Contacts per fibre of set si (other fibres' segments touched), over
        //  the fibres of the last search and all processors (collective)
        setStatistics statistics(const fiberSet& s) const;

        //- The last step's totals (local to this processor)
        const foamfiber::ContactStatistics& last() const { return last_; }

        //- Start a flow step: the totals over its sub-steps from nothing
        void resetStep();

        //- Over the sub-steps since resetStep: the most contacts and
        //  sliding contacts of one sub-step, the smallest gap (+inf: none)
        const foamfiber::ContactStatistics& stepTotals() const { return step_; }

        //- Wall-clock seconds spent in compute since resetStep (this
        //  processor: gather, exchange, search, law)
        double seconds() const { return seconds_; }

        //- The friction history (global keys, elongations)
        const foamfiber::ContactHistory& history() const { return history_; }
        foamfiber::ContactHistory& history() { return history_; }

        //- The selected contact outputs of set s (output.fields: contacts,
        //  contactsSelf, contactForce, contactFibers; model.md 12.5) from
        //  the last compute or count (fibres in the order they had then)
        void fillOutputs(fiberSet& s) const;

        //- Of the last search (count or compute): the segment pairs that
        //  overlap (gap < 0), those within the range, the smallest gap
        //  (GREAT: none) and per gathered segment the contacts with other
        //  fibres and with its own (the order of the sets, fibres, segments)
        void searchSummary
        (
            label& nOverlap,
            label& nInRange,
            scalar& minGap
        ) const;
        const std::vector<label>& otherCounts() const { return nOther_; }
        const std::vector<label>& selfCounts() const { return nSelf_; }

        //- One row per set of the time series dir/contacts.dat (model.md
        //  12.5): time, set, fibres, mean and variance of the contacts per
        //  fibre, variance/mean, and the flow step's contacts, sliding and
        //  smallest gap (nan: none); the master writes
        void writeSeries
        (
            const fileName& dir,
            const word& timeName,
            const PtrList<fiberSet>& sets
        );

        //- The state (docs/model.md 12.6): the friction history of the
        //  local fibres, per fibre, into dir/io.name() (fiberContactsIO.C)
        void writeHistory
        (
            const PtrList<fiberSet>& sets,
            const IOobject& io,
            const fileName& dir,
            const IOstream::streamFormat fmt,
            const IOstream::compressionType cmp
        ) const;

        //- At a restart: the friction history from the records of the
        //  local fibres in file (both copies of a pair checked to agree);
        //  FatalError naming the file where it is damaged
        void readHistory
        (
            const PtrList<fiberSet>& sets,
            const IOobject& io,
            const fileName& file
        );

        //- Every set's segments in flat arrays (set by set, fibre-major):
        //  offset of each set (nSets + 1), centre, axis, velocity, angular
        //  velocity, l, d, mass, the fibre's global key (set index * 2^40 +
        //  fibre id) and the segment's index (also the wall contacts')
        static void gatherSegments
        (
            const PtrList<fiberSet>& sets,
            std::vector<label>& offset,
            std::vector<foamfiber::Vec3>& r,
            std::vector<foamfiber::Vec3>& z,
            std::vector<foamfiber::Vec3>& v,
            std::vector<foamfiber::Vec3>& w,
            std::vector<double>& l,
            std::vector<double>& d,
            std::vector<double>& m,
            std::vector<long>& fibre,
            std::vector<int>& index
        );

        //- Largest step of the explicit law for the lightest segment
        //  (over all processors)
        scalar stableDeltaT(const PtrList<fiberSet>& sets) const;

        //- Before the fibres migrate (collective; the sets' procs() give
        //  each fibre's new owner): the friction history of every pair
        //  with a leaving fibre is sent to its new owner, so that a
        //  contact keeps its spring across processors (docs/model.md 12.9)
        void migrateHistory(const PtrList<fiberSet>& sets);

        //- Referred segments of the last search (parallel)
        label nReferred() const { return label(r_.size()) - nLocal_; }


private:

        //- Gather the segments of all sets (with velocities if motion)
        void gather(const PtrList<fiberSet>& sets);

        //- In parallel (collective): append the referred segments, copies
        //  of the segments of other processors whose capsule, grown by
        //  the range, overlaps the box of this processor's capsules
        void refer(scalar range);

        //- Search (range of the law, or 0 for count); contacts of two
        //  referred segments are dropped (their owners compute them)
        void search(scalar range);

        //- The contact outputs of output.fields need contacts: FatalIOError
        //  naming output.fields otherwise (fiberContactsIO.C)
        static void checkOutputs
        (
            const dictionary& cloudDict,
            const dictionary* contactsDict
        );
};


} // End namespace Foam

#endif

// ************************************************************************* //
