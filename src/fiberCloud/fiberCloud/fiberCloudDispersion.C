/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The dispersion phase of the fibre cloud (docs/model.md 15; issue 23):
    per fibre of a set with dispersion stochastic, one eddy at a time
    (coherent over the fibre), k and epsilon sampled at the cell of the
    fibre's segment 0, the eddies advanced over the sub-step by the core
    (fiberMath/turbulentDispersion.hpp: lives carried across steps, the
    step's time mean of the eddy velocities) and that mean added to the
    sampled fluid velocity u of every segment of the fibre (strain and
    vorticity unchanged). A set without it: nothing computed.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"
#include "fvMesh.H"
#include "turbulentDispersion.hpp"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberCloud::startDispersion()
{
    for (const fiberSet& s : sets_)
    {
        if (!s.dispersion().active())
        {
            continue;
        }
        if (!turbulence_.valid())
        {
            turbulence_.reset
            (
                new fiberTurbulence
                (
                    mesh_, setDictionary(dictPtr_(), s.name()), s.name(),
                    flow_->solveFlow()
                )
            );
        }
        Info<< "    Dispersion of set " << s.name() << ": stochastic eddies,"
            << " CT " << s.dispersion().CT << ", seed "
            << s.dispersion().seed << "; " << turbulence_->source().c_str()
            << nl << endl;
    }
}


void Foam::fiberCloud::dispersionPhase(const scalar dt)
{
    if (!turbulence_.valid())
    {
        return;
    }
    const label me = Pstream::myProcNo();
    const bool par = exchange_.valid();
    for (fiberSet& s : sets_)
    {
        const fiberDispersionSettings& ds = s.dispersion();
        if (!ds.active())
        {
            continue;
        }
        setWork& w = work(s);
        const label N = s.nSegments();
        const label nF = s.nFibers();
        w.eddyMean.assign(nF, foamfiber::Vec3::Zero());
        // The eddies of different sets are independent: the set's index in
        // the high 32 bits of the fibre's key
        const std::uint64_t setKey = std::uint64_t(s.index()) << 32;
        for (label f = 0; f < nF; ++f)
        {
            if (s.status()[f] == fiberSet::STUCK)
            {
                continue;
            }
            // The cell of segment 0 (in parallel: of the first segment held
            // here, a limit of docs/model.md 15)
            label c = -1;
            for (label k = f*N; k < (f + 1)*N && c < 0; ++k)
            {
                if (!par || s.procs()[k] == me)
                {
                    c = s.cells()[k];
                }
            }
            scalar kt = 0, eps = 0;
            if (c >= 0)
            {
                turbulence_->values(c, kt, eps);
            }
            foamfiber::dispersion::EddyState e;
            const foamfiber::Vec3& u = s.eddyU()[f];
            e.u[0] = u(0);
            e.u[1] = u(1);
            e.u[2] = u(2);
            e.life = s.eddyLife()[f];
            e.n = std::uint64_t(s.eddyN()[f]);
            double um[3];
            foamfiber::dispersion::advance
            (
                std::uint64_t(ds.seed),
                setKey | std::uint64_t(s.fiberIds()[f]),
                kt, eps, ds.CT, dt, e, um
            );
            s.eddyU()[f] << e.u[0], e.u[1], e.u[2];
            s.eddyLife()[f] = e.life;
            s.eddyN()[f] = label(e.n);
            w.eddyMean[f] << um[0], um[1], um[2];
        }
        addEddies(s, w.flow);
    }
}


void Foam::fiberCloud::addEddies
(
    fiberSet& s,
    std::vector<foamfiber::SegmentFlow>& flow
)
{
    if (!turbulence_.valid() || !s.dispersion().active())
    {
        return;
    }
    const setWork& w = work(s);
    const label N = s.nSegments();
    const label nF = s.nFibers();
    for (label f = 0; f < nF; ++f)
    {
        for (label k = f*N; k < (f + 1)*N; ++k)
        {
            flow[k].u += w.eddyMean[f];
        }
    }
}


// ************************************************************************* //
