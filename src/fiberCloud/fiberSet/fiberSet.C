/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberSet.H"
#include "dictionaryChecks.H"
#include "Time.H"
#include "FlatOutput.H"
#include "Random.H"
#include "IFstream.H"
#include "DynamicList.H"
#include "mathematicalConstants.H"
#include "unitConversion.H"

#include <stdexcept>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

inline foamfiber::Vec3 toVec3(const Foam::vector& a)
{
    return foamfiber::Vec3(a.x(), a.y(), a.z());
}

const Foam::wordList forceNames
({
    "viscousDrag", "dynamicDrag", "strainTorque", "gravity", "externalForce"
});

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::scalarList Foam::fiberSet::readPerSegment
(
    const dictionary& dict,
    const word& key
) const
{
    scalarList values;
    ITstream& is = dict.lookup(key);
    if (is.size() == 1 && is[0].isNumber())
    {
        values = scalarList(N_, is[0].number());
    }
    else
    {
        is >> values;
    }
    if (values.size() != N_)
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' of fibre set " << name_ << ": "
            << values.size() << " values for " << N_ << " segments" << nl
            << "    Give one value or a list of " << N_ << nl
            << exit(FatalIOError);
    }
    forAll(values, i)
    {
        if (!(values[i] > 0))
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << key << "' of fibre set " << name_
                << ", segment " << i << " = " << values[i]
                << ": must be > 0" << nl << exit(FatalIOError);
        }
    }
    return values;
}


void Foam::fiberSet::readOptions(const dictionary& dict, const vector& g)
{
    using namespace foamfiber;

    ForceTerms& t = options_.terms;
    const wordList forces(dict.get<wordList>("forces"));
    for (const word& f : forces)
    {
        if (!forceNames.found(f))
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'forces' of fibre set " << name_
                << ": unknown force term '" << f << "'" << nl
                << "    Valid force terms: " << flatOutput(forceNames) << nl
                << exit(FatalIOError);
        }
    }
    t.viscousDrag = forces.found("viscousDrag");
    t.dynamicDrag = forces.found("dynamicDrag");
    t.strainTorque = forces.found("strainTorque");
    t.gravity = forces.found("gravity");
    t.g = toVec3(g);
    t.externalForce = forces.found("externalForce");
    t.cD = fiberInput::readPositiveOrDefault(dict, "cD", 1.0, true);

    const word inertia = fiberInput::readChoice
    (
        dict, "rotationalInertia",
        wordList({"cylinder", "thinRod", "none"}), "cylinder"
    );
    t.rotationalInertia =
        inertia == "cylinder" ? RotationalInertia::cylinder
      : inertia == "thinRod" ? RotationalInertia::thinRod
      : RotationalInertia::none;

    const word solver = fiberInput::readChoice
    (
        dict, "solver", wordList({"direct", "tikhonov"}), "direct"
    );
    options_.solver = solver == "direct" ? Solver::direct : Solver::tikhonov;
    options_.tikhonovAlpha =
        fiberInput::readPositiveOrDefault(dict, "tikhonovAlpha", 0, true);

    const word scheme = fiberInput::readChoice
    (
        dict, "scheme", wordList({"projected", "thesis"}), "projected"
    );
    options_.scheme =
        scheme == "projected" ? Scheme::projected : Scheme::thesis;

    if (t.externalForce)
    {
        // One vector "(fx fy fz)" for every segment, or a list of N
        ITstream& is = dict.lookup("externalForce");
        List<vector> F;
        if (is.size() >= 2 && is[0].isPunctuation() && is[1].isNumber())
        {
            F = List<vector>(N_, vector(is));
        }
        else
        {
            is >> F;
        }
        if (F.size() != N_)
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'externalForce' of fibre set " << name_ << ": "
                << F.size() << " vectors for " << N_ << " segments" << nl
                << exit(FatalIOError);
        }
        Fext_.resize(N_);
        forAll(F, i)
        {
            Fext_[i] = toVec3(F[i]);
        }
    }
    else if (dict.found("externalForce"))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'externalForce' of fibre set " << name_
            << " is given but 'forces' does not select externalForce" << nl
            << exit(FatalIOError);
    }
}


void Foam::fiberSet::appendFiber
(
    const std::vector<foamfiber::Vec3>& r,
    const std::vector<foamfiber::Vec3>& z
)
{
    for (label i = 0; i < N_; ++i)
    {
        r_.push_back(r[i]);
        z_.push_back(z[i]);
        v_.push_back(foamfiber::Vec3::Zero());
        w_.push_back(foamfiber::Vec3::Zero());
    }
    fiberIds_.append(nextId_++);
    status_.append(FREE);
}


void Foam::fiberSet::createFibers(const dictionary& dict, const Time& runTime)
{
    using foamfiber::Vec3;

    const word shape = fiberInput::readChoice
    (
        dict, "shape", wordList({"straight", "zigzag", "file"})
    );

    if (shape == "file")
    {
        if (dict.found("placement"))
        {
            FatalIOErrorInFunction(dict)
                << "Fibre set " << name_ << ": 'placement' is not used with"
                << " 'shape file' (the file gives absolute centres)" << nl
                << exit(FatalIOError);
        }
        fileName fName(dict.get<fileName>("file"));
        fName.expand();
        if (!fName.isAbsolute())
        {
            fName = runTime.path()/fName;
        }
        IFstream is(fName);
        if (!is.good())
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'file' of fibre set " << name_ << ": cannot read "
                << fName << nl << exit(FatalIOError);
        }
        DynamicList<scalar> values;
        while (true)
        {
            token tok(is);
            if (!tok.good() || is.eof())
            {
                break;
            }
            if (!tok.isNumber())
            {
                FatalIOErrorInFunction(is)
                    << "File " << fName << " of fibre set " << name_
                    << ": expected numbers 'rx ry rz zx zy zz', got " << tok
                    << nl << exit(FatalIOError);
            }
            values.append(tok.number());
        }
        const label perFiber = 6*N_;
        if (values.empty() || values.size() % perFiber != 0)
        {
            FatalIOErrorInFunction(dict)
                << "File " << fName << " of fibre set " << name_ << ": "
                << values.size() << " numbers is not a multiple of 6 N = "
                << perFiber << nl << exit(FatalIOError);
        }
        const label nF = values.size()/perFiber;
        std::vector<Vec3> r(N_), z(N_);
        for (label f = 0; f < nF; ++f)
        {
            for (label i = 0; i < N_; ++i)
            {
                const label o = f*perFiber + 6*i;
                r[i] = Vec3(values[o], values[o+1], values[o+2]);
                z[i] = Vec3(values[o+3], values[o+4], values[o+5]);
                if (!(z[i].norm() > 0))
                {
                    FatalIOErrorInFunction(dict)
                        << "File " << fName << ", fibre " << f << ", segment "
                        << i << ": zero axis" << nl << exit(FatalIOError);
                }
                z[i].normalize();
            }
            for (label i = 0; i + 1 < N_; ++i)
            {
                const Vec3 gap =
                    (r[i+1] - params_[i+1].l/2*z[i+1])
                  - (r[i] + params_[i].l/2*z[i]);
                const scalar l = 0.5*(params_[i].l + params_[i+1].l);
                if (gap.norm() > 1e-6*l)
                {
                    FatalIOErrorInFunction(dict)
                        << "File " << fName << ", fibre " << f << ": joint "
                        << i + 1 << " is open by " << gap.norm() << " m"
                        << " (more than 1e-6 l): the end of segment " << i
                        << " must be the start of segment " << i + 1 << nl
                        << exit(FatalIOError);
                }
            }
            appendFiber(r, z);
        }
        return;
    }

    // Segment axes of the shape
    vector dir = dict.get<vector>("direction");
    if (mag(dir) < VSMALL)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'direction' of fibre set " << name_ << " is zero" << nl
            << exit(FatalIOError);
    }
    dir /= mag(dir);
    std::vector<Vec3> axes(N_, toVec3(dir));
    if (shape == "zigzag")
    {
        const scalar angle =
            degToRad(dict.get<scalar>("angle"));
        vector n = dict.getOrDefault<vector>("normal", vector(0, 0, 1));
        vector b = n ^ dir;
        if (mag(b) < SMALL)
        {
            FatalIOErrorInFunction(dict)
                << "Entries 'normal' " << n << " and 'direction' " << dir
                << " of fibre set " << name_ << " are parallel" << nl
                << exit(FatalIOError);
        }
        b /= mag(b);
        for (label i = 0; i < N_; ++i)
        {
            const scalar s = (i % 2 == 0 ? 1 : -1)*Foam::sin(angle/2);
            axes[i] = toVec3(Foam::cos(angle/2)*dir + s*b);
        }
    }

    // Centres relative to the centre of mass (docs/model.md section 7)
    std::vector<Vec3> q(N_);
    q[0] = Vec3::Zero();
    for (label i = 0; i + 1 < N_; ++i)
    {
        q[i+1] = q[i] + params_[i].l/2*axes[i] + params_[i+1].l/2*axes[i+1];
    }
    Vec3 qc = Vec3::Zero();
    scalar mTot = 0;
    for (label i = 0; i < N_; ++i)
    {
        qc += constants_[i].m*q[i];
        mTot += constants_[i].m;
    }
    qc /= mTot;

    // Centres of mass of the fibres
    const dictionary& pl = dict.subDict("placement");
    const word type = fiberInput::readChoice
    (
        pl, "type", wordList({"box", "points"})
    );
    List<vector> centres;
    if (type == "box")
    {
        fiberInput::checkKeywords
        (
            pl, wordList({"type", "count", "min", "max", "seed"})
        );
        const label count = pl.get<label>("count");
        if (count < 0)
        {
            FatalIOErrorInFunction(pl)
                << "Entry 'count' of fibre set " << name_ << " = " << count
                << ": must be >= 0" << nl << exit(FatalIOError);
        }
        const vector lo = pl.get<vector>("min");
        const vector hi = pl.get<vector>("max");
        Random rng(pl.getOrDefault<label>("seed", 1));
        centres.setSize(count);
        for (vector& c : centres)
        {
            for (direction k = 0; k < vector::nComponents; ++k)
            {
                c[k] = lo[k] + rng.sample01<scalar>()*(hi[k] - lo[k]);
            }
        }
    }
    else
    {
        fiberInput::checkKeywords(pl, wordList({"type", "points"}));
        centres = pl.get<List<vector>>("points");
    }

    std::vector<Vec3> r(N_);
    for (const vector& c : centres)
    {
        for (label i = 0; i < N_; ++i)
        {
            r[i] = q[i] - qc + toVec3(c);
        }
        appendFiber(r, axes);
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberSet::fiberSet
(
    const word& name,
    const label index,
    const dictionary& dict,
    const Time& runTime,
    const scalar rhoFluid,
    const scalar nu,
    const vector& g,
    const bool restart
)
:
    name_(name),
    index_(index),
    N_(dict.get<label>("segments")),
    params_(),
    constants_(),
    Fext_(),
    options_(),
    stepper_(),
    initialVelocityFluid_(false),
    nRemoved_(0),
    nEscaped_(0),
    nextId_(0)
{
    fiberInput::checkKeywords
    (
        dict,
        wordList
        ({
            "segments", "d", "l", "rho", "shape", "direction", "angle",
            "normal", "file", "placement", "initialVelocity", "forces", "cD",
            "externalForce", "rotationalInertia", "solver", "tikhonovAlpha",
            "scheme"
        })
    );

    if (N_ < 1)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'segments' of fibre set " << name_ << " = " << N_
            << ": a fibre has at least 1 segment" << nl
            << exit(FatalIOError);
    }

    const scalarList d(readPerSegment(dict, "d"));
    const scalarList l(readPerSegment(dict, "l"));
    const scalarList rho(readPerSegment(dict, "rho"));
    params_.resize(N_);
    for (label i = 0; i < N_; ++i)
    {
        params_[i] = foamfiber::FiberParams(d[i], l[i], rho[i]);
    }

    options_.fluid = foamfiber::Fluid(rhoFluid, nu);
    readOptions(dict, g);

    initialVelocityFluid_ =
        fiberInput::readChoice
        (
            dict, "initialVelocity", wordList({"zero", "fluid"}), "zero"
        ) == "fluid";

    try
    {
        stepper_.reset(new foamfiber::FiberStepper(options_));
        constants_ = stepper_->computeConstants(params_);
        stepper_->reserve(static_cast<int>(N_));
    }
    catch (const std::invalid_argument& err)
    {
        FatalIOErrorInFunction(dict)
            << "Fibre set " << name_ << ": " << err.what() << nl
            << exit(FatalIOError);
    }

    if (!restart)
    {
        createFibers(dict, runTime);
    }
    cells_.setSize(r_.size(), -1);
    hints_.setSize(2*r_.size(), -1);
    Re_.assign(r_.size(), 0);
    Xend_.assign(r_.size(), foamfiber::Vec3::Zero());
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::fiberSet::needsGradient() const
{
    const foamfiber::ForceTerms& t = options_.terms;
    return t.viscousDrag || t.dynamicDrag || t.strainTorque;
}


Foam::scalar Foam::fiberSet::minResponseTime() const
{
    if (!options_.terms.viscousDrag)
    {
        return -1;
    }
    scalar tau = GREAT;
    for (const foamfiber::SegmentConstants& c : constants_)
    {
        // A^v's largest eigenvalue is 3 pi eta l max(X^A, Y^A) (2.11)
        const scalar a = max(c.aY, c.aY + c.aXmY);
        tau = min(tau, c.m/a);
    }
    return tau;
}


void Foam::fiberSet::removeFiber(const label f, const bool escaped)
{
    const label n = nFibers();
    const label last = n - 1;
    if (f != last)
    {
        // Keep the order of the fibres: shift the tail down by one fibre
        for (label g = f; g < last; ++g)
        {
            for (label i = 0; i < N_; ++i)
            {
                const label a = g*N_ + i, b = (g + 1)*N_ + i;
                r_[a] = r_[b]; z_[a] = z_[b]; v_[a] = v_[b]; w_[a] = w_[b];
                cells_[a] = cells_[b]; Re_[a] = Re_[b]; Xend_[a] = Xend_[b];
                hints_[2*a] = hints_[2*b]; hints_[2*a+1] = hints_[2*b+1];
            }
            fiberIds_[g] = fiberIds_[g + 1];
            status_[g] = status_[g + 1];
        }
    }
    const std::size_t ns = static_cast<std::size_t>(last*N_);
    r_.resize(ns); z_.resize(ns); v_.resize(ns); w_.resize(ns);
    Re_.resize(ns); Xend_.resize(ns);
    cells_.setSize(last*N_);
    hints_.setSize(2*last*N_);
    fiberIds_.setSize(last);
    status_.setSize(last);
    (escaped ? nEscaped_ : nRemoved_)++;
}


void Foam::fiberSet::setState
(
    const labelList& fiberIds,
    const labelList& status,
    std::vector<foamfiber::Vec3>&& r,
    std::vector<foamfiber::Vec3>&& z,
    std::vector<foamfiber::Vec3>&& v,
    std::vector<foamfiber::Vec3>&& w,
    const label nRemoved,
    const label nEscaped,
    const label nextId
)
{
    fiberIds_ = fiberIds;
    status_ = status;
    r_ = std::move(r);
    z_ = std::move(z);
    v_ = std::move(v);
    w_ = std::move(w);
    cells_.setSize(r_.size(), -1);
    hints_.setSize(2*r_.size(), -1);
    Re_.assign(r_.size(), 0);
    Xend_.assign(r_.size(), foamfiber::Vec3::Zero());
    nRemoved_ = nRemoved;
    nEscaped_ = nEscaped;
    nextId_ = nextId;
}


// ************************************************************************* //
