/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::removalInteraction

Description
    The fibre leaves the domain: it is removed and counted (docs/model.md
    section 11), selected under two names that differ only in the counter:
      - escape: counted as escaped (nEscaped); the default of every patch
        that is not a wall (outlets, open boundaries);
      - remove: counted as removed (nRemoved); a wall that takes fibres out
        of the flow (deposition counted apart from the fibres that leave
        through outlets), the default of walls with `wallInteraction remove`.

Usage
    \verbatim
    patchInteraction
    {
        outlet  { type escape; }
        filter  { type remove; }
    }
    \endverbatim

SourceFiles
    removalInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_removalInteraction_H
#define fiberPatchModels_removalInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                     Class removalInteraction Declaration
\*---------------------------------------------------------------------------*/

class removalInteraction
:
    public fiberPatchModel
{
    // Private Data

        //- escaped (type escape) or removed (type remove)
        const outcome outcome_;


public:

    //- Runtime type information
    TypeName("removal");


    // Constructors

        //- Construct from the model's dictionary (checked first); its type
        //  (escape or remove) selects the counter
        explicit removalInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary (no mesh needed)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~removalInteraction() = default;


    // Member Functions

        virtual bool keepsFibre() const { return false; }

        //- The counter: the cloud removes the fibre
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
