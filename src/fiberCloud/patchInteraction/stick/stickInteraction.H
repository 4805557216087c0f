/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::stickInteraction

Description
    The fibre sticks: it is kept where it was before the step, at rest
    (v = w = 0), with status STUCK, and never moved again (docs/model.md 11).
    The default of walls with `wallInteraction stick`.

Usage
    \verbatim
    patchInteraction { floor { type stick; } }
    \endverbatim

SourceFiles
    stickInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_stickInteraction_H
#define fiberPatchModels_stickInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                          Class stickInteraction Declaration
\*---------------------------------------------------------------------------*/

class stickInteraction
:
    public fiberPatchModel
{

public:

    //- Runtime type information
    TypeName("stick");


    // Constructors

        //- Construct from the model's dictionary (checked first)
        explicit stickInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary (no mesh needed)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~stickInteraction() = default;


    // Member Functions

        virtual bool keepsFibre() const { return true; }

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
