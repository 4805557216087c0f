/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The initial fibres of a set: the shape (straight, zigzag or a shape
    file), the placement (box, with random orientations and random
    sequential addition without overlaps as options, docs/model.md 12.7;
    points; a parallel start keeps the fibres its processor owns) and the
    reading of the continuous injection

\*---------------------------------------------------------------------------*/

#include "fiberSet.H"
#include "Pstream.H"
#include "dictionaryChecks.H"
#include "IStringStream.H"
#include "Time.H"
#include "Random.H"
#include "IFstream.H"
#include "DynamicList.H"
#include "unitConversion.H"
#include "fiberStop.H"
#include "capsuleBins.hpp"

#include <cmath>
#include <string>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

inline foamfiber::Vec3 toVec3(const Foam::vector& a)
{
    return foamfiber::Vec3(a.x(), a.y(), a.z());
}


//- Orientation of the fibres of placement box (docs/model.md 12.7)
enum class boxOrientation
{
    fixed,      //!< the shape as given (entry direction of the set)
    random      //!< a uniform random rotation of the shape per fibre
};

const Foam::Enum<boxOrientation> boxOrientationNames
({
    { boxOrientation::fixed, "fixed" },
    { boxOrientation::random, "random" },
});


//- Overlaps of the capsules of placement box (docs/model.md 12.7)
enum class boxOverlap
{
    allowed,    //!< centres drawn independently
    none        //!< random sequential addition: no two capsules overlap
};

const Foam::Enum<boxOverlap> boxOverlapNames
({
    { boxOverlap::allowed, "allowed" },
    { boxOverlap::none, "none" },
});


//- A uniform random rotation (Haar measure on SO(3)) from three numbers
//  u1, u2, u3 uniform on [0, 1): the unit quaternion (Shoemake, "Uniform
//  random rotations", Graphics Gems III, 1992, 124-132)
//      q = (sqrt(1 - u1) sin(2 pi u2), sqrt(1 - u1) cos(2 pi u2),
//           sqrt(u1) sin(2 pi u3), sqrt(u1) cos(2 pi u3))
//  (x, y, z, w), as its rotation matrix; R e for any fixed unit e is then
//  uniform on the sphere (isotropic: <(R e)(R e)^T> = I/3)
foamfiber::Mat3 uniformRotation
(
    const double u1,
    const double u2,
    const double u3
)
{
    const double twoPi = 2*M_PI;
    const double a = std::sqrt(1 - u1);
    const double b = std::sqrt(u1);
    const double x = a*std::sin(twoPi*u2);
    const double y = a*std::cos(twoPi*u2);
    const double z = b*std::sin(twoPi*u3);
    const double w = b*std::cos(twoPi*u3);
    foamfiber::Mat3 R;
    R << 1 - 2*(y*y + z*z), 2*(x*y - z*w), 2*(x*z + y*w),
         2*(x*y + z*w), 1 - 2*(x*x + z*z), 2*(y*z - x*w),
         2*(x*z - y*w), 2*(y*z + x*w), 1 - 2*(x*x + y*y);
    return R;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Static Data * * * * * * * * * * * * * * * //

const Foam::Enum<Foam::fiberSet::injectionOrientation>
Foam::fiberSet::injectionOrientationNames
({
    { injectionOrientation::random, "random" },
    { injectionOrientation::fixed, "fixed" },
    { injectionOrientation::normal, "normal" },
});


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::fiberSet::readInjection(const dictionary& dict)
{
    const dictionary* ip = dict.findDict("injection");
    if (!ip)
    {
        if (dict.found("injection"))
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'fiberSets." << name_ << ".injection' must be a"
                << " sub-dictionary { type none|patch; ... }" << nl
                << exit(FatalIOError);
        }
        return;
    }
    const dictionary& id = *ip;
    const word type =
        fiberInput::readChoice(id, "type", wordList({"none", "patch"}));
    if (type == "none")
    {
        fiberInput::checkKeywords(id, wordList({"type"}));
        return;
    }
    fiberInput::checkKeywords
    (
        id,
        wordList
        ({
            "type", "patch", "rate", "start", "end", "orientation", "seed"
        })
    );
    if (fiberInput::readChoice
        (
            dict, "shape", wordList({"straight", "zigzag", "file"})
        ) == "file")
    {
        FatalIOErrorInFunction(dict)
            << "Fibre set " << name_ << ": injection needs shape straight or"
            << " zigzag (the shape of every injected fibre); shape file gives"
            << " absolute centres" << nl << exit(FatalIOError);
    }
    injection_.active = true;
    injection_.patch = fiberInput::get<word>(id, "patch");
    injection_.rate = fiberInput::readPositive(id, "rate");
    injection_.start = fiberInput::getOrDefault<scalar>(id, "start", 0);
    injection_.end = fiberInput::getOrDefault<scalar>(id, "end", GREAT);
    if (!(injection_.end > injection_.start))
    {
        FatalIOErrorInEntry(id, "end")
            << "Entry 'fiberSets." << name_ << ".injection.end' = "
            << injection_.end << " s must be after start = "
            << injection_.start << " s" << nl << exit(FatalIOError);
    }
    injection_.orientation = fiberInput::readEnum
    (
        id, "orientation", injectionOrientationNames,
        injectionOrientation::random
    );
    injection_.seed = fiberInput::getOrDefault<label>(id, "seed", 1);
}


Foam::label Foam::fiberSet::injectionSpec::count(const scalar t) const
{
    if (!active || !(t > start))
    {
        return 0;
    }
    // A small tolerance: the same count for a time read back at a restart
    // (a round-off away from the time of the uninterrupted run). The rate
    // was checked at start against the run's endTime (fiberSet::fiberSet);
    // a count beyond a label (endTime raised since) is an error, not a
    // conversion of a too large double (undefined, a SIGFPE)
    const double n =
        std::floor(double(rate)*(min(t, end) - start)*(1 + 1e-12) + 1e-9);
    if (!(n < double(labelMax)))
    {
        FatalErrorInFunction
            << "Injection through patch " << patch << ": rate " << rate
            << " fibres/s x " << min(t, end) - start << " s = " << n
            << " fibres by time " << t << " s, more than the largest label "
            << labelMax << nl << "    Lower the rate or end the injection"
            << " earlier (entries injection.rate, injection.end)" << nl
            << exit(FatalError);
    }
    return label(n);
}


void Foam::fiberSet::appendFiber
(
    const std::vector<foamfiber::Vec3>& r,
    const std::vector<foamfiber::Vec3>& z,
    const std::vector<foamfiber::Vec3>& y,
    const label id
)
{
    for (label i = 0; i < N_; ++i)
    {
        r_.push_back(r[i]);
        z_.push_back(z[i]);
        v_.push_back(foamfiber::Vec3::Zero());
        w_.push_back(foamfiber::Vec3::Zero());
    }
    if (hasFrames())
    {
        // Frames given (one Gram-Schmidt step against z) or parallel
        // transported along the chain (docs/model.md 9.1)
        const std::size_t o = y_.size();
        y_.resize(o + N_);
        foamfiber::Vec3* yf = &y_[o];
        if (y.empty())
        {
            foamfiber::parallelTransportFrames(int(N_), z.data(), yf);
        }
        else
        {
            for (label i = 0; i < N_; ++i)
            {
                yf[i] = foamfiber::orthonormalised(y[i], z[i]);
            }
        }
        if (initialEquilibrium())
        {
            theta0_.resize(o + N_);
            relativeRotations(yf, z.data(), &theta0_[o]);
        }
    }
    fiberIds_.append(id < 0 ? nextId_++ : id);
    status_.append(FREE);
}


std::string Foam::fiberSet::placingText(const label f, const label n) const
{
    return "at start-up, placing the fibres of set " + name_ + " (fibre "
        + std::to_string(f) + " of " + std::to_string(n) + ")";
}


void Foam::fiberSet::placeFromFile
(
    const dictionary& dict,
    const Time& runTime,
    const startFilter& keep
)
{
    using foamfiber::Vec3;

    if (dict.found("placement"))
    {
        FatalIOErrorInFunction(dict)
            << "Fibre set " << name_ << ": 'placement' is not used with"
            << " 'shape file' (the file gives absolute centres)" << nl
            << exit(FatalIOError);
    }
    fileName fName(fiberInput::get<fileName>(dict, "file"));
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
    // One segment per line: 6 columns "rx ry rz zx zy zz" or 9 with
    // the frame axis "yx yy yz" (every line alike); blank lines and
    // comment lines starting with '#' or '//' (as numpy.savetxt writes
    // its header) are skipped, a '//' comment may end a line
    DynamicList<scalar> values;
    DynamicList<label> lineOf;      // line of each segment row
    label cols = 0;
    label colsLine = 0;
    label lineNo = 0;
    std::string line;
    auto where = [&](const label l) -> std::string
    {
        return "File " + fName + " (shape file of fibre set " + name_
            + "), line " + std::to_string(l) + ": ";
    };
    while (is.good())
    {
        is.getLine(line);
        ++lineNo;
        const std::string::size_type first =
            line.find_first_not_of(" \t\r");
        if
        (
            first == std::string::npos
         || line[first] == '#'
         || line.compare(first, 2, "//") == 0
        )
        {
            continue;
        }
        line += '\n';     // ends a trailing // comment
        IStringStream ls(line);
        label n = 0;
        while (true)
        {
            token tok(ls);
            if (!tok.good())
            {
                break;
            }
            if (!tok.isNumber() || !std::isfinite(tok.number()))
            {
                FatalIOErrorInFunction(dict)
                    << where(lineNo).c_str() << "expected numbers"
                    << " 'rx ry rz zx zy zz [yx yy yz]', got " << tok
                    << nl << exit(FatalIOError);
            }
            values.append(tok.number());
            ++n;
        }
        if (n == 0)
        {
            continue;
        }
        if ((n != 6 && n != 9) || (cols && n != cols))
        {
            FatalIOErrorInFunction(dict)
                << where(lineNo).c_str() << n << " numbers; every line"
                << " has 6 'rx ry rz zx zy zz' or every line 9"
                << " 'rx ry rz zx zy zz yx yy yz'"
                << (cols ? " (line " : "")
                << (cols ? Foam::name(colsLine) : word::null)
                << (cols ? " has " : "")
                << (cols ? Foam::name(cols) : word::null)
                << (cols ? ")" : "") << nl << exit(FatalIOError);
        }
        if (!cols)
        {
            colsLine = lineNo;
        }
        cols = n;
        lineOf.append(lineNo);
    }
    const label perFiber = cols*N_;
    if (values.empty() || values.size() % perFiber != 0)
    {
        FatalIOErrorInFunction(dict)
            << "File " << fName << " (shape file of fibre set " << name_
            << "): " << lineOf.size() << " lines of numbers is not a"
            << " multiple of N = " << N_ << " (one line per segment)"
            << nl << exit(FatalIOError);
    }
    if (cols == 9 && !hasFrames())
    {
        Info<< "    Fibre set " << name_ << ": frame axes y of " << fName
            << " not used (no elasticJoints)" << endl;
    }
    const label nF = values.size()/perFiber;
    checkMemory(dict, runTime, nF);
    reserveFibers(nF);
    std::vector<Vec3> r(N_), z(N_), y(cols == 9 && hasFrames() ? N_ : 0);
    for (label f = 0; f < nF; ++f)
    {
        if (f > 0 && f % stopPollInterval == 0)
        {
            fiberStop::pollLocal(runTime, [&]()
            {
                return placingText(f, nF);
            });
        }
        for (label i = 0; i < N_; ++i)
        {
            const label o = f*perFiber + cols*i;
            const label l = lineOf[f*N_ + i];
            r[i] = Vec3(values[o], values[o+1], values[o+2]);
            z[i] = Vec3(values[o+3], values[o+4], values[o+5]);
            if (!(z[i].norm() > 0))
            {
                FatalIOErrorInFunction(dict)
                    << where(l).c_str() << "fibre " << f << ", segment "
                    << i << ": zero axis" << nl << exit(FatalIOError);
            }
            z[i].normalize();
            if (!y.empty())
            {
                y[i] = Vec3(values[o+6], values[o+7], values[o+8]);
                const Vec3 yp = y[i] - y[i].dot(z[i])*z[i];
                if (!(yp.norm() > 1e-6*y[i].norm()))
                {
                    FatalIOErrorInFunction(dict)
                        << where(l).c_str() << "fibre " << f
                        << ", segment " << i << ": frame axis y = ("
                        << y[i](0) << ' ' << y[i](1) << ' ' << y[i](2)
                        << ") is zero or parallel to the axis z" << nl
                        << exit(FatalIOError);
                }
            }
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
                    << where(lineOf[f*N_ + i + 1]).c_str() << "fibre "
                    << f << ": joint " << i + 1 << " is open by "
                    << gap.norm() << " m (more than 1e-6 l): the end of"
                    << " segment " << i << " (line " << lineOf[f*N_ + i]
                    << ") must be the start of segment " << i + 1 << nl
                    << exit(FatalIOError);
            }
        }
        appendFiber(r, z, y);
    }
    if (placed_)
    {
        // Every fibre of the file, for the overlap none of later sets
        for (std::size_t k = 0; k < r_.size(); ++k)
        {
            const label i = label(k) % N_;
            placed_->r.push_back(r_[k]);
            placed_->z.push_back(z_[k]);
            placed_->l.push_back(params_[i].l);
            placed_->d.push_back(params_[i].d);
        }
    }
    if (keep)
    {
        // A parallel start: the fibres this processor owns (a shape
        // file is read whole)
        List<point> p0(nFibers());
        forAll(p0, f)
        {
            p0[f] = point(r_[f*N_](0), r_[f*N_](1), r_[f*N_](2));
        }
        boolList mask;
        keep(*this, 0, p0, mask);
        DynamicList<label> own;
        forAll(mask, f)
        {
            if (mask[f])
            {
                own.append(f);
            }
        }
        reorder(own);
    }
}


Foam::List<Foam::vector> Foam::fiberSet::placementCentres
(
    const dictionary& dict,
    const Time& runTime,
    const std::vector<foamfiber::Vec3>& q,
    const std::vector<foamfiber::Vec3>& axes,
    std::vector<foamfiber::Mat3>& R
)
{
    using foamfiber::Vec3;

    const dictionary& pl = dict.subDict("placement");
    const word type = fiberInput::readChoice
    (
        pl, "type", wordList({"box", "points"})
    );
    List<vector> centres;
    R.clear();
    if (type == "box")
    {
        fiberInput::checkKeywords
        (
            pl,
            wordList
            ({
                "type", "count", "min", "max", "seed", "orientation",
                "overlap", "maxAttempts"
            })
        );
        const label count = fiberInput::get<label>(pl, "count");
        if (count < 0)
        {
            FatalIOErrorInFunction(pl)
                << "Entry 'count' of fibre set " << name_ << " = " << count
                << ": must be >= 0" << nl << exit(FatalIOError);
        }
        const vector lo = fiberInput::get<vector>(pl, "min");
        const vector hi = fiberInput::get<vector>(pl, "max");
        const boxOrientation orientation = fiberInput::readEnum
        (
            pl, "orientation", boxOrientationNames, boxOrientation::fixed
        );
        const boxOverlap overlap = fiberInput::readEnum
        (
            pl, "overlap", boxOverlapNames, boxOverlap::allowed
        );
        const label maxAttempts =
            fiberInput::getOrDefault<label>(pl, "maxAttempts", 1000);
        if (pl.found("maxAttempts") && overlap != boxOverlap::none)
        {
            FatalIOErrorInEntry(pl, "maxAttempts")
                << "Entry 'fiberSets." << name_ << ".placement.maxAttempts'"
                << " is used with 'overlap none' only (overlap is "
                << boxOverlapNames[overlap] << ")" << nl << exit(FatalIOError);
        }
        if (maxAttempts < 1)
        {
            FatalIOErrorInEntry(pl, "maxAttempts")
                << "Entry 'fiberSets." << name_ << ".placement.maxAttempts' = "
                << maxAttempts << ": the draws per fibre must be >= 1" << nl
                << exit(FatalIOError);
        }
        Random rng(fiberInput::getOrDefault<label>(pl, "seed", 1));
        // Before the fibres are allocated: their memory against the
        // machine's
        checkMemory(dict, runTime, count);
        centres.setSize(count);
        const bool rotate = orientation == boxOrientation::random;
        if (rotate)
        {
            R.resize(count);
        }
        // One draw: the centre (the draws of the versions before, in the
        // same order) then, with orientation random, the rotation
        auto draw = [&](const label j)
        {
            vector& c = centres[j];
            for (direction k = 0; k < vector::nComponents; ++k)
            {
                c[k] = lo[k] + rng.sample01<scalar>()*(hi[k] - lo[k]);
            }
            if (rotate)
            {
                const scalar u1 = rng.sample01<scalar>();
                const scalar u2 = rng.sample01<scalar>();
                const scalar u3 = rng.sample01<scalar>();
                R[j] = uniformRotation(u1, u2, u3);
            }
        };
        if (overlap == boxOverlap::allowed)
        {
            forAll(centres, j)
            {
                if (j > 0 && j % stopPollInterval == 0)
                {
                    // Every processor draws every centre: collective
                    fiberStop::pollCollective(runTime, [&]()
                    {
                        return placingText(j, count);
                    });
                }
                draw(j);
            }
            return centres;
        }

        // Random sequential addition (12.7): each fibre drawn again until
        // none of its capsules overlaps a capsule placed before (the
        // incremental bin grid of capsuleBins.hpp: O(count) for a bounded
        // density); every processor places every fibre alike
        scalar reach = 0;       // segment centres from the fibre's centre
        scalar cutoff = 0;      // largest l + d
        scalar vFibre = 0;      // capsule volume of one fibre
        for (label i = 0; i < N_; ++i)
        {
            const scalar l = params_[i].l;
            const scalar d = params_[i].d;
            reach = max(reach, scalar(q[i].norm()));
            cutoff = max(cutoff, l + d);
            vFibre += constant::mathematical::pi*(d*d*l/4 + d*d*d/6);
        }
        foamfiber::CapsuleBins bins;
        bins.reset
        (
            toVec3(lo) - Vec3::Constant(reach),
            toVec3(hi) + Vec3::Constant(reach),
            cutoff,
            long(count)*long(N_)
        );
        // The capsules of the sets placed before that can reach this box
        label nBefore = 0;
        if (placed_)
        {
            const placedCapsules& pc = *placed_;
            const Vec3 a = toVec3(lo) - Vec3::Constant(reach);
            const Vec3 b = toVec3(hi) + Vec3::Constant(reach);
            for (std::size_t k = 0; k < pc.r.size(); ++k)
            {
                const double far = cutoff + 0.5*(pc.l[k] + pc.d[k]);
                const Vec3 x = pc.r[k];
                if
                (
                    (x.array() > (a.array() - far)).all()
                 && (x.array() < (b.array() + far)).all()
                )
                {
                    bins.insert(x, pc.z[k], pc.l[k], pc.d[k]);
                    ++nBefore;
                }
            }
        }
        std::vector<Vec3> r(N_), z(N_);
        forAll(centres, j)
        {
            if (j > 0 && j % stopPollInterval == 0)
            {
                fiberStop::pollCollective(runTime, [&]()
                {
                    return placingText(j, count);
                });
            }
            bool placed = false;
            for (label attempt = 0; attempt < maxAttempts && !placed; ++attempt)
            {
                draw(j);
                const Vec3 c = toVec3(centres[j]);
                placed = true;
                for (label i = 0; i < N_ && placed; ++i)
                {
                    r[i] = rotate ? Vec3(R[j]*q[i] + c) : Vec3(q[i] + c);
                    z[i] = rotate ? Vec3(R[j]*axes[i]) : axes[i];
                    placed = !bins.overlaps
                    (
                        r[i], z[i], params_[i].l, params_[i].d
                    );
                }
            }
            if (!placed)
            {
                // The volume fraction reached, of a box of non-zero volume
                const vector span = max(hi - lo, vector::zero);
                const scalar vBox = span.x()*span.y()*span.z();
                std::string fill;
                if (vBox > 0)
                {
                    fill = "; the placed capsules fill "
                        + Foam::name(std::round(1000*scalar(j)*vFibre/vBox)/10)
                        + " % of the volume of the box of the centres";
                }
                FatalIOErrorInEntry(pl, "count")
                    << "Fibre set " << name_ << ": placement box with"
                    << " 'overlap none' placed " << j << " of the " << count
                    << " fibres asked (entry 'fiberSets." << name_
                    << ".placement.count'): the next one overlapped the"
                    << " placed fibres"
                    << (nBefore ? " (of this set and the sets before it)" : "")
                    << " in each of its " << maxAttempts
                    << " draws (entry 'placement.maxAttempts')"
                    << fill.c_str() << nl
                    << "    Ask fewer fibres (count), enlarge the box"
                    << " (min/max), allow more draws (maxAttempts) or allow"
                    << " overlaps (overlap allowed)" << nl
                    << exit(FatalIOError);
            }
            for (label i = 0; i < N_; ++i)
            {
                bins.insert(r[i], z[i], params_[i].l, params_[i].d);
            }
        }
    }
    else
    {
        fiberInput::checkKeywords(pl, wordList({"type", "points"}));
        centres = fiberInput::get<List<vector>>(pl, "points");
        checkMemory(dict, runTime, centres.size());
    }
    return centres;
}


void Foam::fiberSet::createFibers
(
    const dictionary& dict,
    const Time& runTime,
    const bool shapeOnly,
    const startFilter& keep
)
{
    using foamfiber::Vec3;

    const word shape = fiberInput::readChoice
    (
        dict, "shape", wordList({"straight", "zigzag", "file"})
    );

    if (shape == "file")
    {
        placeFromFile(dict, runTime, keep);
        return;
    }

    // Segment axes of the shape
    vector dir = fiberInput::get<vector>(dict, "direction");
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
        // Angle between neighbouring segment axes, in (0, 180) deg: 0 is
        // straight (use shape straight), 180 folds the fibre onto itself
        const scalar angleDeg = fiberInput::get<scalar>(dict, "angle");
        if (!(angleDeg > 0 && angleDeg < 180))
        {
            FatalIOErrorInEntry(dict, "angle")
                << "Entry 'fiberSets." << name_ << ".angle' = " << angleDeg
                << " deg: the zigzag angle between neighbouring segment axes"
                << " must be in (0, 180) deg, both excluded" << nl
                << exit(FatalIOError);
        }
        const scalar angle = degToRad(angleDeg);
        vector n = fiberInput::getOrDefault<vector>
        (
            dict, "normal", vector(0, 0, 1)
        );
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

    if (injection_.active)
    {
        // The shape about its centre of mass, for the injected fibres
        shapeQ_.resize(N_);
        shapeZ_ = axes;
        shapeRadius_ = 0;
        for (label i = 0; i < N_; ++i)
        {
            shapeQ_[i] = q[i] - qc;
            shapeRadius_ = max
            (
                shapeRadius_, scalar(shapeQ_[i].norm() + params_[i].l/2)
            );
        }
        if (shapeOnly || !dict.found("placement"))
        {
            checkMemory(dict, runTime, 0);
            return;     // a restart, or no fibre at the start
        }
    }

    // Centres of mass of the fibres, and with orientation random the
    // rotation of each fibre's shape; the shape about its centre of mass q0
    // for the options of placement box only (a placement without them
    // allocates nothing new)
    const dictionary* pl = dict.findDict("placement");
    std::vector<Vec3> q0
    (
        pl && (pl->found("orientation") || pl->found("overlap")) ? N_ : 0
    );
    for (std::size_t i = 0; i < q0.size(); ++i)
    {
        q0[i] = q[i] - qc;
    }
    std::vector<foamfiber::Mat3> R;
    const List<vector> centres(placementCentres(dict, runTime, q0, axes, R));

    // The centres and axes of fibre j
    std::vector<Vec3> r(N_);
    std::vector<Vec3> zr(R.empty() ? 0 : N_);
    auto shapeAt = [&](const label j) -> const std::vector<Vec3>&
    {
        if (R.empty())
        {
            for (label i = 0; i < N_; ++i)
            {
                r[i] = q[i] - qc + toVec3(centres[j]);
            }
            return axes;
        }
        for (label i = 0; i < N_; ++i)
        {
            r[i] = R[j]*q0[i] + toVec3(centres[j]);
            zr[i] = R[j]*axes[i];
        }
        return zr;
    };

    if (placed_)
    {
        // Every fibre of the placement (on every processor), for the
        // overlap none of the sets after this one (12.7)
        for (label j = 0; j < centres.size(); ++j)
        {
            const std::vector<Vec3>& zj = shapeAt(j);
            for (label i = 0; i < N_; ++i)
            {
                placed_->r.push_back(r[i]);
                placed_->z.push_back(zj[i]);
                placed_->l.push_back(params_[i].l);
                placed_->d.push_back(params_[i].d);
            }
        }
    }
    if (!keep)
    {
        reserveFibers(centres.size());
        forAll(centres, j)
        {
            if (j > 0 && j % stopPollInterval == 0)
            {
                fiberStop::pollLocal(runTime, [&]()
                {
                    return placingText(j, centres.size());
                });
            }
            appendFiber(r, shapeAt(j), std::vector<Vec3>());
        }
        return;
    }

    // A parallel start: a chunk at a time, the fibres this processor owns
    // (the others' ids are taken too: ids are the serial ones)
    const label chunk = 65536;
    for (label a = 0; a < centres.size(); a += chunk)
    {
        // Every processor takes every chunk: collective
        if (a > 0)
        {
            fiberStop::pollCollective(runTime, [&]()
            {
                return placingText(a, centres.size());
            });
        }
        const label b = min(a + chunk, centres.size());
        List<point> p0(b - a);
        for (label j = a; j < b; ++j)
        {
            const Vec3 r0 = R.empty()
                ? Vec3(q[0] - qc + toVec3(centres[j]))
                : Vec3(R[j]*q0[0] + toVec3(centres[j]));
            p0[j - a] = point(r0(0), r0(1), r0(2));
        }
        boolList mask;
        keep(*this, nextId_, p0, mask);
        for (label j = a; j < b; ++j)
        {
            if (!mask[j - a])
            {
                ++nextId_;
                continue;
            }
            appendFiber(r, shapeAt(j), std::vector<Vec3>());
        }
    }
}



// ************************************************************************* //
