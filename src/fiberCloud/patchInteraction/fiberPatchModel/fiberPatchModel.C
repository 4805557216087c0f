/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(fiberPatchModel, 0);
    defineRunTimeSelectionTable(fiberPatchModel, dictionary);
    defineMemberFunctionSelectionTable(fiberPatchModel, check, dictionary);
}

const Foam::Enum<Foam::fiberPatchModel::outcome>
Foam::fiberPatchModel::outcomeNames
({
    { outcome::escaped, "escaped" },
    { outcome::removed, "removed" },
    { outcome::stuck, "stuck" },
    { outcome::rebound, "rebound" },
});


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberPatchModel::fiberPatchModel(const dictionary& dict)
:
    dict_(dict)
{}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberPatchModel::check(const dictionary& dict)
{
    const word modelType(dict.get<word>("type"));

    auto iter = checkdictionaryMemberFunctionTablePtr_->cfind(modelType);

    if (!iter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "patch interaction (entry 'type' of a patchInteraction entry)",
            modelType,
            *checkdictionaryMemberFunctionTablePtr_
        ) << exit(FatalIOError);
    }

    (*iter())(dict);
}


// * * * * * * * * * * * * * * * * * Selectors * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::fiberPatchModel> Foam::fiberPatchModel::New
(
    const dictionary& dict
)
{
    // Each type's constructor checks its own dictionary first
    const word modelType(dict.get<word>("type"));
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);
    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "patch interaction (entry 'type' of a patchInteraction entry)",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }
    return autoPtr<fiberPatchModel>(cstrIter()(dict));
}


Foam::autoPtr<Foam::fiberPatchModel> Foam::fiberPatchModel::New
(
    const word& type
)
{
    dictionary dict(type);
    dict.add("type", type);
    return New(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::string Foam::fiberPatchModel::description() const
{
    return dict_.get<word>("type");
}


// ************************************************************************* //
