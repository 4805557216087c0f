/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Input checks shared by the fibre cloud's dictionaries: unknown keywords
    and words outside an allowed set stop the run with a FatalIOError that
    names the entry and lists the valid values.

    Warnings about the input (fiberInput::warning) go through one function:
    in the solver an OpenFOAM IOWarning naming the file and line; in the
    checkFiberCloud utility (after setWarningPrefix) one line
    "<prefix><message> (file "<file>", line <n>)" on stdout.

SourceFiles
    dictionaryChecks.C

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_dictionaryChecks_H
#define foamfiber_dictionaryChecks_H

#include "dictionary.H"
#include "wordList.H"
#include "Enum.H"
#include "FlatOutput.H"
#include "OStringStream.H"
#include "vectorList.H"
#include "scalarList.H"
#include "tensor.H"
#include "fileName.H"

#include <string>

//- FatalIOError at the line of entry `key` of dict (OpenFOAM knows the line
//  of every entry; dict's own first line when the entry is absent)
#define FatalIOErrorInEntry(dict, key)                                        \
    ::Foam::FatalIOError                                                      \
    (                                                                         \
        FUNCTION_NAME, __FILE__, __LINE__,                                    \
        ::Foam::fiberInput::entryFile(dict, key),                             \
        ::Foam::fiberInput::entryLine(dict, key)                              \
    )

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberInput
{

//- The file (with scope) and first line of entry `key` of dict (dict's own
//  when the entry is absent), for FatalIOError at the entry's line
string entryFile(const dictionary& dict, const word& key);
label entryLine(const dictionary& dict, const word& key);

//- What an entry of type Type looks like (for the error of get)
inline const char* describe(const scalar*) { return "a number"; }
inline const char* describe(const label*) { return "an integer"; }
inline const char* describe(const bool*)
{
    return "a switch (true/false, on/off, yes/no)";
}
inline const char* describe(const word*) { return "a word"; }
inline const char* describe(const fileName*) { return "a file name"; }
inline const char* describe(const vector*) { return "a vector (x y z)"; }
inline const char* describe(const tensor*)
{
    return "a tensor of 9 numbers (xx xy xz yx yy yz zx zy zz)";
}
inline const char* describe(const List<vector>*)
{
    return "a list of vectors ((x y z) ...)";
}
inline const char* describe(const scalarList*)
{
    return "one number or a list of numbers (a b ...)";
}
inline const char* describe(const wordList*)
{
    return "a list of words (a b ...)";
}

//- dict.get<Type>(key), or deflt when the entry is absent and deflt is
//  given; a value that cannot be read as Type (a vector of two numbers, a
//  word for a number) is a FatalIOError naming the entry, its value and
//  what it must be, at the entry's line
template<class Type>
Type readAs(const dictionary& dict, const word& key, const Type* deflt)
{
    const entry* e = dict.findEntry(key, keyType::LITERAL);
    if (!e && deflt)
    {
        return *deflt;
    }
    if (!e)
    {
        return dict.get<Type>(key);     // OpenFOAM's "not found" error
    }
    const bool oldThrow = FatalIOError.throwExceptions();
    try
    {
        Type value = dict.get<Type>(key);
        FatalIOError.throwExceptions(oldThrow);
        return value;
    }
    catch (const IOerror& err)
    {
        FatalIOError.throwExceptions(oldThrow);
        OStringStream given;
        if (e->isStream())
        {
            for (const token& t : e->stream())
            {
                given << ' ' << t;
            }
        }
        else
        {
            given << " { ... }";
        }
        FatalIOErrorInEntry(dict, key)
            << "Entry '" << key << "' in " << dict.dictName() << " ="
            << given.str().c_str() << ": must be "
            << describe(static_cast<const Type*>(nullptr)) << " ("
            << err.message().c_str() << ")" << nl << exit(FatalIOError);
    }
    return Type();
}

//- The value of the required entry key as Type (see readAs)
template<class Type>
Type get(const dictionary& dict, const word& key)
{
    return readAs<Type>(dict, key, nullptr);
}

//- The value of entry key as Type, deflt when absent (see readAs)
template<class Type>
Type getOrDefault(const dictionary& dict, const word& key, const Type& deflt)
{
    return readAs<Type>(dict, key, &deflt);
}

//- FatalIOError for any keyword of dict that is not in allowed
void checkKeywords(const dictionary& dict, const wordList& allowed);

//- Read the word `key` (default `deflt` when it is absent and deflt is not
//  empty) and FatalIOError unless it is one of `valid`
word readChoice
(
    const dictionary& dict,
    const word& key,
    const wordList& valid,
    const word& deflt = word::null
);

//- Read the word `key` as one of the names of `names` (default `deflt`
//  when the entry is absent); FatalIOError listing the names otherwise
template<class EnumType>
EnumType readEnum
(
    const dictionary& dict,
    const word& key,
    const Enum<EnumType>& names,
    const EnumType deflt
)
{
    return names.get
    (
        readChoice(dict, key, names.names(), names.get(deflt))
    );
}

//- As readEnum, for a required entry
template<class EnumType>
EnumType readEnum
(
    const dictionary& dict,
    const word& key,
    const Enum<EnumType>& names
)
{
    return names.get(readChoice(dict, key, names.names()));
}

//- Read a scalar that must be > 0 (strictly positive) or >= 0
scalar readPositive
(
    const dictionary& dict,
    const word& key,
    const bool allowZero = false
);

//- As readPositive, with a default when the entry is absent
scalar readPositiveOrDefault
(
    const dictionary& dict,
    const word& key,
    const scalar deflt,
    const bool allowZero = false
);

//- Send warnings as one line "<prefix><message> (file ..., line ...)" to
//  stdout (checkFiberCloud) instead of OpenFOAM's IOWarning (empty: back
//  to IOWarning)
void setWarningPrefix(const std::string& prefix);

//- Warning about the input in dict: IOWarning (file, line) in the solver,
//  one prefixed line after setWarningPrefix. Returns the number of
//  warnings given so far.
label warning(const dictionary& dict, const std::string& message);

//- Number of warnings given so far
label nWarnings();

//- One line of a multi-line message: newlines and runs of blanks become
//  one blank, trailing blanks removed
std::string flatten(const std::string& message);

} // End namespace fiberInput
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
