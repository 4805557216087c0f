/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Application
    fiberCoreDriver

Description
    Mesh-free driver of the fibre core (src/fiberCloud/fiberMath): reads a
    scene file, advances every fibre nSteps times in the linear flow
    u = U0 + G x evaluated exactly at the current segment centres, and
    writes the final state (with --every K, a trajectory: the initial state,
    the state after every K-th step and the final state, as consecutive
    state blocks).

Usage
    \verbatim
    fiberCoreDriver [--every K] [--block] scene.txt [out.txt]
    fiberCoreDriver --bench [nFibers [nSteps [all|free|block|elastic]]]
    fiberCoreDriver --terms
    \endverbatim

    --terms prints the registered force terms and coefficients
    (terms/forceTerms.hxx): "forces <name> ..." and "coefficients <name> ...".

    --block steps all fibres of the scene together with
    FiberStepper::stepBlock (issue 13) instead of one after the other with
    step; it needs fibres of the same segments (the same d, l, rho of
    segment i in every fibre), no frames and options stepBlock vectorises
    (free chains, solver direct, scheme projected or thesis).

    Scene file (plain ASCII, whitespace-separated tokens, lines whose first
    non-blank character is '#' are comments), keywords in this order:
    \verbatim
    foamfiberScene 1
    fluid <rhoF> <nu>
    flow <U0x> <U0y> <U0z> <G11> <G12> <G13> <G21> <G22> <G23> <G31> <G32> <G33>
    terms <viscousDrag 0|1> <dynamicDrag 0|1> <strainTorque 0|1> <cD>
    inertia <cylinder|thinRod|none>
    gravity <gx> <gy> <gz>            (or: gravity none)
    externalForce <0|1>
    solver <direct|tikhonov> <alpha>
    scheme <projected|thesis|extrapolated>
    dt <dt> steps <nSteps>
    fibers <F> <N>
    F*N lines, fibre-major then segment:
        d l rho rx ry rz zx zy zz vx vy vz wx wy wz Fx Fy Fz
    \endverbatim
    G is row-major, G_ab = du_a/dx_b.

    Version 2 (docs/model.md section 9) has three more lines after scheme,
    and nine more columns per segment:
    \verbatim
    foamfiberScene 2
    ...                                (as version 1 up to scheme)
    externalTorque <0|1>
    elastic none                       (or: elastic <E> <G> <tauD> <implicit|explicit>)
    startEnd <free|pinned|clamped>
    dt <dt> steps <nSteps>
    fibers <F> <N>
    F*N lines: d l rho rx ry rz zx zy zz vx vy vz wx wy wz Fx Fy Fz
               yx yy yz Tx Ty Tz t0x t0y t0z
    \endverbatim
    Version 3 names the force terms (the registration list
    terms/forceTerms.hxx: a new term needs no change of the format); as
    version 2 with the lines terms, gravity, externalForce and
    externalTorque replaced by three lines after flow:
    \verbatim
    foamfiberScene 3
    fluid ...  flow ...                (as version 1)
    forces <n> <term> ...              (n registered names, e.g. viscousDrag)
    coefficients <n> <name> <value> ...  (n pairs, e.g. cD 1; others default)
    g <gx> <gy> <gz>                   (gravity's g)
    inertia ...  solver ...  scheme ...
    elastic ...  startEnd ...          (as version 2)
    dt <dt> steps <nSteps>
    fibers <F> <N>
    F*N lines: the 27 columns of version 2 (F and T read with externalForce,
               externalTorque)
    \endverbatim

    y is the frame axis (all zero: no frames; required with elastic), T the
    external torque, t0 the equilibrium rotation of joint i (on segment i;
    that of segment 0 is ignored). A negative G means E/(2 (1 + 0.3)).

    Output (stdout without out.txt):
    \verbatim
    foamfiberState 1
    fibers <F> <N>
    F*N lines: rx ry rz zx zy zz vx vy vz wx wy wz      (%.17g)
    diagnostics <max||z|-1|> <max gap/l> <max residual> (maxima over steps)
    \endverbatim
    and for a version 2 scene with frames, "foamfiberState 2", the columns
    yx yy yz appended, and a fourth diagnostic, the max frame error.
    Bad input: a message naming the entry on stderr, exit code 1.

    --bench times nFibers (default 20000) fibres of 7 thesis segments
    (d = 50 um, l = 1 mm, rho = 1380, air) for nSteps (default 50) steps
    with all terms on, then with viscous drag and strain torque only, and
    prints microseconds per segment-step of the core (the exact flow
    evaluation is not timed); the same two with FiberStepper::stepBlock
    (all fibres in one block, laneWidth at a time, with the per-fibre
    outputs Re_s, joint forces and diagnostics); then all terms plus
    elastic joints (E = 10 GPa, implicit moments, docs/model.md 9.4-9.6).
    "free" runs the first two only, "block" the stepBlock two only,
    "elastic" the last only (for profiles).

SourceFiles
    fiberCoreDriver.cpp

\*---------------------------------------------------------------------------*/

#include "fiberStepper.hpp"
#include "linearFlow.hpp"
#include "turbulentDispersion.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <time.h>

using namespace foamfiber;

namespace
{

//- Error in the scene file
class SceneError
:
    public std::runtime_error
{
public:
    explicit SceneError(const std::string& msg) : std::runtime_error(msg) {}
};


struct Token
{
    std::string text;
    int line;
};


//- Token stream of a scene file
class Tokens
{
public:

    explicit Tokens(const std::string& fileName)
    :
        file_(fileName),
        pos_(0)
    {
        std::ifstream is(fileName.c_str());
        if (!is)
        {
            throw SceneError("cannot open scene file '" + fileName + "'");
        }
        std::string line;
        int lineNo = 0;
        while (std::getline(is, line))
        {
            ++lineNo;
            const std::size_t first = line.find_first_not_of(" \t\r\f\v");
            if (first == std::string::npos || line[first] == '#')
            {
                continue;
            }
            std::istringstream ls(line);
            Token t;
            t.line = lineNo;
            while (ls >> t.text)
            {
                tokens_.push_back(t);
            }
        }
    }

    std::string where() const
    {
        std::ostringstream os;
        os << file_ << ":";
        if (pos_ < tokens_.size())
        {
            os << tokens_[pos_].line;
        }
        else
        {
            os << "end of file";
        }
        return os.str();
    }

    [[noreturn]] void fail(const std::string& msg) const
    {
        throw SceneError(where() + ": " + msg);
    }

    const Token& next(const std::string& what)
    {
        if (pos_ >= tokens_.size())
        {
            fail("unexpected end of file, expected " + what);
        }
        return tokens_[pos_++];
    }

    void expectKeyword(const char* keyword)
    {
        if (pos_ >= tokens_.size())
        {
            fail(std::string("unexpected end of file, expected keyword '")
                + keyword + "'");
        }
        if (tokens_[pos_].text != keyword)
        {
            fail(std::string("expected keyword '") + keyword
                + "' but found '" + tokens_[pos_].text + "'");
        }
        ++pos_;
    }

    //- Peek at the next token (empty at the end)
    std::string peek() const
    {
        return pos_ < tokens_.size() ? tokens_[pos_].text : std::string();
    }

    double number(const std::string& what)
    {
        const std::size_t at = pos_;
        const Token& t = next(what);
        errno = 0;
        char* end = nullptr;
        const double x = std::strtod(t.text.c_str(), &end);
        if (end == t.text.c_str() || *end != '\0' || errno == ERANGE)
        {
            pos_ = at;
            fail("entry " + what + ": '" + t.text + "' is not a number");
        }
        if (!std::isfinite(x))
        {
            pos_ = at;
            fail("entry " + what + ": '" + t.text + "' is not finite");
        }
        return x;
    }

    long integer(const std::string& what)
    {
        const std::size_t at = pos_;
        const Token& t = next(what);
        errno = 0;
        char* end = nullptr;
        const long x = std::strtol(t.text.c_str(), &end, 10);
        if (end == t.text.c_str() || *end != '\0' || errno == ERANGE)
        {
            pos_ = at;
            fail("entry " + what + ": '" + t.text + "' is not an integer");
        }
        return x;
    }

    bool flag(const std::string& what)
    {
        const std::size_t at = pos_;
        const Token& t = next(what);
        if (t.text == "0")
        {
            return false;
        }
        if (t.text == "1")
        {
            return true;
        }
        pos_ = at;
        fail("entry " + what + ": '" + t.text + "' must be 0 or 1");
    }

    std::string word(const std::string& what)
    {
        return next(what).text;
    }

    //- Step back one token (for error messages naming it)
    void back()
    {
        if (pos_ > 0)
        {
            --pos_;
        }
    }

    bool atEnd() const { return pos_ >= tokens_.size(); }


private:

    std::string file_;
    std::vector<Token> tokens_;
    std::size_t pos_;
};


struct Scene
{
    ModelOptions opts;
    Vec3 U0;
    Mat3 G;
    double dt;
    long nSteps;
    int F;
    int N;
    std::vector<std::vector<FiberParams> > params;
    std::vector<FiberState> states;
    std::vector<std::vector<Vec3> > Fext;

    // Version 2 (docs/model.md section 9)
    int version;
    bool frames;
    std::vector<std::vector<Vec3> > Text;
    std::vector<std::vector<Vec3> > theta0;     //!< N-1 per fibre
};


//- The registered force terms (terms/forceTerms.hxx), as "a, b or c"
std::string forceTermNames()
{
    std::vector<std::string> n;
#define FOAMFIBER_TERM_NAME(name, Type, def) n.push_back(#name);
    FOAMFIBER_FORCE_TERMS(FOAMFIBER_TERM_NAME)
#undef FOAMFIBER_TERM_NAME
    std::string list;
    for (std::size_t k = 0; k < n.size(); ++k)
    {
        list += (k == 0 ? "" : k + 1 == n.size() ? " or " : ", ") + n[k];
    }
    return list;
}


//- The force terms of a version 3 scene, by the names of the registration
//  list: "forces <n> <term> ..." (n names), "coefficients <n> <name>
//  <value> ..." (n pairs; FOAMFIBER_FORCE_TERM_COEFFS, e.g. cD, >= 0; the
//  others keep their defaults) and "g <gx> <gy> <gz>"
void readForces(Tokens& tk, ForceTerms& t)
{
    tk.expectKeyword("forces");
#define FOAMFIBER_TERM_OFF(name, Type, def) t.name = false;
    FOAMFIBER_FORCE_TERMS(FOAMFIBER_TERM_OFF)
#undef FOAMFIBER_TERM_OFF
    const long nTerms = tk.integer("forces n");
    if (nTerms < 0)
    {
        tk.back();
        tk.fail("entry forces n: must be >= 0");
    }
    for (long k = 0; k < nTerms; ++k)
    {
        const std::string w = tk.word("forces term");
        bool known = false;
#define FOAMFIBER_TERM_ON(name, Type, def)                                    \
        if (w == #name)                                                       \
        {                                                                     \
            t.name = true;                                                    \
            known = true;                                                     \
        }
        FOAMFIBER_FORCE_TERMS(FOAMFIBER_TERM_ON)
#undef FOAMFIBER_TERM_ON
        if (!known)
        {
            tk.back();
            tk.fail("entry forces: unknown force term '" + w + "' ("
                + forceTermNames() + ")");
        }
    }

    tk.expectKeyword("coefficients");
    const long nCoeffs = tk.integer("coefficients n");
    if (nCoeffs < 0)
    {
        tk.back();
        tk.fail("entry coefficients n: must be >= 0");
    }
    for (long k = 0; k < nCoeffs; ++k)
    {
        const std::string w = tk.word("coefficient name");
        bool known = false;
        std::string names;
#define FOAMFIBER_TERM_COEFF(term, name, def)                                 \
        names += std::string(names.empty() ? "" : ", ") + #name;              \
        if (w == #name)                                                       \
        {                                                                     \
            t.name = tk.number("coefficients " #name);                        \
            if (t.name < 0)                                                   \
            {                                                                 \
                tk.back();                                                    \
                tk.fail("entry coefficients " #name ": must be >= 0");        \
            }                                                                 \
            known = true;                                                     \
        }
        FOAMFIBER_FORCE_TERM_COEFFS(FOAMFIBER_TERM_COEFF)
#undef FOAMFIBER_TERM_COEFF
        if (!known)
        {
            tk.back();
            tk.fail("entry coefficients: unknown coefficient '" + w + "' ("
                + names + ")");
        }
    }

    tk.expectKeyword("g");
    t.g(0) = tk.number("g gx");
    t.g(1) = tk.number("g gy");
    t.g(2) = tk.number("g gz");
}


Scene readScene(const std::string& fileName)
{
    Tokens tk(fileName);
    Scene s;

    tk.expectKeyword("foamfiberScene");
    {
        const long version = tk.integer("foamfiberScene version");
        if (version < 1 || version > 3)
        {
            tk.back();
            tk.fail("entry foamfiberScene: unsupported version "
                + std::to_string(version) + " (expected 1, 2 or 3)");
        }
        s.version = static_cast<int>(version);
    }

    tk.expectKeyword("fluid");
    s.opts.fluid.rho = tk.number("fluid rhoF");
    s.opts.fluid.nu = tk.number("fluid nu");
    if (s.opts.fluid.rho < 0)
    {
        tk.back(); tk.back();
        tk.fail("entry fluid: rhoF must be >= 0");
    }
    if (s.opts.fluid.nu < 0)
    {
        tk.back();
        tk.fail("entry fluid: nu must be >= 0");
    }

    tk.expectKeyword("flow");
    {
        const char* comp[3] = {"x", "y", "z"};
        for (int a = 0; a < 3; ++a)
        {
            s.U0(a) = tk.number(std::string("flow U0") + comp[a]);
        }
        for (int a = 0; a < 3; ++a)
        {
            for (int b = 0; b < 3; ++b)
            {
                s.G(a, b) = tk.number
                (
                    "flow G" + std::to_string(a + 1) + std::to_string(b + 1)
                );
            }
        }
    }

    ForceTerms& t = s.opts.terms;
    if (s.version >= 3)
    {
        readForces(tk, t);
    }
    else
    {
        tk.expectKeyword("terms");
        t.viscousDrag = tk.flag("terms viscousDrag");
        t.dynamicDrag = tk.flag("terms dynamicDrag");
        t.strainTorque = tk.flag("terms strainTorque");
        t.cD = tk.number("terms cD");
        if (t.cD < 0)
        {
            tk.back();
            tk.fail("entry terms cD: must be >= 0");
        }
    }

    tk.expectKeyword("inertia");
    {
        const std::string w = tk.word("inertia model");
        if (w == "cylinder")
        {
            t.rotationalInertia = RotationalInertia::cylinder;
        }
        else if (w == "thinRod")
        {
            t.rotationalInertia = RotationalInertia::thinRod;
        }
        else if (w == "none")
        {
            t.rotationalInertia = RotationalInertia::none;
        }
        else
        {
            tk.back();
            tk.fail("entry inertia: unknown model '" + w
                + "' (cylinder, thinRod or none)");
        }
    }

    if (s.version <= 2)
    {
        tk.expectKeyword("gravity");
        if (tk.peek() == "none")
        {
            tk.word("gravity");
            t.gravity = false;
            t.g.setZero();
        }
        else
        {
            t.gravity = true;
            t.g(0) = tk.number("gravity gx");
            t.g(1) = tk.number("gravity gy");
            t.g(2) = tk.number("gravity gz");
        }

        tk.expectKeyword("externalForce");
        t.externalForce = tk.flag("externalForce");
    }

    tk.expectKeyword("solver");
    {
        const std::string w = tk.word("solver type");
        if (w == "direct")
        {
            s.opts.solver = Solver::direct;
        }
        else if (w == "tikhonov")
        {
            s.opts.solver = Solver::tikhonov;
        }
        else
        {
            tk.back();
            tk.fail("entry solver: unknown solver '" + w
                + "' (direct or tikhonov)");
        }
        s.opts.tikhonovAlpha = tk.number("solver alpha");
        if (s.opts.tikhonovAlpha < 0)
        {
            tk.back();
            tk.fail("entry solver alpha: must be >= 0");
        }
    }

    tk.expectKeyword("scheme");
    {
        const std::string w = tk.word("scheme");
        if (w == "projected")
        {
            s.opts.scheme = Scheme::projected;
        }
        else if (w == "thesis")
        {
            s.opts.scheme = Scheme::thesis;
        }
        else if (w == "extrapolated")
        {
            s.opts.scheme = Scheme::extrapolated;
        }
        else
        {
            tk.back();
            tk.fail("entry scheme: unknown scheme '" + w
                + "' (projected, thesis or extrapolated)");
        }
    }

    if (s.version >= 2)
    {
        if (s.version == 2)
        {
            tk.expectKeyword("externalTorque");
            t.externalTorque = tk.flag("externalTorque");
        }

        tk.expectKeyword("elastic");
        ElasticJoints& el = s.opts.elastic;
        if (tk.peek() == "none")
        {
            tk.word("elastic");
            el.active = false;
        }
        else
        {
            el.active = true;
            el.E = tk.number("elastic E");
            el.G = tk.number("elastic G");
            el.dampingTime = tk.number("elastic dampingTime");
            const std::string w = tk.word("elastic moments");
            if (w == "implicit")
            {
                el.moments = JointMoments::implicitMoments;
            }
            else if (w == "explicit")
            {
                el.moments = JointMoments::explicitMoments;
            }
            else
            {
                tk.back();
                tk.fail("entry elastic moments: unknown '" + w
                    + "' (implicit or explicit)");
            }
        }

        tk.expectKeyword("startEnd");
        const std::string w = tk.word("startEnd");
        if (w == "free")
        {
            s.opts.startEnd = StartEnd::free;
        }
        else if (w == "pinned")
        {
            s.opts.startEnd = StartEnd::pinned;
        }
        else if (w == "clamped")
        {
            s.opts.startEnd = StartEnd::clamped;
        }
        else
        {
            tk.back();
            tk.fail("entry startEnd: unknown '" + w
                + "' (free, pinned or clamped)");
        }
    }

    tk.expectKeyword("dt");
    s.dt = tk.number("dt");
    if (!(s.dt > 0))
    {
        tk.back();
        tk.fail("entry dt: must be > 0");
    }
    tk.expectKeyword("steps");
    s.nSteps = tk.integer("steps");
    if (s.nSteps < 0)
    {
        tk.back();
        tk.fail("entry steps: must be >= 0");
    }

    tk.expectKeyword("fibers");
    {
        const long F = tk.integer("fibers F");
        if (F < 1 || F > 100000000L)
        {
            tk.back();
            tk.fail("entry fibers F: must be >= 1");
        }
        const long N = tk.integer("fibers N");
        if (N < 1 || N > 100000000L)
        {
            tk.back();
            tk.fail("entry fibers N: must be >= 1");
        }
        s.F = static_cast<int>(F);
        s.N = static_cast<int>(N);
    }

    s.params.assign(s.F, std::vector<FiberParams>(s.N));
    s.states.resize(s.F);
    s.Fext.assign(s.F, std::vector<Vec3>(s.N, Vec3::Zero()));
    s.Text.assign(s.F, std::vector<Vec3>(s.N, Vec3::Zero()));
    s.theta0.assign
    (
        s.F, std::vector<Vec3>(s.N > 1 ? s.N - 1 : 0, Vec3::Zero())
    );

    const char* col[27] =
    {
        "d", "l", "rho", "rx", "ry", "rz", "zx", "zy", "zz",
        "vx", "vy", "vz", "wx", "wy", "wz", "Fx", "Fy", "Fz",
        "yx", "yy", "yz", "Tx", "Ty", "Tz", "t0x", "t0y", "t0z"
    };
    const int nCol = s.version >= 2 ? 27 : 18;
    bool anyFrame = false;
    for (int f = 0; f < s.F; ++f)
    {
        s.states[f].resize(s.N, s.version >= 2);
        for (int i = 0; i < s.N; ++i)
        {
            const std::string entry =
                "fibre " + std::to_string(f) + " segment "
              + std::to_string(i);
            double x[27];
            for (int k = 0; k < nCol; ++k)
            {
                x[k] = tk.number(entry + " " + col[k]);
            }
            if (nCol == 27)
            {
                s.states[f].y[i] = Vec3(x[18], x[19], x[20]);
                anyFrame = anyFrame || s.states[f].y[i] != Vec3::Zero();
                s.Text[f][i] = Vec3(x[21], x[22], x[23]);
                if (i > 0)
                {
                    s.theta0[f][i-1] = Vec3(x[24], x[25], x[26]);
                }
            }
            FiberParams& p = s.params[f][i];
            p = FiberParams(x[0], x[1], x[2]);
            FiberState& st = s.states[f];
            st.r[i] = Vec3(x[3], x[4], x[5]);
            st.z[i] = Vec3(x[6], x[7], x[8]);
            st.v[i] = Vec3(x[9], x[10], x[11]);
            st.w[i] = Vec3(x[12], x[13], x[14]);
            s.Fext[f][i] = Vec3(x[15], x[16], x[17]);
        }
    }
    if (!tk.atEnd())
    {
        tk.fail("unexpected trailing entry '" + tk.peek() + "'");
    }
    s.frames = anyFrame;
    if (!s.frames)
    {
        for (int f = 0; f < s.F; ++f)
        {
            s.states[f].y.clear();
        }
    }
    if (s.opts.elastic.active && !s.frames && s.N > 1)
    {
        tk.fail("elastic joints need the frame axes y (columns yx yy yz)");
    }
    return s;
}


void writeState(std::FILE* os, const Scene& s, const StepDiagnostics& d)
{
    std::fprintf(os, "foamfiberState %d\n", s.frames ? 2 : 1);
    std::fprintf(os, "fibers %d %d\n", s.F, s.N);
    const int nq = s.frames ? 5 : 4;
    for (int f = 0; f < s.F; ++f)
    {
        const FiberState& st = s.states[f];
        for (int i = 0; i < s.N; ++i)
        {
            const Vec3* q[5] =
            {
                &st.r[i], &st.z[i], &st.v[i], &st.w[i],
                s.frames ? &st.y[i] : nullptr
            };
            for (int k = 0; k < nq; ++k)
            {
                for (int a = 0; a < 3; ++a)
                {
                    std::fprintf
                    (
                        os, (k == 0 && a == 0) ? "%.17g" : " %.17g",
                        (*q[k])(a)
                    );
                }
            }
            std::fprintf(os, "\n");
        }
    }
    if (s.frames)
    {
        std::fprintf
        (
            os, "diagnostics %.17g %.17g %.17g %.17g\n",
            d.maxAxisNormError, d.maxJointGap, d.maxConstraintResidual,
            d.maxFrameError
        );
    }
    else
    {
        std::fprintf
        (
            os, "diagnostics %.17g %.17g %.17g\n",
            d.maxAxisNormError, d.maxJointGap, d.maxConstraintResidual
        );
    }
}


FiberStepper makeStepper(const ModelOptions& opts, const std::string& file)
{
    try
    {
        return FiberStepper(opts);
    }
    catch (const std::invalid_argument& e)
    {
        throw SceneError(file + ": " + e.what());
    }
}


//- The scene's fibres stepped together by stepBlock (--block)
void runSceneBlock
(
    Scene& s,
    FiberStepper& stepper,
    const std::vector<SegmentConstants>& c,
    const LinearFlow& flow,
    std::FILE* os,
    const long every,
    StepDiagnostics& runDiag
)
{
    const int F = s.F;
    const int N = s.N;
    const std::size_t n = static_cast<std::size_t>(F)*N;
    std::vector<Vec3> r(n), z(n), v(n), w(n), Fext(n), Text(n);
    for (int f = 0; f < F; ++f)
    {
        for (int i = 0; i < N; ++i)
        {
            const int k = f*N + i;
            r[k] = s.states[f].r[i];
            z[k] = s.states[f].z[i];
            v[k] = s.states[f].v[i];
            w[k] = s.states[f].w[i];
            Fext[k] = s.Fext[f][i];
            Text[k] = s.Text[f][i];
        }
    }
    std::vector<SegmentFlow> fl(n);
    std::vector<double> Re(n);
    std::vector<Vec3> X(n);
    std::vector<StepDiagnostics> diag(static_cast<std::size_t>(F));

    FiberStepInput in(N, c.data(), nullptr);
    in.Fext = Fext.data();
    in.Text = Text.data();
    FiberBlock blk;
    blk.nFibres = F;
    blk.flow = fl.data();
    blk.r = r.data();
    blk.z = z.data();
    blk.v = v.data();
    blk.w = w.data();
    blk.forceStride = N;
    blk.Re = Re.data();
    blk.jointForce = X.data();
    blk.diag = diag.data();

    // The block state back into the scene, for writeState
    auto copyBack = [&]()
    {
        for (int f = 0; f < F; ++f)
        {
            for (int i = 0; i < N; ++i)
            {
                const int k = f*N + i;
                s.states[f].r[i] = r[k];
                s.states[f].z[i] = z[k];
                s.states[f].v[i] = v[k];
                s.states[f].w[i] = w[k];
            }
        }
    };

    for (long step = 0; step < s.nSteps; ++step)
    {
        flow.evaluate(static_cast<int>(n), r.data(), fl.data());
        stepper.stepBlock(in, s.dt, blk);
        for (int f = 0; f < F; ++f)
        {
            runDiag.combine(diag[static_cast<std::size_t>(f)]);
        }
        if (every > 0 && (step + 1) % every == 0 && step + 1 < s.nSteps)
        {
            copyBack();
            writeState(os, s, runDiag);
        }
    }
    copyBack();
}


int runScene
(
    const std::string& sceneFile,
    const std::string& outFile,
    const long every,
    const bool block
)
{
    Scene s = readScene(sceneFile);

    FiberStepper stepper = makeStepper(s.opts, sceneFile);

    // Constants once per fibre (sections 3-5: they depend only on d, l, rho)
    std::vector<std::vector<SegmentConstants> > consts(s.F);
    for (int f = 0; f < s.F; ++f)
    {
        consts[f].resize(s.N);
        for (int i = 0; i < s.N; ++i)
        {
            try
            {
                consts[f][i] = stepper.segmentConstants(s.params[f][i]);
            }
            catch (const std::invalid_argument& e)
            {
                throw SceneError
                (
                    sceneFile + ": fibre " + std::to_string(f)
                  + " segment " + std::to_string(i) + ": " + e.what()
                );
            }
        }
    }

    std::vector<std::vector<JointConstants> > joints(s.F);
    for (int f = 0; f < s.F; ++f)
    {
        joints[f] = stepper.jointConstants(consts[f]);
    }

    const LinearFlow flow(s.U0, s.G);
    std::vector<SegmentFlow> fl(s.N);
    stepper.reserve(s.N);

    std::FILE* os = stdout;
    if (!outFile.empty())
    {
        os = std::fopen(outFile.c_str(), "w");
        if (!os)
        {
            throw SceneError("cannot write '" + outFile + "'");
        }
    }

    if (block)
    {
        bool same = !s.frames && stepper.blockSteppable();
        for (int f = 1; f < s.F && same; ++f)
        {
            for (int i = 0; i < s.N; ++i)
            {
                const FiberParams& a = s.params[f][i];
                const FiberParams& b = s.params[0][i];
                same = same && a.d == b.d && a.l == b.l && a.rho == b.rho;
            }
        }
        if (!same)
        {
            throw SceneError
            (
                sceneFile + ": --block needs fibres of the same segments, no"
                " frames, free chains, solver direct and scheme projected or"
                " thesis"
            );
        }
    }

    StepDiagnostics runDiag;
    if (every > 0)
    {
        writeState(os, s, runDiag);
    }
    if (block)
    {
        runSceneBlock(s, stepper, consts[0], flow, os, every, runDiag);
    }
    for (long n = 0; n < s.nSteps && !block; ++n)
    {
        for (int f = 0; f < s.F; ++f)
        {
            FiberState& st = s.states[f];
            flow.evaluate(s.N, st.r.data(), fl.data());
            FiberStepInput in(s.N, consts[f].data(), fl.data());
            in.Fext = s.Fext[f].data();
            in.Text = s.Text[f].data();
            in.joints = joints[f].data();
            in.theta0 = s.theta0[f].data();
            in.sampler = &flow;     // the second-order scheme (7.1)
            const StepDiagnostics d = stepper.step
            (
                in, s.dt,
                FiberStateView
                (
                    st.r.data(), st.z.data(), st.v.data(), st.w.data(),
                    s.frames ? st.y.data() : nullptr
                )
            );
            runDiag.combine(d);
        }
        // A trajectory: the state every `every` steps (after step n+1)
        if (every > 0 && (n + 1) % every == 0 && n + 1 < s.nSteps)
        {
            writeState(os, s, runDiag);
        }
    }
    writeState(os, s, runDiag);
    if (os == stdout)
    {
        std::fflush(stdout);
    }
    else if (std::fclose(os) != 0)
    {
        throw SceneError("error writing '" + outFile + "'");
    }
    return 0;
}


//- CPU time of this thread [s] (robust against other load on the machine)
double threadCpuSeconds()
{
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9*double(ts.tv_nsec);
}


//- Time nFibers x 7 segments x nSteps with the given terms; returns
//  microseconds per segment-step of the core
double benchOnce
(
    const ForceTerms& terms,
    const int nFibers,
    const int nSteps,
    StepDiagnostics& diag,
    const bool elastic = false,
    const bool block = false
)
{
    const int N = 7;
    ModelOptions opts;
    opts.terms = terms;
    opts.fluid = Fluid(1.2, 1.5e-5);
    if (elastic)
    {
        // Cellulose, implicit moments (docs/model.md 9.4)
        opts.elastic.active = true;
        opts.elastic.E = 1e10;
    }
    FiberStepper stepper(opts);

    const std::vector<FiberParams> p(N, FiberParams(50e-6, 1e-3, 1380.0));
    const std::vector<SegmentConstants> c = stepper.computeConstants(p);
    const std::vector<JointConstants> jc = stepper.jointConstants(c);

    // A general linear flow: shear 100 1/s plus some strain and rotation
    Mat3 G;
    G << 10.0, 100.0, 0.0,
         -5.0, -10.0, 20.0,
          3.0,   0.0,  0.0;
    const LinearFlow flow(Vec3(0.1, 0.0, 0.0), G);

    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);

    std::vector<Vec3> r(nFibers*N), z(nFibers*N), v(nFibers*N), w(nFibers*N);
    std::vector<Vec3> Fext(nFibers*N);
    std::vector<Vec3> y(elastic ? nFibers*N : 0);
    std::vector<SegmentFlow> fl(nFibers*N);
    for (int f = 0; f < nFibers; ++f)
    {
        const Vec3 centre(0.05*uni(rng), 0.05*uni(rng), 0.05*uni(rng));
        Vec3 q = centre;
        for (int i = 0; i < N; ++i)
        {
            Vec3 zi(uni(rng), uni(rng), uni(rng));
            zi += Vec3(2.0, 0.0, 0.0);
            zi.normalize();
            const int k = f*N + i;
            z[k] = zi;
            q += (i > 0 ? 0.5*p[i-1].l*z[k-1] : Vec3(Vec3::Zero()))
               + 0.5*p[i].l*zi;
            r[k] = q;
            v[k] = flow.velocity(q);
            w[k] = flow.Omega();
            Fext[k] = 1e-9*Vec3(uni(rng), uni(rng), uni(rng));
        }
        if (elastic)
        {
            parallelTransportFrames(N, &z[f*N], &y[f*N]);
        }
    }
    stepper.reserve(N);

    // stepBlock: the block of all fibres, with the per-fibre outputs the
    // cloud keeps (Re_s, joint forces, diagnostics)
    std::vector<double> Re(block ? nFibers*N : 0);
    std::vector<Vec3> Xend(block ? nFibers*N : 0);
    std::vector<StepDiagnostics> diags(block ? nFibers : 0);
    FiberBlock blk;
    blk.nFibres = nFibers;
    blk.flow = fl.data();
    blk.r = r.data();
    blk.z = z.data();
    blk.v = v.data();
    blk.w = w.data();
    blk.forceStride = N;
    blk.Re = Re.data();
    blk.jointForce = Xend.data();
    blk.diag = diags.data();
    FiberStepInput inBlock(N, c.data(), nullptr);
    inBlock.Fext = Fext.data();

    const double dt = 1e-5;
    double seconds = 0;
    for (int n = 0; n < nSteps; ++n)
    {
        for (int k = 0; k < nFibers*N; ++k)
        {
            flow.evaluate(r[k], fl[k]);
        }
        const double t0 = threadCpuSeconds();
        if (block)
        {
            stepper.stepBlock(inBlock, dt, blk);
            for (int f = 0; f < nFibers; ++f)
            {
                diag.combine(diags[f]);
            }
        }
        for (int f = 0; f < nFibers && !block; ++f)
        {
            const int k = f*N;
            if (elastic)
            {
                FiberStepInput in(N, c.data(), &fl[k]);
                in.Fext = &Fext[k];
                in.joints = jc.data();
                diag.combine
                (
                    stepper.step
                    (
                        in, dt, FiberStateView(&r[k], &z[k], &v[k], &w[k], &y[k])
                    )
                );
                continue;
            }
            const StepDiagnostics d = stepper.step
            (
                N, c.data(), &fl[k], &Fext[k], dt,
                &r[k], &z[k], &v[k], &w[k]
            );
            diag.combine(d);
        }
        seconds += threadCpuSeconds() - t0;
    }
    return 1e6*seconds/(double(nFibers)*N*nSteps);
}


//- which: "all" (the three sets below), "free" (the first two, no elastic
//  joints) or "elastic" (the third)
int runBench(const int nFibers, const int nSteps, const std::string& which)
{
    std::printf
    (
        "fiberCoreDriver --bench: %d fibres x 7 segments x %d steps\n",
        nFibers, nSteps
    );

    ForceTerms all;
    all.viscousDrag = true;
    all.dynamicDrag = true;
    all.strainTorque = true;
    all.cD = 1.0;
    all.rotationalInertia = RotationalInertia::cylinder;
    all.gravity = true;
    all.g = Vec3(0, 0, -9.81);
    all.externalForce = true;

    ForceTerms visc;
    visc.viscousDrag = true;
    visc.dynamicDrag = false;
    visc.strainTorque = true;
    visc.rotationalInertia = RotationalInertia::cylinder;

    StepDiagnostics d1, d2, d3, d4, d5;
    const bool free = (which == "all" || which == "free");
    const bool block = (which == "all" || which == "block");
    const bool elastic = (which == "all" || which == "elastic");
    const double t1 = free ? benchOnce(all, nFibers, nSteps, d1) : 0;
    const double t2 = free ? benchOnce(visc, nFibers, nSteps, d2) : 0;
    const double t4 =
        block ? benchOnce(all, nFibers, nSteps, d4, false, true) : 0;
    const double t5 =
        block ? benchOnce(visc, nFibers, nSteps, d5, false, true) : 0;
    const double t3 = elastic ? benchOnce(all, nFibers, nSteps, d3, true) : 0;
    if (free)
    {
        std::printf
        (
            "all terms (viscous, dynamic, strain, cylinder, gravity, external):"
            " %.4f us per segment-step\n", t1
        );
        std::printf
        (
            "viscous drag + strain torque + cylinder inertia:"
            "                   %.4f us per segment-step\n", t2
        );
    }
    if (block)
    {
        std::printf
        (
            "stepBlock, all terms:"
            "                                              %.4f us per"
            " segment-step", t4
        );
        if (free)
        {
            std::printf(" (%.3fx step)", t4/t1);
        }
        std::printf("\n");
        std::printf
        (
            "stepBlock, viscous drag + strain torque + cylinder inertia:"
            "        %.4f us per segment-step", t5
        );
        if (free)
        {
            std::printf(" (%.3fx step)", t5/t2);
        }
        std::printf("\n");
    }
    if (elastic)
    {
        std::printf
        (
            "all terms + elastic joints (E = 10 GPa, implicit, 6x6 blocks):"
            "     %.4f us per segment-step", t3
        );
        if (free)
        {
            std::printf(" (%.2fx all terms)", t3/t1);
        }
        std::printf("\n");
    }
    if (free || block)
    {
        const StepDiagnostics& d = free ? d1 : d4;
        std::printf
        (
            "diagnostics (all terms): max||z|-1| %.3g, max gap/l %.3g,"
            " max residual %.3g m/s\n",
            d.maxAxisNormError, d.maxJointGap, d.maxConstraintResidual
        );
    }
    if (free && block)
    {
        // The same fibres, steps and flow: stepBlock does the operations
        // of step in the same order, so the diagnostics agree exactly
        const bool same =
            d1.maxAxisNormError == d4.maxAxisNormError
         && d1.maxJointGap == d4.maxJointGap
         && d1.maxConstraintResidual == d4.maxConstraintResidual
         && d2.maxAxisNormError == d5.maxAxisNormError
         && d2.maxJointGap == d5.maxJointGap
         && d2.maxConstraintResidual == d5.maxConstraintResidual;
        std::printf
        (
            "stepBlock diagnostics %s those of step\n",
            same ? "equal" : "DIFFER FROM"
        );
    }
    return 0;
}


void usage()
{
    std::fprintf
    (
        stderr,
        "Usage: fiberCoreDriver [--every K] [--block] scene.txt [out.txt]\n"
        "           (--every K: also the initial state and every K-th step,\n"
        "           as consecutive state blocks)\n"
        "       fiberCoreDriver --bench [nFibers [nSteps [all|free|block|elastic]]]\n"
    );
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    try
    {
        if (argc == 2 && std::string(argv[1]) == "--terms")
        {
            // The registration list (terms/forceTerms.hxx), for the scene
            // writer's check (tests/test_core.py)
            std::cout << "forces";
#define FOAMFIBER_TERM_NAME(name, Type, def) std::cout << ' ' << #name;
            FOAMFIBER_FORCE_TERMS(FOAMFIBER_TERM_NAME)
#undef FOAMFIBER_TERM_NAME
            std::cout << "\ncoefficients";
#define FOAMFIBER_TERM_COEFF(term, name, def) std::cout << ' ' << #name;
            FOAMFIBER_FORCE_TERM_COEFFS(FOAMFIBER_TERM_COEFF)
#undef FOAMFIBER_TERM_COEFF
            std::cout << std::endl;
            return 0;
        }
        if (argc == 10 && std::string(argv[1]) == "--dispersion")
        {
            // --dispersion seed firstId nFibres k epsilon CT dt nSteps: the
            // displacement x = sum u'_step dt of fibres following the eddies
            // of turbulentDispersion.hpp (tests/test_dispersion_core.py),
            // one line per fibre: x y z and the number of eddies drawn
            const std::uint64_t seed = std::strtoull(argv[2], nullptr, 10);
            const std::uint64_t id0 = std::strtoull(argv[3], nullptr, 10);
            const long nF = std::atol(argv[4]);
            const double k = std::atof(argv[5]);
            const double eps = std::atof(argv[6]);
            const double CT = std::atof(argv[7]);
            const double dt = std::atof(argv[8]);
            const long nSteps = std::atol(argv[9]);
            std::cout.precision(17);
            for (long f = 0; f < nF; ++f)
            {
                foamfiber::dispersion::EddyState e;
                double x[3] = {0, 0, 0};
                for (long n = 0; n < nSteps; ++n)
                {
                    double um[3];
                    foamfiber::dispersion::advance
                    (
                        seed, id0 + std::uint64_t(f), k, eps, CT, dt, e, um
                    );
                    for (int c = 0; c < 3; ++c)
                    {
                        x[c] += um[c]*dt;
                    }
                }
                std::cout << x[0] << ' ' << x[1] << ' ' << x[2] << ' ' << e.n
                    << '\n';
            }
            return 0;
        }
        if (argc >= 2 && std::string(argv[1]) == "--bench")
        {
            int nFibers = 20000;
            int nSteps = 50;
            if (argc >= 3)
            {
                nFibers = std::atoi(argv[2]);
            }
            if (argc >= 4)
            {
                nSteps = std::atoi(argv[3]);
            }
            const std::string which = argc >= 5 ? argv[4] : "all";
            if
            (
                nFibers < 1 || nSteps < 1 || argc > 5
             || (which != "all" && which != "free" && which != "block"
              && which != "elastic")
            )
            {
                usage();
                return 1;
            }
            return runBench(nFibers, nSteps, which);
        }
        long every = 0;
        bool block = false;
        int a = 1;
        while (a < argc)
        {
            const std::string opt(argv[a]);
            if (opt == "--every" && a + 1 < argc)
            {
                every = std::atol(argv[a + 1]);
                a += 2;
                if (every < 1)
                {
                    usage();
                    return 1;
                }
            }
            else if (opt == "--block")
            {
                block = true;
                ++a;
            }
            else
            {
                break;
            }
        }
        if (argc - a < 1 || argc - a > 2)
        {
            usage();
            return 1;
        }
        return runScene
        (
            argv[a], argc - a == 2 ? argv[a + 1] : "", every, block
        );
    }
    catch (const SceneError& e)
    {
        std::fprintf(stderr, "fiberCoreDriver: error: %s\n", e.what());
        return 1;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "fiberCoreDriver: error: %s\n", e.what());
        return 1;
    }
}

// ************************************************************************* //
