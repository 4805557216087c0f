// The databases of the processor folders processor0 .. processorN-1 of the
// case, as reconstructPar makes them (decomposeFiberCloud,
// reconstructFiberCloud); after setRootCase.H and createTime.H

const label nProcs = fileHandler().nProcs(args.path());
if (nProcs == 0)
{
    FatalErrorInFunction
        << "No processor* folders in " << args.path()
        << ": run decomposePar first" << exit(FatalError);
}

PtrList<Time> databases(nProcs);
forAll(databases, proci)
{
    databases.set
    (
        proci,
        new Time
        (
            Time::controlDictName,
            args.rootPath(),
            args.caseName()/("processor" + Foam::name(proci))
        )
    );
}
