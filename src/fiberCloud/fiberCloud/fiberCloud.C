/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberCloud::fiberCloud
(
    const word& cloudName,
    const volVectorField& U,
    const dimensionedScalar& nu
)
:
    name_(cloudName),
    U_(U),
    nu_(nu),
    dictPtr_(),
    active_(false)
{
    const fvMesh& mesh = U_.mesh();

    IOobject io
    (
        cloudName + "Properties",
        mesh.time().constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    );

    if (!io.typeHeaderOk<IOdictionary>(true))
    {
        Info<< "    No " << io.name() << ": no fibres, flow only" << nl
            << endl;
        return;
    }

    dictPtr_.reset(new IOdictionary(io));
    const dictionary& dict = dictPtr_();

    active_ = dict.lookupOrDefault<Switch>("active", true);

    if (active_ && dict.found("fiberSets"))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'fiberSets': fibre sets are not yet supported by this"
            << " build of fiberCloud (only 'active' is read)." << nl
            << "    Remove 'fiberSets' or set 'active false;' to run the flow"
            << " only." << exit(FatalIOError);
    }

    Info<< "    " << io.name() << ": active " << Switch(active_)
        << ", 0 fibres" << nl << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberCloud::evolve()
{
    if (!active_)
    {
        return;
    }
}


// ************************************************************************* //
