/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Stochastic eddy-interaction model of turbulent dispersion for whole
    fibres (docs/model.md section 15; issue 23). OpenFOAM-free. Selected
    per set (dispersion { type stochastic; }) and called by the cloud's
    dispersion phase (fiberCloud/fiberCloudDispersion.C).

    One eddy at a time per fibre, coherent over the fibre: its velocity u'
    is added to the sampled fluid velocity at every segment. An eddy born
    in turbulence (k, epsilon) has
        u' = sqrt(2k/3) xi,   xi three independent standard normals
             (isotropic: <u'_i u'_i> = 2k, each component 2k/3)
        lifetime tau ~ Exp(T_L), mean T_L = C_T k/epsilon
    (exponential lifetimes: a Poisson renewal of the velocity, whose
    autocorrelation is exp(-s/T_L); so for a fibre that follows the eddy
    velocity D = <u'^2> T_L = (2k/3) T_L per component and the mean-square
    displacement per component is 2 D t for t >> T_L, Taylor 1921).
    C_T = 0.3 by default: T_L = 0.3 k/epsilon, the Lagrangian integral time
    of the k-epsilon estimates (e.g. 2 x 0.15 k/epsilon; Gosman & Ioannides
    1983 use an eddy lifetime of the same order; Fluent's discrete random
    walk C_L = 0.15 for its "time scale constant" relates to T_L/2).
    With omega instead of epsilon: epsilon = C_mu k omega, C_mu = 0.09.

    Independent of the step: the eddy's remaining life is carried across
    steps and sub-steps; a step longer than the remaining life ends that
    eddy and draws the next ones until the step is covered, and the step
    gets the time mean of the eddy velocities over it,
        u'_step = (1/dt) sum_k u'_k dt_k,
    so that the displacement of a fibre that follows the eddies is the
    same for any dt (no zeroing at dt >= T_L, unlike OpenFOAM's
    StochasticDispersionRAS).

    Reproducible: eddy number n of fibre id (global) draws its numbers from
    a counter-based generator keyed by (seed, id, n) (SplitMix64 of the
    key; Steele, Lea & Flood 2014), so the sequence is the same in parallel
    and after a restart that restores (u', remaining life, n).

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_turbulentDispersion_hpp
#define foamfiber_turbulentDispersion_hpp

#include <cmath>
#include <cstdint>

namespace foamfiber
{
namespace dispersion
{

//- The state of a fibre's current eddy (per fibre, written with the cloud)
struct EddyState
{
    double u[3];        //!< eddy velocity u' [m/s]
    double life;        //!< remaining life [s] (<= 0: draw the next eddy)
    std::uint64_t n;    //!< number of eddies drawn so far

    EddyState() : u{0, 0, 0}, life(0), n(0) {}
};

//- SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective mix of
//  64 bits
inline std::uint64_t mix64(std::uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30))*0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27))*0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

//- Uniform number in (0, 1) number j of eddy n of fibre id: the 53 high
//  bits of mix64(mix64(mix64(seed) ^ id) ^ n ... ) plus half a unit
inline double uniform
(
    const std::uint64_t seed,
    const std::uint64_t id,
    const std::uint64_t n,
    const unsigned j
)
{
    const std::uint64_t k = mix64(mix64(mix64(mix64(seed) ^ id) ^ n) ^ j);
    return (double(k >> 11) + 0.5)*(1.0/9007199254740992.0);
}

//- Draw eddy number n of fibre id in (k, epsilon): u' = sqrt(2k/3) xi
//  (Box-Muller: xi_0,1 = sqrt(-2 ln a) (cos, sin)(2 pi b), xi_2 from the
//  second pair), lifetime -T_L ln(c), T_L = C_T k/epsilon
inline void drawEddy
(
    const std::uint64_t seed,
    const std::uint64_t id,
    const std::uint64_t n,
    const double k,
    const double epsilon,
    const double CT,
    double u[3],
    double& life
)
{
    const double pi = 3.14159265358979323846;
    const double sigma = std::sqrt(2.0*k/3.0);
    const double r0 = std::sqrt(-2.0*std::log(uniform(seed, id, n, 0)));
    const double a0 = 2.0*pi*uniform(seed, id, n, 1);
    const double r1 = std::sqrt(-2.0*std::log(uniform(seed, id, n, 2)));
    const double a1 = 2.0*pi*uniform(seed, id, n, 3);
    u[0] = sigma*r0*std::cos(a0);
    u[1] = sigma*r0*std::sin(a0);
    u[2] = sigma*r1*std::cos(a1);
    const double TL = epsilon > 0 ? CT*k/epsilon : 0;
    life = -TL*std::log(uniform(seed, id, n, 4));
}

//- Advance the eddies of fibre id over a step dt in (k, epsilon) and
//  return the time mean of the eddy velocity over the step in uMean.
//  k <= 0 or epsilon <= 0: no turbulence, uMean = 0 (the state is kept)
inline void advance
(
    const std::uint64_t seed,
    const std::uint64_t id,
    const double k,
    const double epsilon,
    const double CT,
    const double dt,
    EddyState& e,
    double uMean[3]
)
{
    uMean[0] = uMean[1] = uMean[2] = 0;
    if (!(k > 0) || !(epsilon > 0) || !(dt > 0))
    {
        return;
    }
    double left = dt;
    // Bounded: a step of many eddy lifetimes draws about dt/T_L eddies
    for (int guard = 0; guard < 100000000; ++guard)
    {
        if (e.life <= 0)
        {
            drawEddy(seed, id, e.n, k, epsilon, CT, e.u, e.life);
            ++e.n;
        }
        const double part = e.life < left ? e.life : left;
        uMean[0] += e.u[0]*part;
        uMean[1] += e.u[1]*part;
        uMean[2] += e.u[2]*part;
        e.life -= part;
        left -= part;
        if (!(left > 0))
        {
            break;
        }
    }
    uMean[0] /= dt;
    uMean[1] /= dt;
    uMean[2] /= dt;
}

} // End namespace dispersion
} // End namespace foamfiber

#endif

// ************************************************************************* //
