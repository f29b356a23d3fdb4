// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcHilbertCurve.h"

#include <cstdlib>
#include <numeric>

namespace orc
{
namespace
{

int Sign(int v)
{
  return (v > 0) - (v < 0);
}

/// Python's floor division by two, which the construction relies on for negative vectors.
int HalfFloor(int v)
{
  return v >= 0 ? v / 2 : -((-v + 1) / 2);
}

/**
 * Fill the parallelogram spanned by the major vector a and the minor vector b from (x, y).
 * The major side is split in two when the domain is long and thin; otherwise the domain is cut
 * into the curve's three parts: a half along b, the full width, and back down.
 */
void Generate(int x, int y, int ax, int ay, int bx, int by, int width,
  std::vector<std::int32_t>& order)
{
  const int w = std::abs(ax + ay);
  const int h = std::abs(bx + by);
  const int dax = Sign(ax), day = Sign(ay); // unit major direction
  const int dbx = Sign(bx), dby = Sign(by); // unit minor direction

  if (h == 1)
  {
    for (int i = 0; i < w; ++i, x += dax, y += day)
    {
      order.push_back(y * width + x);
    }
    return;
  }
  if (w == 1)
  {
    for (int i = 0; i < h; ++i, x += dbx, y += dby)
    {
      order.push_back(y * width + x);
    }
    return;
  }

  int ax2 = HalfFloor(ax), ay2 = HalfFloor(ay);
  int bx2 = HalfFloor(bx), by2 = HalfFloor(by);
  const int w2 = std::abs(ax2 + ay2);
  const int h2 = std::abs(bx2 + by2);

  if (2 * w > 3 * h)
  {
    if ((w2 % 2) && (w > 2))
    {
      ax2 += dax; // prefer even steps
      ay2 += day;
    }
    Generate(x, y, ax2, ay2, bx, by, width, order);
    Generate(x + ax2, y + ay2, ax - ax2, ay - ay2, bx, by, width, order);
  }
  else
  {
    if ((h2 % 2) && (h > 2))
    {
      bx2 += dbx; // prefer even steps
      by2 += dby;
    }
    Generate(x, y, bx2, by2, ax2, ay2, width, order);
    Generate(x + bx2, y + by2, ax, ay, bx - bx2, by - by2, width, order);
    Generate(x + (ax - dax) + (bx2 - dbx), y + (ay - day) + (by2 - dby), -bx2, -by2,
      -(ax - ax2), -(ay - ay2), width, order);
  }
}

} // namespace

std::vector<std::int32_t> HilbertOrder(int width, int height)
{
  std::vector<std::int32_t> order;
  if (width <= 0 || height <= 0)
  {
    return order;
  }
  order.reserve(static_cast<size_t>(width) * height);
  if (width >= height)
  {
    Generate(0, 0, width, 0, 0, height, width, order);
  }
  else
  {
    Generate(0, 0, 0, height, width, 0, width, order);
  }
  return order;
}

std::vector<std::int32_t> ScanlineOrder(int width, int height)
{
  std::vector<std::int32_t> order(width > 0 && height > 0 ? static_cast<size_t>(width) * height : 0);
  std::iota(order.begin(), order.end(), 0);
  return order;
}

} // namespace orc
