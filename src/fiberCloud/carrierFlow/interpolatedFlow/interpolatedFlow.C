/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "interpolatedFlow.H"
#include "fvcGrad.H"
#include "volPointInterpolation.H"
#include "dictionaryChecks.H"
#include "addToRunTimeSelectionTable.H"
#include "addToMemberFunctionSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace carrierFlows
{
    defineTypeNameAndDebug(interpolated, 0);
    addToRunTimeSelectionTable(carrierFlow, interpolated, dictionary);
    addToMemberFunctionSelectionTable
    (
        carrierFlow, interpolated, check, dictionary
    );
}
}


// * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

// The scheme name of entry interpolationSchemes.<key> (default deflt),
// checked against OpenFOAM's run-time selection table of interpolation<Type>
template<class Type>
Foam::word readScheme
(
    const Foam::dictionary& schemes,
    const Foam::word& key,
    const Foam::word& deflt
)
{
    using namespace Foam;
    const word name = fiberInput::getOrDefault<word>(schemes, key, deflt);
    const auto& table = *interpolation<Type>::dictionaryConstructorTablePtr_;
    if (!table.found(name))
    {
        FatalIOErrorInEntry(schemes, key)
            << "Entry 'flow.interpolationSchemes." << key << "': unknown"
            << " interpolation scheme '" << name << "'" << nl
            << "    Valid schemes: " << flatOutput(table.sortedToc()) << nl
            << exit(FatalIOError);
    }
    return name;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

void Foam::carrierFlows::interpolated::check(const dictionary& dict)
{
    word UScheme, gradUScheme;
    readSchemes(dict, UScheme, gradUScheme);
}


void Foam::carrierFlows::interpolated::readSchemes
(
    const dictionary& dict,
    word& UScheme,
    word& gradUScheme
)
{
    fiberInput::checkKeywords
    (
        dict,
        wordList({"type", "frozen", "interpolationSchemes", "fastCellPoint"})
    );
    fiberInput::getOrDefault<bool>(dict, "frozen", false);
    fiberInput::getOrDefault<bool>(dict, "fastCellPoint", true);

    UScheme = "cellPoint";
    gradUScheme = word::null;
    if (dict.found("interpolationSchemes"))
    {
        const dictionary& schemes = dict.subDict("interpolationSchemes");
        fiberInput::checkKeywords(schemes, wordList({"U", "grad(U)"}));
        UScheme = readScheme<vector>(schemes, "U", UScheme);
        if (schemes.found("grad(U)"))
        {
            gradUScheme = readScheme<tensor>(schemes, "grad(U)", UScheme);
        }
    }
    if (gradUScheme.empty())
    {
        gradUScheme = UScheme;
        // The default for grad(U) must be a tensor scheme too
        if (!interpolation<tensor>::dictionaryConstructorTablePtr_->found(UScheme))
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'flow.interpolationSchemes.U' = " << UScheme
                << ": no tensor interpolation of that name for grad(U);"
                << " give 'grad(U)' too" << nl << exit(FatalIOError);
        }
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
    frozen_(fiberInput::getOrDefault<bool>(dict, "frozen", false)),
    UScheme_("cellPoint"),
    gradUScheme_(word::null),
    built_(false),
    gradUPtr_(),
    UInterp_(),
    gradUInterp_(),
    cellPoint_(false),
    cell_(false),
    locator_(nullptr),
    pointU_(),
    pointGradU_()
{
    // Every rule that needs no mesh (check)
    readSchemes(dict, UScheme_, gradUScheme_);

    // The interpolators are built in update()
    UInterp_ = interpolation<vector>::New(UScheme_, U_);
    cellPoint_ =
        UScheme_ == "cellPoint" && gradUScheme_ == "cellPoint"
     && fiberInput::getOrDefault<bool>(dict, "fastCellPoint", true);
    cell_ =
        UScheme_ == "cell" && gradUScheme_ == "cell"
     && fiberInput::getOrDefault<bool>(dict, "fastCellPoint", true);
    if (cellPoint_)
    {
        locator_ = &meshLocator::New(U_.mesh());
    }

    Info<< "    interpolation: U " << UScheme_ << ", grad(U) " << gradUScheme_
        << (frozen_ ? ", frozen flow (not solved)" : "") << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::carrierFlows::interpolated::update(const bool needGradient)
{
    // A frozen flow never changes: build the interpolators once
    const bool haveGradient =
        cellPoint_ ? pointGradU_.valid()
      : cell_ ? gradUPtr_.valid()
      : gradUInterp_.valid();
    if (frozen_ && built_ && (haveGradient || !needGradient))
    {
        return;
    }
    built_ = true;

    if (needGradient)
    {
        if (gradUPtr_.valid())
        {
            gradUPtr_() = fvc::grad(U_);
        }
        else
        {
            gradUPtr_.reset(new volTensorField("grad(U)", fvc::grad(U_)));
        }
    }
    else
    {
        gradUPtr_.clear();
    }

    if (cellPoint_)
    {
        // Point values once per flow step (as interpolationCellPoint does)
        const volPointInterpolation& vpi = volPointInterpolation::New(U_.mesh());
        pointU_.reset(vpi.interpolate(U_).ptr());
        pointGradU_.clear();
        if (needGradient)
        {
            pointGradU_.reset(vpi.interpolate(gradUPtr_()).ptr());
        }
        return;
    }
    if (cell_)
    {
        // The cell values of U and grad(U)
        return;
    }

    // Any other scheme: OpenFOAM's interpolation classes
    UInterp_.clear();
    UInterp_ = interpolation<vector>::New(UScheme_, U_);
    gradUInterp_.clear();
    if (needGradient)
    {
        gradUInterp_ = interpolation<tensor>::New(gradUScheme_, gradUPtr_());
    }
}


void Foam::carrierFlows::interpolated::sample
(
    const label n,
    const foamfiber::Vec3* x,
    const label* cells,
    segmentLocation* locs,
    foamfiber::SegmentFlow* flow
) const
{
    const bool gradient =
        cellPoint_ ? pointGradU_.valid()
      : cell_ ? gradUPtr_.valid()
      : gradUInterp_.valid();

    const vectorField& Uc = U_.primitiveField();
    const tensorField* gradUc =
        gradUPtr_.valid() ? &gradUPtr_().primitiveField() : nullptr;
    const vectorField* pU = cellPoint_ ? &pointU_().primitiveField() : nullptr;
    const tensorField* pG =
        cellPoint_ && gradient ? &pointGradU_().primitiveField() : nullptr;

    for (label i = 0; i < n; ++i)
    {
        const label celli = cells[i];
        vector u;
        tensor gU(Zero);
        if (cellPoint_)
        {
            // u = w0 U_cell + w1 U_a + w2 U_b + w3 U_c (cellPoint, with the
            // tetrahedron and weights of the segment's location)
            segmentLocation& loc = locs[i];
            if (loc.face < 0)
            {
                const point p(x[i](0), x[i](1), x[i](2));
                locator_->weights
                (
                    p, celli, locator_->pyramidFace(p, celli), loc
                );
            }
            const scalar* w = loc.w;
            const label* t = loc.tri;
            u = w[0]*Uc[celli] + w[1]*(*pU)[t[0]] + w[2]*(*pU)[t[1]]
              + w[3]*(*pU)[t[2]];
            if (gradient)
            {
                gU = w[0]*(*gradUc)[celli] + w[1]*(*pG)[t[0]]
                   + w[2]*(*pG)[t[1]] + w[3]*(*pG)[t[2]];
            }
        }
        else if (cell_)
        {
            // cell: the cell value (interpolationCell)
            u = Uc[celli];
            if (gradient)
            {
                gU = (*gradUc)[celli];
            }
        }
        else
        {
            const point p(x[i](0), x[i](1), x[i](2));
            u = UInterp_->interpolate(p, celli);
            if (gradient)
            {
                gU = gradUInterp_->interpolate(p, celli);
            }
        }
        foamfiber::SegmentFlow& fl = flow[i];
        fl.u << u.x(), u.y(), u.z();

        if (gradient)
        {
            // OpenFOAM's grad(U) is (grad U)_ba = dU_a/dx_b: G = (grad U)^T,
            // E = (G + G^T)/2, Omega = (G32 - G23, G13 - G31, G21 - G12)/2
            const scalar exy = 0.5*(gU.yx() + gU.xy());
            const scalar exz = 0.5*(gU.zx() + gU.xz());
            const scalar eyz = 0.5*(gU.zy() + gU.yz());
            fl.E <<
                gU.xx(), exy, exz,
                exy, gU.yy(), eyz,
                exz, eyz, gU.zz();
            fl.Omega <<
                0.5*(gU.yz() - gU.zy()),
                0.5*(gU.zx() - gU.xz()),
                0.5*(gU.xy() - gU.yx());
        }
    }
}


// ************************************************************************* //
