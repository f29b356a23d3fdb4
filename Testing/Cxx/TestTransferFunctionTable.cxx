// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The summed-area table's O(1) classification against brute force over random transfer functions.
#include "orcTransferFunctionTable.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{

/// Interpolated opacity of a scalar, written out here independently of the marcher.
double OpacityAt(const orc::TransferFunctionTable& table, double v)
{
  const double x = std::min<double>(table.GetSize() - 1,
    std::max(0.0, (v - table.GetLowestScalar()) * table.GetScale()));
  const int i = std::min(table.GetSize() - 2, static_cast<int>(x));
  const float* e = table.GetEntries();
  return e[4 * i + 3] + (x - i) * (e[4 * i + 7] - e[4 * i + 3]);
}

} // namespace

TEST(TransferFunctionTable, CorrectsOpacityForTheStep)
{
  const float rgb[6] = { 1, 0, 0, 0, 1, 0 };
  const float alpha[2] = { 0.5f, 1.0f };
  orc::TransferFunctionTable table;
  table.Build(rgb, alpha, 2, 0.0, 1.0, 0.25, 2.0);
  EXPECT_NEAR(table.GetEntries()[3], 1.0 - std::pow(0.5, 0.125), 1e-7);
  EXPECT_EQ(table.GetEntries()[7], 1.0f);
}

TEST(TransferFunctionTable, ClassificationMatchesBruteForce)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial)
  {
    const int n = 2 + static_cast<int>(u(rng) * 300);
    const double lo = -1000.0 * u(rng), hi = lo + 1.0 + 4000.0 * u(rng);
    std::vector<float> rgb(3 * n, 0.5f), alpha(n);
    // Runs of zero and non-zero opacity, so all three states occur.
    bool on = u(rng) < 0.5;
    for (int i = 0; i < n; ++i)
    {
      if (u(rng) < 0.08)
      {
        on = !on;
      }
      alpha[i] = on ? static_cast<float>(0.01 + u(rng)) : 0.0f;
    }
    orc::TransferFunctionTable table;
    table.Build(rgb.data(), alpha.data(), n, lo, hi, 0.5, 1.0);
    for (int q = 0; q < 200; ++q)
    {
      double a = lo - 10 + (hi - lo + 20) * u(rng), b = lo - 10 + (hi - lo + 20) * u(rng);
      if (q % 10 == 0)
      {
        b = a; // a single value
      }
      if (a > b)
      {
        std::swap(a, b);
      }
      const orc::NodeState state = table.Classify(a, b);
      // Brute force over the entries any value of [a, b] can read, widened by one each side.
      const auto entry = [&](double v) {
        return static_cast<int>(std::min<double>(n - 1, std::max(0.0, (v - lo) * table.GetScale())));
      };
      const int first = std::max(0, entry(a) - 1), last = std::min(n - 1, entry(b) + 2);
      int nonEmpty = 0;
      for (int i = first; i <= last; ++i)
      {
        nonEmpty += table.GetEntries()[4 * i + 3] > 0.0f ? 1 : 0;
      }
      const orc::NodeState expected = nonEmpty == 0 ? orc::NodeState::Transparent
        : nonEmpty == last - first + 1              ? orc::NodeState::Opaque
                                                    : orc::NodeState::Translucent;
      ASSERT_EQ(state, expected) << "trial " << trial << " range [" << a << ", " << b << "]";
      // And the point of it: a transparent range reads no opacity anywhere, an opaque one everywhere.
      if (state != orc::NodeState::Translucent)
      {
        for (int s = 0; s <= 64; ++s)
        {
          const double v = a + (b - a) * s / 64.0;
          if (state == orc::NodeState::Transparent)
          {
            ASSERT_EQ(OpacityAt(table, v), 0.0) << "value " << v;
          }
          else
          {
            ASSERT_GT(OpacityAt(table, v), 0.0) << "value " << v;
          }
        }
      }
    }
  }
}
