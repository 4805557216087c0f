/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The regime check (docs/model.md section 16): per set the largest
    segment Reynolds number, the Stokes number, the fibre step over the
    segment response time and, with elastic joints, the bending ratio; a
    warning naming the term a set would need when its drag model is used
    outside its range.

\*---------------------------------------------------------------------------*/

#include "fiberCloud.H"

// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::fiberCloud::regime Foam::fiberCloud::setRegime
(
    const fiberSet& s,
    const scalar dt
) const
{
    regime g;
    const foamfiber::ModelOptions& o = s.options();
    const std::vector<foamfiber::SegmentConstants>& c = s.constants();

    // Re_s = d |u - v|/nu at the segment centres (docs/model.md section 8),
    // as the step left it
    g.maxRe = 0;
    for (const double re : s.Re())
    {
        g.maxRe = max(g.maxRe, re);
    }

    // The largest strain rate |E| = sqrt(2 E:E) (gammadot in simple shear)
    // of the flow sampled at the segment centres of the last sub-step
    const label nSeg = s.r().size();
    const std::vector<foamfiber::SegmentFlow>& flow = work_[s.index()].flow;
    scalar maxStrain = 0;
    for (label k = 0; k < nSeg && k < label(flow.size()); ++k)
    {
        maxStrain = max(maxStrain, std::sqrt(2*flow[k].E.squaredNorm()));
    }

    // tau = m/(3 pi eta l Y^A): the Stokes response time of a segment to
    // a normal slip (the longest of the two directions for slender
    // segments); St = tau_max |E|_max; dt/tau_min with minResponseTime
    // (A^v's largest eigenvalue)
    g.tauMax = -1;
    if (o.terms.viscousDrag)
    {
        for (const foamfiber::SegmentConstants& ci : c)
        {
            g.tauMax = max(g.tauMax, ci.m/min(ci.aY, ci.aY + ci.aXmY));
        }
    }
    g.maxRe = returnReduce(g.maxRe, maxOp<scalar>());
    maxStrain = returnReduce(maxStrain, maxOp<scalar>());
    g.strain = maxStrain;
    g.stokes = g.tauMax > 0 ? g.tauMax*maxStrain : -1;
    const scalar tauMin = s.minResponseTime();
    g.dtOverTau = tauMin > 0 ? dt/tauMin : -1;

    // S = E I_a/(eta |E| L^4), I_a = pi d^4/64, L the contour length
    // (docs/model.md 9.10), with elastic joints and a strain
    g.bending = -1;
    if (o.elastic.active && maxStrain > 0 && o.fluid.eta() > 0 && !c.empty())
    {
        scalar L = 0, dMin = GREAT;
        for (const foamfiber::SegmentConstants& ci : c)
        {
            L += ci.l;
            dMin = min(dMin, ci.d);
        }
        const scalar Ia = constant::mathematical::pi*pow4(dMin)/64;
        g.bending = o.elastic.E*Ia/(o.fluid.eta()*maxStrain*pow4(L));
    }
    return g;
}


void Foam::fiberCloud::checkRegime(const scalar dt, const bool report) const
{
    if (regimeWarned_.size() != std::size_t(sets_.size()))
    {
        regimeWarned_.assign(sets_.size(), false);
    }
    for (const fiberSet& s : sets_)
    {
        const foamfiber::ForceTerms& t = s.options().terms;
        if (!t.viscousDrag)
        {
            continue;
        }
        const regime g = setRegime(s, dt);

        // The drag model's range: Stokes (viscousDrag) Re_s < 1; the
        // cylinder correlations (correlationDrag) Re_n < 2e5 (White's fit)
        const scalar reMax = t.correlationDrag ? 2e5 : 1;
        const bool outside = g.maxRe > reMax;
        if (report || (outside && !regimeWarned_[s.index()]))
        {
            Info<< name_ << ": regime of set " << s.name() << ": max Re_s "
                << g.maxRe << ", Stokes number " << g.stokes
                << " (tau |E|, tau " << g.tauMax << " s, |E| " << g.strain
                << " 1/s), dt/tau " << g.dtOverTau;
            if (g.bending >= 0)
            {
                Info<< ", bending ratio " << g.bending;
            }
            Info<< endl;
        }
        if (outside && !regimeWarned_[s.index()])
        {
            regimeWarned_[s.index()] = true;
            if (t.correlationDrag)
            {
                WarningInFunction
                    << "Fibre set " << s.name() << ": segment Reynolds number"
                    << " Re_s up to " << g.maxRe << ", above " << reMax
                    << " where the cylinder correlations of correlationDrag"
                    << " hold (docs/model.md section 14)" << endl;
            }
            else
            {
                WarningInFunction
                    << "Fibre set " << s.name() << ": segment Reynolds number"
                    << " Re_s up to " << g.maxRe << ", above " << reMax
                    << " where the Stokes drag of viscousDrag holds"
                    << (t.dynamicDrag ? " (dynamicDrag's constant cD is no"
                        " cylinder correlation)" : "")
                    << ": use the finite-Re drag, forces (viscousDrag"
                    << " correlationDrag ...) without dynamicDrag"
                    << " (docs/model.md sections 14, 16)" << endl;
            }
        }
    }
}


// ************************************************************************* //
