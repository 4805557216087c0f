/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "carrierFlow.H"

#include <cfenv>
#include <cmath>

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


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::carrierFlow::maxSpeed() const
{
    // The finite speeds only, with the floating-point traps held: a field
    // holding NaN (a diverged flow, a spoilt file) is reported where a
    // fibre samples it (fiberCloud::flowFaultText), not as a SIGFPE here
    std::fenv_t env;
    std::feholdexcept(&env);
    scalar u = 0;
    auto take = [&u](const vectorField& U)
    {
        for (const vector& x : U)
        {
            const scalar m = Foam::sqrt(magSqr(x));
            if (std::isfinite(m) && m > u)
            {
                u = m;
            }
        }
    };
    take(U_.primitiveField());
    for (const fvPatchVectorField& pf : U_.boundaryField())
    {
        if (!pf.coupled())
        {
            take(pf);
        }
    }
    std::feclearexcept(FE_ALL_EXCEPT);
    std::fesetenv(&env);
    return returnReduce(u, maxOp<scalar>());
}


// ************************************************************************* //
