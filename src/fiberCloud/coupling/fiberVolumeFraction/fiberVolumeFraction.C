/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "fiberVolumeFraction.H"
#include "fiberSet.H"
#include "volFields.H"
#include "Time.H"
#include "PstreamBuffers.H"

// * * * * * * * * * * * * * * * * Functions * * * * * * * * * * * * * * * //

void Foam::fiberVolumeFraction::write
(
    const word& cloudName,
    const fvMesh& mesh,
    const PtrList<fiberSet>& sets
)
{
    //- alpha_c = sum_{k in c} V_k/V_c, V_k = pi d^2 l/4 the segment's
    //  displaced volume (SegmentConstants::volume), k in c: its centre in
    //  cell c (on the processor of procs()[k] in parallel)
    volScalarField alpha
    (
        IOobject
        (
            cloudName + ":" + outputName(), mesh.time().timeName(), mesh,
            IOobject::NO_READ, IOobject::NO_WRITE, false
        ),
        mesh,
        dimensionedScalar(dimless, Zero)
    );
    scalarField& a = alpha.primitiveFieldRef();
    const label me = Pstream::myProcNo();
    List<DynamicList<label>> rc(Pstream::nProcs());
    List<DynamicList<scalar>> rv(Pstream::nProcs());
    for (const fiberSet& s : sets)
    {
        const label N = s.nSegments();
        const labelUList& cells = s.cells();
        const labelUList& procs = s.procs();
        for (label k = 0; k < s.nFibers()*N; ++k)
        {
            const scalar v = s.constants()[k % N].volume;
            const label p = procs.empty() ? me : procs[k];
            if (p == me)
            {
                a[cells[k]] += v;
            }
            else
            {
                rc[p].append(cells[k]);
                rv[p].append(v);
            }
        }
    }
    if (Pstream::parRun())
    {
        PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);
        forAll(rc, p)
        {
            if (p != me)
            {
                UOPstream os(p, pBufs);
                os  << rc[p] << rv[p];
            }
        }
        pBufs.finishedSends();
        forAll(rc, p)
        {
            if (p != me)
            {
                UIPstream is(p, pBufs);
                labelList c(is);
                scalarList v(is);
                forAll(c, i)
                {
                    a[c[i]] += v[i];
                }
            }
        }
    }
    a /= mesh.V().field();
    alpha.correctBoundaryConditions();
    if (!alpha.write())
    {
        FatalErrorInFunction
            << "Cannot write " << alpha.objectPath() << exit(FatalError);
    }
}


// ************************************************************************* //
