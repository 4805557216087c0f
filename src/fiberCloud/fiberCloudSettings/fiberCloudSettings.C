/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberCloudSettings.H"
#include "fiberContacts.H"
#include "fiberWallContacts.H"
#include "fiberCoupling.H"
#include "fiberVolumeFraction.H"
#include "fiberPatchInteraction.H"
#include "carrierFlow.H"
#include "dictionaryChecks.H"
#include "Time.H"
#include "entry.H"
#include "IFstream.H"
#include "FlatOutput.H"

#include <cmath>
#include <sstream>

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

const Foam::Enum<Foam::fiberCloudSettings::wallInteraction>
Foam::fiberCloudSettings::wallInteractionNames
({
    { wallInteraction::rebound, "rebound" },
    { wallInteraction::stick, "stick" },
    { wallInteraction::remove, "remove" },
});


const Foam::Enum<Foam::fiberCloudSettings::timeStepType>
Foam::fiberCloudSettings::timeStepTypeNames
({
    { timeStepType::flow, "flow" },
    { timeStepType::fixed, "fixed" },
    { timeStepType::responseTime, "responseTime" },
    { timeStepType::contact, "contact" },
});


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

// A number as text, as OpenFOAM writes it (6 significant digits)
std::string num(const double x)
{
    std::ostringstream os;
    os.precision(6);
    os << x;
    return os.str();
}

// The fluid's kinematic viscosity nu (constant/transportProperties, read by
// the solver, the function object or checkFiberCloud) must be > 0 and
// finite: every drag, the Reynolds number and the response time divide by
// or scale with it (nu = 0 was a SIGFPE in fiberSet::minResponseTime).
// FatalIOError at the entry's line (the file read again for it)
void checkViscosity(const Foam::Time& runTime, const Foam::scalar nu)
{
    using namespace Foam;
    if (nu > 0 && std::isfinite(nu))
    {
        return;
    }
    IOobject io
    (
        "transportProperties", runTime.constant(), runTime,
        IOobject::MUST_READ, IOobject::NO_WRITE, false
    );
    autoPtr<IOdictionary> tp;
    if (io.typeHeaderOk<IOdictionary>(true))
    {
        tp.reset(new IOdictionary(io));
    }
    const dictionary& where = tp.valid() ? tp() : dictionary::null;
    FatalIOErrorInEntry(where, "nu")
        << "Entry 'nu' in constant/transportProperties = " << nu
        << " m2/s: the fluid's kinematic viscosity must be > 0 and finite"
        << " (e.g. 1.5e-05 for air, 1e-06 for water); the fibre drag, the"
        << " segment Reynolds number and the response time divide by it"
        << nl << exit(FatalIOError);
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

const Foam::dictionary& Foam::fiberCloudSettings::timeStepDict() const
{
    return dict_.isDict("timeStep") ? dict_.subDict("timeStep") : dict_;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberCloudSettings::fiberCloudSettings(const dictionary& dict)
:
    dict_(dict),
    active_(true),
    rhoFluid_(0),
    g_(Zero),
    timeStepType_(timeStepType::flow),
    fixedDeltaT_(0),
    responseFactor_(0),
    maxSubSteps_(defaultMaxSubSteps),
    contactFactor_(0),
    wallInteraction_(wallInteraction::rebound),
    writeVTK_(true),
    writeLog_(true)
{
    fiberInput::checkKeywords
    (
        dict,
        wordList
        ({
            "active", "rhoFluid", "g", "flow", "timeStep", "wallInteraction",
            "patchInteraction", "contacts", "coupling", "output",
            "fiberDefaults",
            "fiberSets"
        })
    );

    active_ = fiberInput::getOrDefault<bool>(dict, "active", true);
    if (!active_)
    {
        return;
    }

    rhoFluid_ = fiberInput::readPositive(dict, "rhoFluid", true);
    g_ = fiberInput::getOrDefault<vector>(dict, "g", Zero);

    // The flow: every rule that needs no mesh (the type, its keywords, the
    // interpolation scheme names)
    carrierFlow::check(dict.subDict("flow"));

    // Fibre time step
    if (dict.found("timeStep"))
    {
        const dictionary& ts = dict.subDict("timeStep");
        fiberInput::checkKeywords
        (
            ts, wordList({"type", "deltaT", "factor", "maxSubSteps"})
        );
        timeStepType_ = fiberInput::readEnum(ts, "type", timeStepTypeNames);
        if (timeStepType_ == timeStepType::fixed)
        {
            fixedDeltaT_ = fiberInput::readPositive(ts, "deltaT");
        }
        else if (timeStepType_ == timeStepType::responseTime)
        {
            responseFactor_ = fiberInput::readPositive(ts, "factor");
        }
        else if (timeStepType_ == timeStepType::contact)
        {
            contactFactor_ =
                fiberInput::readPositiveOrDefault(ts, "factor", 1);
            if (contactFactor_ > 1)
            {
                FatalIOErrorInEntry(ts, "factor")
                    << "Entry 'timeStep.factor' = " << contactFactor_
                    << " with 'type contact': the fibre step factor x T_c/10"
                    << " must not exceed the contact law's step limit T_c/10"
                    << " (docs/model.md 12.4): factor in (0, 1], default 1"
                    << nl << exit(FatalIOError);
            }
        }

        maxSubSteps_ =
            fiberInput::getOrDefault<label>(ts, "maxSubSteps", maxSubSteps_);
        if (maxSubSteps_ < 1)
        {
            FatalIOErrorInEntry(ts, "maxSubSteps")
                << "Entry 'timeStep.maxSubSteps' = " << maxSubSteps_
                << ": must be >= 1 (default " << label(defaultMaxSubSteps)
                << ")" << nl << exit(FatalIOError);
        }
    }

    wallInteraction_ = fiberInput::readEnum
    (
        dict, "wallInteraction", wallInteractionNames,
        wallInteraction::rebound
    );

    // The models per patch: every rule that needs no mesh (the patches
    // they name are checked by the cloud, with the mesh)
    fiberPatchInteraction::check(dict);

    // Contacts between segments (docs/model.md section 12)
    fiberContacts::check(dict);
    if (timeStepType_ == timeStepType::contact)
    {
        const fiberContacts contacts(dict);
        if (!contacts.active())
        {
            FatalIOErrorInEntry(timeStepDict(), "type")
                << "Entry 'timeStep.type' = contact sets the fibre step from"
                << " the contact law's step limit, and needs contacts"
                << " { type frictional; kn ...; } (entry 'contacts.type' is "
                << (dict.isDict("contacts") ? "none" : "not given")
                << ")" << nl << "    Select contacts, or use timeStep"
                << " { type flow | fixed | responseTime; }" << nl
                << exit(FatalIOError);
        }
        contactLaw_ = contacts.law();
    }

    // The laws of the wall model contact, with their defaults from contacts
    // (docs/model.md section 11.2)
    fiberWallContacts::check(dict);
    // Two-way coupling (docs/model.md section 13)
    fiberCoupling::check(dict);

    if (dict.found("output"))
    {
        const dictionary& out = dict.subDict("output");
        fiberInput::checkKeywords(out, wordList({"vtk", "log", "fields"}));
        writeVTK_ = fiberInput::getOrDefault<bool>(out, "vtk", true);
        writeLog_ = fiberInput::getOrDefault<bool>(out, "log", true);
        // The optional outputs: names of the registry's (each once)
        outputFields_ =
            fiberInput::getOrDefault<wordList>(out, "fields", wordList());
        // and the cloud's per-cell fibre volume fraction (docs/model.md 13.7)
        wordList valid(fiberSet::outputFieldNames());
        valid.append(fiberVolumeFraction::outputName());
        forAll(outputFields_, i)
        {
            const word& f = outputFields_[i];
            if (!valid.found(f) || outputFields_.find(f) != i)
            {
                FatalIOErrorInEntry(out, "fields")
                    << "Entry 'output.fields' = " << flatOutput(outputFields_)
                    << ": " << (valid.found(f) ? "repeated" : "unknown")
                    << " field '" << f << "'" << nl
                    << "    Valid fields: " << flatOutput(valid) << nl
                    << exit(FatalIOError);
            }
        }
    }

    if (dict.found("fiberDefaults") && !dict.isDict("fiberDefaults"))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'fiberDefaults' is not a dictionary" << nl
            << exit(FatalIOError);
    }
    // fiberSets is required
    dict.subDict("fiberSets");
}


// * * * * * * * * * * * * * * * Static Functions  * * * * * * * * * * * * * //

Foam::autoPtr<Foam::IOdictionary> Foam::fiberCloudSettings::readDictionary
(
    const word& cloudName,
    const objectRegistry& obr
)
{
    IOobject io
    (
        cloudName + "Properties",
        obr.time().constant(),
        obr,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    );
    if (!io.typeHeaderOk<IOdictionary>(true))
    {
        return nullptr;
    }

    // A duplicate keyword (e.g. two fibre sets of the same name) is an
    // error with its line, not a silent replacement of the first entry: a
    // first pass reads the file with entry::inputMode::ERROR (IOdictionary
    // itself resets the mode to merge when it reads), then the IOdictionary
    const entry::inputMode oldMode = entry::globalInputMode;
    const bool oldThrow = FatalIOError.throwExceptions();
    autoPtr<IOdictionary> dictPtr;
    try
    {
        // The case's constant/ in a parallel run too (a global object)
        IFstream is(typeFilePath<IOdictionary>(io));
        dictionary check;
        check.name() = is.name();
        entry::globalInputMode = entry::inputMode::ERROR;
        check.read(is);
        entry::globalInputMode = oldMode;
        dictPtr.reset(new IOdictionary(io));
    }
    catch (const IOerror& err)
    {
        entry::globalInputMode = oldMode;
        FatalIOError.throwExceptions(oldThrow);
        const std::string msg = err.message();
        const std::string dup = "duplicate entry: ";
        if (msg.compare(0, dup.size(), dup) == 0)
        {
            FatalIOError
            (
                FUNCTION_NAME, __FILE__, __LINE__,
                err.ioFileName(), err.ioStartLineNumber()
            )   << "Duplicate entry '"
                << fiberInput::flatten(msg.substr(dup.size())).c_str()
                << "': a keyword (and so a fibre set name) may be given"
                << " only once in a dictionary" << nl << exit(FatalIOError);
        }
        const bool illDefined =
            msg.find("ill defined primitiveEntry") != std::string::npos;
        FatalIOError
        (
            err.functionName().c_str(), err.sourceFileName().c_str(),
            err.sourceFileLineNumber(), err.ioFileName(),
            err.ioStartLineNumber()
        )   << msg.c_str()
            << (illDefined ? ": the value cannot be read (a missing ';', or"
                " a number beyond 1e300 in magnitude, OpenFOAM's VGREAT,"
                " which OpenFOAM does not read as a number)" : "")
            << nl << exit(FatalIOError);
    }
    entry::globalInputMode = oldMode;
    FatalIOError.throwExceptions(oldThrow);
    return dictPtr;
}


Foam::dictionary Foam::fiberCloudSettings::setDictionary
(
    const dictionary& cloudDict,
    const word& setName
)
{
    const dictionary& own = cloudDict.subDict("fiberSets").subDict(setName);
    // fiberDefaults: entries shared by every set, which a set overrides
    dictionary setDict(cloudDict.subOrEmptyDict("fiberDefaults"));
    setDict.merge(own);
    setDict.name() = own.name();
    return setDict;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fiberCloudSettings::createSets
(
    const Time& runTime,
    const scalar nu,
    const bool restart,
    PtrList<fiberSet>& sets,
    const fiberSet::startFilter& keep
) const
{
    // Before any fibre is made (the solver, the function object and
    // checkFiberCloud all come here)
    checkViscosity(runTime, nu);

    const dictionary& setsDict = dict_.subDict("fiberSets");
    sets.clear();
    // Two-way coupling deposits the step's fluid force: formed (and
    // written) as with output { fields (fluidForce); }
    wordList outputs(outputFields_);
    if (fiberCoupling::selected(dict_) && !outputs.found("fluidForce"))
    {
        outputs.append("fluidForce");
    }
    scalar plannedBytes = 0;

    // placement box with overlap none keeps a set apart from the sets
    // before it too (docs/model.md 12.7): the sets before the last such set
    // and that set record their capsules (freed at the end of the
    // construction), no set otherwise (nothing allocated)
    label lastRSA = -1;
    if (!restart)
    {
        label k = 0;
        for (const entry& e : setsDict)
        {
            if (!e.isDict())
            {
                continue;
            }
            const dictionary sd(setDictionary(dict_, e.keyword()));
            const dictionary* pl = sd.findDict("placement");
            const entry* ov =
                pl ? pl->findEntry("overlap", keyType::LITERAL) : nullptr;
            if (ov && ov->isStream())
            {
                ITstream& is = ov->stream();
                if (is.size() && is[0].isWord() && is[0].wordToken() == "none")
                {
                    lastRSA = k;
                }
            }
            ++k;
        }
    }
    fiberSet::placedCapsules placed;

    for (const entry& e : setsDict)
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(setsDict)
                << "Entry '" << e.keyword() << "' of fiberSets is not a"
                << " dictionary (each fibre set is a sub-dictionary)" << nl
                << exit(FatalIOError);
        }
        const dictionary setDict(setDictionary(dict_, e.keyword()));
        sets.append
        (
            new fiberSet
            (
                e.keyword(), sets.size(), setDict, runTime, rhoFluid_, nu,
                g_, restart, keep, plannedBytes, outputs,
                sets.size() <= lastRSA ? &placed : nullptr
            )
        );
        // The memory of the sets so far (each set checks its own fibres
        // with these, before it allocates them: fiberSet::checkMemory)
        plannedBytes += sets.last().plannedBytes();

        if
        (
            timeStepType_ == timeStepType::responseTime
         && sets.last().minResponseTime() < 0
        )
        {
            FatalIOErrorInFunction(dict_)
                << "Entry 'timeStep.type responseTime' needs viscousDrag in"
                << " every fibre set; set " << e.keyword() << " has none"
                << nl << "    Use 'type fixed; deltaT ...;' instead" << nl
                << exit(FatalIOError);
        }
    }
}


Foam::scalar Foam::fiberCloudSettings::fiberDeltaT
(
    const scalar flowDt,
    const PtrList<fiberSet>& sets
) const
{
    switch (timeStepType_)
    {
        case timeStepType::fixed:
            return min(fixedDeltaT_, flowDt);

        case timeStepType::responseTime:
        {
            scalar tau = GREAT;
            for (const fiberSet& s : sets)
            {
                tau = min(tau, s.minResponseTime());
            }
            return min(responseFactor_*tau, flowDt);
        }

        case timeStepType::contact:
        {
            // T_c/10 of the lightest segment of any set (docs/model.md
            // 12.4), as the cloud's start-up check of the contact step
            scalar mMin = GREAT;
            for (const fiberSet& s : sets)
            {
                for (const foamfiber::SegmentConstants& c : s.constants())
                {
                    mMin = min(mMin, c.m);
                }
            }
            if (!(mMin < GREAT))
            {
                return flowDt;
            }
            return min
            (
                contactFactor_*foamfiber::contactStableDeltaT
                (
                    contactLaw_, mMin
                ),
                flowDt
            );
        }

        default:
            return flowDt;
    }
}


Foam::label Foam::fiberCloudSettings::nSubSteps
(
    const scalar flowDt,
    const PtrList<fiberSet>& sets
) const
{
    const scalar dt = fiberDeltaT(flowDt, sets);
    // In floating point first: 1e-12 s steps of a 1e-4 s flow step do not
    // fit a label
    const double n = std::ceil(flowDt/dt - 1e-9);
    if (!(n <= maxSubSteps_))
    {
        std::string entry;
        if (timeStepType_ == timeStepType::fixed)
        {
            entry = "Entry 'timeStep.deltaT' = " + num(fixedDeltaT_) + " s";
        }
        else if (timeStepType_ == timeStepType::contact)
        {
            entry = "Entry 'timeStep.type' = contact (dt = factor "
                + num(contactFactor_) + " x the contact law's step limit = "
                + num(dt) + " s; contacts.kn = " + num(contactLaw_.kn)
                + " N/m)";
        }
        else
        {
            entry = "Entry 'timeStep.factor' = " + num(responseFactor_)
                + " (dt = factor x the smallest response time = "
                + num(dt) + " s)";
        }
        FatalIOErrorInEntry
        (
            timeStepDict(),
            timeStepType_ == timeStepType::fixed ? "deltaT"
          : timeStepType_ == timeStepType::contact ? "type" : "factor"
        )   << entry.c_str() << ": " << num(n).c_str() << " fibre sub-steps"
            << " per flow step of " << flowDt << " s (system/controlDict"
            << " deltaT), more than timeStep.maxSubSteps = " << maxSubSteps_
            << "." << nl
            << "    Use a fibre time step of at least "
            << flowDt/maxSubSteps_ << " s (flow deltaT/maxSubSteps), a"
            << " smaller flow deltaT, or raise timeStep.maxSubSteps" << nl
            << exit(FatalIOError);
    }
    return max(label(1), label(n));
}


void Foam::fiberCloudSettings::checkStart
(
    const scalar flowDt,
    const PtrList<fiberSet>& sets
) const
{
    const label n = nSubSteps(flowDt, sets);
    const scalar dt = flowDt/n;
    const dictionary& setsDict = dict_.subDict("fiberSets");

    for (const fiberSet& s : sets)
    {
        const dictionary& sd = setsDict.subDict(s.name());

        // Translational response time m/lambda_max(A^v) (fiberSet.H)
        const scalar tau = s.minResponseTime();
        if (tau > 0 && dt > tau)
        {
            fiberInput::warning
            (
                sd,
                "Fibre set " + s.name() + ": the fibre time step dt = "
              + num(dt) + " s exceeds the set's smallest translational"
                " response time m/A = " + num(tau) + " s (dt/tau = "
              + num(dt/tau) + "): the step is stable (implicit in the"
                " drag) but does not resolve the velocity relaxation, so"
                " inertial transients (release, rebound) are not followed."
                " For them use timeStep { type responseTime; factor 0.5; }"
                " or a fixed deltaT below " + num(tau) + " s"
            );
        }

        // Explicit elastic moments: 2/omega_max (fiberSet.H)
        const scalar dtEl = s.explicitStableDeltaT();
        if (dtEl > 0 && dt > dtEl)
        {
            fiberInput::warning
            (
                sd,
                "Fibre set " + s.name() + ": the fibre time step dt = "
              + num(dt) + " s exceeds the stability limit of explicit"
                " elastic moments 2/omega_max = " + num(dtEl) + " s ("
              + num(dt/dtEl) + " times; docs/model.md 9.9): the joint"
                " vibrations grow. Use elasticJoints { moments implicit; }"
                " or a fixed deltaT below " + num(dtEl) + " s"
            );
        }
    }
}


// ************************************************************************* //
