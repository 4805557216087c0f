/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::functionObjects::fiberCloudFunctionObject

Group
    grpLagrangianFunctionObjects

Description
    The fibre cloud (constant/<cloud>Properties, the same dictionary and
    code as fiberIcoFoam) inside any incompressible solver that registers
    U: pimpleFoam, pisoFoam, icoFoam, ... (the pattern of OpenFOAM's
    icoUncoupledKinematicCloud). One-way coupled; nu from the solver's
    transportProperties (Newtonian only); with a turbulence model the fibres
    see the resolved (RANS: the mean) U, without turbulent dispersion.

    When: Time::run() executes the function objects at the start of the
    next time step, after the solver's runTime.write() of the step just
    solved (and once more after the last step). execute() then evolves the
    fibres over the step just solved (time t, deltaT and U of that step, as
    fiberIcoFoam's evolve() after its flow solution) and, if t was a write
    time, writes the cloud state into the folder of t (after the flow
    fields, its state dictionary last, as fiberIcoFoam does). So the state
    written at t is the state at t in every solver: icoFoam with this
    function object gives bitwise the fibres of fiberIcoFoam
    (tests/test_function_object.py). A restart reads the state of the start
    time as fiberIcoFoam does.

    Refused at start (exit 1, nothing written; functionObjectList would
    only warn about a FatalError and run on without fibres, so every error
    of the cloud is raised as a FatalIOError): flow { frozen true; } (the
    solver solves the flow; a frozen flow runs in fiberIcoFoam, which then
    solves nothing), a second cloud of the same name (the function object
    in fiberIcoFoam, which carries its own cloud), a non-Newtonian
    transportModel.

    Steady solvers are refused at start, detected by what they are: a
    SIMPLE loop (simpleFoam and the other SIMPLE solvers register a
    simpleControl, whatever their ddtSchemes), or a pseudo-time ddt scheme
    of U as fvm::ddt(U) selects it (ddt(U), else default; steadyState or a
    local time step: localEuler, CoEuler, SLTS). The fibres would advance by
    the pseudo time step through a flow that is not yet converged; run the
    fibres through the converged flow with fiberIcoFoam and flow { frozen
    true; } instead (docs/function-object.md).

Usage
    system/controlDict:
    \verbatim
    functions
    {
        fibres
        {
            type        fiberCloud;
            libs        ("libfiberCloud.so");
            cloud       fiberCloud;     // optional: constant/<cloud>Properties
            U           U;              // optional
        }
    }
    \endverbatim

SourceFiles
    fiberCloudFunctionObject.C

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_fiberCloudFunctionObject_H
#define functionObjects_fiberCloudFunctionObject_H

#include "fvMeshFunctionObject.H"
#include "fiberCloud.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{

/*---------------------------------------------------------------------------*\
                  Class fiberCloudFunctionObject Declaration
\*---------------------------------------------------------------------------*/

class fiberCloudFunctionObject
:
    public fvMeshFunctionObject
{
    // Private Data

        //- The cloud
        autoPtr<Foam::fiberCloud> cloud_;


    // Private Member Functions

        //- nu [m2/s] of the solver's transportProperties (Newtonian)
        dimensionedScalar readNu() const;

        //- Why the solver is steady (empty: it is not): a registered
        //  simpleControl (a SIMPLE loop, whatever ddtSchemes says), or a
        //  pseudo-time ddt scheme of U (steadyState, or a local time step:
        //  localEuler, CoEuler, SLTS), as fvm::ddt(U) selects it
        string steadyCause(const word& UName) const;


public:

    //- Runtime type information
    TypeName("fiberCloud");


    // Constructors

        fiberCloudFunctionObject
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );

        //- No copy construct
        fiberCloudFunctionObject(const fiberCloudFunctionObject&) = delete;

        //- No copy assignment
        void operator=(const fiberCloudFunctionObject&) = delete;


    //- Destructor
    virtual ~fiberCloudFunctionObject() = default;


    // Member Functions

        //- Evolve the fibres over the step just solved; write them at a
        //  write time
        virtual bool execute();

        //- Nothing (execute() writes, at the time the state is for)
        virtual bool write();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace functionObjects
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
