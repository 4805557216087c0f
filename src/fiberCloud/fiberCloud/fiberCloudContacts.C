/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The contacts' part of the cloud's state at a restart (docs/model.md
    12.6): the friction history read back from the state when the state
    has one (entry contactHistory of <time>/uniform/<cloud>State); a state
    written without contacts restarts with no history.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"
#include "dictionaryChecks.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloud::readContactHistory(const word& timeName)
{
    const IOdictionary state
    (
        IOobject
        (
            name_ + "State", timeName, "uniform", mesh_,
            IOobject::MUST_READ, IOobject::NO_WRITE, false
        )
    );
    const fileName local = fileName("lagrangian")/name_;
    word histName;
    if (!state.readIfPresent("contactHistory", histName))
    {
        Info<< "    Restart: the state of " << timeName << " was written"
            << " without contacts: the contacts start with no friction"
            << " history (docs/model.md 12.6)" << endl;
        return;
    }
    if (histName != fiberContacts::historyName)
    {
        FatalIOErrorInEntry(state, "contactHistory")
            << "Restart from " << timeName << ": entry 'contactHistory' = "
            << histName << " of " << state.objectPath() << ": must be "
            << fiberContacts::historyName << ": the state is damaged" << nl
            << exit(FatalIOError);
    }
    const fileName file =
        mesh_.time().path()/timeName/local/fiberContacts::historyName;
    if (!isFile(file))
    {
        FatalIOErrorInEntry(state, "contactHistory")
            << "Restart from " << timeName << ": the state "
            << state.objectPath() << " was written with contacts but there"
            << " is no friction history " << file << ": the state is"
            << " incomplete or damaged" << nl
            << "    Remove the folder (rm -r " << mesh_.time().path()/timeName
            << "), or restart from an earlier written time" << nl
            << exit(FatalIOError);
    }
    const IOobject io
    (
        fiberContacts::historyName, timeName, local, mesh_,
        IOobject::MUST_READ, IOobject::NO_WRITE, false
    );
    contacts_->readHistory(sets_, io, file);
    Info<< "    Restart: read the friction history of "
        << contacts_->history().size() << " contacts from "
        << (timeName/local/fiberContacts::historyName).c_str() << endl;
}


// ************************************************************************* //
