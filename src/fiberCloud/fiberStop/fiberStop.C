/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberStop.H"
#include "Time.H"
#include "Pstream.H"
#include "error.H"

#include <csignal>
#include <cstdlib>
#include <iostream>

// * * * * * * * * * * * * * * * * Global Data * * * * * * * * * * * * * * * //

volatile std::sig_atomic_t Foam::fiberStop::signalReceived = 0;


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- The application named by the stop line
Foam::word application_("foamfiber");

//- The last complete time
Foam::word lastComplete_;

//- The exit status of a stop (128 + signal)
int exitCode_ = 0;

//- After MPI_Finalize (UPstream::exit(0)): leave with the stop's status
void exitWithStopCode()
{
    std::_Exit(exitCode_);
}

extern "C" void requestStop(int sig)
{
    if (Foam::fiberStop::signalReceived)
    {
        // A second signal: the default action, at once
        std::signal(sig, SIG_DFL);
        std::raise(sig);
        return;
    }
    Foam::fiberStop::signalReceived = sig;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

void Foam::fiberStop::installHandlers(const word& application)
{
    application_ = application;
    struct sigaction sa;
    sa.sa_handler = requestStop;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (const int sig : {SIGINT, SIGTERM})
    {
        if (sigaction(sig, &sa, nullptr) != 0)
        {
            FatalErrorInFunction
                << "Cannot install the handler of signal " << sig
                << exit(FatalError);
        }
    }
}


bool Foam::fiberStop::parallel()
{
    return Pstream::parRun();
}


int Foam::fiberStop::agreed()
{
    int sig = signalReceived;
    if (Pstream::parRun())
    {
        reduce(sig, maxOp<int>());
    }
    return sig;
}


void Foam::fiberStop::setLastComplete(const word& timeName)
{
    lastComplete_ = timeName;
}


void Foam::fiberStop::stopAtEnd(const int sig, const Time& runTime)
{
    static bool stopping = false;
    if (stopping)
    {
        return;
    }
    stopping = true;
    Info<< nl << application_.c_str() << ": stopped by "
        << (sig == SIGINT ? "SIGINT" : "SIGTERM") << " at time "
        << runTime.timeName() << "; last complete time "
        << (lastComplete_.empty() ? runTime.timeName() : lastComplete_)
        << " (the solver ends after this time step)" << endl;
    std::cout.flush();
    std::cerr.flush();
    exitCode_ = 128 + sig;
    // Registered last, run first when the solver leaves (after its own
    // MPI_Finalize in a parallel run): std::_Exit with the stop's status
    std::atexit(exitWithStopCode);
    // The end time set to this time: Time::run() sees the loop over after
    // the function objects of this step (stopAt(saWriteNow) would run and
    // write one more step)
    const_cast<Time&>(runTime).setEndTime(runTime.value());
}


void Foam::fiberStop::stop
(
    const int sig,
    const Time& runTime,
    const std::string& where
)
{
    Info<< nl << application_.c_str() << ": stopped by "
        << (sig == SIGINT ? "SIGINT" : "SIGTERM") << " at time "
        << runTime.timeName();
    if (!where.empty())
    {
        Info<< ' ' << where.c_str() << " (the step is abandoned: nothing of"
            << " it is written)";
    }
    Info<< "; last complete time "
        << (lastComplete_.empty() ? runTime.timeName() : lastComplete_)
        << endl;
    std::cout.flush();
    std::cerr.flush();
    exitCode_ = 128 + sig;
    if (Pstream::parRun())
    {
        // Every processor is here (the stop is agreed): end MPI as a normal
        // run does, so that mpirun forwards the whole output (an MPI_Abort
        // of one rank could kill the master before its stop line was
        // read), then leave with 128 + sig (the first handler std::exit
        // runs: registered last)
        std::atexit(exitWithStopCode);
        UPstream::exit(0);
    }
    // Not a return from main: Debian's ~argList ends with UPstream::exit(0),
    // which would hide the stop from the caller
    UPstream::exit(exitCode_);
    std::exit(exitCode_);   // not reached
}


// ************************************************************************* //
