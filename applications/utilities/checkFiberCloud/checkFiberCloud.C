/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    checkFiberCloud

Group
    grpLagrangianUtilities

Description
    Checks a case's fibre cloud input with the cloud's own reading code (one
    copy of every rule, the one fiberIcoFoam runs): system/controlDict,
    constant/transportProperties (nu) and constant/fiberCloudProperties.

    Without a mesh (no constant/polyMesh) it runs every rule that needs no
    mesh (fiberCloudSettings: keywords, values, flow type and interpolation
    scheme names, the fibre sets and their shapes and shape files, the
    sub-step cap); with a mesh it also reads the mesh and U of the start time
    (as fiberIcoFoam's createFields) and constructs the real fiberCloud, so
    that a fibre placed outside the mesh is found. It writes nothing, except
    with -writeInitialState: the cloud's state as constructed at the start
    time, before any step, in
        <case>/postProcessing/fiberCloud/initialState/<startTime>/
    in the format of a written time folder (fiberCloud::writeStateTo).

    Output on stdout, one message per line:
    \verbatim
    checkFiberCloud: error: <message> (file "<file>", line <n>)
    checkFiberCloud: warning: <message> (file "<file>", line <n>)
    checkFiberCloud: ok: <F> fibres in <S> sets (mesh checked)
    checkFiberCloud: ok: <F> fibres in <S> sets (no mesh: placement not checked)
    \endverbatim
    (and, for a case without fibres, "ok: 0 fibres in 0 sets (no
    constant/fiberCloudProperties: flow only)" or "(inactive: flow only)").
    Exit status 0 when ok (warnings allowed), 1 on an error.

Usage
    \verbatim
    checkFiberCloud [-case DIR] [-writeInitialState]
    \endverbatim

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "fvMesh.H"
#include "volFields.H"
#include "IOdictionary.H"
#include "OSspecific.H"
#include "fiberCloud.H"
#include "fiberCloudSettings.H"
#include "dictionaryChecks.H"

#include <cstdlib>
#include <exception>
#include <string>

using namespace Foam;

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

const char* const prefix = "checkFiberCloud: ";

// The file and line an IOerror knows, as " (file "...", line n)"
std::string where(const IOerror& err)
{
    std::string file = err.ioFileName();
    if (file.empty() || file == "unknown")
    {
        return std::string();
    }
    // A dictionary's name is "<file>.<scope>": keep the file
    const std::string::size_type slash = file.rfind('/');
    const std::string::size_type dot =
        file.find('.', slash == std::string::npos ? 0 : slash + 1);
    std::string out = " (file \"" + file.substr(0, dot) + "\"";
    if (err.ioStartLineNumber() >= 0)
    {
        out += ", line " + std::to_string(err.ioStartLineNumber());
    }
    return out + ")";
}


int fail(const std::string& message)
{
    Info<< prefix << "error: " << fiberInput::flatten(message).c_str()
        << endl;
    return 1;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace
{

int checkCase(const argList& args, const bool writeInitial);

}


int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Check the fibre cloud input of a case with the cloud's own code"
        " (without a mesh: every rule that needs none)"
    );
    argList::noParallel();
    argList::noBanner();
    argList::noFunctionObjects();
    argList::addBoolOption
    (
        "writeInitialState",
        "Write the cloud's initial state to"
        " postProcessing/fiberCloud/initialState/<startTime> (needs the mesh)"
    );

    // Outside the try: its destructor ends the process (UPstream::exit)
    argList args(argc, argv);
    if (!args.checkRootCase())
    {
        return fail("case directory " + args.path() + " not found");
    }
    const bool writeInitial = args.found("writeInitialState");

    // Every FatalError and FatalIOError from here on is one line on stdout
    FatalError.throwExceptions();
    FatalIOError.throwExceptions();
    fiberInput::setWarningPrefix(std::string(prefix) + "warning: ");

    const int status = checkCase(args, writeInitial);

    // The exit status must survive ~argList, which ends the process with
    // status 0 (UPstream::exit): exit here, with the output flushed
    Info<< flush;
    std::exit(status);
}


namespace
{

int checkCase(const argList& args, const bool writeInitial)
{
    try
    {

        Time runTime(Time::controlDictName, args);

        const word cloudName("fiberCloud");
        const bool hasMesh =
            isFile(runTime.path()/runTime.constant()/"polyMesh"/"faces");
        if (writeInitial && !hasMesh)
        {
            return fail
            (
                "-writeInitialState needs the mesh (constant/polyMesh):"
                " run blockMesh first"
            );
        }

        if (!hasMesh)
        {
            // Every rule that needs no mesh
            IOdictionary transportProperties
            (
                IOobject
                (
                    "transportProperties",
                    runTime.constant(),
                    runTime,
                    IOobject::MUST_READ,
                    IOobject::NO_WRITE
                )
            );
            const dimensionedScalar nu
            (
                "nu", dimViscosity, transportProperties
            );

            autoPtr<IOdictionary> dictPtr =
                fiberCloudSettings::readDictionary(cloudName, runTime);
            if (!dictPtr.valid())
            {
                Info<< prefix << "ok: 0 fibres in 0 sets (no constant/"
                    << cloudName << "Properties: flow only)" << endl;
                return 0;
            }
            const fiberCloudSettings settings(dictPtr());
            if (!settings.active())
            {
                Info<< prefix << "ok: 0 fibres in 0 sets (inactive: flow"
                    << " only)" << endl;
                return 0;
            }
            PtrList<fiberSet> sets;
            settings.createSets(runTime, nu.value(), false, sets);
            settings.checkStart(runTime.deltaTValue(), sets);
            label nF = 0;
            for (const fiberSet& s : sets)
            {
                nF += s.nFibers();
            }
            Info<< prefix << "ok: " << nF << " fibres in " << sets.size()
                << " sets (no mesh: placement not checked)" << endl;
            return 0;
        }

        // With the mesh: the real cloud, as fiberIcoFoam constructs it
        fvMesh mesh
        (
            IOobject
            (
                fvMesh::defaultRegion,
                runTime.timeName(),
                runTime,
                IOobject::MUST_READ
            )
        );
        IOdictionary transportProperties
        (
            IOobject
            (
                "transportProperties",
                runTime.constant(),
                mesh,
                IOobject::MUST_READ,
                IOobject::NO_WRITE
            )
        );
        const dimensionedScalar nu("nu", dimViscosity, transportProperties);
        volVectorField U
        (
            IOobject
            (
                "U",
                runTime.timeName(),
                mesh,
                IOobject::MUST_READ,
                IOobject::NO_WRITE
            ),
            mesh
        );

        fiberCloud cloud(cloudName, U, nu);
        if (!cloud.active())
        {
            Info<< prefix << "ok: 0 fibres in 0 sets ("
                << (isFile(runTime.path()/runTime.constant()
                    /(cloudName + "Properties"))
                  ? "inactive" : "no constant/" + cloudName + "Properties")
                << ": flow only)" << endl;
            return 0;
        }

        if (writeInitial)
        {
            const fileName timeDir =
                runTime.path()/"postProcessing"/cloudName/"initialState"
               /runTime.timeName();
            // Only this folder: no file of an earlier check is left over
            if (isDir(timeDir) && !rmDir(timeDir))
            {
                return fail("cannot remove the old " + timeDir);
            }
            // The contacts of the placement (docs/model.md 12.5)
            cloud.countPlacementContacts(Info);
            cloud.writeStateTo(timeDir);
            cloud.writePlacementContacts(timeDir);
            Info<< "Wrote the initial state to " << timeDir << endl;
        }

        // The regime check at start (docs/model.md section 16): without a
        // flow only the response times and the flow step over them; the
        // Reynolds and Stokes numbers come with the flow (the solver's log)
        for (const fiberSet& s : cloud.sets())
        {
            const scalar tau = s.minResponseTime();
            if (tau > 0)
            {
                Info<< "Regime at start of set " << s.name()
                    << ": shortest segment response time " << tau
                    << " s, flow step/tau " << runTime.deltaTValue()/tau
                    << "; Re_s and the Stokes number need the flow (the"
                    << " solver logs them: 'regime of set')" << endl;
            }
        }

        Info<< prefix << "ok: " << cloud.nFibers() << " fibres in "
            << cloud.nSets() << " sets (mesh checked)" << endl;
        return 0;
    }
    catch (const IOerror& err)
    {
        return fail(std::string(err.message()) + where(err));
    }
    catch (const error& err)
    {
        return fail(err.message());
    }
    catch (const std::exception& err)
    {
        return fail(err.what());
    }
}

} // End anonymous namespace


// ************************************************************************* //
