// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Pixel orders: a bijection onto the image, and consecutive pixels are neighbours.
#include "orcHilbertCurve.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

namespace
{

struct Steps
{
  int Axial = 0;    // to a 4-neighbour
  int Diagonal = 0; // to an 8-neighbour only
  int Jumps = 0;    // anything further
};

Steps CheckBijectionAndCountSteps(const std::vector<std::int32_t>& order, int w, int h)
{
  EXPECT_EQ(order.size(), static_cast<size_t>(w) * h);
  std::vector<int> seen(static_cast<size_t>(w) * h, 0);
  Steps steps;
  for (size_t p = 0; p < order.size(); ++p)
  {
    EXPECT_GE(order[p], 0);
    EXPECT_LT(order[p], w * h);
    if (order[p] < 0 || order[p] >= w * h)
    {
      return steps;
    }
    ++seen[order[p]];
    if (p > 0)
    {
      const int dx = std::abs(order[p] % w - order[p - 1] % w);
      const int dy = std::abs(order[p] / w - order[p - 1] / w);
      if (dx + dy == 1)
        ++steps.Axial;
      else if (dx == 1 && dy == 1)
        ++steps.Diagonal;
      else
        ++steps.Jumps;
    }
  }
  for (int count : seen)
  {
    EXPECT_EQ(count, 1);
  }
  return steps;
}

} // namespace

TEST(HilbertCurve, IsTheClassicCurveOnPowerOfTwoSquares)
{
  for (int n : { 1, 2, 4, 8, 64, 512 })
  {
    const Steps s = CheckBijectionAndCountSteps(orc::HilbertOrder(n, n), n, n);
    EXPECT_EQ(s.Diagonal, 0) << n;
    EXPECT_EQ(s.Jumps, 0) << n;
  }
  EXPECT_EQ(orc::HilbertOrder(4, 4).front(), 0); // starts at the bottom-left corner
}

TEST(HilbertCurve, CoversAnyRectangleWithNeighbouringSteps)
{
  int sizes[][2] = { { 1, 1 }, { 1, 7 }, { 9, 1 }, { 2, 3 }, { 3, 2 }, { 5, 5 }, { 7, 12 },
    { 12, 7 }, { 31, 17 }, { 100, 3 }, { 3, 100 }, { 640, 480 }, { 500, 333 }, { 333, 500 },
    { 1001, 999 }, { 512, 511 } };
  for (auto& size : sizes)
  {
    const int w = size[0], h = size[1];
    const Steps s = CheckBijectionAndCountSteps(orc::HilbertOrder(w, h), w, h);
    EXPECT_EQ(s.Jumps, 0) << w << "x" << h;
    // The generalized construction needs a diagonal step only for some odd-by-even rectangles.
    if (w % 2 == 0 && h % 2 == 0)
    {
      EXPECT_EQ(s.Diagonal, 0) << w << "x" << h;
    }
    EXPECT_LE(s.Diagonal, 1 + (w * h) / 1000) << w << "x" << h;
  }
}

TEST(HilbertCurve, ScanlineIsRowByRowFromTheBottom)
{
  const std::vector<std::int32_t> order = orc::ScanlineOrder(5, 3);
  CheckBijectionAndCountSteps(order, 5, 3);
  for (size_t i = 0; i < order.size(); ++i)
  {
    EXPECT_EQ(order[i], static_cast<std::int32_t>(i));
  }
  EXPECT_TRUE(orc::HilbertOrder(0, 5).empty());
}
