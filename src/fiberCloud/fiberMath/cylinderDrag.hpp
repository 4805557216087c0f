/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Drag per unit length of a long circular cylinder at finite Reynolds
    number (docs/model.md section 14), for the force term correlationDrag
    (terms/correlationDrag.hxx) and the regime check. OpenFOAM-free.

    Every function returns the dimensionless drag per unit length
        g(Re) = f/(eta u) = Re C(Re)/2,
    f the force per unit length [N/m], u the speed of the component of the
    slip it opposes (normal or tangential to the axis), eta = rho_f nu,
    C = f/(1/2 rho_f u^2 d) the drag coefficient and Re = u d/nu the
    Reynolds number of that component.

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_cylinderDrag_hpp
#define foamfiber_cylinderDrag_hpp

#include <cmath>

namespace foamfiber
{
namespace cylinderDrag
{

//- Euler's constant
const double eulerGamma = 0.57721566490153286;

//- Normal drag, Kaplun (1957) to second order in Lamb's (1911) Oseen
//  parameter eps = 1/(1/2 - gamma - ln(Re/8)):
//      C_n = (8 pi/Re) eps (1 - 0.87 eps^2),  g = 4 pi eps (1 - 0.87 eps^2)
//  (leading term: Lamb's f = 4 pi eta u/(1/2 - gamma - ln(Re/8))); an
//  expansion for Re -> 0, used for Re <= normalKaplunMax. g(0) = 0.
inline double normalKaplun(const double Re)
{
    if (!(Re > 0))
    {
        return 0;
    }
    const double pi = 3.14159265358979323846;
    const double eps = 1.0/(0.5 - eulerGamma - std::log(Re/8.0));
    return 4.0*pi*eps*(1.0 - 0.87*eps*eps);
}

//- Normal drag, White (Viscous Fluid Flow, 1991, the curve fit to the
//  cylinder data for 1 < Re < 2e5): C_n = 1 + 10 Re^(-2/3),
//  g = Re/2 + 5 Re^(1/3); used for Re >= normalWhiteMin
inline double normalWhite(const double Re)
{
    return 0.5*Re + 5.0*std::cbrt(Re);
}

//- The joins of the normal drag: Kaplun up to 0.5, White from 1, between
//  them the power law (straight in log-log) through the two end values
const double normalKaplunMax = 0.5;
const double normalWhiteMin = 1.0;

//- Normal drag per unit length g_n(Re) of the three ranges (continuous:
//  the power law meets both end values)
inline double normal(const double Re)
{
    if (Re <= normalKaplunMax)
    {
        return normalKaplun(Re);
    }
    if (Re >= normalWhiteMin)
    {
        return normalWhite(Re);
    }
    const double gA = normalKaplun(normalKaplunMax);
    const double gB = normalWhite(normalWhiteMin);
    const double p =
        std::log(gB/gA)/std::log(normalWhiteMin/normalKaplunMax);
    return gA*std::pow(Re/normalKaplunMax, p);
}

//- Tangential (axial) drag per unit length, the laminar boundary-layer
//  form C_t = 4 Re^(-1/2) (attributed to Thom by the public fibre solver
//  pm8000/flexfibres, used at Re_t >= 10 there): g_t = 2 Re^(1/2).
//  Below its range the segment keeps its Stokes tangential drag (the
//  term takes the larger of the two, docs/model.md section 14)
inline double tangential(const double Re)
{
    return Re > 0 ? 2.0*std::sqrt(Re) : 0.0;
}

} // End namespace cylinderDrag
} // End namespace foamfiber

#endif

// ************************************************************************* //
