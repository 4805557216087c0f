/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberPatchModels::reboundInteraction

Description
    The fibre rebounds (docs/model.md 11.1). It is kept where it was before
    the step. With its centre-of-mass velocity v_c = sum m_i v_i/sum m_i,
    the normal part v_n = v_c . n (n the outward unit normal of the face it
    crossed; only v_n > 0, towards the patch, is changed) and the
    tangential part v_t = v_c - v_n n, every segment gets the same velocity
    change, which keeps the joints closed:
        dv = -(1 + e) v_n n - min(mu (1 + e) v_n, |v_t|) v_t/|v_t|
    so that the normal speed after is e v_n and the tangential speed is
    reduced by Coulomb friction of the normal impulse, mu (1 + e) v_n per
    unit mass, at most to zero (impulse at the centre of mass: the angular
    velocities are not changed). e = 1, mu = 0 (the defaults) are the
    specular reflection of `wallInteraction rebound`. A fibre with a fixed
    start end (pinned, clamped) is stopped where it was instead (v = w = 0):
    a uniform velocity change would move its fixed point.

Usage
    \verbatim
    patchInteraction
    {
        walls
        {
            type    rebound;
            e       0.5;        // coefficient of restitution, 0 <= e <= 1 (default 1)
            mu      0.3;        // friction coefficient, >= 0 (default 0)
        }
    }
    \endverbatim

SourceFiles
    reboundInteraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberPatchModels_reboundInteraction_H
#define fiberPatchModels_reboundInteraction_H

#include "fiberPatchModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberPatchModels
{

/*---------------------------------------------------------------------------*\
                          Class reboundInteraction Declaration
\*---------------------------------------------------------------------------*/

class reboundInteraction
:
    public fiberPatchModel
{

    // Private Data

        //- Coefficient of restitution, 0 <= e <= 1
        const scalar e_;

        //- Friction coefficient, >= 0
        const scalar mu_;


public:

    //- Runtime type information
    TypeName("rebound");


    // Constructors

        //- Construct from the model's dictionary (checked first)
        explicit reboundInteraction(const dictionary& dict);


    // Static Functions

        //- Check the model's dictionary (no mesh needed)
        static void check(const dictionary& dict);


    //- Destructor
    virtual ~reboundInteraction() = default;


    // Member Functions

        virtual bool keepsFibre() const { return true; }

        virtual outcome interact
        (
            fiberSet& s,
            const label f,
            const vector& n
        ) const;

        virtual string description() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace fiberPatchModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
