/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberCloudKinematicView

Description
    The fibre cloud seen as OpenFOAM's kinematicCloud interface, registered
    in the mesh under the cloud's name, so that OpenFOAM's cloud function
    objects that ask for a kinematicCloud (cloudInfo) work on it:
      nParcels                the fibres (this processor's)
      massInSystem            sum of the segment masses m = rho pi d^2 l/4
      linearMomentumOfSystem  sum of m v over the segments
      linearKineticEnergyOfSystem  sum of m |v|^2/2
      Dij(i, j)               (sum d^i / sum d^j)^(1/(i-j)) over the
                              segments, all processors
      Dmax                    the largest segment diameter, all processors
    The Eulerian fields of a coupled cloud (vDotSweep, theta, alpha,
    rhoEff) are not provided (the fibres are one-way coupled): asking for
    them is a FatalError saying so. It never writes anything (the cloud
    writes its state itself).

SourceFiles
    fiberCloudKinematicView.C

\*---------------------------------------------------------------------------*/

#ifndef fiberCloudKinematicView_H
#define fiberCloudKinematicView_H

#include "regIOobject.H"
#include "kinematicCloud.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class fiberCloud;

/*---------------------------------------------------------------------------*\
                   Class fiberCloudKinematicView Declaration
\*---------------------------------------------------------------------------*/

class fiberCloudKinematicView
:
    public regIOobject,
    public kinematicCloud
{
    // Private Data

        const fiberCloud& cloud_;

    // Private Member Functions

        //- FatalError: a field of a coupled cloud
        [[noreturn]] void notProvided(const char* what) const;


public:

    //- Runtime type information
    TypeName("fiberCloudKinematicView");


    // Constructors

        //- Registered in the cloud's mesh under the cloud's name
        fiberCloudKinematicView(const IOobject& io, const fiberCloud& cloud);


    //- Destructor
    virtual ~fiberCloudKinematicView() = default;


    // Member Functions

        virtual label nParcels() const;
        virtual scalar massInSystem() const;
        virtual vector linearMomentumOfSystem() const;
        virtual scalar linearKineticEnergyOfSystem() const;
        virtual scalar Dij(const label i, const label j) const;
        virtual scalar Dmax() const;
        virtual const tmp<volScalarField> vDotSweep() const;
        virtual const tmp<volScalarField> theta() const;
        virtual const tmp<volScalarField> alpha() const;
        virtual const tmp<volScalarField> rhoEff() const;

        //- Writes nothing
        virtual bool writeData(Ostream&) const
        {
            return true;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
