/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloudFunctionObject.H"
#include "addToRunTimeSelectionTable.H"
#include "IOdictionary.H"
#include "volFields.H"
#include "simpleControl.H"
#include "fiberStop.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(fiberCloudFunctionObject, 0);

    addToRunTimeSelectionTable
    (
        functionObject,
        fiberCloudFunctionObject,
        dictionary
    );
}
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::dimensionedScalar
Foam::functionObjects::fiberCloudFunctionObject::readNu() const
{
    // The solver's transportProperties: icoFoam's IOdictionary, or the
    // singlePhaseTransportModel of pimpleFoam, pisoFoam, simpleFoam (an
    // IOdictionary too); read from constant/ if nothing registered it
    autoPtr<IOdictionary> own;
    const IOdictionary* tp =
        mesh_.foundObject<IOdictionary>("transportProperties")
      ? &mesh_.lookupObject<IOdictionary>("transportProperties")
      : nullptr;
    if (!tp)
    {
        own.reset
        (
            new IOdictionary
            (
                IOobject
                (
                    "transportProperties", time_.constant(), mesh_,
                    IOobject::MUST_READ, IOobject::NO_WRITE, false
                )
            )
        );
        tp = own.get();
    }
    const word model =
        tp->lookupOrDefault<word>("transportModel", "Newtonian");
    if (model != "Newtonian")
    {
        FatalIOErrorInFunction(*tp)
            << "Function object " << name() << " (fiberCloud): transportModel "
            << model << ": the fibre model needs a Newtonian fluid (one"
            << " kinematic viscosity nu); valid: Newtonian" << nl
            << exit(FatalIOError);
    }
    return dimensionedScalar("nu", dimViscosity, *tp);
}


Foam::string
Foam::functionObjects::fiberCloudFunctionObject::steadyCause
(
    const word& UName
) const
{
    if (mesh_.foundObject<simpleControl>(solutionControl::typeName))
    {
        return "a SIMPLE loop (simpleControl), ddtSchemes aside";
    }
    // The ddt scheme of U as fvm::ddt(U) selects it (ddt(U), else default),
    // through a bounded wrapper
    const word ddtName("ddt(" + UName + ")");
    const dictionary& ddtDict = mesh_.schemesDict().subDict("ddtSchemes");
    const word key = ddtDict.found(ddtName) ? ddtName : word("default");
    wordList names;
    if (ddtDict.found(key))
    {
        ITstream& is = ddtDict.lookup(key);
        forAll(is, i)
        {
            if (is[i].isWord())
            {
                names.append(is[i].wordToken());
            }
        }
    }
    const label k = names.size() > 1 && names[0] == "bounded" ? 1 : 0;
    // steadyState: no time derivative; the local time-step schemes: a
    // pseudo time that differs from cell to cell
    const wordList pseudo({"steadyState", "localEuler", "CoEuler", "SLTS"});
    if (names.size() > k && pseudo.found(names[k]))
    {
        return
            string(ddtName + " " + names[k])
          + (names[k] == "steadyState" ? "" : ": a local pseudo time step");
    }
    return string();
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::fiberCloudFunctionObject::fiberCloudFunctionObject
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    cloud_()
{
    // Every time step: the fibres advance by the step just solved, so an
    // execution every n-th step would skip n - 1 steps of their motion
    const word execControl =
        dict.lookupOrDefault<word>("executeControl", "timeStep");
    const label execInterval =
        dict.lookupOrDefault<label>("executeInterval", 1);
    if (execControl != "timeStep" || execInterval != 1)
    {
        FatalIOErrorInFunction(dict)
            << "Function object " << name << " (fiberCloud): executeControl "
            << execControl << ", executeInterval " << execInterval << ": the"
            << " fibres must move every time step (they advance by the step"
            << " just solved); remove these entries (timeStart/timeEnd may"
            << " delay the fibres)" << nl << exit(FatalIOError);
    }
    const word cloudName = dict.lookupOrDefault<word>("cloud", "fiberCloud");
    const word UName = dict.lookupOrDefault<word>("U", "U");
    if (!mesh_.foundObject<volVectorField>(UName))
    {
        FatalIOErrorInFunction(dict)
            << "Function object " << name << " (fiberCloud): the solver has"
            << " no velocity field " << UName << " (entry U)" << nl
            << exit(FatalIOError);
    }
    // A steady solver, by what it is: its SIMPLE loop (simpleFoam and the
    // other SIMPLE solvers register a simpleControl before the function
    // objects start, whatever their ddtSchemes), or a pseudo-time ddt
    // scheme of U (the scheme the solver's fvm::ddt(U) uses: ddt(U) or the
    // default). The fibres would be stepped by the pseudo time step (1 s)
    // through a flow that is not yet converged
    const string why = steadyCause(UName);
    if (!why.empty())
    {
        FatalIOErrorInFunction(dict)
            << "Function object " << name << " (fiberCloud): the solver is"
            << " steady (" << why.c_str() << "): the fibres would move by the"
            << " pseudo time step (deltaT " << time_.deltaTValue() << " s)"
            << " through a flow that is not yet converged" << nl
            << "    Converge the flow, then run the fibres through it with"
            << " fiberIcoFoam and flow { type interpolated; frozen true; }"
            << " (docs/function-object.md)" << nl << exit(FatalIOError);
    }

    // SIGINT/SIGTERM: the flag only (fiberStop.H), acted on in execute()
    // at the end of the step just solved, and in the cloud's long loops.
    // Without it the solver's default action killed the run wherever it
    // was, in a write too; the last complete time is the start until a
    // write
    const string app(getEnv("FOAM_EXECUTABLE"));
    fiberStop::installHandlers(app.empty() ? word("solver") : word(fileName(app).name()));
    fiberStop::setLastComplete(time_.timeName());

    Info<< "Function object " << name << ": constructing the fibre cloud "
        << cloudName << endl;
    try
    {
        cloud_.reset
        (
            new Foam::fiberCloud
            (
                cloudName, mesh_.lookupObject<volVectorField>(UName), readNu()
            )
        );
    }
    catch (const IOerror&)
    {
        throw;      // functionObjectList stops the run (exit 1)
    }
    catch (const error& err)
    {
        // functionObjectList would only warn about a FatalError and run the
        // solver on without fibres: every error of the cloud stops the run
        FatalIOErrorInFunction(dict)
            << "Function object " << name << " (fiberCloud): "
            << err.message().c_str() << nl << exit(FatalIOError);
    }

    // The solver solves the flow: a frozen flow (fiberIcoFoam's, which
    // then solves nothing) would sample the initial point values with the
    // solved cell values
    if (!cloud_->active())
    {
        return;     // no or an inactive dictionary: nothing to do
    }
    const dictionary& flowDict = cloud_->dict().subDict("flow");
    if (flowDict.lookupOrDefault<bool>("frozen", false))
    {
        FatalIOErrorInFunction(flowDict)
            << "Function object " << name << " (fiberCloud): flow { frozen"
            << " true; } in " << cloud_->dict().name() << ": the solver"
            << " solves the flow every step, so it cannot be frozen here" << nl
            << "    Run a frozen flow with fiberIcoFoam (which then solves"
            << " nothing), or use frozen false (the solved U) or a linear"
            << " flow" << nl << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::fiberCloudFunctionObject::execute()
{
    // The step just solved: time, deltaT and U of that step (Time::run()
    // executes before the next increment), and written into its folder
    // after the flow fields
    cloud_->evolve();
    // A stop agreed by every processor (a reduce, every step): the step
    // just solved is written completely (the flow fields with
    // Time::writeNow when it is no write time, then the fibres), then the
    // solver ends after this step (the other function objects still run
    // and write theirs) with the stop line and exit 128 + signal, as
    // fiberIcoFoam
    const int sig = fiberStop::agreed();
    if (sig && !time_.writeTime())
    {
        const_cast<Time&>(time_).writeNow();
    }
    cloud_->write();
    if (time_.writeTime())
    {
        fiberStop::setLastComplete(time_.timeName());
    }
    if (sig)
    {
        fiberStop::stopAtEnd(sig, time_);
    }
    return true;
}


bool Foam::functionObjects::fiberCloudFunctionObject::write()
{
    return true;
}


// ************************************************************************* //
