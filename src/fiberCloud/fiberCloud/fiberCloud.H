/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberCloud

Description
    The cloud of flexible fibres carried by an incompressible flow (Andric
    2012, chapter 3): the OpenFOAM layer around the fibre mathematics of
    fiberMath/ (which is free of OpenFOAM types).

    Construction reads constant/<cloudName>Properties when it exists; a case
    without that file runs the flow only. The solver calls evolve() once per
    flow time step.

    Status: this class is the hook that fiberIcoFoam constructs and evolves.
    Fibre sets, interpolation of U, Omega and the strain rate at segment
    centres, output and restart are the subject of the coupling work
    (docs/model.md describes the model they will use); until then a case that
    asks for fibres (a fiberSets entry) is stopped with a FatalIOError
    rather than silently run without them.

Usage
    constant/fiberCloudProperties:
    \verbatim
    active      true;   // optional, default true
    \endverbatim

SourceFiles
    fiberCloud.C

\*---------------------------------------------------------------------------*/

#ifndef fiberCloud_H
#define fiberCloud_H

#include "volFields.H"
#include "dimensionedScalar.H"
#include "IOdictionary.H"
#include "autoPtr.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class fiberCloud Declaration
\*---------------------------------------------------------------------------*/

class fiberCloud
{
    // Private Data

        //- Name of the cloud (lagrangian/<name> on output)
        const word name_;

        //- The carrier velocity field
        const volVectorField& U_;

        //- Kinematic viscosity of the carrier fluid [m2/s]
        const dimensionedScalar nu_;

        //- constant/<name>Properties, when present
        autoPtr<IOdictionary> dictPtr_;

        //- Whether the cloud moves fibres at all
        bool active_;


public:

    // Constructors

        //- Construct from the cloud name, the flow velocity and viscosity
        fiberCloud
        (
            const word& cloudName,
            const volVectorField& U,
            const dimensionedScalar& nu
        );

        //- No copy construct
        fiberCloud(const fiberCloud&) = delete;

        //- No copy assignment
        void operator=(const fiberCloud&) = delete;


    // Member Functions

        //- Cloud name
        const word& name() const
        {
            return name_;
        }

        //- True when the case selects fibres
        bool active() const
        {
            return active_;
        }

        //- Advance the fibres over the flow time step just solved
        void evolve();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
