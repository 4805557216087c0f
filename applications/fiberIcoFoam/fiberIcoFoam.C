/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2016 OpenFOAM Foundation
    Copyright (C) 2019 OpenCFD Ltd.
    Copyright (C) 2026 foamfiber developers (fibre cloud coupling)
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Application
    fiberIcoFoam

Group
    grpIncompressibleSolvers

Description
    Transient solver for incompressible, laminar flow of Newtonian fluids
    (icoFoam v1912) carrying a cloud of flexible fibres (one-way, or two-way
    with coupling { type twoWay; }: the fibres' force of their last step in
    the U equation, docs/model.md section 13;
    Andric 2012, chapter 3). The fibre cloud is constructed from
    constant/fiberCloudProperties and evolved once per flow time step, after
    the PISO loop, with the flow at the new time level. With a frozen flow
    (U read from the start time and not solved, as in
    icoUncoupledKinematicParcelFoam) or an analytic linear flow, the flow
    equations are not solved at all.

    At a write time the flow fields are written first, then the fibre
    cloud (its state dictionary last, which marks the time complete).

    SIGINT and SIGTERM stop the run cleanly (fiberStop.H): the handler only
    sets a flag; the time loop finishes the step and any write in progress,
    prints "fiberIcoFoam: stopped by SIGINT at time <t>; last complete time
    <T>" and exits with 128 + the signal number (130, 143). In a parallel
    run the processors agree on the stop at each step boundary (a reduce of
    the flag), so all stop after the same step. Inside the long loops of the
    cloud (placement, injection, stepping, locating) the flag is polled too:
    a stop there abandons the step ("... at time <t> in the fibre injection
    of set <s> (fibre k of n) ..."), writing nothing of it. A second signal
    while stopping ends the process at once (the default action). <T> is
    the last time written completely in this run, or the start time: the
    run restarts from it (docs/model.md, "Case life cycle").

    \heading Solver details
    The solver uses the PISO algorithm to solve the continuity equation:

        \f[
            \div \vec{U} = 0
        \f]

    and momentum equation:

        \f[
            \ddt{\vec{U}}
          + \div \left( \vec{U} \vec{U} \right)
          - \div \left(\nu \grad \vec{U} \right)
          = - \grad p
        \f]

    Where:
    \vartable
        \vec{U} | Velocity
        p       | Pressure
    \endvartable

    \heading Required fields
    \plaintable
        U       | Velocity [m/s]
        p       | Kinematic pressure, p/rho [m2/s2]
    \endplaintable

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pisoControl.H"
#include "fiberCloud.H"
#include "fiberStop.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Transient solver for incompressible, laminar flow"
        " of Newtonian fluids, carrying flexible fibres."
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"

    // After argList, which installs OpenFOAM's handlers (fiberStop.H)
    fiberStop::installHandlers("fiberIcoFoam");

    #include "createTime.H"
    #include "createMesh.H"

    pisoControl piso(mesh);

    #include "createFields.H"

    // The last time written completely (the start: the restart point),
    // named by a stop during the construction of the cloud too
    fiberStop::setLastComplete(runTime.timeName());

    #include "createFiberCloud.H"
    #include "initContinuityErrs.H"

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    Info<< "\nStarting time loop\n" << endl;

    // The stop signal, agreed by every processor at each step boundary (a
    // reduce of the flag: all stop at the same step)
    int stopSignal = 0;

    while (!(stopSignal = fiberStop::agreed()) && runTime.loop())
    {
        Info<< "Time = " << runTime.timeName() << nl << endl;

        // The flow, unless it is frozen or imposed analytically
        if (fibers.solveFlow())
        {
            #include "icoFoamStep.H"
        }

        // Fibres: moved through the new flow field (two-way coupled: their
        // force enters the next U equation, icoFoamStep.H)
        fibers.evolve();

        // The flow fields, then the cloud (its state dictionary last)
        runTime.write();
        fibers.write();
        if (runTime.writeTime())
        {
            fiberStop::setLastComplete(runTime.timeName());
        }

        runTime.printExecutionTime(Info);
    }

    if (stopSignal)
    {
        // The line naming the last complete time, exit 128 + signal
        fiberStop::stop(stopSignal, runTime, std::string());
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
