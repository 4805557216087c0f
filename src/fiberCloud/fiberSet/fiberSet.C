/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberSet.H"
#include <algorithm>
#include <functional>
#include "Pstream.H"
#include "dictionaryChecks.H"
#include "IStringStream.H"
#include "Time.H"
#include "FlatOutput.H"
#include "Random.H"
#include "IFstream.H"
#include "DynamicList.H"
#include "mathematicalConstants.H"
#include "unitConversion.H"
#include "fiberStop.H"
#include "fiberSetTerms.H"

#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>
#include <stdexcept>
#include <string>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

inline foamfiber::Vec3 toVec3(const Foam::vector& a)
{
    return foamfiber::Vec3(a.x(), a.y(), a.z());
}

//- The keywords of a fibre set: the registered terms' coefficients
//  (terms/forceTerms.hxx, e.g. cD) after forces
Foam::wordList setKeywords()
{
    Foam::DynamicList<Foam::word> k
    (
        Foam::wordList
        ({
            "segments", "d", "l", "rho", "shape", "direction", "angle",
            "normal", "file", "placement", "initialVelocity", "forces"
        })
    );
#define FOAMFIBER_COEFF_NAME(term, name, def) k.append(#name);
    FOAMFIBER_FORCE_TERM_COEFFS(FOAMFIBER_COEFF_NAME)
#undef FOAMFIBER_COEFF_NAME
    k.append
    (
        Foam::wordList
        ({
            "externalForce", "rotationalInertia", "solver", "tikhonovAlpha",
            "scheme", "elasticJoints", "externalTorque", "startEnd",
            "injection", "dispersion"
        })
    );
    return Foam::wordList(std::move(k));
}

const Foam::wordList elasticKeywords
({
    "E", "G", "dampingTime", "equilibrium", "curvature", "moments"
});

// The word choices of a set (one list of names each)

const Foam::Enum<foamfiber::RotationalInertia> rotationalInertiaNames
({
    { foamfiber::RotationalInertia::cylinder, "cylinder" },
    { foamfiber::RotationalInertia::thinRod, "thinRod" },
    { foamfiber::RotationalInertia::none, "none" },
});

const Foam::Enum<foamfiber::Solver> solverNames
({
    { foamfiber::Solver::direct, "direct" },
    { foamfiber::Solver::tikhonov, "tikhonov" },
});

//- Entry 'scheme' (docs/model.md 7): which scheme works with which options
//  (e.g. elastic joints need projected or extrapolated) is decided by the
//  core (FiberStepper's constructor), the one place of that rule
const Foam::Enum<foamfiber::Scheme> schemeNames
({
    { foamfiber::Scheme::projected, "projected" },
    { foamfiber::Scheme::thesis, "thesis" },
    { foamfiber::Scheme::extrapolated, "extrapolated" },
});

const Foam::Enum<foamfiber::StartEnd> startEndNames
({
    { foamfiber::StartEnd::free, "free" },
    { foamfiber::StartEnd::pinned, "pinned" },
    { foamfiber::StartEnd::clamped, "clamped" },
});

// Holds the floating-point exception traps (FOAM_SIGFPE) for its lifetime
// or until release(), clearing the flags raised meanwhile
class holdFpExceptions
{
    std::fenv_t env_;
    bool held_;

public:

    holdFpExceptions()
    :
        held_(std::feholdexcept(&env_) == 0)
    {}

    void release()
    {
        if (held_)
        {
            std::feclearexcept(FE_ALL_EXCEPT);
            std::fesetenv(&env_);
            held_ = false;
        }
    }

    ~holdFpExceptions()
    {
        release();
    }
};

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
        values = fiberInput::get<scalarList>(dict, key);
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


std::vector<foamfiber::Vec3> Foam::fiberSet::readSegmentVectors
(
    const dictionary& dict,
    const word& key
) const
{
    // One vector "(x y z)" for every segment, or a list of N
    if (!dict.found(key))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' of fibre set " << name_ << " is"
            << " missing: 'forces' selects " << key << " (give one vector"
            << " or a list of " << N_ << ")" << nl << exit(FatalIOError);
    }
    ITstream& is = dict.lookup(key);
    List<vector> F;
    if (is.size() >= 2 && is[0].isPunctuation() && is[1].isNumber())
    {
        F = List<vector>(N_, fiberInput::get<vector>(dict, key));
    }
    else
    {
        F = fiberInput::get<List<vector>>(dict, key);
    }
    if (F.size() != N_)
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' of fibre set " << name_ << ": "
            << F.size() << " vectors for " << N_ << " segments" << nl
            << "    Give one vector or a list of " << N_ << nl
            << exit(FatalIOError);
    }
    std::vector<foamfiber::Vec3> out(N_);
    forAll(F, i)
    {
        out[i] = toVec3(F[i]);
        if (!out[i].allFinite())
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << key << "' of fibre set " << name_
                << ", segment " << i << " = " << F[i] << ": not finite"
                << nl << exit(FatalIOError);
        }
    }
    return out;
}


void Foam::fiberSet::readOptions(const dictionary& dict, const vector& g)
{
    using namespace foamfiber;

    ForceTerms& t = options_.terms;
    const wordList forces(readFiberForceTerms(dict, name_, options_.fluid.rho, g, t));

    t.rotationalInertia = fiberInput::readEnum
    (
        dict, "rotationalInertia", rotationalInertiaNames,
        RotationalInertia::cylinder
    );

    options_.solver =
        fiberInput::readEnum(dict, "solver", solverNames, Solver::direct);
    options_.tikhonovAlpha =
        fiberInput::readPositiveOrDefault(dict, "tikhonovAlpha", 0, true);

    options_.scheme =
        fiberInput::readEnum(dict, "scheme", schemeNames, Scheme::projected);

    // Constant force and torque per segment (docs/model.md 4, 9.6): given
    // exactly when the term is selected
    for (const word key : {"externalForce", "externalTorque"})
    {
        const bool selected = forces.found(key);
        if (selected)
        {
            (key == "externalForce" ? Fext_ : Text_) =
                readSegmentVectors(dict, key);
        }
        else if (dict.found(key))
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << key << "' of fibre set " << name_
                << " is given but 'forces' does not select " << key << nl
                << exit(FatalIOError);
        }
    }
    t.externalTorque = forces.found("externalTorque");

    // Condition at the start point P_0 (docs/model.md 9.5)
    options_.startEnd =
        fiberInput::readEnum(dict, "startEnd", startEndNames, StartEnd::free);

    readElasticJoints(dict);

    // Which solver and scheme the coupled system of elastic joints and fixed
    // ends needs is checked by the core (FiberStepper's constructor, the
    // one place of the rule; docs/model.md 9.8)
}


void Foam::fiberSet::readElasticJoints(const dictionary& dict)
{
    using namespace foamfiber;

    ElasticJoints& el = options_.elastic;
    el = ElasticJoints();
    equilibrium_ = equilibriumType::straight;
    el.active =
        fiberInput::get<wordList>(dict, "forces").found("elasticJoints");

    const word key("elasticJoints");
    if (!el.active)
    {
        if (dict.found(key))
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << key << "' of fibre set " << name_
                << " is given but 'forces' does not select elasticJoints"
                << nl << exit(FatalIOError);
        }
        return;
    }
    if (!dict.isDict(key))
    {
        FatalIOErrorInFunction(dict)
            << "Fibre set " << name_ << ": 'forces' selects elasticJoints"
            << " but the sub-dictionary 'elasticJoints { E ...; }' is "
            << (dict.found(key) ? "not a dictionary" : "missing") << nl
            << exit(FatalIOError);
    }
    const dictionary& ed = dict.subDict(key);
    const std::string whereStr = "in elasticJoints of fibre set " + name_;
    const char* where = whereStr.c_str();

    for (const entry& e : ed)
    {
        if (!elasticKeywords.found(e.keyword()))
        {
            FatalIOErrorInFunction(ed)
                << "Unknown keyword '" << e.keyword() << "' " << where << nl
                << "    Valid keywords: " << flatOutput(elasticKeywords) << nl
                << exit(FatalIOError);
        }
    }

    // A scalar >= 0
    auto nonNegative = [&](const word& k, const scalar deflt) -> scalar
    {
        if (!ed.found(k))
        {
            if (deflt < 0 && k == "E")
            {
                FatalIOErrorInFunction(ed)
                    << "Entry '" << k << "' " << where << " is missing:"
                    << " Young's modulus [Pa] >= 0 is required" << nl
                    << exit(FatalIOError);
            }
            return deflt;
        }
        const scalar x = fiberInput::get<scalar>(ed, k);
        if (!(x >= 0) || !std::isfinite(x))
        {
            FatalIOErrorInFunction(ed)
                << "Entry '" << k << "' " << where << " = " << x
                << ": must be >= 0 (and finite)" << nl << exit(FatalIOError);
        }
        return x;
    };
    // A word of a given set
    auto choice = [&](const word& k, const wordList& valid) -> word
    {
        const word value = fiberInput::getOrDefault<word>(ed, k, valid[0]);
        if (!valid.found(value))
        {
            FatalIOErrorInFunction(ed)
                << "Entry '" << k << "' " << where << ": unknown value '"
                << value << "'" << nl
                << "    Valid values: " << flatOutput(valid) << nl
                << exit(FatalIOError);
        }
        return value;
    };

    el.E = nonNegative("E", -1);
    el.G = nonNegative("G", -1);     // < 0: E/(2 (1 + 0.3)) (section 9.3)
    el.dampingTime = nonNegative("dampingTime", 0);
    el.moments =
        choice("moments", wordList({"implicit", "explicit"})) == "implicit"
      ? JointMoments::implicitMoments
      : JointMoments::explicitMoments;

    const word eq =
        choice("equilibrium", wordList({"straight", "initial", "curvature"}));
    equilibrium_ =
        eq == "straight" ? equilibriumType::straight
      : eq == "initial" ? equilibriumType::initial
      : equilibriumType::curvature;

    if (equilibrium_ != equilibriumType::curvature)
    {
        if (ed.found("curvature"))
        {
            FatalIOErrorInFunction(ed)
                << "Entry 'curvature' " << where << " is given but"
                << " 'equilibrium' is " << eq << " (curvature is used with"
                << " 'equilibrium curvature' only)" << nl
                << exit(FatalIOError);
        }
        return;
    }
    if (!ed.found("curvature"))
    {
        FatalIOErrorInFunction(ed)
            << "Entry 'curvature' " << where << " is missing: 'equilibrium"
            << " curvature' needs (kappa_x kappa_y tau) [1/m, 1/m, rad/m]"
            << nl << exit(FatalIOError);
    }
    const vector kappa = fiberInput::get<vector>(ed, "curvature");
    if (!toVec3(kappa).allFinite())
    {
        FatalIOErrorInFunction(ed)
            << "Entry 'curvature' " << where << " = " << kappa
            << ": not finite" << nl << exit(FatalIOError);
    }
    // theta0_j = l_joint,j (kappa_x, kappa_y, tau), l_joint,j =
    // (l_{j-1} + l_j)/2 (section 9.2), in the frame of segment j-1
    theta0Set_.assign(N_ > 1 ? N_ - 1 : 0, Vec3::Zero());
    for (label j = 1; j < N_; ++j)
    {
        theta0Set_[j-1] =
            0.5*(params_[j-1].l + params_[j].l)*toVec3(kappa);
    }
}


void Foam::fiberSet::relativeRotations
(
    const foamfiber::Vec3* y,
    const foamfiber::Vec3* z,
    foamfiber::Vec3* theta
) const
{
    // theta_j = log(R_{j-1}^T R_j) (section 9.2), at j; zero at 0
    theta[0] = foamfiber::Vec3::Zero();
    for (label j = 1; j < N_; ++j)
    {
        theta[j] = foamfiber::relativeRotation(y[j-1], z[j-1], y[j], z[j]);
    }
}


void Foam::fiberSet::checkInjectionCount
(
    const dictionary& dict,
    const Time& runTime
) const
{
    if (!injection_.active)
    {
        return;
    }
    // The count over the run [start, min(end, endTime)] must fit a label
    // (injectionSpec::count: a rate of 1e300 was a SIGFPE there, after the
    // checker had said ok); the product formed with the traps held (it may
    // overflow to Inf)
    const scalar tEnd = min(injection_.end, runTime.endTime().value());
    const scalar duration = max(tEnd - injection_.start, scalar(0));
    holdFpExceptions fpHold;
    const double n = double(injection_.rate)*duration;
    const double maxRate = duration > 0 ? double(labelMax)/duration : 0;
    fpHold.release();
    if (!(n < double(labelMax)))
    {
        const dictionary& id = dict.subDict("injection");
        FatalIOErrorInEntry(id, "rate")
            << "Entry 'fiberSets." << name_ << ".injection.rate' = "
            << injection_.rate << " fibres/s: " << n << " fibres over the"
            << " injection [start, min(end, endTime)] = [" << injection_.start
            << ", " << tEnd << "] s, more than a fibre count can hold (the"
            << " largest label, " << labelMax << ")" << nl
            << "    Give a rate below " << maxRate << " fibres/s, or end the"
            << " injection earlier (entry injection.end)" << nl
            << exit(FatalIOError);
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
    const bool restart,
    const startFilter& keep,
    const scalar bytesBefore,
    const wordList& outputs,
    placedCapsules* placed
)
:
    name_(name),
    index_(index),
    N_(fiberInput::get<label>(dict, "segments")),
    params_(),
    constants_(),
    Fext_(),
    Text_(),
    options_(),
    stepper_(),
    initialVelocityFluid_(false),
    joints_(),
    equilibrium_(equilibriumType::straight),
    injection_(),
    shapeQ_(),
    shapeZ_(),
    shapeRadius_(0),
    theta0Set_(),
    outputs_(outputs),
    nRemoved_(0),
    nEscaped_(0),
    nextId_(0),
    bytesBefore_(bytesBefore),
    plannedBytes_(0),
    placed_(placed)
{
    fiberInput::checkKeywords(dict, setKeywords());
    readInjection(dict);
    checkInjectionCount(dict, runTime);

    if (N_ < 1)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'segments' of fibre set " << name_ << " = " << N_
            << ": a fibre has at least 1 segment" << nl
            << exit(FatalIOError);
    }
    {
        // One fibre of N segments must fit, before the per-segment entries
        // and the core's work arrays are allocated (segments 1e8 was killed
        // by the system for want of memory); bytesPerSegment before the
        // options are read: without frames, a lower bound
        const double avail = availableMemory();
        const double need = double(N_)*bytesPerSegment();
        if (avail > 0 && need > avail)
        {
            const double GiB = 1024.0*1024.0*1024.0;
            FatalIOErrorInEntry(dict, "segments")
                << "Entry 'segments' of fibre set " << name_ << " = " << N_
                << ": one fibre of that many segments needs at least "
                << need/GiB << " GiB (" << bytesPerSegment() << " bytes per"
                << " segment), more than the " << avail/GiB << " GiB the"
                << " machine has available (MemAvailable of /proc/meminfo)"
                << nl << exit(FatalIOError);
        }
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
    dispersion_ = fiberDispersionSettings::read(dict, name_);

    initialVelocityFluid_ =
        fiberInput::readChoice
        (
            dict, "initialVelocity", wordList({"zero", "fluid"}), "zero"
        ) == "fluid";

    // The constants may overflow (e.g. rho 1e300 with a large d, l): hold
    // the floating-point traps of FOAM_SIGFPE while they are computed, so
    // that a non-finite constant is reported below naming the entries
    holdFpExceptions fpHold;
    try
    {
        stepper_.reset(new foamfiber::FiberStepper(options_));
        constants_ = stepper_->computeConstants(params_);
        stepper_->reserve(static_cast<int>(N_));
        if (hasFrames())
        {
            // k_b, k_t of every joint, once per set (section 9.3)
            joints_ = stepper_->jointConstants(constants_);
        }
    }
    catch (const std::invalid_argument& err)
    {
        FatalIOErrorInFunction(dict)
            << "Fibre set " << name_ << ": " << err.what()
            << "; given: forces "
            << flatOutput(fiberInput::get<wordList>(dict, "forces"))
            << ", solver " << solverNames[options_.solver]
            << ", scheme " << schemeNames[options_.scheme]
            << ", startEnd " << startEndNames[options_.startEnd] << nl
            << exit(FatalIOError);
    }

    fpHold.release();

    // Constants that cannot run: a mass, inertia or drag coefficient that
    // overflows (e.g. rho 1e300 with a large d, l)
    for (label i = 0; i < N_; ++i)
    {
        const foamfiber::SegmentConstants& c = constants_[i];
        const double values[] =
        {
            c.m, c.volume, c.Iperp, c.Ipar, c.aY, c.aXmY, c.cY, c.cXmY,
            c.hY, c.kA, c.kC, c.bodyForce(0), c.bodyForce(1), c.bodyForce(2)
        };
        const char* names[] =
        {
            "mass m = rho pi d^2 l/4", "volume pi d^2 l/4",
            "moment of inertia I_perp", "moment of inertia I_par",
            "drag coefficient 3 pi eta l Y^A", "drag coefficient 3 pi eta l X^A",
            "rotational drag pi eta l^3 Y^C", "rotational drag pi eta l^3 X^C",
            "strain torque pi eta l^3 Y^H", "dynamic drag C_D rho_f d l/2",
            "dynamic drag C_D rho_f d l^3/24", "buoyant weight (m - rho_f V) g",
            "buoyant weight (m - rho_f V) g", "buoyant weight (m - rho_f V) g"
        };
        for (std::size_t k = 0; k < sizeof(values)/sizeof(values[0]); ++k)
        {
            if (!std::isfinite(values[k]))
            {
                FatalIOErrorInEntry(dict, "rho")
                    << "Fibre set " << name_ << ", segment " << i << ": the "
                    << names[k] << " is not finite (" << values[k]
                    << ") with d = " << c.d << ", l = " << c.l << ", rho = "
                    << params_[i].rho << " (entries fiberSets." << name_
                    << ".d, .l, .rho): the values overflow double precision"
                    << nl << exit(FatalIOError);
            }
        }
    }
    for (const foamfiber::JointConstants& jc : joints_)
    {
        if (!std::isfinite(jc.kb) || !std::isfinite(jc.kt))
        {
            FatalIOErrorInFunction(dict)
                << "Fibre set " << name_ << ": a joint stiffness is not"
                << " finite (k_b = " << jc.kb << ", k_t = " << jc.kt
                << "; entries fiberSets." << name_ << ".elasticJoints.E, G"
                << " and d, l)" << nl << exit(FatalIOError);
        }
    }

    if (!restart || injection_.active)
    {
        // At a restart only the shape of the injected fibres
        createFibers(dict, runTime, restart, keep);
    }
    // The arrays that placement does not give (cells, outputs, ...)
    growFilled(nFibers(), true);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::fiberSet::needsGradient() const
{
    const foamfiber::ForceTerms& t = options_.terms;
    return t.viscousDrag || t.dynamicDrag || t.strainTorque;
}


Foam::scalar Foam::fiberSet::explicitStableDeltaT() const
{
    if
    (
        !hasFrames()
     || options_.elastic.moments != foamfiber::JointMoments::explicitMoments
     || N_ < 2
    )
    {
        return -1;
    }
    // Symplectic Euler on the undamped joint modes is stable for
    // omega dt < 2. The modes of a chain of N rotors of inertia I coupled by
    // N-1 springs k solve K x = omega^2 I x with K = k L, L the path-graph
    // Laplacian, whose largest eigenvalue is 4 sin^2((N-1) pi/(2N)): for a
    // uniform free-free chain omega_max = 2 sqrt(k/I) sin((N-1) pi/(2N))
    // (docs/model.md 9.9, benchmarks/elastic.py). For non-uniform segments
    // the Rayleigh quotient bounds omega_max^2 <= (max k/min I) lambda_max(L)
    // (so the limit below is a lower bound of the true one); a clamped start
    // (one more spring to a fixed segment) raises lambda_max(L) towards 4:
    // sin = 1 there. Both twisting (k_t, I_par) and bending (k_b, I_perp);
    // a mode without inertia (I = 0: thinRod, none) has no such limit.
    const scalar s =
        options_.startEnd == foamfiber::StartEnd::clamped
      ? 1
      : Foam::sin((N_ - 1)*constant::mathematical::pi/(2*N_));
    scalar kt = 0, kb = 0;
    for (const foamfiber::JointConstants& jc : joints_)
    {
        kt = max(kt, jc.kt);
        kb = max(kb, jc.kb);
    }
    scalar Ipar = GREAT, Iperp = GREAT;
    for (const foamfiber::SegmentConstants& c : constants_)
    {
        Ipar = min(Ipar, c.Ipar);
        Iperp = min(Iperp, c.Iperp);
    }
    scalar omega2 = 0;      // omega_max^2/(4 s^2)
    if (Ipar > 0)
    {
        omega2 = max(omega2, kt/Ipar);
    }
    if (Iperp > 0)
    {
        omega2 = max(omega2, kb/Iperp);
    }
    if (!(omega2 > 0))
    {
        return -1;
    }
    return 2/(2*Foam::sqrt(omega2)*s);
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



void Foam::fiberSet::selectExternalLoads()
{
    foamfiber::ForceTerms& t = options_.terms;
    if (t.externalForce && t.externalTorque)
    {
        return;
    }
    t.externalForce = true;
    t.externalTorque = true;
    // The same options but the two terms: the constants do not change
    stepper_.reset(new foamfiber::FiberStepper(options_));
    stepper_->reserve(static_cast<int>(N_));
}


// ************************************************************************* //
