/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The start of the wall model contact (docs/model.md section 11.2): the
    faces of the contact patches binned for the search, the sets given
    per-fibre loads, the explicit law's step limit warned.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "Time.H"
#include "dictionaryChecks.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloud::startWallContacts()
{
    const dictionary& dict = dictPtr_();
    if (!fiberWallContacts::selected(dict))
    {
        return;     // no patch of model contact: nothing allocated
    }
    if (Pstream::parRun())
    {
        FatalIOErrorInFunction(dict.subDict("patchInteraction"))
            << "Entry 'patchInteraction': the wall model contact runs in"
            << " serial only so far (a segment near a processor boundary"
            << " may touch a wall face of the neighbour's part, which is not"
            << " copied in; docs/model.md section 11.2). Run this case"
            << " without decomposing it, or with type rebound for its walls"
            << nl << exit(FatalIOError);
    }
    wallContacts_.reset
    (
        new fiberWallContacts
        (
            mesh_.boundaryMesh(), dict, patchInteraction_(), sets_
        )
    );
    if (!wallContacts_->nPatches())
    {
        wallContacts_.reset();
        return;
    }
    for (fiberSet& s : sets_)
    {
        s.selectExternalLoads();
    }

    // The explicit law's step limit against the walls (11.2, 12.4)
    const scalar dtC = wallContacts_->stableDeltaT(sets_);
    const scalar dt = settings_->fiberDeltaT(mesh_.time().deltaTValue(), sets_);
    if (dt > dtC)
    {
        OStringStream os;
        os.precision(4);
        os  << "wall contacts: the fibre time step dt = " << dt << " s exceeds"
            << " the contact law's step limit T_c/10 = " << dtC << " s (T_c ="
            << " 2 pi sqrt(m_eff/kn), m_eff = m/4 of the lightest segment"
            << " struck at its end): the explicit contact spring gains"
            << " energy and fibres can pass through the wall. Use timeStep {"
            << " type fixed; deltaT " << dtC << "; } (sub-steps of the flow"
            << " step) or a smaller kn";
        fiberInput::warning(dict.subDict("patchInteraction"), os.str());
    }
    if (writeLog_)
    {
        wallContacts_->report(Info, mesh_.boundaryMesh());
        Info<< "    Wall contacts: step limit " << dtC << " s" << nl << endl;
    }
}


// ************************************************************************* //
