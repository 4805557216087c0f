/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Class
    Foam::fiberCoupling

Description
    Two-way momentum coupling of a fibre cloud (docs/model.md section 13):
    the force of the fibres on the fluid, deposited per flow step into the
    cells and handed to the U equation as a source (fiberIcoFoam's own, or
    the fvOption fiberCloudSource of any incompressible solver).

    Selected per cloud in fiberCloudProperties (default none: the cloud
    makes no fiberCoupling, nothing is allocated or computed):
    \verbatim
    coupling
    {
        type        twoWay;         // none | twoWay (default none)
        implicit    yes;            // semi-implicit drag part (default yes)
    }
    \endverbatim

    Per fibre sub-step dt of the flow step DT, each stepped segment k adds
    -F_h,k dt/DT [N] into the cell it was sampled in (F_h the fluid force of
    the step, StepOutputs.fluidForce): the force of the fibres on the fluid
    over the step, D. Explicit (implicit no): the next U equation gets
    S = D/(rho V) [m/s^2; kinematic solvers: divided by rhoFluid].

    Semi-implicit (implicit yes): the next solve gives the fluid the
    reaction of the fibres' next step predicted in the new velocity U,
    E - C U (C = fvm::Sp), with per segment k (drag resistance a_k, the
    largest eigenvalue of A_k; mass m_k; body and external force G_k;
    velocity v_k): tau_k = m_k/a_k and
        C += K_k,  E += K_k (v_k - G_k/a_k) + G_k,
        K_k = m_k (1 - exp(-DT/tau_k))/DT
    (the drag impulse over DT of a segment relaxing from v_k to U + G/a,
    divided by -DT); the next fibre step's actual D less that prediction,
    P = D - (E - C U), is paid back explicitly in the solve after. So
        S = (E + P)/(rho V) - fvm::Sp(C/(rho V), U)
    gives the fluid over a run what the fibres lost, but for the P in
    flight; stable and without overshoot at any DT/tau (docs/model.md
    13.3).

    The fields <cloud>:UTrans (E + P), <cloud>:UCoeff (C), <cloud>:UPred
    (E) are the state of the source between the fibre step and the next
    solve: written with the cloud at every write time, read back at a
    restart.

SourceFiles
    fiberCoupling.C

\*---------------------------------------------------------------------------*/

#ifndef fiberCoupling_H
#define fiberCoupling_H

#include "volFields.H"
#include "fvMatricesFwd.H"
#include "Enum.H"
#include "regIOobject.H"
#include "fiberTypes.hpp"
#include "PtrList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class fiberSet;

/*---------------------------------------------------------------------------*\
                        Class fiberCoupling Declaration
\*---------------------------------------------------------------------------*/

class fiberCoupling
:
    public regIOobject
{
public:

    //- coupling.type
    enum class couplingType { none, twoWay };
    static const Enum<couplingType> couplingTypeNames;

private:

    // Private Data

        const fvMesh& mesh_;

        //- Name of the cloud
        const word cloudName_;

        //- Fluid density [kg/m3] (the kinematic solvers' U equation)
        const scalar rho_;

        //- Whether the drag's linear part is taken implicitly
        const bool implicit_;

        //- The explicit source of the next solve per cell, E + P [N]
        volVectorField UTrans_;

        //- The implicit coefficient of the next solve per cell, C [kg/s]
        volScalarField UCoeff_;

        //- The prediction's explicit part E [N] (implicit only)
        volVectorField UPred_;

        //- Whether the fields were read (a restart)
        bool read_;

        //- The force of the fibres on the fluid over the flow step, D
        //  [N] per cell
        vectorField D_;

        //- Totals of the last flow step: the force of the fluid on the
        //  fibres (sum F_h dt/DT) [N], the fibres' net weight (gravity
        //  less buoyancy, plus the sets' external forces) [N], and the
        //  correction in flight (sum P) [N]
        vector onFibres_;
        vector weight_;
        vector inFlight_;

        //- Number of sources built (SU) since the last fibre step
        label nBuilt_;

        //- Parallel runs: per processor, the cells there and the D of the
        //  segments whose centres lie in its part (sent at endStep)
        List<DynamicList<label>> remoteCells_;
        List<DynamicList<vector>> remoteD_;

        //- The next prediction E, C being formed (the last sub-step), and
        //  its parts for other processors' cells (semi-implicit)
        vectorField Enew_;
        scalarField Cnew_;
        List<DynamicList<label>> predCells_;
        List<DynamicList<vector>> predE_;
        List<DynamicList<scalar>> predC_;


    // Private Member Functions

        //- Parallel runs: the values of cells of other processors (per
        //  processor: cells, vectors, scalars when S non-null) sent there
        //  and added into V (and S); the lists emptied (collective)
        void sendBack
        (
            List<DynamicList<label>>& cells,
            List<DynamicList<vector>>& vals,
            List<DynamicList<scalar>>* svals,
            vectorField& V,
            scalarField* S
        ) const;


public:

    //- Runtime type information
    TypeName("fiberCoupling");


    // Constructors

        //- Construct for cloud cloudName from its dictionary (coupling
        //  twoWay), the mesh and the fluid density
        fiberCoupling
        (
            const word& cloudName,
            const dictionary& cloudDict,
            const fvMesh& mesh,
            const scalar rhoFluid
        );


    // Static Functions

        //- The rules of the entry coupling that need no mesh (the cloud
        //  dictionary cloudDict): FatalIOError naming the entry
        static void check(const dictionary& cloudDict);

        //- Whether cloudDict selects coupling twoWay
        static bool selected(const dictionary& cloudDict);

        //- The name the coupling of cloud cloudName is registered under
        static word registeredName(const word& cloudName)
        {
            return cloudName + ":coupling";
        }


    // Member Functions

        bool implicit() const { return implicit_; }
        const volVectorField& UTrans() const { return UTrans_; }
        const volScalarField& UCoeff() const { return UCoeff_; }

        //- At the start of a run (after the fibres were placed or read):
        //  unless the fields were read (a restart), the prediction of the
        //  first step from the initial state (semi-implicit)
        void start(const PtrList<fiberSet>& sets);

        //- The prediction E, C of the fibres' next step of DT (docs/model.md
        //  13.3), formed over the sets after their last sub-step's step
        //  (before the locate: the cells of the flow sampled, flow, of s;
        //  null: the dynamic drag's part left out of a): startPredict,
        //  predictSet per set, then endStep (or finishPredict) takes it
        void startPredict();
        void predictSet
        (
            const fiberSet& s,
            const foamfiber::SegmentFlow* flow,
            const scalar DT
        );

        //- The prediction formed: the parts of other processors' cells
        //  sent there (collective), into UPred and UCoeff
        void finishPredict();

        //- Before the fibre sub-steps of a flow step: D and the totals
        //  zeroed. FatalError when the flow step was solved (flowSolved)
        //  without the source (no solver or fvOption added it)
        void startStep(const bool flowSolved);

        //- After the step of one sub-step of set s: its stepped segments'
        //  -F_h w into the cells they were sampled in (cells, on the
        //  processors procs: empty in serial), w = dt/DT
        void deposit
        (
            const fiberSet& s,
            const labelUList& cells,
            const labelUList& procs,
            const scalar w
        );

        //- After the sub-steps of the flow step (U the flow they were
        //  stepped in): the source of the next solve (explicit: D;
        //  semi-implicit: P = D - (E - C U), then the next prediction,
        //  formed by predictSet); collective in parallel (the deposits into
        //  other processors' cells sent back)
        void endStep(const volVectorField& U);

        //- The source of the kinematic U equation [m/s^2 in the matrix of
        //  dimensions m^4/s^2] (see the class description)
        tmp<fvVectorMatrix> SU(const volVectorField& U);

        //- The log line of the flow step (totals, equal and opposite)
        void log() const;

        //- Write the fields into the time folder (write times)
        void writeFields() const;

        //- regIOobject: nothing of its own (the fields write themselves)
        virtual bool writeData(Ostream&) const
        {
            return true;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
