// Fibre cloud: reads constant/fiberCloudProperties (see fiberCloud.H)
Info<< "Constructing fiber cloud" << endl;
fiberCloud fibers("fiberCloud", U, nu);
