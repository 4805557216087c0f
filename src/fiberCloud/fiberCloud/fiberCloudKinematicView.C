/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloudKinematicView.H"
#include "fiberCloud.H"
#include "volFields.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(fiberCloudKinematicView, 0);
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloudKinematicView::notProvided(const char* what) const
{
    FatalErrorInFunction
        << "The fibre cloud " << name() << " provides no " << what
        << " field: it is one-way coupled (no Eulerian fields of the"
        << " dispersed phase); only the cloud totals (number, mass, momentum,"
        << " kinetic energy, diameters) are available, as cloudInfo reports"
        << exit(FatalError);
    std::abort();
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberCloudKinematicView::fiberCloudKinematicView
(
    const IOobject& io,
    const fiberCloud& cloud
)
:
    regIOobject(io),
    kinematicCloud(),
    cloud_(cloud)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::fiberCloudKinematicView::nParcels() const
{
    return cloud_.nFibers();
}


Foam::scalar Foam::fiberCloudKinematicView::massInSystem() const
{
    scalar m = 0;
    for (const fiberSet& s : cloud_.sets())
    {
        scalar mFibre = 0;
        for (const foamfiber::SegmentConstants& c : s.constants())
        {
            mFibre += c.m;
        }
        m += s.nFibers()*mFibre;
    }
    return m;
}


Foam::vector Foam::fiberCloudKinematicView::linearMomentumOfSystem() const
{
    vector p(Zero);
    for (const fiberSet& s : cloud_.sets())
    {
        const label N = s.nSegments();
        for (std::size_t k = 0; k < s.v().size(); ++k)
        {
            const scalar m = s.constants()[k % N].m;
            p += m*vector(s.v()[k](0), s.v()[k](1), s.v()[k](2));
        }
    }
    return p;
}


Foam::scalar Foam::fiberCloudKinematicView::linearKineticEnergyOfSystem() const
{
    scalar e = 0;
    for (const fiberSet& s : cloud_.sets())
    {
        const label N = s.nSegments();
        for (std::size_t k = 0; k < s.v().size(); ++k)
        {
            e += 0.5*s.constants()[k % N].m*s.v()[k].squaredNorm();
        }
    }
    return e;
}


Foam::scalar Foam::fiberCloudKinematicView::Dij
(
    const label i,
    const label j
) const
{
    scalar si = 0, sj = 0;
    for (const fiberSet& s : cloud_.sets())
    {
        for (const foamfiber::FiberParams& p : s.params())
        {
            si += s.nFibers()*std::pow(p.d, i);
            sj += s.nFibers()*std::pow(p.d, j);
        }
    }
    reduce(si, sumOp<scalar>());
    reduce(sj, sumOp<scalar>());
    return sj > 0 && i != j ? std::pow(si/sj, 1.0/(i - j)) : 0;
}


Foam::scalar Foam::fiberCloudKinematicView::Dmax() const
{
    scalar d = 0;
    for (const fiberSet& s : cloud_.sets())
    {
        if (s.nFibers())
        {
            for (const foamfiber::FiberParams& p : s.params())
            {
                d = max(d, p.d);
            }
        }
    }
    return returnReduce(d, maxOp<scalar>());
}


const Foam::tmp<Foam::volScalarField>
Foam::fiberCloudKinematicView::vDotSweep() const
{
    notProvided("vDotSweep");
}


const Foam::tmp<Foam::volScalarField>
Foam::fiberCloudKinematicView::theta() const
{
    notProvided("theta (volume fraction)");
}


const Foam::tmp<Foam::volScalarField>
Foam::fiberCloudKinematicView::alpha() const
{
    notProvided("alpha (volume fraction)");
}


const Foam::tmp<Foam::volScalarField>
Foam::fiberCloudKinematicView::rhoEff() const
{
    notProvided("rhoEff (effective density)");
}


// ************************************************************************* //
