/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "dictionaryChecks.H"
#include "FlatOutput.H"
#include "messageStream.H"

// * * * * * * * * * * * * * * * Local Data  * * * * * * * * * * * * * * * * //

namespace
{
    //- Prefix of warning lines (empty: OpenFOAM's IOWarning)
    std::string warningPrefix_;

    //- Warnings given so far
    Foam::label nWarnings_ = 0;
}

// * * * * * * * * * * * * * * * * Functions * * * * * * * * * * * * * * * * //

Foam::string Foam::fiberInput::entryFile
(
    const dictionary& dict,
    const word& key
)
{
    const entry* e = dict.findEntry(key, keyType::LITERAL);
    return e ? string(e->name()) : string(dict.name());
}


Foam::label Foam::fiberInput::entryLine
(
    const dictionary& dict,
    const word& key
)
{
    const entry* e = dict.findEntry(key, keyType::LITERAL);
    return e ? e->startLineNumber() : dict.startLineNumber();
}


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
            FatalIOErrorInEntry(dict, e.keyword())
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
        value = fiberInput::get<word>(dict, key);
    }
    if (!valid.found(value))
    {
        FatalIOErrorInEntry(dict, key)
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
    const scalar value = fiberInput::get<scalar>(dict, key);
    if (!(allowZero ? value >= 0 : value > 0))
    {
        FatalIOErrorInEntry(dict, key)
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


void Foam::fiberInput::setWarningPrefix(const std::string& prefix)
{
    warningPrefix_ = prefix;
}


Foam::label Foam::fiberInput::warning
(
    const dictionary& dict,
    const std::string& message
)
{
    ++nWarnings_;
    if (warningPrefix_.empty())
    {
        IOWarningInFunction(dict) << message.c_str() << nl << endl;
    }
    else
    {
        // The file of dict: its name up to the scope
        const std::string& name = dict.name();
        const std::string::size_type slash = name.rfind('/');
        const std::string::size_type dot =
            name.find('.', slash == std::string::npos ? 0 : slash + 1);
        Info<< warningPrefix_.c_str() << flatten(message).c_str()
            << " (file \"" << name.substr(0, dot).c_str() << "\", line "
            << dict.startLineNumber() << ")" << endl;
    }
    return nWarnings_;
}


Foam::label Foam::fiberInput::nWarnings()
{
    return nWarnings_;
}


std::string Foam::fiberInput::flatten(const std::string& message)
{
    std::string out;
    out.reserve(message.size());
    bool blank = false;
    for (const char c : message)
    {
        if (c == '\n' || c == '\r' || c == '\t' || c == ' ')
        {
            blank = !out.empty();
            continue;
        }
        if (blank)
        {
            out += ' ';
            blank = false;
        }
        out += c;
    }
    return out;
}


// ************************************************************************* //
