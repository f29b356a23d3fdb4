// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cmath>

namespace orc
{

void TransferFunctionTable::Build(const float* rgb, const float* opacity, int n, double lo,
  double hi, double step, double unitDistance)
{
  this->Size = n;
  this->Lowest = lo;
  this->Scale = hi > lo ? (n - 1) / (hi - lo) : 0.0;
  this->Top = n - 1;
  this->Entries.resize(4 * static_cast<size_t>(n));
  this->SummedArea.assign(static_cast<size_t>(n) + 1, 0);
  const double exponent = step / unitDistance;
  for (int i = 0; i < n; ++i)
  {
    const double alpha = std::min(1.0, std::max(0.0, static_cast<double>(opacity[i])));
    // 1 - (1 - alpha)^exponent, in a form that keeps a faint opacity's relative precision.
    const double corrected = alpha >= 1.0 ? 1.0 : -std::expm1(exponent * std::log1p(-alpha));
    float* entry = &this->Entries[4 * static_cast<size_t>(i)];
    entry[0] = rgb[3 * i];
    entry[1] = rgb[3 * i + 1];
    entry[2] = rgb[3 * i + 2];
    entry[3] = static_cast<float>(corrected);
    this->SummedArea[i + 1] = this->SummedArea[i] + (entry[3] > 0.0f ? 1 : 0);
  }
  this->WideEntries.assign(this->Entries.begin(), this->Entries.end());
  this->BuildIntegrals(opacity, unitDistance);
  this->FirstLit = n + 1; // none: [n, n) is empty, and every coordinate is below it
  this->LastLit = n - 1;
  for (int i = 0; i < n; ++i)
  {
    if (this->Entries[4 * static_cast<size_t>(i) + 3] > 0.0f)
    {
      this->FirstLit = std::min(this->FirstLit, i);
      this->LastLit = i;
    }
  }
}

void TransferFunctionTable::BuildIntegrals(const float* opacity, double unitDistance)
{
  const int n = this->Size;
  this->Integrals.assign(8 * static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
  {
    double* entry = &this->Integrals[8 * static_cast<std::size_t>(i)];
    const double alpha = std::min(1.0, std::max(0.0, static_cast<double>(opacity[i])));
    // Zero exactly where the corrected opacity is, so that the octree's classification holds.
    const bool lit = this->Entries[4 * static_cast<std::size_t>(i) + 3] > 0.0f;
    entry[0] = !lit ? 0.0 : (alpha >= 1.0 ? MaximumOpticalDepth : -std::log1p(-alpha)) / unitDistance;
    for (int c = 0; c < 3; ++c)
    {
      entry[c + 1] = this->Entries[4 * static_cast<std::size_t>(i) + c];
    }
    if (i > 0)
    {
      // The integrals up to entry i: those up to i - 1 and the whole step from i - 1 (IntegralsAt, f = 1).
      const double* before = entry - 8;
      const double tau = before[0], dtau = entry[0] - before[0];
      entry[4] = before[4] + tau + 0.5 * dtau;
      for (int c = 0; c < 3; ++c)
      {
        const double colour = before[c + 1], dcolour = entry[c + 1] - before[c + 1];
        entry[c + 5] = before[c + 5] + colour * tau + 0.5 * (colour * dtau + tau * dcolour) + dcolour * dtau / 3.0;
      }
    }
  }
}

int TransferFunctionTable::EntryIndex(double v) const
{
  // The same arithmetic as Coordinate(), so a sample's entry can never fall outside its node's.
  const double x = this->Coordinate(v);
  return x == x ? static_cast<int>(x) : 0;
}

void TransferFunctionTable::CountEntries(
  double minValue, double maxValue, int& entries, int& withOpacity) const
{
  // A value v reads entries floor(x) and floor(x) + 1. One more entry on each side absorbs the
  // rounding of trilinear interpolation, which may leave [min, max] by an ulp.
  const int first = std::max(0, this->EntryIndex(minValue) - 1);
  const int last = std::min(this->Size - 1, this->EntryIndex(maxValue) + 2);
  entries = last - first + 1;
  withOpacity = this->SummedArea[last + 1] - this->SummedArea[first];
}

NodeState TransferFunctionTable::Classify(double minValue, double maxValue) const
{
  int entries, withOpacity;
  this->CountEntries(minValue, maxValue, entries, withOpacity);
  if (withOpacity == 0)
  {
    return NodeState::Transparent;
  }
  return withOpacity == entries ? NodeState::Opaque : NodeState::Translucent;
}

void GradientOpacityTable::Build(const float* factor, int n, double top)
{
  this->Factors.resize(n);
  this->SummedArea.assign(static_cast<size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
  {
    this->Factors[i] = std::min(1.0, std::max(0.0, static_cast<double>(factor[i])));
    this->SummedArea[i + 1] = this->SummedArea[i] + (this->Factors[i] > 0.0 ? 1 : 0);
  }
  this->TopMagnitude = top;
  this->Scale = (n - 1) / top;
  this->Top = n - 1;
  this->TopEntry = n - 2;
}

NodeState GradientOpacityTable::Classify(const TransferFunctionTable& scalars, double minValue,
  double maxValue, double minMagnitude, double maxMagnitude) const
{
  int scalarEntries, scalarLit;
  scalars.CountEntries(minValue, maxValue, scalarEntries, scalarLit);
  // Magnitudes in [min, max] read entries floor(x_min) .. floor(x_max) + 1; one more on each side
  // for rounding (a sample's magnitude may leave the node's bounds by an ulp or so), as for the
  // scalars. A NaN bound takes the whole table on its side.
  const auto entry = [this](double magnitude, int ifNaN) {
    double x = magnitude * this->Scale;
    x = x > 0.0 ? x : 0.0;
    x = x < this->Top ? x : this->Top;
    return magnitude == magnitude ? static_cast<int>(x) : ifNaN;
  };
  const int first = std::max(0, entry(minMagnitude, 0) - 1);
  const int last = std::min(this->GetSize() - 1, entry(maxMagnitude, this->GetSize()) + 2);
  const int gradientEntries = last - first + 1;
  const int gradientLit = this->SummedArea[last + 1] - this->SummedArea[first];
  // The rectangle's count of entries with opacity: S_s S_g, over its area.
  const long long lit = static_cast<long long>(scalarLit) * gradientLit;
  if (lit == 0)
  {
    return NodeState::Transparent;
  }
  return lit == static_cast<long long>(scalarEntries) * gradientEntries ? NodeState::Opaque
                                                                        : NodeState::Translucent;
}

} // namespace orc
