/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchInteraction

Description
    The patch interaction of a fibre cloud (docs/model.md section 11): one
    fiberPatchModel per boundary patch, from the cloud's optional
    `patchInteraction` dictionary (keys: patch names or regular
    expressions, matched as OpenFOAM matches boundaryField entries: an
    exact name first, else the last matching expression), every other wall
    patch by `wallInteraction`, every other patch by escape; and the
    counts, per fibre set and patch, of what happened there (escaped,
    removed, stuck, rebound).

    The counts are local to each processor (the owner of a fibre counts
    its interactions) and summed where they are reported: in the log, in
    the state dictionary (per set, `patches { <patch> { escaped n; ... } }`,
    written only with `patchInteraction` selected, so that the state files
    of cases without it are unchanged), and in
    postProcessing/<cloud>/patchInteraction/<startTime>/patchInteraction.dat
    (cumulative counts at every flow step, one line per set and patch).
    Their sum over the patches equals the set's nEscaped and nRemoved, and
    its stuck count equals the number of stuck fibres.

SourceFiles
    fiberPatchInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchInteraction_H
#define fiberPatchInteraction_H

#include "fiberPatchModel.H"
#include "fiberCloudSettings.H"
#include "polyBoundaryMesh.H"
#include "PtrList.H"
#include "FixedList.H"
#include "OFstream.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                    Class fiberPatchInteraction Declaration
\*---------------------------------------------------------------------------*/

class fiberPatchInteraction
{
public:

    //- Counts of one patch, by fiberPatchModel::outcome
    typedef FixedList<label, fiberPatchModel::nOutcomes> counts;


private:

    // Private Data

        const polyBoundaryMesh& patches_;

        //- Number of patches that are not processor patches (the same on
        //  every processor: the slots of models_ and counts_)
        const label nPatch_;

        //- Whether the dictionary has patchInteraction
        bool selected_;

        //- Model per patch that is not a processor patch; the escape model
        //  for a centre lost without a face (index nPatch_)
        PtrList<fiberPatchModel> models_;

        //- Local counts [set][patch] (patch nPatch_: no face known)
        List<List<counts>> counts_;

        //- The time series (master, opened at the first write)
        autoPtr<OFstream> file_;


    // Private Member Functions

        //- Local counts [set][patch] summed over the processors, in one
        //  exchange (collective)
        static List<List<counts>> summed(const List<List<counts>>& local);


public:

    // Constructors

        //- Construct for the boundary of a mesh from the cloud dictionary
        //  (FatalIOError for an entry matching no patch, or a processor
        //  patch), for nSets fibre sets
        fiberPatchInteraction
        (
            const polyBoundaryMesh& patches,
            const dictionary& cloudDict,
            const fiberCloudSettings::wallInteraction wallDefault,
            const label nSets
        );


    // Static Functions

        //- Check the patchInteraction dictionary of a cloud dictionary
        //  without a mesh (entries are dictionaries with a valid type)
        static void check(const dictionary& cloudDict);


    // Member Functions

        //- Whether patchInteraction is selected
        bool selected() const { return selected_; }

        //- The slot of patch patchi: itself, or nPatch_ for -1 (a centre
        //  lost without a face; a processor patch is never an exit)
        label slot(const label patchi) const
        {
            return patchi < 0 || patchi >= nPatch_ ? nPatch_ : patchi;
        }

        //- The model of patch patchi (-1: a centre lost without a face)
        const fiberPatchModel& model(const label patchi) const
        {
            return models_[slot(patchi)];
        }

        //- Count an outcome of set seti at patch patchi
        void count
        (
            const label seti,
            const label patchi,
            const fiberPatchModel::outcome o
        )
        {
            counts_[seti][slot(patchi)][static_cast<label>(o)]++;
        }

        //- The counts of every set summed over the processors [set][patch]
        //  (collective: one exchange)
        List<List<counts>> globalCounts() const;

        //- The counts of set seti summed over the processors [patch]
        //  (collective)
        List<counts> globalCounts(const label seti) const;

        //- Name of count slot patchi (a patch name, or "none")
        word slotName(const label patchi) const;

        //- The patches with a non-zero count in the global counts c of a
        //  set [patch], as one line "patch outcome n, ...; patch ..." (empty
        //  if none)
        string summary(const List<counts>& c) const;

        //- Add set seti's counts to its state dictionary sd (collective;
        //  only with patchInteraction selected)
        void writeState(const label seti, dictionary& sd) const;

        //- Read set seti's counts from its state dictionary (into the
        //  master's counts; zero elsewhere). A state without them (written
        //  without patchInteraction) gives zero counts and a warning when
        //  the set had removed or escaped fibres.
        void readState
        (
            const label seti,
            const dictionary& sd,
            const word& setName
        );

        //- Append the global counts of every set, all [set][patch], at time
        //  timeName to the time series (the master writes)
        void writeSeries
        (
            const fileName& dir,
            const word& timeName,
            const wordList& setNames,
            const List<List<counts>>& all
        );

        //- The models, one line per patch (the log at start)
        void report(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
