// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   pixel orders: a Hilbert curve over any W x H image, and plain scan lines
 *
 * The paper's section 2.2: consecutive pixels of a space-filling curve look at nearby parts of the
 * volume, so a task made of a run of the curve reuses the bricks and cache lines its rays touch.
 * For images whose sides are not equal powers of two the classic curve does not fit; this follows the
 * generalized Hilbert ("gilbert") construction of Jakub Cervený, which covers any rectangle with a
 * curve whose consecutive cells are neighbours (an odd-by-even rectangle may need one diagonal step).
 *
 * Pixel p of an order is the linear index y W + x, row 0 at the bottom.
 */
#ifndef orcHilbertCurve_h
#define orcHilbertCurve_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <cstdint>
#include <vector>

namespace orc
{

/// Every pixel of a W x H image once, along a generalized Hilbert curve starting at (0, 0).
OCTREERAYCASTFILTERS_EXPORT std::vector<std::int32_t> HilbertOrder(int width, int height);

/// Every pixel of a W x H image once, row by row from the bottom.
OCTREERAYCASTFILTERS_EXPORT std::vector<std::int32_t> ScanlineOrder(int width, int height);

} // namespace orc

#endif
