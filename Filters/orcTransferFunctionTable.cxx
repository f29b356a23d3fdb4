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

int TransferFunctionTable::EntryIndex(double v) const
{
  // The same arithmetic as Coordinate(), so a sample's entry can never fall outside its node's.
  const double x = this->Coordinate(v);
  return x == x ? static_cast<int>(x) : 0;
}

NodeState TransferFunctionTable::Classify(double minValue, double maxValue) const
{
  // A value v reads entries floor(x) and floor(x) + 1. One more entry on each side absorbs the
  // rounding of trilinear interpolation, which may leave [min, max] by an ulp.
  const int first = std::max(0, this->EntryIndex(minValue) - 1);
  const int last = std::min(this->Size - 1, this->EntryIndex(maxValue) + 2);
  const int nonEmpty = this->SummedArea[last + 1] - this->SummedArea[first];
  if (nonEmpty == 0)
  {
    return NodeState::Transparent;
  }
  return nonEmpty == last - first + 1 ? NodeState::Opaque : NodeState::Translucent;
}

} // namespace orc
