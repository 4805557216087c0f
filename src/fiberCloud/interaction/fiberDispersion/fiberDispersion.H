/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberDispersionSettings, Foam::fiberTurbulence

Description
    Turbulent dispersion of whole fibres in the cloud (docs/model.md 15;
    issue 23): the entry of a fibre set
    \verbatim
        dispersion
        {
            type    none;       // none (default) | stochastic
            CT      0.3;        // T_L = CT k/epsilon (> 0)
            seed    1;          // >= 0: eddy n of fibre id from (seed, id, n)
        }
    \endverbatim
    read by fiberSet (so by the solver and checkFiberCloud alike), and the
    turbulence fields k and epsilon (or omega, epsilon = 0.09 k omega) the
    eddies are drawn in: the solver's (its turbulence model's fields in the
    mesh's registry), else read from the time folder (a frozen or analytic
    flow; in checkFiberCloud, which has no turbulence model; in a solver
    without a turbulence model they stay at the values read, warned about).
    The eddy model itself is the OpenFOAM-free core
    fiberMath/turbulentDispersion.hpp.

SourceFiles
    fiberDispersion.C

\*---------------------------------------------------------------------------*/

#ifndef fiberDispersion_H
#define fiberDispersion_H

#include "dictionary.H"
#include "Enum.H"
#include "volFields.H"
#include "autoPtr.H"

namespace Foam
{

//- The entry dispersion of a fibre set
class fiberDispersionSettings
{
public:

    enum class modelType { none, stochastic };

    //- The names of entry dispersion.type
    static const Enum<modelType> modelNames;

    modelType model;
    scalar CT;
    label seed;

    fiberDispersionSettings() : model(modelType::none), CT(0.3), seed(1) {}

    bool active() const { return model == modelType::stochastic; }

    //- Read (and check) the sub-dictionary dispersion of the set
    //  dictionary setDict (absent: type none); FatalIOError naming the
    //  entry and the allowed values
    static fiberDispersionSettings read
    (
        const dictionary& setDict,
        const word& setName
    );
};


//- k and epsilon at cells for the eddies (per cloud, when some set has
//  dispersion stochastic)
class fiberTurbulence
{
    const volScalarField* k_;
    const volScalarField* epsilon_;
    const volScalarField* omega_;
    autoPtr<volScalarField> kOwn_, epsilonOwn_, omegaOwn_;

    //- Where they come from (for the log)
    string source_;

public:

    //- C_mu of epsilon = C_mu k omega (the k-omega models' beta*)
    static constexpr scalar Cmu = 0.09;

    //- Find the fields; FatalIOError naming entry dispersion.type of set
    //  setName (its dictionary setDict) when k, or both epsilon and omega,
    //  are missing; solvedFlow: warn when read from the time folder
    fiberTurbulence
    (
        const fvMesh& mesh,
        const dictionary& setDict,
        const word& setName,
        const bool solvedFlow
    );

    //- k [m2/s2] and epsilon [m2/s3] of cell c
    void values(const label c, scalar& k, scalar& epsilon) const
    {
        k = (*k_)[c];
        epsilon = epsilon_ ? (*epsilon_)[c] : Cmu*k*(*omega_)[c];
    }

    const string& source() const { return source_; }
};

} // End namespace Foam

#endif

// ************************************************************************* //
