/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::escapeInteraction

Description
    The fibre escapes: it is removed from the domain and counted as escaped
    (nEscaped; docs/model.md 11). The default of every patch that is not a
    wall (outlets, open boundaries).

Usage
    \verbatim
    patchInteraction { outlet { type escape; } }
    \endverbatim

SourceFiles
    escapeInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_escapeInteraction_H
#define fiberPatchModels_escapeInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                          Class escapeInteraction Declaration
\*---------------------------------------------------------------------------*/

class escapeInteraction
:
    public fiberPatchModel
{

public:

    //- Runtime type information
    TypeName("escape");


    // Constructors

        //- Construct from the model's dictionary (checked first)
        explicit escapeInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary (no mesh needed)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~escapeInteraction() = default;


    // Member Functions

        virtual bool keepsFibre() const { return false; }

        virtual outcome interact
        (
            fiberSet& s,
            const label f,
            const vector& n
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace fiberPatchModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
