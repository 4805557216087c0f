/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "dictionaryChecks.H"
#include "FlatOutput.H"

// * * * * * * * * * * * * * * * * Functions * * * * * * * * * * * * * * * * //

void Foam::fiberInput::checkKeywords
(
    const dictionary& dict,
    const wordList& allowed
)
{
    for (const entry& e : dict)
    {
        if (!allowed.found(e.keyword()))
        {
            FatalIOErrorInFunction(dict)
                << "Unknown keyword '" << e.keyword() << "' in "
                << dict.dictName() << nl
                << "    Valid keywords: " << flatOutput(allowed) << nl
                << exit(FatalIOError);
        }
    }
}


Foam::word Foam::fiberInput::readChoice
(
    const dictionary& dict,
    const word& key,
    const wordList& valid,
    const word& deflt
)
{
    word value = deflt;
    if (deflt.empty() || dict.found(key))
    {
        value = dict.get<word>(key);
    }
    if (!valid.found(value))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.dictName()
            << ": unknown value '" << value << "'" << nl
            << "    Valid values: " << flatOutput(valid) << nl
            << exit(FatalIOError);
    }
    return value;
}


Foam::scalar Foam::fiberInput::readPositive
(
    const dictionary& dict,
    const word& key,
    const bool allowZero
)
{
    const scalar value = dict.get<scalar>(key);
    if (!(allowZero ? value >= 0 : value > 0))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.dictName() << " = "
            << value << ": must be " << (allowZero ? ">= 0" : "> 0") << nl
            << exit(FatalIOError);
    }
    return value;
}


Foam::scalar Foam::fiberInput::readPositiveOrDefault
(
    const dictionary& dict,
    const word& key,
    const scalar deflt,
    const bool allowZero
)
{
    return dict.found(key) ? readPositive(dict, key, allowZero) : deflt;
}


// ************************************************************************* //
