/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberCloudSettings

Description
    Everything of constant/fiberCloudProperties that needs no mesh: the
    top-level keywords, the flow dictionary (carrierFlow::check), the fibre
    time step and its sub-step cap, the wall interaction, the output
    switches, and the fibre sets themselves (built from the dictionary: the
    placement is checked against the mesh by the cloud only). The cloud's
    constructor reads through this class, and so does the checkFiberCloud
    utility without a mesh: one copy of every rule.

    Reading the file (readDictionary) makes a duplicate keyword anywhere in
    it a FatalIOError with its line (entry::inputMode::ERROR while the
    file is read), so that a second fibre set of the same name is refused
    instead of replacing the first.

    Fibre time step (entry timeStep): the fibre step dt for a flow step
    Delta t is
        flow:          dt = Delta t
        fixed:         dt = min(deltaT, Delta t)
        responseTime:  dt = min(factor min_s tau_s, Delta t),
                       tau_s = min over the segments of m/lambda_max(A^v)
                       (fiberSet::minResponseTime)
        contact:       dt = min(factor T_c/10, Delta t), T_c/10 the step
                       limit of the explicit contact law for the lightest
                       segment (contactStableDeltaT, docs/model.md 12.4;
                       needs contacts { type frictional; ... }), factor in
                       (0, 1], default 1
    taken as Delta t/n with n = ceil(Delta t/dt) sub-steps per flow step;
    more than maxSubSteps sub-steps is a FatalIOError (at start, and at any
    flow step whose Delta t would need them) giving n and the fix. At start,
    once per set, a warning when dt exceeds the set's smallest
    translational response time, or, with elasticJoints { moments
    explicit; }, the explicit stability limit of its joints
    (fiberSet::explicitStableDeltaT).

Usage
    \verbatim
    output
    {
        vtk         true;       // optional, default true
        log         true;       // optional, default true
        fields      (fluidForce fluidTorque);   // optional, default ():
                                // per-segment step outputs, written in the
                                // state and VTK (not read at a restart);
                                // what is not selected is neither computed
                                // nor allocated
    }
    timeStep
    {
        type        fixed;      // flow (default) | fixed | responseTime
                                // | contact
        deltaT      1e-4;       // fixed: the fibre time step [s]
        factor      0.5;        // responseTime: dt = factor * min tau;
                                // contact: dt = factor * T_c/10 (default 1)
        maxSubSteps 10000;      // optional, default 10000
    }
    \endverbatim

SourceFiles
    fiberCloudSettings.C

\*---------------------------------------------------------------------------*/

#ifndef fiberCloudSettings_H
#define fiberCloudSettings_H

#include "IOdictionary.H"
#include "Enum.H"
#include "autoPtr.H"
#include "PtrList.H"
#include "fiberSet.H"
#include "contactLaw.hpp"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class Time;

/*---------------------------------------------------------------------------*\
                     Class fiberCloudSettings Declaration
\*---------------------------------------------------------------------------*/

class fiberCloudSettings
{
public:

    //- What happens when a segment centre reaches a wall patch
    enum class wallInteraction
    {
        rebound,    //!< fibre kept where it was, normal velocity reflected
        stick,      //!< fibre kept where it was, at rest, not moved again
        remove      //!< fibre removed and counted
    };

    //- How the fibre time step is chosen
    enum class timeStepType
    {
        flow,           //!< one fibre step per flow step
        fixed,          //!< a given fibre time step
        responseTime,   //!< factor * smallest translational response time
        contact         //!< factor * the contact law's step limit (12.4)
    };

    //- Names of wallInteraction (entry wallInteraction)
    static const Enum<wallInteraction> wallInteractionNames;

    //- Names of timeStepType (entry timeStep.type)
    static const Enum<timeStepType> timeStepTypeNames;

    //- Default of timeStep.maxSubSteps
    static const label defaultMaxSubSteps = 10000;


private:

    // Private Data

        //- The cloud dictionary
        const dictionary& dict_;

        //- Whether the cloud moves fibres at all
        bool active_;

        //- Fluid density [kg/m3], gravity [m/s2]
        scalar rhoFluid_;
        vector g_;

        //- Fibre time step control
        timeStepType timeStepType_;
        scalar fixedDeltaT_;
        scalar responseFactor_;
        label maxSubSteps_;

        //- timeStep type contact: the factor and the contact law
        scalar contactFactor_;
        foamfiber::ContactParameters contactLaw_;

        //- Wall interaction
        wallInteraction wallInteraction_;

        //- Output switches
        bool writeVTK_;
        bool writeLog_;

        //- The optional per-segment outputs selected (output.fields; the
        //  fields of fiberSet::outputFieldNames)
        wordList outputFields_;


    // Private Member Functions

        //- The timeStep dictionary (or the cloud's, when absent)
        const dictionary& timeStepDict() const;


public:

    // Constructors

        //- Read (and check) the cloud dictionary; the flow dictionary is
        //  checked by carrierFlow::check. Keeps a reference to dict.
        explicit fiberCloudSettings(const dictionary& dict);

        //- No copy construct
        fiberCloudSettings(const fiberCloudSettings&) = delete;


    // Static Functions

        //- Read constant/<cloudName>Properties (duplicate keywords are a
        //  FatalIOError with their line); empty when the file is absent
        static autoPtr<IOdictionary> readDictionary
        (
            const word& cloudName,
            const objectRegistry& obr
        );

        //- The dictionary of fibre set setName: fiberDefaults merged with
        //  fiberSets.<setName> (named as the set's own dictionary)
        static dictionary setDictionary
        (
            const dictionary& cloudDict,
            const word& setName
        );


    // Member Functions

        bool active() const { return active_; }
        scalar rhoFluid() const { return rhoFluid_; }
        const vector& g() const { return g_; }
        wallInteraction wall() const { return wallInteraction_; }
        timeStepType timeStep() const { return timeStepType_; }
        label maxSubSteps() const { return maxSubSteps_; }
        bool writeVTK() const { return writeVTK_; }
        bool writeLog() const { return writeLog_; }
        const wordList& outputFields() const { return outputFields_; }

        //- Construct the fibre sets of fiberSets into `sets` (their fibres
        //  from shape and placement unless `restart`; a parallel start
        //  keeps the fibres `keep` selects, fiberSet::startFilter)
        void createSets
        (
            const Time& runTime,
            const scalar nu,
            const bool restart,
            PtrList<fiberSet>& sets,
            const fiberSet::startFilter& keep = fiberSet::startFilter()
        ) const;

        //- Fibre time step for a flow step of flowDt (before the rounding
        //  to a whole number of sub-steps)
        scalar fiberDeltaT
        (
            const scalar flowDt,
            const PtrList<fiberSet>& sets
        ) const;

        //- Sub-steps n = ceil(flowDt/dt) per flow step; FatalIOError when
        //  n > maxSubSteps, giving n and the fix
        label nSubSteps
        (
            const scalar flowDt,
            const PtrList<fiberSet>& sets
        ) const;

        //- Checks at start for a flow step of flowDt: the sub-step cap,
        //  then, once per set, the warnings on dt (response time, explicit
        //  elastic limit)
        void checkStart
        (
            const scalar flowDt,
            const PtrList<fiberSet>& sets
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
