/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    The cell side of a uniform bin grid over a box (docs/model.md 12.2):
    at least minCell, grown until the grid has at most 8 n + 64 cells for n
    items (a sparse cloud does not make a huge grid). Shared by the segment
    grid and the wall faces' grid.

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_gridCellSize_hpp
#define foamfiber_gridCellSize_hpp

#include "fiberTypes.hpp"

#include <cmath>

namespace foamfiber
{

//- h >= minCell with (floor(ext_x/h) + 1)(floor(ext_y/h) + 1)(floor(ext_z/h)
//  + 1) <= 8 n + 64 for the box extent ext
inline double gridCellSize(const Vec3& ext, const double minCell, const int n)
{
    const double maxCells = 8.0*n + 64.0;
    double h = minCell;
    for (;;)
    {
        const double cells =
            (std::floor(ext(0)/h) + 1)*(std::floor(ext(1)/h) + 1)
           *(std::floor(ext(2)/h) + 1);
        if (cells <= maxCells)
        {
            return h;
        }
        h *= std::cbrt(cells/maxCells)*1.0001;
    }
}

} // End namespace foamfiber

#endif

// ************************************************************************* //
