/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The entry dispersion of a fibre set and the turbulence fields of the
    eddies (docs/model.md 15).

\*---------------------------------------------------------------------------*/

#include "fiberDispersion.H"
#include "dictionaryChecks.H"
#include "fvMesh.H"
#include "Time.H"

// * * * * * * * * * * * * * * * Static Data * * * * * * * * * * * * * * * //

const Foam::Enum<Foam::fiberDispersionSettings::modelType>
Foam::fiberDispersionSettings::modelNames
({
    { modelType::none, "none" },
    { modelType::stochastic, "stochastic" },
});


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * //

Foam::fiberDispersionSettings Foam::fiberDispersionSettings::read
(
    const dictionary& setDict,
    const word& setName
)
{
    fiberDispersionSettings s;
    const entry* e = setDict.findEntry("dispersion", keyType::LITERAL);
    if (!e)
    {
        return s;
    }
    if (!e->isDict())
    {
        FatalIOErrorInEntry(setDict, "dispersion")
            << "Entry 'dispersion' of fibre set " << setName << ": must be a"
            << " sub-dictionary dispersion { type none | stochastic; CT 0.3;"
            << " seed 1; }" << nl << exit(FatalIOError);
    }
    const dictionary& d = e->dict();
    fiberInput::checkKeywords(d, wordList({"type", "CT", "seed"}));
    s.model = fiberInput::readEnum(d, "type", modelNames, modelType::none);
    s.CT = fiberInput::readPositiveOrDefault(d, "CT", 0.3);
    s.seed = fiberInput::getOrDefault<label>(d, "seed", 1);
    if (s.seed < 0)
    {
        FatalIOErrorInEntry(d, "seed")
            << "Entry 'dispersion.seed' of fibre set " << setName << " = "
            << s.seed << ": must be an integer >= 0" << nl
            << exit(FatalIOError);
    }
    return s;
}


Foam::fiberTurbulence::fiberTurbulence
(
    const fvMesh& mesh,
    const dictionary& setDict,
    const word& setName,
    const bool solvedFlow
)
:
    k_(nullptr),
    epsilon_(nullptr),
    omega_(nullptr)
{
    bool fromFile = false;
    auto find = [&](const word& name, autoPtr<volScalarField>& own)
        -> const volScalarField*
    {
        if (mesh.foundObject<volScalarField>(name))
        {
            return &mesh.lookupObject<volScalarField>(name);
        }
        // Registered and written at the write times (as the frozen U), so
        // that a restart from a written time finds them there
        IOobject io
        (
            name, mesh.time().timeName(), mesh, IOobject::MUST_READ,
            IOobject::AUTO_WRITE, true
        );
        if (!io.typeHeaderOk<volScalarField>(true))
        {
            return nullptr;
        }
        own.reset(new volScalarField(io, mesh));
        fromFile = true;
        return own.get();
    };
    k_ = find("k", kOwn_);
    epsilon_ = find("epsilon", epsilonOwn_);
    if (!epsilon_)
    {
        omega_ = find("omega", omegaOwn_);
    }
    const dictionary& d = setDict.subDict("dispersion");
    if (!k_ || (!epsilon_ && !omega_))
    {
        FatalIOErrorInEntry(d, "type")
            << "Entry 'dispersion.type' = stochastic of fibre set " << setName
            << ": needs the turbulence fields k and epsilon (or omega);"
            << " missing: " << (k_ ? "" : "k ")
            << (!epsilon_ && !omega_ ? "epsilon/omega" : "")
            << " (neither a turbulence model's field in the solver nor a file"
            << " in the time folder " << mesh.time().timeName() << ")" << nl
            << "    Use dispersion { type none; }, a solver with a RAS"
            << " turbulence model (pimpleFoam, simpleFoam with kEpsilon,"
            << " kOmegaSST), or for a frozen flow the fields k and epsilon in"
            << " the time folder" << nl << exit(FatalIOError);
    }
    source_ = string("k and ") + (epsilon_ ? "epsilon" : "omega (epsilon ="
        " 0.09 k omega)") + (fromFile ? " read from the time folder "
        + mesh.time().timeName() + " (constant in time)" : " of the solver's"
        " turbulence model");
    if (fromFile && solvedFlow)
    {
        fiberInput::warning
        (
            d,
            "dispersion of fibre set " + setName + ": k and epsilon (or"
            " omega) are not in the solver's registry (no turbulence model,"
            " or checkFiberCloud): read from the time folder "
            + mesh.time().timeName() + "; they stay at these values"
            " (right for a frozen flow)"
        );
    }
}


// ************************************************************************* //
