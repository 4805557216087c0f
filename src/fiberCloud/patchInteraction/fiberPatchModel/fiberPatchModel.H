/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModel

Description
    What happens to a fibre when one of its segment centres leaves the
    domain through a boundary patch (docs/model.md section 11): the base of
    the patch interaction models, selected per patch by name or regular
    expression in the cloud dictionary (as OpenFOAM's localInteraction):

    \verbatim
    patchInteraction
    {
        "outlet.*"  { type escape; }                // removed, counted escaped
        bottom      { type stick; }                 // kept at rest, not moved again
        walls       { type rebound; e 0.5; mu 0.3; }
        drain       { type remove; }                // removed, counted removed
    }
    \endverbatim

    A patch not named keeps the old rule: a wall patch does what
    `wallInteraction` says (rebound with e = 1, mu = 0 | stick | remove),
    any other patch lets the fibre escape.

    A model either keeps the fibre (rebound, stick: the cloud first puts
    every segment back where it was before the step, then the model sets
    its velocities) or removes it (escape, remove). Each model is a class
    registered in its own .C file (escape and remove, which differ only in
    the counter, are one class under two names); its static check(dict)
    holds every rule of its dictionary (run without a mesh by
    checkFiberCloud).

SourceFiles
    fiberPatchModel.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModel_H
#define fiberPatchModel_H

#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "memberFunctionSelectionTables.H"
#include "autoPtr.H"
#include "Enum.H"
#include "vector.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class fiberSet;

/*---------------------------------------------------------------------------*\
                       Class fiberPatchModel Declaration
\*---------------------------------------------------------------------------*/

class fiberPatchModel
{
public:

    //- What the interaction did (the counters of docs/model.md 11)
    enum class outcome
    {
        escaped = 0,    //!< removed, counted as escaped (nEscaped)
        removed = 1,    //!< removed, counted as removed (nRemoved)
        stuck = 2,      //!< kept at rest, status STUCK
        rebound = 3     //!< kept, velocity changed
    };

    //- Number of outcomes
    static const label nOutcomes = 4;

    //- Names of the outcomes (the counters' names in the log and state)
    static const Enum<outcome> outcomeNames;


protected:

    // Protected Data

        //- The model's dictionary (patchInteraction.<patch>)
        const dictionary dict_;


    // Protected Member Functions

        //- The rebound of docs/model.md 11.1 of fibre f of s from a wall of
        //  outward unit normal nf, with restitution e and friction mu: the
        //  centre-of-mass velocity's normal part v_n = v_c . n reversed
        //  times e, the tangential one reduced by at most mu (1 + e) v_n;
        //  a fibre with a fixed start end is stopped; one moving away
        //  already unchanged (rebound, and contact's safety rule: e = mu = 0)
        static outcome reflect
        (
            fiberSet& s,
            label f,
            const vector& nf,
            scalar e,
            scalar mu
        );


public:

    //- Runtime type information
    TypeName("fiberPatchModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            fiberPatchModel,
            dictionary,
            (const dictionary& dict),
            (dict)
        );

        //- The static check(dict) of every type, by type name
        declareMemberFunctionSelectionTable
        (
            void,
            fiberPatchModel,
            check,
            dictionary,
            (const dictionary& dict),
            (dict)
        );


    // Constructors

        //- Construct from the model's dictionary
        explicit fiberPatchModel(const dictionary& dict);

        //- No copy construct
        fiberPatchModel(const fiberPatchModel&) = delete;


    // Static Functions

        //- Check a model dictionary without a mesh: dict.type (FatalIOError
        //  listing the valid types), then that type's check(dict)
        static void check(const dictionary& dict);


    // Selectors

        //- Select by dict.type (FatalIOError listing the valid types)
        static autoPtr<fiberPatchModel> New(const dictionary& dict);

        //- The model of a keyword-only rule (the defaults: "rebound",
        //  "stick", "remove", "escape" with their default coefficients)
        static autoPtr<fiberPatchModel> New(const word& type);


    //- Destructor
    virtual ~fiberPatchModel() = default;


    // Member Functions

        //- Whether the fibre stays in the domain (then the cloud puts it
        //  back where it was before the step before interact is called)
        virtual bool keepsFibre() const = 0;

        //- The interaction of fibre f of set s with a patch face of outward
        //  unit normal n (the face through which a segment centre left):
        //  sets the velocities (and status) of a kept fibre; returns what
        //  happened. A removing model only returns (the cloud removes).
        virtual outcome interact
        (
            fiberSet& s,
            const label f,
            const vector& n
        ) const = 0;

        //- One line describing the model and its coefficients (the log)
        virtual string description() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
