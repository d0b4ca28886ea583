/* dem_vtk.h -- a snapshot of the grains and walls as a legacy VTK file
 * (ASCII, DATASET POLYDATA), which ParaView and VisIt open as is.
 *
 * Layout of the file:
 *   # vtk DataFile Version 3.0 / a title line / ASCII / DATASET POLYDATA
 *   POINTS n+4m double       the n grain centres, then 4 corners per wall
 *   VERTICES n 2n            one vertex cell per grain (so they show as
 *                            points: Glyph them by "radius" as spheres)
 *   POLYGONS m 5m            one quad per wall, clipped to the box
 *   POINT_DATA n+4m
 *     SCALARS radius double 1      m (0 at wall corners)
 *     SCALARS id int 1             the grain's original index (-1: wall)
 *     SCALARS embedment double 1   m, the grain's deepest plastic dent in
 *                                  any wall (0 at wall corners)
 *     VECTORS velocity double      m/s (a wall's corners: its velocity)
 *   CELL_DATA n+m
 *     SCALARS kind int 1           0 grain, 1 wall
 * Numbers are written with 17 significant digits, so a reader gets the
 * same doubles back.  Only walls whose normal lies along an axis are drawn
 * (the quad spans the box on the other two); others are left out (m counts
 * the drawn ones).
 *
 * dem_vtk_write writes to a temporary file beside path and renames it
 * over path (fio_write_atomic, fileio.h), so a failed write leaves no
 * partial file.  0, or FR_EIO
 * with "path: strerror" in err. */
#ifndef FR_DEM_VTK_H
#define FR_DEM_VTK_H

#include <stddef.h>
#include "dem.h"

int dem_vtk_write(const struct dem *d, const char *path, const char *title,
		  char *err, size_t errlen);

#endif
