/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloudSource.H"
#include "fiberCoupling.H"
#include "fiberCloudKinematicView.H"
#include "fvMatrices.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{
    defineTypeNameAndDebug(fiberCloudSource, 0);
    addToRunTimeSelectionTable(option, fiberCloudSource, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fv::fiberCloudSource::fiberCloudSource
(
    const word& name,
    const word& modelType,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    option(name, modelType, dict, mesh),
    cloudName_()
{
    read(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::fv::fiberCloudSource::read(const dictionary& dict)
{
    if (!option::read(dict))
    {
        return false;
    }
    cloudName_ = dict.lookupOrDefault<word>("cloud", "fiberCloud");
    fieldNames_ = wordList(1, dict.lookupOrDefault<word>("U", "U"));
    applied_.setSize(fieldNames_.size(), false);
    return true;
}


void Foam::fv::fiberCloudSource::addSup
(
    fvMatrix<vector>& eqn,
    const label fieldi
)
{
    // The coupling registered by the cloud (the fiberCloud function
    // object's, constructed when the function objects start, before the
    // first flow solve)
    const word key(fiberCoupling::registeredName(cloudName_));
    if (!mesh_.foundObject<fiberCoupling>(key))
    {
        const bool cloud =
            mesh_.foundObject<fiberCloudKinematicView>(cloudName_);
        FatalIOErrorInFunction(dict_)
            << "fvOption " << name_ << " (type fiberCloudSource, cloud "
            << cloudName_ << "): "
            << (
                   cloud
                 ? "the fibre cloud " + cloudName_ + " is one-way coupled:"
                   " set coupling { type twoWay; } in constant/"
                 + cloudName_ + "Properties, or remove this fvOption"
                 : "no fibre cloud " + cloudName_ + " runs in this solver:"
                   " add the function object { type fiberCloud; libs"
                   " (\"libfiberCloud.so\"); cloud " + cloudName_ + "; } to"
                   " system/controlDict (or name its cloud in entry cloud)"
               ).c_str()
            << nl << exit(FatalIOError);
    }
    fiberCoupling& c = mesh_.lookupObjectRef<fiberCoupling>(key);
    eqn += c.SU(eqn.psi());
}


// ************************************************************************* //
