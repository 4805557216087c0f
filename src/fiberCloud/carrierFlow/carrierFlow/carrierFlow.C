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
    defineMemberFunctionSelectionTable(carrierFlow, check, dictionary);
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


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::carrierFlow::check(const dictionary& dict)
{
    const word modelType(dict.get<word>("type"));

    auto iter = checkdictionaryMemberFunctionTablePtr_->cfind(modelType);

    if (!iter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "carrierFlow (entry 'flow.type')",
            modelType,
            *checkdictionaryMemberFunctionTablePtr_
        ) << exit(FatalIOError);
    }

    (*iter())(dict);
}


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
