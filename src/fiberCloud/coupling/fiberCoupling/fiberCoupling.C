/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCoupling.H"
#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "fvMatrices.H"
#include "fvmSup.H"
#include "Time.H"

#include <cmath>

// * * * * * * * * * * * * * * * Static Data * * * * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(fiberCoupling, 0);
}

const Foam::Enum<Foam::fiberCoupling::couplingType>
Foam::fiberCoupling::couplingTypeNames
({
    { couplingType::none, "none" },
    { couplingType::twoWay, "twoWay" },
});


namespace
{

Foam::IOobject fieldIO
(
    const Foam::word& name,
    const Foam::fvMesh& mesh
)
{
    // The state of the source between the fibre step and the next solve:
    // read back at a restart, written by the cloud (writeFields), never by
    // runTime.write() (which in a function-object run comes before the
    // fibre step of the same time)
    return Foam::IOobject
    (
        name, mesh.time().timeName(), mesh, Foam::IOobject::READ_IF_PRESENT,
        Foam::IOobject::NO_WRITE
    );
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberCoupling::fiberCoupling
(
    const word& cloudName,
    const dictionary& cloudDict,
    const fvMesh& mesh,
    const scalar rhoFluid
)
:
    regIOobject
    (
        IOobject
        (
            registeredName(cloudName), mesh.time().timeName(), mesh,
            IOobject::NO_READ, IOobject::NO_WRITE, true
        )
    ),
    mesh_(mesh),
    cloudName_(cloudName),
    rho_(rhoFluid),
    implicit_
    (
        fiberInput::getOrDefault<bool>
        (
            cloudDict.subDict("coupling"), "implicit", true
        )
    ),
    UTrans_
    (
        fieldIO(cloudName + ":UTrans", mesh), mesh,
        dimensionedVector(dimForce, Zero)
    ),
    UCoeff_
    (
        fieldIO(cloudName + ":UCoeff", mesh), mesh,
        dimensionedScalar(dimMass/dimTime, Zero)
    ),
    UPred_
    (
        fieldIO(cloudName + ":UPred", mesh), mesh,
        dimensionedVector(dimForce, Zero)
    ),
    read_
    (
        fieldIO(cloudName + ":UTrans", mesh).typeHeaderOk<volVectorField>(true)
    ),
    D_(mesh.nCells(), Zero),
    onFibres_(Zero),
    weight_(Zero),
    inFlight_(Zero),
    nBuilt_(0),
    remoteCells_(Pstream::nProcs()),
    remoteD_(Pstream::nProcs()),
    Enew_(implicit_ ? mesh.nCells() : 0, Zero),
    Cnew_(implicit_ ? mesh.nCells() : 0, Zero),
    predCells_(Pstream::nProcs()),
    predE_(Pstream::nProcs()),
    predC_(Pstream::nProcs())
{
    check(cloudDict);
    Info<< "    Coupling: two-way, "
        << (implicit_ ? "semi-implicit" : "explicit")
        << " drag source in the U equation ("
        << (read_ ? "read from " : "fields ") << UTrans_.name() << ", "
        << UCoeff_.name() << (read_ ? " of the start time" : "") << ")"
        << nl << endl;
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::fiberCoupling::check(const dictionary& cloudDict)
{
    if (cloudDict.found("coupling") && !cloudDict.isDict("coupling"))
    {
        FatalIOErrorInEntry(cloudDict, "coupling")
            << "Entry 'coupling' must be a dictionary { type none | twoWay;"
            << " implicit yes | no; }" << nl << exit(FatalIOError);
    }
    const dictionary* dict = cloudDict.findDict("coupling");
    if (!dict)
    {
        return;
    }
    fiberInput::checkKeywords(*dict, wordList({"type", "implicit"}));
    fiberInput::readEnum(*dict, "type", couplingTypeNames, couplingType::none);
    fiberInput::getOrDefault<bool>(*dict, "implicit", true);
}


bool Foam::fiberCoupling::selected(const dictionary& cloudDict)
{
    const dictionary* dict = cloudDict.findDict("coupling");
    return
        dict
     && fiberInput::readEnum
        (
            *dict, "type", couplingTypeNames, couplingType::none
        ) == couplingType::twoWay;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * //

void Foam::fiberCoupling::predictSet
(
    const fiberSet& s,
    const foamfiber::SegmentFlow* flow,
    const scalar DT
)
{
    //- The reaction of the next fibre step of DT, linear in the solved U
    //  (docs/model.md 13.3): per segment (mass m, drag resistance a, body
    //  and external force G, velocity v) relaxing from v towards U + G/a
    //  with tau = m/a over DT, its drag impulse over DT is
    //      J = m (1 - exp(-DT/tau)) (U + G/a - v) - G DT
    //  and the fluid's -J/DT = -K U + [K (v - G/a) + G], K = m (1 -
    //  exp(-DT/tau))/DT: C += K, E += K (v - G/a) + G. a: the largest
    //  eigenvalue of A (an over-estimate keeps the scheme free of
    //  overshoot): viscous max(aY, aY + aXmY) (A^v = aY I + aXmY zz, thesis
    //  2.11) plus dynamic kA |P_perp (u - v)| (A^I = kA v_perp P_perp,
    //  2.17; u the flow sampled at the segment for the last sub-step).
    //  Into Enew_, Cnew_ at the cells of the centres (of the last sample);
    //  the segments in other processors' parts: sent there (finishPredict)
    vectorField& E = Enew_;
    scalarField& C = Cnew_;
    const label me = Pstream::myProcNo();
    List<DynamicList<label>>& rc = predCells_;
    List<DynamicList<vector>>& rE = predE_;
    List<DynamicList<scalar>>& rC = predC_;
    {
        const labelUList& procs = s.procs();
        const label N = s.nSegments();
        const label nF = s.nFibers();
        const std::vector<foamfiber::SegmentConstants>& c = s.constants();
        const foamfiber::ForceTerms& t = s.options().terms;
        const foamfiber::Vec3* Fext = s.externalForce();
        const labelUList& cells = s.cells();
        for (label f = 0; f < nF; ++f)
        {
            if (s.status()[f] == fiberSet::STUCK)
            {
                continue;
            }
            for (label i = 0; i < N; ++i)
            {
                const label k = f*N + i;
                const label celli = cells[k];
                const foamfiber::SegmentConstants& ci = c[i];
                const vector v(s.v()[k](0), s.v()[k](1), s.v()[k](2));
                scalar a = 0;
                if (t.viscousDrag)
                {
                    a += max(ci.aY, ci.aY + ci.aXmY);
                }
                if (t.dynamicDrag && flow)
                {
                    const vector z(s.z()[k](0), s.z()[k](1), s.z()[k](2));
                    const foamfiber::Vec3& uk = flow[k].u;
                    const vector rel(vector(uk(0), uk(1), uk(2)) - v);
                    a += ci.kA*mag(rel - (rel & z)*z);
                }
                if (!(a > 0) || !(ci.m > 0))
                {
                    continue;   // no drag: no coupling
                }
                vector G(Zero);
                if (t.gravity)
                {
                    G += vector
                    (
                        ci.bodyForce(0), ci.bodyForce(1), ci.bodyForce(2)
                    );
                }
                if (Fext)
                {
                    G += vector(Fext[i](0), Fext[i](1), Fext[i](2));
                }
                const scalar K = ci.m*(-std::expm1(-DT*a/ci.m))/DT;
                const vector Ek(K*(v - G/a) + G);
                const label p = procs.empty() ? me : procs[k];
                if (p == me)
                {
                    C[celli] += K;
                    E[celli] += Ek;
                }
                else
                {
                    rc[p].append(celli);
                    rE[p].append(Ek);
                    rC[p].append(K);
                }
            }
        }
    }
}


void Foam::fiberCoupling::startPredict()
{
    Enew_ = Zero;
    Cnew_ = Zero;
}


void Foam::fiberCoupling::finishPredict()
{
    if (Pstream::parRun())
    {
        sendBack(predCells_, predE_, &predC_, Enew_, &Cnew_);
    }
    UPred_.primitiveFieldRef() = Enew_;
    UCoeff_.primitiveFieldRef() = Cnew_;
}


void Foam::fiberCoupling::sendBack
(
    List<DynamicList<label>>& cells,
    List<DynamicList<vector>>& vals,
    List<DynamicList<scalar>>* svals,
    vectorField& V,
    scalarField* S
) const
{
    // The reverse of the sampling exchange (docs/parallel.md 7): (cell,
    // value) pairs to the processor holding the cell, summed there in the
    // order of the sending processors
    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
    forAll(cells, p)
    {
        if (p == Pstream::myProcNo())
        {
            continue;
        }
        UOPstream os(p, pBufs);
        os  << cells[p] << vals[p];
        if (svals)
        {
            os  << (*svals)[p];
        }
    }
    pBufs.finishedSends();
    forAll(cells, p)
    {
        if (p == Pstream::myProcNo())
        {
            continue;
        }
        UIPstream is(p, pBufs);
        labelList c(is);
        vectorList v(is);
        forAll(c, i)
        {
            V[c[i]] += v[i];
        }
        if (svals)
        {
            scalarList sv(is);
            forAll(c, i)
            {
                (*S)[c[i]] += sv[i];
            }
        }
        cells[p].clear();
        vals[p].clear();
        if (svals)
        {
            (*svals)[p].clear();
        }
    }
}


void Foam::fiberCoupling::start(const PtrList<fiberSet>& sets)
{
    if (read_ || !implicit_)
    {
        return;     // a restart's source as written; explicit: none yet
    }
    // No flow sampled yet: the viscous drag's part of a only
    startPredict();
    for (const fiberSet& s : sets)
    {
        predictSet(s, nullptr, mesh_.time().deltaTValue());
    }
    finishPredict();
    UTrans_.primitiveFieldRef() = UPred_.primitiveField();
}


void Foam::fiberCoupling::startStep(const bool flowSolved)
{
    if (flowSolved && nBuilt_ == 0)
    {
        // A solved flow step went by without the source: the fibres would
        // act on nothing (their reaction is lost)
        FatalErrorInFunction
            << "Fibre cloud " << cloudName_ << ": coupling { type twoWay; }"
            << " but the flow step to time " << mesh_.time().timeName()
            << " was solved without the fibres' source: fiberIcoFoam adds"
            << " it to its U equation; another solver needs the fvOption"
            << nl << "    fibres { type fiberCloudSource; libs"
            << " (\"libfiberCloud.so\"); cloud " << cloudName_ << "; }" << nl
            << "    in system/fvOptions (or constant/fvOptions); or set"
            << " coupling { type none; } in " << cloudName_ << "Properties"
            << nl << exit(FatalError);
    }
    nBuilt_ = 0;
    D_ = Zero;
    onFibres_ = weight_ = Zero;
}


void Foam::fiberCoupling::deposit
(
    const fiberSet& s,
    const labelUList& cells,
    const labelUList& procs,
    const scalar w
)
{
    //- Per stepped segment k of the sub-step (weight w = dt/DT, the time
    //  average over the flow step; docs/model.md 13.1): D[c_k] -= w F_h,k
    //  (Newton's third law), c_k the cell the centre was sampled in
    const label N = s.nSegments();
    const label nF = s.nFibers();
    const std::vector<foamfiber::Vec3>& Fh = s.fluidForce();
    const std::vector<foamfiber::SegmentConstants>& c = s.constants();
    const foamfiber::ForceTerms& t = s.options().terms;
    const foamfiber::Vec3* Fext = s.externalForce();
    const label me = Pstream::myProcNo();
    for (label f = 0; f < nF; ++f)
    {
        if (s.status()[f] == fiberSet::STUCK)
        {
            continue;       // not stepped: the wall holds it
        }
        for (label i = 0; i < N; ++i)
        {
            const label k = f*N + i;
            const vector F(Fh[k](0), Fh[k](1), Fh[k](2));
            const label p = procs.empty() ? me : procs[k];
            if (p == me)
            {
                D_[cells[k]] -= w*F;
            }
            else
            {
                // Another processor's cell: sent there at endStep
                remoteCells_[p].append(cells[k]);
                remoteD_[p].append(-w*F);
            }
            onFibres_ += w*F;
            // The net weight, for the log (gravity less buoyancy, external)
            const foamfiber::SegmentConstants& ci = c[i];
            if (t.gravity)
            {
                weight_ += w*vector
                (
                    ci.bodyForce(0), ci.bodyForce(1), ci.bodyForce(2)
                );
            }
            if (Fext)
            {
                weight_ += w*vector(Fext[i](0), Fext[i](1), Fext[i](2));
            }
        }
    }
}


void Foam::fiberCoupling::endStep(const volVectorField& U)
{
    if (Pstream::parRun())
    {
        sendBack(remoteCells_, remoteD_, nullptr, D_, nullptr);
    }
    vectorField& UT = UTrans_.primitiveFieldRef();
    if (!implicit_)
    {
        UT = D_;
        inFlight_ = gSum(D_);
        return;
    }
    // P = D - (E - C U): what the last solve's prediction missed, paid
    // back in the next solve with the next prediction
    const vectorField& u = U.primitiveField();
    const scalarField& C = UCoeff_.primitiveField();
    const vectorField& E = UPred_.primitiveField();
    forAll(UT, celli)
    {
        UT[celli] = D_[celli] - (E[celli] - C[celli]*u[celli]);
    }
    inFlight_ = gSum(UT);
    finishPredict();
    UT += UPred_.primitiveField();
}


Foam::tmp<Foam::fvVectorMatrix> Foam::fiberCoupling::SU
(
    const volVectorField& U
)
{
    //- S = UTrans/(rho V) - fvm::Sp(UCoeff/(rho V), U) (the kinematic
    //  equation: divided by rho); explicit: UTrans/(rho V)
    tmp<fvVectorMatrix> tS
    (
        new fvVectorMatrix(U, dimVolume*dimVelocity/dimTime)
    );
    fvVectorMatrix& S = tS.ref();
    // fvMatrix: a source term +s of the equation is source() -= V s (here
    // V s = UTrans/rho); a term +sp U is diag() += V sp
    S.source() -= UTrans_.primitiveField()/rho_;
    if (implicit_)
    {
        S.diag() -= UCoeff_.primitiveField()/rho_;
    }
    ++nBuilt_;
    return tS;
}


void Foam::fiberCoupling::log() const
{
    // tests/test_coupling.py reads this line. The force on the fluid from
    // the cells, the force on the fibres from the segments: equal and
    // opposite to round-off
    const vector onFluid = gSum(D_);
    const vector onFibres = returnReduce(onFibres_, sumOp<vector>());
    const vector weight = returnReduce(weight_, sumOp<vector>());
    Info<< cloudName_ << ": coupling: force of the fibres on the fluid "
        << onFluid << " N, of the fluid on the fibres " << onFibres
        << " N (sum " << (onFluid + onFibres) << "), fibres' net weight "
        << weight << " N, "
        << (implicit_ ? "prediction's correction" : "source")
        << " in flight " << inFlight_ << " N" << endl;
}


void Foam::fiberCoupling::writeFields() const
{
    // Into the time folder of the write time (the fields' instance is the
    // construction time: set it to the time written)
    const word t = mesh_.time().timeName();
    for (const regIOobject* f : {
        static_cast<const regIOobject*>(&UTrans_),
        static_cast<const regIOobject*>(&UCoeff_),
        static_cast<const regIOobject*>(&UPred_)
    })
    {
        regIOobject& io = const_cast<regIOobject&>(*f);
        io.instance() = t;
        if (!io.write())
        {
            FatalErrorInFunction
                << "Cannot write " << io.objectPath() << exit(FatalError);
        }
    }
}


// ************************************************************************* //
