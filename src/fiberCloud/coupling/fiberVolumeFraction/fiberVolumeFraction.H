/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The fibre volume fraction per cell, <cloud>:alphaFibres (docs/model.md
    section 13.7), written at the write times when output { fields
    (alphaFibres); } asks for it (nothing computed otherwise):
        alpha_c = sum over the segment centres in cell c of pi d^2 l/4 / V_c
    (each segment's volume counted in the cell of its centre, as the
    coupling deposits its force; a segment across a cell face is not split).

SourceFiles
    fiberVolumeFraction.C

\*---------------------------------------------------------------------------*/

#ifndef fiberVolumeFraction_H
#define fiberVolumeFraction_H

#include "fvMesh.H"
#include "PtrList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class fiberSet;

namespace fiberVolumeFraction
{

//- The name of the output field (output.fields)
inline word outputName()
{
    return "alphaFibres";
}

//- Compute and write <cloudName>:alphaFibres into the time folder of the
//  mesh's time (collective in parallel: the segments in other processors'
//  parts counted there); FatalError when it cannot be written
void write
(
    const word& cloudName,
    const fvMesh& mesh,
    const PtrList<fiberSet>& sets
);

} // End namespace fiberVolumeFraction
} // End namespace Foam

#endif

// ************************************************************************* //
