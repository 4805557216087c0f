/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::removeInteraction

Description
    The fibre is removed from the domain and counted as removed (nRemoved;
    docs/model.md 11): a wall that takes fibres out of the flow (deposition
    counted apart from the fibres that leave through outlets). The default
    of walls with `wallInteraction remove`.

Usage
    \verbatim
    patchInteraction { filter { type remove; } }
    \endverbatim

SourceFiles
    removeInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_removeInteraction_H
#define fiberPatchModels_removeInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                          Class removeInteraction Declaration
\*---------------------------------------------------------------------------*/

class removeInteraction
:
    public fiberPatchModel
{

public:

    //- Runtime type information
    TypeName("remove");


    // Constructors

        //- Construct from the model's dictionary (checked first)
        explicit removeInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary (no mesh needed)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~removeInteraction() = default;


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
