/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The registration list of the force terms (docs/model.md section 4):
    every term once, in the order its contributions are summed, with its
    dictionary name (the word in 'forces (...)'), its type (the struct of
    terms/<name>.hxx) and whether it is selected by default.

    Two parts:
    - FOAMFIBER_FORCE_TERMS(X), a macro X-list (include guard): ForceTerms
      (fiberTypes.hpp) has one bool per entry, the dictionary reading
      (fiberSetTerms.C) and the core driver's scene file loop over it;
      FOAMFIBER_FORCE_TERM_COEFFS(C) lists the scalar coefficients of the
      terms (ForceTerms gets one double each, read from the fibre-set
      dictionary, >= 0).
    - With FOAMFIBER_TERM_BODIES defined: the term structs (terms/<name>.hxx,
      templated on the lane type) and Terms, the compile-time list the step
      loops over (fiberStepper.cpp for the scalar and coupled steps,
      fiberBlockKernel.hxx for the SIMD lanes). This part has no include
      guard: it is included inside the namespace of each kernel copy
      (the AVX2 copy under its function target).

    Adding a term: terms/<name>.hxx, one line in FOAMFIBER_FORCE_TERMS
    (and in FOAMFIBER_FORCE_TERM_COEFFS for a coefficient), one #include
    below; and its term in the numpy reference (reference/_model.py).

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_forceTermList_hxx
#define foamfiber_forceTermList_hxx

//- X(dictionaryName, Type, selectedByDefault), in summation order.
//  viscousDrag must stay first: it sets the coefficients (terms/viscousDrag.hxx);
//  correlationDrag second: it raises viscousDrag's to the finite-Re drag
#define FOAMFIBER_FORCE_TERMS(X)                                              \
    X(viscousDrag, ViscousDrag, true)                                         \
    X(correlationDrag, CorrelationDrag, false)                                \
    X(dynamicDrag, DynamicDrag, false)                                        \
    X(strainTorque, StrainTorque, true)                                       \
    X(gravity, Gravity, false)                                                \
    X(externalForce, ExternalForce, false)                                    \
    X(externalTorque, ExternalTorque, false)

//- C(term, coefficient, default): a scalar coefficient (>= 0) of a term, a
//  keyword of the fibre-set dictionary (fiberSetTerms.C)
#define FOAMFIBER_FORCE_TERM_COEFFS(C)                                        \
    C(dynamicDrag, cD, 1.0)

#endif


#ifdef FOAMFIBER_TERM_BODIES

#include "termBase.hxx"
#include "viscousDrag.hxx"
#include "correlationDrag.hxx"
#include "dynamicDrag.hxx"
#include "strainTorque.hxx"
#include "gravity.hxx"
#include "externalForce.hxx"
#include "externalTorque.hxx"

//- The terms of FOAMFIBER_FORCE_TERMS, in order
#define FOAMFIBER_TERM_TYPE(name, Type, def) Type,
typedef TermList<FOAMFIBER_FORCE_TERMS(FOAMFIBER_TERM_TYPE) TermEnd> Terms;
#undef FOAMFIBER_TERM_TYPE

#endif

// ************************************************************************* //
