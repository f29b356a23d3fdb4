// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcNodeSteps.h"

#include <cmath>

namespace orc
{

void NodeSteps::InitializeSlopes(const MinMaxOctree& octree)
{
  const MinMaxOctree::Level& leaves = octree.GetLevel(0);
  std::copy(leaves.Dims, leaves.Dims + 3, this->LeafDims);
  std::copy(octree.GetPointDimensions(), octree.GetPointDimensions() + 3, this->PointDims);
  this->LeafSize = octree.GetLeafSize();
  this->Differences.assign(3 * leaves.State.size(), 0.0f);
}

void NodeSteps::BuildVariation(const TransferFunctionTable& table)
{
  const int n = table.GetSize();
  this->Entries = n;
  this->Lowest = table.GetLowestScalar();
  this->Scale = table.GetScale();
  const float* entries = table.GetEntries();
  // Entry i's channels of f: the extinction and the three emissions, per world unit.
  const auto channels = [&](int i, double f[4]) {
    const double tau = table.GetExtinction(i);
    f[0] = tau;
    for (int c = 0; c < 3; ++c)
    {
      f[c + 1] = static_cast<double>(entries[4 * static_cast<std::size_t>(i) + c]) * tau;
    }
  };
  std::vector<double> steps(static_cast<std::size_t>(std::max(n - 1, 1)), 0.0);
  double before[4], after[4];
  channels(0, before);
  for (int i = 0; i + 1 < n; ++i)
  {
    channels(i + 1, after);
    double step = 0.0;
    for (int c = 0; c < 4; ++c)
    {
      step = std::max(step, std::fabs(after[c] - before[c]));
    }
    steps[i] = step;
    std::copy(after, after + 4, before);
  }
  this->StepPrefix.assign(steps.size() + 1, 0.0);
  for (std::size_t i = 0; i < steps.size(); ++i)
  {
    this->StepPrefix[i + 1] = this->StepPrefix[i] + steps[i];
  }
  this->Steepest.Build(steps);
  std::vector<double> extinction(n);
  for (int i = 0; i < n; ++i)
  {
    extinction[i] = table.GetExtinction(i);
  }
  this->Densest.Build(extinction);
}

void NodeSteps::RangeMaximum::Build(const std::vector<double>& values)
{
  this->Levels.assign(1, values);
  for (std::size_t width = 2; width <= values.size(); width *= 2)
  {
    const std::vector<double>& finer = this->Levels.back();
    std::vector<double> coarser(values.size() - width + 1);
    for (std::size_t i = 0; i < coarser.size(); ++i)
    {
      coarser[i] = std::max(finer[i], finer[i + width / 2]);
    }
    this->Levels.push_back(std::move(coarser));
  }
}

double NodeSteps::RangeMaximum::Of(int i, int j) const
{
  int k = 0;
  while ((2 << k) <= j - i + 1)
  {
    ++k;
  }
  return std::max(this->Levels[k][i], this->Levels[k][j - (1 << k) + 1]);
}

void NodeSteps::Variation(
  double minValue, double maxValue, double& steepest, double& total, double& densest) const
{
  steepest = total = densest = 0.0;
  if (!(minValue <= maxValue) || this->Entries < 2)
  {
    return; // no values (NaN only)
  }
  // Table steps i .. j: those between the entries the range reads, one more on each side for the
  // rounding of trilinear samples (as TransferFunctionTable::CountEntries counts them).
  const double top = this->Entries - 1;
  const auto coordinate = [&](double v) {
    const double x = (v - this->Lowest) * this->Scale;
    return x < 0.0 ? 0.0 : (x > top ? top : x);
  };
  const int last = this->Entries - 2;
  const int i = std::max(0, static_cast<int>(coordinate(minValue)) - 1);
  const int j = std::min(last, static_cast<int>(coordinate(maxValue)) + 1);
  if (i > j)
  {
    return;
  }
  total = this->StepPrefix[j + 1] - this->StepPrefix[i];
  steepest = this->Steepest.Of(i, j) * this->Scale;
  densest = this->Densest.Of(i, j + 1);
}

int NodeSteps::LevelOf(double a, double b, double allowed) const
{
  if (!(a > 0.0 && b > 0.0))
  {
    return Levels - 1; // the field, or the transfer function over its values, is constant here
  }
  // The longest h with e(h) = min(a h, b) h <= Budget E (e grows with h), then the level below it.
  const double resolved = std::sqrt(allowed / a); // where a h^2 reaches the allowance
  const double h = a * resolved <= b ? resolved : allowed / b;
  const double level = std::floor(2.0 * std::log2(h / this->FinestStep)); // h_m <= h
  return level < 0.0 ? 0 : (level >= Levels - 1 ? Levels - 1 : static_cast<int>(level));
}

void NodeSteps::Choose(const MinMaxOctree& octree, const TransferFunctionTable& table,
  const double worldToIndex[9], double maximumError, double finestStep, const double range[2],
  const float* rgb, const float* opacity, double unitDistance)
{
  this->BuildVariation(table);
  this->FinestStep = finestStep;
  // |ds/dt| along a unit world direction d is at most sum_a g_a |r_a . d|, r_a the rows of M^-1;
  // by Cauchy-Schwarz, at most sqrt(sum_a (g_a |r_a|)^2) times the spectral norm of the rows made
  // unit, which is 1 where they are orthogonal (any spacing with an orthonormal direction matrix)
  // and at most sqrt(3) otherwise.
  const double* inverse = worldToIndex;
  double rowLength[3];
  for (int a = 0; a < 3; ++a)
  {
    rowLength[a] = std::sqrt(inverse[3 * a] * inverse[3 * a] + inverse[3 * a + 1] * inverse[3 * a + 1] +
      inverse[3 * a + 2] * inverse[3 * a + 2]);
  }
  double skew = 0.0; // the largest |cosine| between two rows
  for (int a = 0; a < 3; ++a)
  {
    const int b = (a + 1) % 3;
    const double dot = inverse[3 * a] * inverse[3 * b] + inverse[3 * a + 1] * inverse[3 * b + 1] +
      inverse[3 * a + 2] * inverse[3 * b + 2];
    skew = std::max(skew, std::fabs(dot) / (rowLength[a] * rowLength[b]));
  }
  const double unitRowsNorm = skew < 1e-9 ? 1.0 : std::sqrt(3.0);
  const MinMaxOctree::Level& leaves = octree.GetLevel(0);
  const std::size_t count = leaves.State.size();
  const double crossing = octree.GetLeafSize() * 16.0 * finestStep; // a leaf's edge: K voxels
  this->LeafLevels.assign(count, 0);
  std::fill(this->LevelCounts, this->LevelCounts + Levels, 0);
  for (std::size_t leaf = 0; leaf < count; ++leaf)
  {
    if (leaves.State[leaf] == NodeState::Transparent)
    {
      continue;
    }
    double slope = 0.0; // G
    for (int a = 0; a < 3; ++a)
    {
      const double g = this->Differences[3 * leaf + a] * rowLength[a];
      slope += g * g;
    }
    slope = std::sqrt(slope) * unitRowsNorm;
    double steepest, total, densest;
    this->Variation(leaves.Min[leaf], leaves.Max[leaf], steepest, total, densest);
    // Its share of E: in proportion to the most it can absorb along one leaf's edge.
    const double absorbed = -std::expm1(-densest * crossing);
    const int level =
      this->LevelOf(Kink * steepest * slope, 0.5 * total, Budget * maximumError * absorbed);
    this->LeafLevels[leaf] = static_cast<std::uint8_t>(level);
    ++this->LevelCounts[level];
  }
  this->Tables.resize(Levels);
  for (int level = 0; level < Levels; ++level)
  {
    this->Tables[level].Build(
      rgb, opacity, table.GetSize(), range[0], range[1], this->GetStep(level), unitDistance);
  }
}

} // namespace orc
