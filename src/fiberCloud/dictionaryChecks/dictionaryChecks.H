/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Input checks shared by the fibre cloud's dictionaries: unknown keywords
    and words outside an allowed set stop the run with a FatalIOError that
    names the entry and lists the valid values.

SourceFiles
    dictionaryChecks.C

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_dictionaryChecks_H
#define foamfiber_dictionaryChecks_H

#include "dictionary.H"
#include "wordList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberInput
{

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

} // End namespace fiberInput
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
