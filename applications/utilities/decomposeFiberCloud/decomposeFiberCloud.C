/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    decomposeFiberCloud

Group
    grpParallelUtilities

Description
    Decomposes the fibre cloud of a case exactly (docs/parallel.md section
    4): for every selected time with a fibre state, the segments of
    <time>/lagrangian/<cloud>/ split into every processorP/<time>/lagrangian/
    <cloud>/ by the cell of each segment (cellProcAddressing), in the serial
    order, with 17 significant digits and the processors' cells, and the
    state dictionary last. Run it after decomposePar (which decomposes the
    flow, and the cloud at the case's writePrecision only); `foamfiber run
    --np N` does. The times are decomposePar's: the start time of the
    controlDict unless -time, -latestTime etc. select others; a selected
    time without a fibre state in the case is skipped.

Usage
    \b decomposeFiberCloud [-cloud fiberCloud] [time selection options]

SourceFiles
    decomposeFiberCloud.C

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
        "Decompose the fibre cloud of a case exactly (after decomposePar)"
    );
    argList::noParallel();
    timeSelector::addOptions(true, true);
    argList::addOption("cloud", "name", "The cloud (default fiberCloud)");

    #include "setRootCase.H"
    #include "createTime.H"

    const word cloudName = args.getOrDefault<word>("cloud", "fiberCloud");
    #include "createProcessorTimes.H"

    // As decomposePar: the start time, unless times are selected
    const instantList times = timeSelector::selectIfPresent(runTime, args);
    label nDone = 0;
    for (const instant& t : times)
    {
        const word timeName = t.name();
        const fileName stateFile =
            runTime.path()/timeName/"uniform"/(cloudName + "State");
        if (!isFile(stateFile, false))
        {
            continue;
        }
        if (!isDir(databases[0].path()/timeName))
        {
            FatalErrorInFunction
                << "Time " << timeName << " has a fibre state but no folder "
                << databases[0].path()/timeName << ": run decomposePar"
                << " for it first" << exit(FatalError);
        }
        fiberCloud::decomposeState(runTime, databases, cloudName, timeName);
        Info<< "Time " << timeName << ": decomposed " << cloudName << endl;
        ++nDone;
    }
    Info<< "decomposeFiberCloud: " << nDone << " times of " << cloudName
        << " into " << nProcs << " processors" << nl << "End" << nl << endl;
    return 0;
}


// ************************************************************************* //
