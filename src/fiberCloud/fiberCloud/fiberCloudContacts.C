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

    checkFiberCloud -writeInitialState (docs/model.md 12.5): the contacts of
    the placement counted and written (contacts, contactsSelf), with one
    line giving the overlapping segment pairs and the smallest gap.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"
#include "dictionaryChecks.H"
#include "fiberCloudIOTools.H"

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


void Foam::fiberCloud::countPlacementContacts(Ostream& os)
{
    if (!contacts_.valid())
    {
        return;
    }
    contacts_->count(sets_);
    for (fiberSet& s : sets_)
    {
        contacts_->fillOutputs(s);
    }
    label nOverlap = 0, nInRange = 0;
    scalar minGap = GREAT;
    contacts_->searchSummary(nOverlap, nInRange, minGap);
    os  << "Contacts of the placement: " << nOverlap << " segment pairs"
        << " overlap (gap < 0), " << nInRange << " within the contact range "
        << contacts_->law().range << " m, smallest gap ";
    if (minGap < GREAT)
    {
        os  << minGap << " m";
    }
    else
    {
        os  << "- (no segments within the range)";
    }
    os  << endl;
}


void Foam::fiberCloud::writePlacementContacts(const fileName& timeDir) const
{
    if (!contacts_.valid())
    {
        return;
    }
    using namespace fiberCloudIO;
    const word instance = timeDir.name();
    const fileName local = fileName("lagrangian")/name_;
    const fileName dir = timeDir/local;
    const Time& runTime = mesh_.time();
    const wordList selected(sets_.size() ? sets_[0].outputs() : wordList());
    const std::vector<label>* counts[2] =
        {&contacts_->otherCounts(), &contacts_->selfCounts()};
    const word names[2] = {"contacts", "contactsSelf"};
    for (label k = 0; k < 2; ++k)
    {
        if (selected.found(names[k]))
        {
            continue;   // written with the state
        }
        const labelField values
        (
            UList<label>
            (
                const_cast<label*>(counts[k]->data()),
                label(counts[k]->size())
            )
        );
        writeFieldFile
        (
            IOobject
            (
                names[k], instance, local, mesh_, IOobject::NO_READ,
                IOobject::NO_WRITE, false
            ),
            values, dir, runTime.writeFormat(), runTime.writeCompression()
        );
    }
}


// ************************************************************************* //
