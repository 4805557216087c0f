/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "interpolatedFlow.H"
#include "fvcGrad.H"
#include "volPointInterpolation.H"
#include "polyMeshTetDecomposition.H"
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

    Info<< "    interpolation: U " << UScheme_ << ", grad(U) " << gradUScheme_
        << (frozen_ ? ", frozen flow (not solved)" : "") << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::carrierFlows::interpolated::update(const bool needGradient)
{
    // A frozen flow never changes: build the interpolators once
    const bool haveGradient = cellPoint_ ? pointGradU_.valid() : gradUInterp_.valid();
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

    // Any other scheme: OpenFOAM's interpolation classes
    UInterp_.clear();
    UInterp_ = interpolation<vector>::New(UScheme_, U_);
    gradUInterp_.clear();
    if (needGradient)
    {
        gradUInterp_ = interpolation<tensor>::New(gradUScheme_, gradUPtr_());
    }
}


void Foam::carrierFlows::interpolated::cellPointWeights
(
    const point& p,
    const label celli,
    label* hint,
    barycentric& w,
    triFace& tri
) const
{
    const fvMesh& mesh = U_.mesh();
    const scalar tol = SMALL;       // as cellPointWeight::tol
    const scalar cellVolume = mesh.cellVolumes()[celli];

    auto inside = [&](const tetIndices& tetIs) -> bool
    {
        const scalar det = tetIs.tet(mesh).pointToBarycentric(p, w);
        return
            mag(det/cellVolume) > tol
         && w[0] + tol > 0 && w[1] + tol > 0 && w[2] + tol > 0
         && w[0] + w[1] + w[2] < 1 + tol;
    };

    // The tetrahedron of the last call, if it belongs to this cell
    const label facei = hint[0];
    if
    (
        facei >= 0
     && (
            mesh.faceOwner()[facei] == celli
         || (mesh.isInternalFace(facei) && mesh.faceNeighbour()[facei] == celli)
        )
    )
    {
        const tetIndices tetIs(celli, facei, hint[1]);
        if (inside(tetIs))
        {
            tri = tetIs.faceTriIs(mesh);
            return;
        }
    }

    // Search the cell's tetrahedra, as cellPointWeight::findTetrahedron
    const List<tetIndices> cellTets =
        polyMeshTetDecomposition::cellTetIndices(mesh, celli);
    for (const tetIndices& tetIs : cellTets)
    {
        if (inside(tetIs))
        {
            tri = tetIs.faceTriIs(mesh);
            hint[0] = tetIs.face();
            hint[1] = tetIs.tetPt();
            return;
        }
    }

    // Not inside any (round-off at a boundary): the nearest tetrahedron
    scalar minDist = VGREAT;
    label nearest = 0;
    forAll(cellTets, t)
    {
        const scalar dist =
            cellTets[t].tet(mesh).nearestPoint(p).distance();
        if (dist < minDist)
        {
            minDist = dist;
            nearest = t;
        }
    }
    const tetIndices& tetIs = cellTets[nearest];
    w = tetIs.tet(mesh).pointToBarycentric(p);
    tri = tetIs.faceTriIs(mesh);
    hint[0] = tetIs.face();
    hint[1] = tetIs.tetPt();
}


void Foam::carrierFlows::interpolated::sample
(
    const label n,
    const foamfiber::Vec3* x,
    const label* cells,
    label* hints,
    foamfiber::SegmentFlow* flow
) const
{
    const bool gradient = cellPoint_ ? pointGradU_.valid() : gradUInterp_.valid();

    for (label i = 0; i < n; ++i)
    {
        const point p(x[i](0), x[i](1), x[i](2));
        const label celli = cells[i];
        vector u;
        tensor gU(Zero);
        if (cellPoint_)
        {
            // u = w0 U_cell + w1 U_a + w2 U_b + w3 U_c (cellPoint)
            barycentric w;
            triFace tri;
            cellPointWeights(p, celli, &hints[2*i], w, tri);
            const pointVectorField& pU = pointU_();
            u = U_[celli]*w[0] + pU[tri[0]]*w[1] + pU[tri[1]]*w[2]
              + pU[tri[2]]*w[3];
            if (gradient)
            {
                const volTensorField& gradU = gradUPtr_();
                const pointTensorField& pG = pointGradU_();
                gU = gradU[celli]*w[0] + pG[tri[0]]*w[1] + pG[tri[1]]*w[2]
                   + pG[tri[2]]*w[3];
            }
        }
        else
        {
            u = UInterp_->interpolate(p, celli);
            if (gradient)
            {
                gU = gradUInterp_->interpolate(p, celli);
            }
        }
        flow[i].u << u.x(), u.y(), u.z();

        if (gradient)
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
