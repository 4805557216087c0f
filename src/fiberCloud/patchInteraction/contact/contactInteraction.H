/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::contactInteraction

Description
    The wall model `contact` (docs/model.md 11.2): the segment capsules meet
    the patch's faces through the frictional contact law of the segment
    pairs (12.3), applied in the cloud's interaction phase, before the step
    (fiberWallContacts), so that no part of a fibre crosses the wall and
    fibres rest and slide on it.

    This class is the patch model proper: what happens when a segment
    centre still crosses the patch (a contact too soft for the impact, or a
    step too large for the law): the fibre is put back where it was before
    the step and its motion towards the wall is stopped, every segment
    losing the normal part v_n n of the centre-of-mass velocity (v_n > 0,
    towards the wall), the tangential part and the angular velocities kept
    (counted `rebound`). A fibre with a fixed start end is stopped (v = w =
    0), as by `rebound`.

Usage
    \verbatim
    patchInteraction
    {
        walls
        {
            type        contact;
            kn          1;          // [N/m]; default: contacts.kn, else required
            range       2e-6;       // [m]; default contacts.range, else 0
            restitution 0.5;        // (exp(-2), 1]; contacts', else 0.5
            ktRatio     0.2857;     // contacts', else 2/7
            muStatic    0.3;        // contacts', else 0.3
            muKinetic   0.3;        // <= muStatic; contacts', else muStatic
            cohesion    0;          // [N]; contacts', else 0
        }
    }
    \endverbatim

SourceFiles
    contactInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_contactInteraction_H
#define fiberPatchModels_contactInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                      Class contactInteraction Declaration
\*---------------------------------------------------------------------------*/

class contactInteraction
:
    public fiberPatchModel
{
public:

    //- Runtime type information
    TypeName("contact");

    //- The keywords of the law (as the cloud's contacts, without type)
    static const wordList lawKeywords;


    // Constructors

        //- Construct from the model's dictionary (checked first)
        explicit contactInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary without a mesh: the keywords and the
        //  range of each value given (the law with its defaults from the
        //  cloud's contacts is checked by fiberWallContacts::check)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~contactInteraction() = default;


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
