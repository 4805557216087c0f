/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "carrierFlow.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(carrierFlow, 0);
    defineRunTimeSelectionTable(carrierFlow, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::carrierFlow::carrierFlow
(
    const dictionary& dict,
    const volVectorField& U
)
:
    dict_(dict),
    U_(U)
{}


// * * * * * * * * * * * * * * * * * Selectors * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::carrierFlow> Foam::carrierFlow::New
(
    const dictionary& dict,
    const volVectorField& U
)
{
    const word modelType(dict.get<word>("type"));

    Info<< "    Selecting carrier flow " << modelType << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "carrierFlow (entry 'flow.type')",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<carrierFlow>(cstrIter()(dict, U));
}


// ************************************************************************* //
