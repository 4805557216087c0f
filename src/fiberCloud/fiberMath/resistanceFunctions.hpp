/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Equivalent prolate spheroid of a cylindrical segment (Cox 1971, thesis
    eqs. 2.7-2.8 as corrected in the errata) and the Kim & Karrila resistance
    functions X^A, Y^A, X^C, Y^C, Y^H of a prolate spheroid (thesis 2.3.1),
    evaluated through the a1/g formulation of docs/model.md section 3, which
    is accurate to round-off for every eccentricity in [0, 1).

SourceFiles
    resistanceFunctions.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_resistanceFunctions_hpp
#define foamfiber_resistanceFunctions_hpp

namespace foamfiber
{

//- Dimensionless resistance functions of a prolate spheroid
struct ResistanceFunctions
{
    double XA;
    double YA;
    double XC;
    double YC;
    double YH;

    ResistanceFunctions() : XA(0), YA(0), XC(0), YC(0), YH(0) {}
};


//- Equivalent spheroid of a cylinder of aspect ratio r_c = l/d
struct EquivalentSpheroid
{
    double rc;          //!< cylinder aspect ratio l/d
    double re;          //!< spheroid aspect ratio a/b
    double e;           //!< eccentricity sqrt(1 - 1/r_e^2)
    double oneMinusE2;  //!< 1 - e^2 = 1/r_e^2

    EquivalentSpheroid() : rc(0), re(0), e(0), oneMinusE2(0) {}
};


//- Lower limit of the cylinder aspect ratio for Cox's relation:
//  r_e >= r_c  <=>  r_c >= exp(1.24^2) = 4.6534 (docs/model.md section 3)
double coxAspectRatioLimit();

//- Throws std::invalid_argument, naming the value and the limit
//  exp(1.24^2), unless rc >= exp(1.24^2) (and finite)
//  (docs/model.md section 3, "Validity").
void checkCoxValidity(double rc);

//- Cox's equivalent spheroid aspect ratio (thesis 2.7, errata):
//      r_e = 1.24 r_c / sqrt(ln r_c)
//  (docs/model.md section 3). Throws std::invalid_argument for r_c <= 1
//  (undefined); does not apply the validity limit (see checkCoxValidity).
double coxEquivalentAspectRatio(double rc);

//- Equivalent spheroid of a cylinder of length l and diameter d:
//  r_c = l/d, r_e = 1.24 r_c/sqrt(ln r_c) (2.7), a = l/2, b = a/r_e (2.8),
//  e = sqrt(1 - 1/r_e^2), 1 - e^2 = 1/r_e^2 (docs/model.md section 3).
//  Checks the validity limit (throws std::invalid_argument).
EquivalentSpheroid equivalentSpheroid(double l, double d);

//- Kim & Karrila functions (thesis 2.3.1, docs/model.md section 3) from the
//  eccentricity e, 1 - e^2 and r_e = 1/sqrt(1 - e^2):
//      a1 = atanh(e)/e,   g = (atanh(e) - e)/e^3
//      X^A = (4/3)/(g + a1)            Y^A = (8/3)/(3 a1 - g)
//      X^C = (2/3)(1 - e^2)/(a1 - g)   Y^C = (2/3)(2 - e^2)/(g + a1)
//      Y^H = (2/3) e^2/(g + a1)
//  with g = sum_{k>=0} e^{2k}/(2k+3), a1 = 1 + e^2 g for e <= 0.5 and
//  atanh(e) = ln((1 + e) r_e) for e > 0.5.
ResistanceFunctions resistanceFunctions(double e, double oneMinusE2, double re);

//- As above from e alone (1 - e^2 = (1 - e)(1 + e)); throws
//  std::invalid_argument unless 0 <= e < 1.
ResistanceFunctions resistanceFromEccentricity(double e);

//- As above from the spheroid aspect ratio r_e >= 1: e = sqrt(1 - 1/r_e^2),
//  1 - e^2 = 1/r_e^2; throws std::invalid_argument for r_e < 1.
ResistanceFunctions resistanceFromSpheroidAspectRatio(double re);

//- Resistance functions of the spheroid equivalent to a cylinder (l, d):
//  equivalentSpheroid + resistanceFunctions (throws outside the validity
//  limit).
ResistanceFunctions cylinderResistance(double l, double d);

} // End namespace foamfiber

#endif

// ************************************************************************* //
