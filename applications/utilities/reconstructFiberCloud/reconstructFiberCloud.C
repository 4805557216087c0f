/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    reconstructFiberCloud

Group
    grpParallelUtilities

Description
    Reconstructs the fibre cloud of a decomposed case exactly as a serial
    run writes it (docs/parallel.md section 4): for every selected time,
    the segments of every processorP/<time>/lagrangian/<cloud>/ in the
    serial order (set, fibre id, segment), with 17 significant digits and
    the cells of the undecomposed mesh, and the state dictionary last.
    Run it after reconstructPar (which reconstructs the flow, and the cloud
    at the case's writePrecision only, in processor order); `foamfiber run
    --np N` does. A time without a fibre state on processor 0 is skipped;
    a time whose state is incomplete on some processor is an error.

Usage
    \b reconstructFiberCloud [-cloud fiberCloud] [time selection options]

SourceFiles
    reconstructFiberCloud.C

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "timeSelector.H"
#include "OSspecific.H"
#include "fiberCloud.H"

using namespace Foam;

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Reconstruct the fibre cloud of a decomposed case exactly as a serial"
        " run writes it (after reconstructPar)"
    );
    argList::noParallel();
    timeSelector::addOptions(true, true);
    argList::addOption("cloud", "name", "The cloud (default fiberCloud)");

    #include "setRootCase.H"
    #include "createTime.H"

    const word cloudName = args.getOrDefault<word>("cloud", "fiberCloud");
    #include "createProcessorTimes.H"

    const instantList times =
        timeSelector::select(databases[0].times(), args);
    label nDone = 0;
    for (const instant& t : times)
    {
        const word timeName = t.name();
        const fileName stateFile =
            databases[0].path()/timeName/"uniform"/(cloudName + "State");
        if (!isFile(stateFile, false))
        {
            continue;
        }
        fiberCloud::reconstructState(runTime, databases, cloudName, timeName);
        Info<< "Time " << timeName << ": reconstructed " << cloudName << endl;
        ++nDone;
    }
    Info<< "reconstructFiberCloud: " << nDone << " times of " << cloudName
        << " from " << nProcs << " processors" << nl << "End" << nl << endl;
    return 0;
}


// ************************************************************************* //
