/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The loops over the registry of a fibre set's arrays
    (fiberSet::forEachField): allocation, copy, truncation, reordering,
    the state read at a restart and the migration records. Each loop visits
    the arrays in the registry's order; none holds a list of its own.

\*---------------------------------------------------------------------------*/

#include "fiberSet.H"
#include "Pstream.H"

#include <algorithm>
#include <functional>
#include <type_traits>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using Foam::label;
using Foam::fiberSet;
using namespace Foam::fiberSetField;

// The value of an element that is not given (info::value)
inline foamfiber::Vec3 filled(const foamfiber::Vec3*, const info&)
{
    return foamfiber::Vec3::Zero();
}

inline double filled(const double*, const info&)
{
    return 0;
}

inline Foam::segmentLocation filled(const Foam::segmentLocation*, const info&)
{
    return Foam::segmentLocation();
}

inline label filled(const label*, const info& x)
{
    return
        x.value == fill::minusOne ? label(-1)
      : x.value == fill::myProc ? Foam::Pstream::myProcNo()
      : label(0);
}


// Resize to n elements, new ones v
template<class T>
inline void resizeTo(std::vector<T>& a, const std::size_t n, const T& v)
{
    a.resize(n, v);
}

inline void resizeTo
(
    Foam::DynamicList<label>& a,
    const std::size_t n,
    const label v
)
{
    a.setSize(label(n), v);
}


// Room for n elements
template<class T>
inline void reserveFor(std::vector<T>& a, const std::size_t n)
{
    a.reserve(n);
}

inline void reserveFor(Foam::DynamicList<label>& a, const std::size_t n)
{
    a.setCapacity(label(n));
}


// Elements per fibre of an array: N per segment, 1 per fibre
inline label perFibre(const info& x, const label N)
{
    return x.perSegment() ? N : 1;
}


// a[k*n + i] = a[order[k]*n + i] (a permuted copy of order.size() fibres;
// empty: nothing)
template<class Array>
void permuteFibreArray
(
    Array& a,
    const Foam::labelUList& order,
    const label n
)
{
    if (a.empty())
    {
        return;
    }
    const Array old(a);
    a.resize(order.size()*n);
    forAll(order, k)
    {
        const label o = order[k]*n;
        for (label i = 0; i < n; ++i)
        {
            a[k*n + i] = old[o + i];
        }
    }
}


// Each visitor below takes the arrays of a set (C fiberSet::*) and does
// nothing for the derived values of the registry (no arrays of the set)
#define derivedNothing                                                       \
    void operator()(const derived, const info&) const                        \
    {}


// Fibre `from` into the place of fibre `to` (arrays that are not empty)
struct copyFiberOp
{
    derivedNothing
    fiberSet& s;
    const label from, to, N;

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        C& a = s.*m;
        if (a.empty())
        {
            return;
        }
        const label n = perFibre(x, N);
        for (label i = 0; i < n; ++i)
        {
            a[to*n + i] = a[from*n + i];
        }
    }
};


// The first nF fibres of the arrays that are not empty
struct truncateOp
{
    derivedNothing
    fiberSet& s;
    const label nF, N;

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        C& a = s.*m;
        if (!a.empty())
        {
            a.resize(std::size_t(nF)*perFibre(x, N));
        }
    }
};


// Permute the arrays that are not empty (fiberSet::reorder)
struct reorderOp
{
    derivedNothing
    fiberSet& s;
    const Foam::labelUList& order;
    const label N;

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        permuteFibreArray(s.*m, order, perFibre(x, N));
    }
};


// Room for nF fibres in the placed arrays of the set
struct reserveOp
{
    derivedNothing
    fiberSet& s;
    const label nF, N;

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        if (x.isPlaced() && s.allocated(x))
        {
            reserveFor(s.*m, std::size_t(nF)*perFibre(x, N));
        }
    }
};


// The arrays of the set (placed too if `placedToo`) grown to nF fibres,
// new elements filled; the others of the group emptied. clear: emptied
// first
struct growOp
{
    derivedNothing
    fiberSet& s;
    const label nF, N;
    const bool placedToo, clear;

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        if (x.isPlaced() && !placedToo)
        {
            return;
        }
        C& a = s.*m;
        if (clear || !s.allocated(x))
        {
            a.clear();
        }
        if (s.allocated(x))
        {
            resizeTo
            (
                a, std::size_t(nF)*perFibre(x, N), filled(a.data(), x)
            );
        }
    }
};


// The record of a fibre for migration: the packed arrays of the set, per
// fibre its labels, per segment i its labels and scalars, per fibre its
// scalars (the pass), in the registry's order
struct packOp
{
    derivedNothing
    enum pass { fibreLabels, segment, fibreScalars };

    const fiberSet& s;
    const pass p;
    const label k;      // the element: fibre f, or segment f*N + i
    Foam::DynamicList<label>& L;
    Foam::DynamicList<Foam::scalar>& S;

    bool wanted(const info& x, const bool isLabel) const
    {
        return
            x.inRecord() && s.allocated(x)
         && (
                p == segment ? x.perSegment()
              : !x.perSegment() && isLabel == (p == fibreLabels)
            );
    }

    void put(const foamfiber::Vec3& a) const
    {
        S.append(a(0));
        S.append(a(1));
        S.append(a(2));
    }
    void put(const double a) const { S.append(a); }
    void put(const label a) const { L.append(a); }
    void put(const Foam::segmentLocation&) const {}

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        const C& a = s.*m;
        if (wanted(x, std::is_same<typename C::value_type, label>::value))
        {
            put(a[k]);
        }
    }
};


// A fibre from its record (packOp's passes, in the same order): the
// packed arrays' elements k, read from L at l and S at j
struct unpackOp
{
    derivedNothing

    fiberSet& s;
    const packOp::pass p;
    const label k;
    const Foam::labelUList& L;
    const Foam::scalarUList& S;
    label& l;
    label& j;

    bool wanted(const info& x, const bool isLabel) const
    {
        return
            x.inRecord() && s.allocated(x)
         && (
                p == packOp::segment ? x.perSegment()
              : !x.perSegment() && isLabel == (p == packOp::fibreLabels)
            );
    }

    void get(foamfiber::Vec3& a) const
    {
        a = foamfiber::Vec3(S[j], S[j + 1], S[j + 2]);
        j += 3;
    }
    void get(double& a) const { a = S[j++]; }
    void get(label& a) const { a = L[l++]; }
    void get(Foam::segmentLocation&) const {}

    template<class C>
    void operator()(C fiberSet::* m, const info& x) const
    {
        C& a = s.*m;
        if (wanted(x, std::is_same<typename C::value_type, label>::value))
        {
            get(a[k]);
        }
    }
};


// The sizes of a fibre's record: labels and scalars of N segments
struct recordSizeOp
{
    derivedNothing
    const fiberSet& s;
    const label N;
    label nL = 0, nS = 0;

    recordSizeOp(const fiberSet& set, const label n)
    :
        s(set),
        N(n)
    {}

    static label components(const foamfiber::Vec3*) { return 3; }
    static label components(const double*) { return 1; }
    static label components(const Foam::segmentLocation*) { return 0; }

    template<class T>
    void count(const T* e, const label n)
    {
        nS += n*components(e);
    }
    void count(const label*, const label n)
    {
        nL += n;
    }

    template<class C>
    void operator()(C fiberSet::* m, const info& x)
    {
        if (x.inRecord() && s.allocated(x))
        {
            typedef typename C::value_type T;
            count(static_cast<const T*>(nullptr), perFibre(x, N));
        }
    }
};


// The names of the fields allocated when selected
struct outputNamesOp
{
    derivedNothing
    Foam::DynamicList<Foam::word>& names;

    template<class C>
    void operator()(C fiberSet::*, const info& x) const
    {
        if (x.alloc == when::selected)
        {
            names.append(x.name);
        }
    }
};

#undef derivedNothing

} // End anonymous namespace


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::fiberSet::allocated(const fiberSetField::info& x) const
{
    switch (x.alloc)
    {
        case when::always: return true;
        case when::parallel: return Pstream::parRun();
        case when::frames: return hasFrames();
        case when::theta0: return initialEquilibrium();
        case when::pinned: return pinned();
        case when::dispersion: return dispersion_.active();
        case when::selected: break;
    }
    // Selected in output.fields (compared without a word made per call:
    // the migration asks per segment)
    for (const word& w : outputs_)
    {
        if (w == x.name)
        {
            return true;
        }
    }
    return false;
}


Foam::wordList Foam::fiberSet::outputFieldNames()
{
    DynamicList<word> names;
    outputNamesOp op{names};
    forEachField(op);
    return wordList(std::move(names));
}


void Foam::fiberSet::reserveFibers(const label nF)
{
    reserveOp op{*this, nF, N_};
    forEachField(op);
}


void Foam::fiberSet::growFilled(const label nF, const bool clear)
{
    growOp op{*this, nF, N_, false, clear};
    forEachField(op);
}


void Foam::fiberSet::copyFiber(const label from, const label to)
{
    copyFiberOp op{*this, from, to, N_};
    forEachField(op);
}


void Foam::fiberSet::truncate(const label n)
{
    truncateOp op{*this, n, N_};
    forEachField(op);
}


void Foam::fiberSet::removeFiber(const label f, const bool escaped)
{
    // Keep the order of the fibres: shift the tail down by one fibre
    const label last = nFibers() - 1;
    for (label g = f; g < last; ++g)
    {
        copyFiber(g + 1, g);
    }
    truncate(last);
    (escaped ? nEscaped_ : nRemoved_)++;
}


void Foam::fiberSet::reorder(const labelUList& order)
{
    const label n = nFibers();
    for (const label o : order)
    {
        if (o < 0 || o >= n)
        {
            FatalErrorInFunction
                << "Fibre set " << name_ << ": fibre " << o << " in an order"
                << " of " << n << " fibres" << abort(FatalError);
        }
    }
    // Segment i of new fibre k from old fibre order[k]; the per-fibre
    // arrays alike
    reorderOp op{*this, order, N_};
    forEachField(op);
}


void Foam::fiberSet::removeFibersUnordered(const labelUList& fibres)
{
    labelList order(fibres);
    std::sort(order.begin(), order.end(), std::greater<label>());
    label n = nFibers();
    for (const label f : order)
    {
        // The last fibre into the place of f (the fibres after f that are
        // removed are gone already: descending order)
        if (f != n - 1)
        {
            copyFiber(n - 1, f);
        }
        --n;
    }
    truncate(n);
}


void Foam::fiberSet::appendInjected
(
    const std::vector<foamfiber::Vec3>& r,
    const std::vector<foamfiber::Vec3>& z,
    const label id
)
{
    appendFiber(r, z, std::vector<foamfiber::Vec3>(), id);
    growFilled(nFibers());
}


void Foam::fiberSet::setState
(
    const labelList& fiberIds,
    const labelList& status,
    std::vector<foamfiber::Vec3>&& r,
    std::vector<foamfiber::Vec3>&& z,
    std::vector<foamfiber::Vec3>&& v,
    std::vector<foamfiber::Vec3>&& w,
    std::vector<foamfiber::Vec3>&& y,
    std::vector<foamfiber::Vec3>&& theta0,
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
    y_.clear();
    theta0_.clear();
    if (hasFrames())
    {
        if (y.size() == r_.size())
        {
            y_ = std::move(y);
        }
        else
        {
            // No frames in the state: parallel transport (section 9.1)
            y_.resize(r_.size());
            for (label f = 0; f < nFibers(); ++f)
            {
                foamfiber::parallelTransportFrames
                (
                    int(N_), &z_[f*N_], &y_[f*N_]
                );
            }
        }
    }
    if (initialEquilibrium())
    {
        theta0_ = std::move(theta0);
    }
    // The arrays that are not read: as for new fibres
    growFilled(nFibers(), true);
    nRemoved_ = nRemoved;
    nEscaped_ = nEscaped;
    nextId_ = nextId;
}


void Foam::fiberSet::packFiber
(
    const label f,
    labelList& L,
    scalarList& S
) const
{
    // Labels: the fibre's (id, status), then per segment (processor, cell);
    // scalars: per segment (r, z, v, w, Re, jointForce; y, jointMoment;
    // theta0; the selected outputs), then the fibre's (the anchor force)
    const label N = N_;
    DynamicList<label> l(2 + 2*N);
    DynamicList<scalar> s(N*25 + 3);
    {
        packOp op{*this, packOp::fibreLabels, f, l, s};
        forEachField(op);
    }
    for (label i = 0; i < N; ++i)
    {
        packOp op{*this, packOp::segment, f*N + i, l, s};
        forEachField(op);
    }
    {
        packOp op{*this, packOp::fibreScalars, f, l, s};
        forEachField(op);
    }
    L.transfer(l);
    S.transfer(s);
}


void Foam::fiberSet::appendPacked(const labelUList& L, const scalarUList& S)
{
    const label N = N_;
    const label f = nFibers();
    recordSizeOp size(*this, N);
    forEachField(size);
    if (L.size() != size.nL || S.size() != size.nS)
    {
        FatalErrorInFunction
            << "Fibre set " << name_ << ": a migrated fibre record of "
            << L.size() << " labels and " << S.size() << " scalars for "
            << N << " segments (expected " << size.nL << " and " << size.nS
            << ")" << abort(FatalError);
    }
    // Every array one fibre longer (its tetrahedra and weights not
    // computed: face -1), then the record's values in its order
    growOp grow{*this, f + 1, N, true, false};
    forEachField(grow);
    label l = 0, j = 0;
    {
        unpackOp op{*this, packOp::fibreLabels, f, L, S, l, j};
        forEachField(op);
    }
    for (label i = 0; i < N; ++i)
    {
        unpackOp op{*this, packOp::segment, f*N + i, L, S, l, j};
        forEachField(op);
    }
    {
        unpackOp op{*this, packOp::fibreScalars, f, L, S, l, j};
        forEachField(op);
    }
}


// ************************************************************************* //
