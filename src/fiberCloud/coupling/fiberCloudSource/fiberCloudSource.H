/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fv::fiberCloudSource

Description
    The fvOption that adds a fibre cloud's two-way coupling source
    (fiberCoupling, docs/model.md section 13) to the U equation of an
    incompressible solver with fvOptions (pimpleFoam, pisoFoam). The cloud
    is the one of the fiberCloud function object (which owns it and moves
    its fibres after each flow solve); this option finds the cloud's
    coupling in the mesh's registry (<cloud>:coupling) when the U equation
    is first built, and stops the run with a clear error when the cloud is
    not there or is not coupled (coupling { type twoWay; }).

Usage
    system/fvOptions (or constant/fvOptions):
    \verbatim
    fibres
    {
        type        fiberCloudSource;
        libs        ("libfiberCloud.so");
        cloud       fiberCloud;     // optional, default fiberCloud
        U           U;              // optional, default U
    }
    \endverbatim

SourceFiles
    fiberCloudSource.C

\*---------------------------------------------------------------------------*/

#ifndef fiberCloudSource_H
#define fiberCloudSource_H

#include "fvOption.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{

/*---------------------------------------------------------------------------*\
                      Class fiberCloudSource Declaration
\*---------------------------------------------------------------------------*/

class fiberCloudSource
:
    public option
{
    // Private Data

        //- The cloud's name
        word cloudName_;

public:

    //- Runtime type information
    TypeName("fiberCloudSource");


    // Constructors

        fiberCloudSource
        (
            const word& name,
            const word& modelType,
            const dictionary& dict,
            const fvMesh& mesh
        );


    // Member Functions

        //- Add the cloud's source to the U equation
        virtual void addSup(fvMatrix<vector>& eqn, const label fieldi);

        //- Read the dictionary
        virtual bool read(const dictionary& dict);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace fv
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
