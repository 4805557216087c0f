#!/bin/sh
#------------------------------------------------------------------------------
#  foamfiber: flexible fibres in OpenFOAM flows
#------------------------------------------------------------------------------
# Description
#     Compile the fibre core (src/fiberCloud/fiberMath) with the mesh-free
#     driver and the unit tests with g++ directly, without OpenFOAM, into
#     /tmp/foamfiber-core/ (or $FOAMFIBER_CORE_BUILD), then run the tests.
#
#     Usage: build-standalone.sh [-norun]
#
#     Environment: CXX (default g++), EIGEN_INC (default /usr/include/eigen3),
#     OPTFLAGS (default -O2 for the tests, -O3 for the driver, as wmake Opt).
#------------------------------------------------------------------------------
set -e

here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../../.." && pwd)
src="$top/src/fiberCloud/fiberMath"
out="${FOAMFIBER_CORE_BUILD:-/tmp/foamfiber-core}"
CXX="${CXX:-g++}"
EIGEN_INC="${EIGEN_INC:-/usr/include/eigen3}"

# The library sources (the same list goes into Make/files)
libSrc="$src/resistanceFunctions.cpp $src/blockTridiagonal.cpp $src/elasticJoints.cpp $src/fiberStepper.cpp $src/fiberStepperExtrapolated.cpp $src/fiberBlockStep.cpp"

# The flags OpenFOAM v1912 uses for C++ plus warnings as errors
warn="-std=c++11 -Wall -Wextra -Wold-style-cast -Werror"
inc="-isystem $EIGEN_INC -I$src -I$src/terms -I$src/contact"

mkdir -p "$out"

echo "fiberCoreDriver -> $out/fiberCoreDriver"
$CXX $warn ${OPTFLAGS:--O3} $inc \
    "$here/fiberCoreDriver.cpp" $libSrc -o "$out/fiberCoreDriver"

# Tests: Eigen's own heap allocations are trapped (EIGEN_RUNTIME_NO_MALLOC
# in every translation unit, so that the no-allocation test sees them)
echo "fiberMathTest   -> $out/fiberMathTest"
$CXX $warn ${OPTFLAGS:--O2} -DEIGEN_RUNTIME_NO_MALLOC $inc \
    "$top/applications/test/fiberMathTest/fiberMathTest.cpp" $libSrc \
    -o "$out/fiberMathTest"

echo "fiberContactTest -> $out/fiberContactTest"
$CXX $warn ${OPTFLAGS:--O2} $inc \
    "$top/applications/test/fiberContactTest/fiberContactTest.cpp" \
    "$src/contact/segmentGrid.cpp" "$src/contact/contactLaw.cpp" \
    -o "$out/fiberContactTest"

echo "fiberWallTest   -> $out/fiberWallTest"
$CXX $warn ${OPTFLAGS:--O2} $inc \
    "$top/applications/test/fiberWallTest/fiberWallTest.cpp" \
    "$src/contact/wallGeometry.cpp" "$src/contact/wallContact.cpp" \
    "$src/contact/contactLaw.cpp" \
    -o "$out/fiberWallTest"

if [ "$1" != "-norun" ]
then
    echo "running $out/fiberMathTest"
    "$out/fiberMathTest"
    echo "running $out/fiberContactTest"
    "$out/fiberContactTest"
    echo "running $out/fiberWallTest"
    "$out/fiberWallTest"
fi

#------------------------------------------------------------------------------
