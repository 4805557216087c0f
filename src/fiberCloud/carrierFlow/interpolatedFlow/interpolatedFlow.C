/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "interpolatedFlow.H"
#include "fvcGrad.H"
#include "interpolationCellPoint.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace carrierFlows
{
    defineTypeNameAndDebug(interpolated, 0);
    addToRunTimeSelectionTable(carrierFlow, interpolated, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::carrierFlows::interpolated::interpolated
(
    const dictionary& dict,
    const volVectorField& U
)
:
    carrierFlow(dict, U),
    frozen_(dict.getOrDefault<bool>("frozen", false)),
    UScheme_("cellPoint"),
    gradUScheme_(word::null),
    built_(false),
    gradUPtr_(),
    UInterp_(),
    gradUInterp_()
{
    fiberInput::checkKeywords
    (
        dict,
        wordList({"type", "frozen", "interpolationSchemes"})
    );

    if (dict.found("interpolationSchemes"))
    {
        const dictionary& schemes = dict.subDict("interpolationSchemes");
        fiberInput::checkKeywords(schemes, wordList({"U", "grad(U)"}));
        UScheme_ = schemes.getOrDefault<word>("U", UScheme_);
        gradUScheme_ = schemes.getOrDefault<word>("grad(U)", word::null);
    }
    if (gradUScheme_.empty())
    {
        gradUScheme_ = UScheme_;
    }

    // Check the names now (the interpolators are built in update())
    UInterp_ = interpolation<vector>::New(UScheme_, U_);

    Info<< "    interpolation: U " << UScheme_ << ", grad(U) " << gradUScheme_
        << (frozen_ ? ", frozen flow (not solved)" : "") << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::carrierFlows::interpolated::update(const bool needGradient)
{
    // A frozen flow never changes: build the interpolators once
    if (frozen_ && built_ && (gradUInterp_.valid() || !needGradient))
    {
        return;
    }
    built_ = true;

    // Interpolators cache point values of the field: rebuild them for the
    // new flow (cellPoint interpolates cell values to points once here)
    UInterp_.clear();
    UInterp_ = interpolation<vector>::New(UScheme_, U_);

    if (needGradient)
    {
        gradUInterp_.clear();
        if (gradUPtr_.valid())
        {
            gradUPtr_() = fvc::grad(U_);
        }
        else
        {
            gradUPtr_.reset(new volTensorField("grad(U)", fvc::grad(U_)));
        }
        gradUInterp_ = interpolation<tensor>::New(gradUScheme_, gradUPtr_());
    }
    else
    {
        gradUInterp_.clear();
        gradUPtr_.clear();
    }
}


void Foam::carrierFlows::interpolated::sample
(
    const label n,
    const foamfiber::Vec3* x,
    const label* cells,
    foamfiber::SegmentFlow* flow
) const
{
    // cellPoint for both fields: find the tetrahedron and its weights once
    // per centre and use them for U and grad(U)
    typedef interpolationCellPoint<vector> cpVector;
    typedef interpolationCellPoint<tensor> cpTensor;
    const cpVector* cpU = dynamic_cast<const cpVector*>(UInterp_.get());
    const cpTensor* cpG =
        gradUInterp_.valid()
      ? dynamic_cast<const cpTensor*>(gradUInterp_.get())
      : nullptr;
    const fvMesh& mesh = U_.mesh();

    for (label i = 0; i < n; ++i)
    {
        const vector p(x[i](0), x[i](1), x[i](2));
        vector u;
        tensor gU(Zero);
        if (cpU && (cpG || !gradUInterp_.valid()))
        {
            const cellPointWeight cpw(mesh, p, cells[i]);
            u = cpU->interpolate(cpw);
            if (cpG)
            {
                gU = cpG->interpolate(cpw);
            }
        }
        else
        {
            u = UInterp_->interpolate(p, cells[i]);
            if (gradUInterp_.valid())
            {
                gU = gradUInterp_->interpolate(p, cells[i]);
            }
        }
        flow[i].u << u.x(), u.y(), u.z();

        if (gradUInterp_.valid())
        {
            // OpenFOAM's grad(U) is (grad U)_ba = dU_a/dx_b: G = (grad U)^T
            foamfiber::Mat3 G;
            G <<
                gU.xx(), gU.yx(), gU.zx(),
                gU.xy(), gU.yy(), gU.zy(),
                gU.xz(), gU.yz(), gU.zz();
            flow[i].E = 0.5*(G + G.transpose());
            flow[i].Omega <<
                0.5*(G(2, 1) - G(1, 2)),
                0.5*(G(0, 2) - G(2, 0)),
                0.5*(G(1, 0) - G(0, 1));
        }
    }
}


// ************************************************************************* //
