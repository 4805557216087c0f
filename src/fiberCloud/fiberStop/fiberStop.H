/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Namespace
    Foam::fiberStop

Description
    The clean stop of a run on SIGINT or SIGTERM (fiberIcoFoam): the
    handler only sets a flag; the run stops at the next point where that is
    safe, prints one line
        <application>: stopped by SIGTERM at time <t>[ <where>]; last
        complete time <T>
    and exits with 128 + the signal number (130, 143). A second signal while
    stopping ends the process at once (the default action).

    Where the run looks at the flag:
      - at every time-step boundary (agreed(): in a parallel run a reduce of
        the flag, so that every processor stops at the same step; the write
        in progress is finished first);
      - inside the long loops of the cloud, so that a step that would take
        minutes (a million fibres placed or injected, stepped, located)
        stops within a fraction of a second: pollLocal() in the loops that
        only this processor runs (serial runs only: a processor of a
        parallel run cannot leave them alone), pollCollective() in the loops
        that every processor runs alike (the placement chunks, the draws of
        the injected fibres, the sub-steps). A stop there abandons the step:
        nothing of it is written (the cloud writes only at write times,
        after the step), the last complete time is the restart point.
    Without installHandlers() (checkFiberCloud, the function object in
    another solver) the flag is never set and every poll is a no-op.

SourceFiles
    fiberStop.C

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_fiberStop_H
#define foamfiber_fiberStop_H

#include "word.H"

#include <csignal>
#include <string>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class Time;

namespace fiberStop
{

//- The stop signal received by this process (0: none); set by the handler
//  only
extern volatile std::sig_atomic_t signalReceived;

//- Replace OpenFOAM's SIGINT handler (which re-raises the signal, killing
//  the run mid-write) and the default SIGTERM action by the flag; the
//  application's name starts the stop line
void installHandlers(const word& application);

//- The signal some processor received (0: none); collective in parallel (a
//  reduce of the flag): call it at the same point on every processor
int agreed();

//- The last time written completely (the start time until the first
//  write), named by the stop line
void setLastComplete(const word& timeName);

//- The stop line and the exit with 128 + sig (every processor calls it
//  together in a parallel run). `where` (may be empty) says where in the
//  step the run stopped
[[noreturn]] void stop
(
    const int sig,
    const Time& runTime,
    const std::string& where
);

//- A stop at the end of a function object's step (another solver's time
//  loop, which only the function object sees): the stop line (once, even
//  when several function objects ask), then the end time set to this
//  time, so that the solver ends its loop after this step, and
//  the exit status 128 + sig when it leaves (every processor calls it
//  together in a parallel run). The caller has written the step
void stopAtEnd(const int sig, const Time& runTime);

//- In a loop that only this processor runs: stop (serial runs only) when
//  the flag is set. where() builds the text naming the place (called only
//  then)
template<class Where>
inline void pollLocal(const Time& runTime, const Where& where);

//- In a loop that every processor runs alike (the same iterations): stop
//  when some processor received a signal (a reduce, so call it every few
//  thousand iterations, not per item)
template<class Where>
inline void pollCollective(const Time& runTime, const Where& where);

//- Whether this process runs in parallel (Pstream::parRun, out of line)
bool parallel();

} // End namespace fiberStop
} // End namespace Foam


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

template<class Where>
inline void Foam::fiberStop::pollLocal(const Time& runTime, const Where& where)
{
    if (signalReceived && !parallel())
    {
        stop(signalReceived, runTime, where());
    }
}


template<class Where>
inline void Foam::fiberStop::pollCollective
(
    const Time& runTime,
    const Where& where
)
{
    const int sig = agreed();
    if (sig)
    {
        stop(sig, runTime, where());
    }
}


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
