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
