/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Cox's equivalent spheroid and the Kim & Karrila resistance functions
    (thesis 2.7-2.8, 2.3.1; docs/model.md section 3).

SourceFiles
    resistanceFunctions.cpp

\*---------------------------------------------------------------------------*/

#include "resistanceFunctions.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace foamfiber
{

namespace
{

std::string formatNumber(double x)
{
    std::ostringstream os;
    os.precision(10);
    os << x;
    return os.str();
}

} // End anonymous namespace


double coxAspectRatioLimit()
{
    return std::exp(1.24*1.24);
}


void checkCoxValidity(double rc)
{
    const double limit = coxAspectRatioLimit();
    if (!(rc >= limit) || !std::isfinite(rc))
    {
        throw std::invalid_argument
        (
            "segment aspect ratio l/d = " + formatNumber(rc)
          + " is outside the validity range of Cox's equivalent spheroid"
            " r_e = 1.24 r_c/sqrt(ln r_c): l/d must be >= exp(1.24^2) = "
          + formatNumber(limit)
        );
    }
}


double coxEquivalentAspectRatio(double rc)
{
    if (!(rc > 1.0) || !std::isfinite(rc))
    {
        throw std::invalid_argument
        (
            "cylinder aspect ratio r_c = " + formatNumber(rc)
          + ": Cox's relation r_e = 1.24 r_c/sqrt(ln r_c) needs r_c > 1"
            " (and is valid only for r_c >= exp(1.24^2) = "
          + formatNumber(coxAspectRatioLimit()) + ")"
        );
    }
    return 1.24*rc/std::sqrt(std::log(rc));
}


EquivalentSpheroid equivalentSpheroid(double l, double d)
{
    EquivalentSpheroid s;
    s.rc = l/d;
    checkCoxValidity(s.rc);
    s.re = coxEquivalentAspectRatio(s.rc);
    s.oneMinusE2 = 1.0/(s.re*s.re);
    s.e = std::sqrt(1.0 - s.oneMinusE2);
    return s;
}


ResistanceFunctions resistanceFunctions
(
    const double e,
    const double oneMinusE2,
    const double re
)
{
    const double e2 = e*e;
    double a1;
    double g;

    if (e <= 0.5)
    {
        // g = sum_{k>=0} e^{2k}/(2k+3), a1 = 1 + e^2 g: no cancellation
        g = 0;
        double p = 1;
        for (int k = 0; k < 200; ++k)
        {
            const double term = p/(2*k + 3);
            g += term;
            if (term <= 0.25*std::numeric_limits<double>::epsilon()*g)
            {
                break;
            }
            p *= e2;
        }
        a1 = 1.0 + e2*g;
    }
    else
    {
        // atanh(e) = ln((1 + e) r_e): no loss as e -> 1
        const double atanhE = std::log((1.0 + e)*re);
        a1 = atanhE/e;
        g = (atanhE - e)/(e2*e);
    }

    ResistanceFunctions f;
    f.XA = (4.0/3.0)/(g + a1);
    f.YA = (8.0/3.0)/(3.0*a1 - g);
    f.XC = (2.0/3.0)*oneMinusE2/(a1 - g);
    f.YC = (2.0/3.0)*(2.0 - e2)/(g + a1);
    f.YH = (2.0/3.0)*e2/(g + a1);
    return f;
}


ResistanceFunctions resistanceFromEccentricity(double e)
{
    if (!(e >= 0.0 && e < 1.0))
    {
        throw std::invalid_argument
        (
            "eccentricity e = " + formatNumber(e) + " must be in [0, 1)"
        );
    }
    const double oneMinusE2 = (1.0 - e)*(1.0 + e);
    return resistanceFunctions(e, oneMinusE2, 1.0/std::sqrt(oneMinusE2));
}


ResistanceFunctions resistanceFromSpheroidAspectRatio(double re)
{
    if (!(re >= 1.0) || !std::isfinite(re))
    {
        throw std::invalid_argument
        (
            "spheroid aspect ratio r_e = " + formatNumber(re)
          + " must be >= 1 and finite"
        );
    }
    const double oneMinusE2 = 1.0/(re*re);
    return resistanceFunctions(std::sqrt(1.0 - oneMinusE2), oneMinusE2, re);
}


ResistanceFunctions cylinderResistance(double l, double d)
{
    const EquivalentSpheroid s = equivalentSpheroid(l, d);
    return resistanceFunctions(s.e, s.oneMinusE2, s.re);
}

} // End namespace foamfiber

// ************************************************************************* //
