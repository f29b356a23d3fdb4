// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::TransferFunctionTable
 * @brief   tabulated transfer function and the summed-area table that classifies scalar ranges
 *
 * The table holds colour and step-corrected opacity at N evenly spaced scalars over the volume's
 * scalar range; samples read it with linear interpolation. Beside it sits the summed-area table of
 * the paper's section 1.2 (Crow 1984): for the indicator f(i) = [opacity(i) > 0] it stores the prefix
 * sums S(i) = f(0) + ... + f(i - 1). The integral of f over any scalar range then costs two reads,
 * which classifies that range, and with it any octree node holding it, in O(1):
 *
 *   - Transparent: no entry the range can touch has opacity, so every sample in it is empty;
 *   - Opaque: every entry has opacity (the paper's "integral equals the area"): march it all;
 *   - Translucent: mixed: split the node and classify the parts.
 *
 * The classification is conservative: a range is called transparent only if every value that a
 * trilinear sample of it can produce, after the table's own interpolation and rounding, reads
 * opacity 0. That is what lets the octree skip space without changing a single bit of the image.
 *
 * The transfer function here is one-dimensional (scalar value); the paper's table is
 * multi-dimensional only because its transfer function may also depend on the gradient.
 */
#ifndef orcTransferFunctionTable_h
#define orcTransferFunctionTable_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <cstdint>
#include <vector>

namespace orc
{

/// The three states of an octree node under a transfer function (the paper's section 1.3).
enum class NodeState : std::uint8_t
{
  Transparent = 0,
  Opaque = 1,
  Translucent = 2
};

class OCTREERAYCASTFILTERS_EXPORT TransferFunctionTable
{
public:
  /**
   * Build the table from colour (3 floats per entry) and opacity (1 float per entry) tabulated at
   * scalars lo + i (hi - lo) / (n - 1). Opacity is per `unitDistance` of world length and is
   * corrected for the sample step: alpha' = 1 - (1 - alpha)^(step / unitDistance).
   */
  void Build(const float* rgb, const float* opacity, int n, double lo, double hi, double step,
    double unitDistance);

  /// Classify the closed scalar range [minValue, maxValue].
  NodeState Classify(double minValue, double maxValue) const;

  int GetSize() const { return this->Size; }
  double GetLowestScalar() const { return this->Lowest; }
  /// Table entries per scalar unit: a scalar v sits at table coordinate (v - lo) * scale.
  double GetScale() const { return this->Scale; }
  /// n entries of (r, g, b, corrected alpha).
  const float* GetEntries() const { return this->Entries.data(); }
  /// The same entries widened to double (exactly), for SIMD lanes that gather doubles.
  const double* GetWideEntries() const { return this->WideEntries.data(); }

  /**
   * The table coordinates [lo, hi) outside which opacity is exactly 0: a coordinate x reads entries
   * floor(x) and floor(x) + 1, so x < lo = (first entry with opacity) - 1 reads two entries of opacity
   * 0, and so does x >= hi = (last entry with opacity) + 1. An empty table gives lo = hi = n.
   */
  void GetOpaqueSpan(double& lo, double& hi) const
  {
    lo = this->FirstLit - 1.0;
    hi = this->LastLit + 1.0;
  }

  /// Table coordinate of a scalar, clamped to [0, n - 1]; NaN stays NaN (callers test for it).
  double Coordinate(double v) const
  {
    double x = (v - this->Lowest) * this->Scale;
    x = x < 0.0 ? 0.0 : x;
    return x > this->Top ? this->Top : x;
  }

private:
  int EntryIndex(double v) const;

  int Size = 0;
  double Lowest = 0.0;
  double Scale = 1.0;
  double Top = 0.0;
  std::vector<float> Entries;
  std::vector<double> WideEntries;
  std::vector<std::int32_t> SummedArea; // Size + 1 prefix counts of entries with opacity > 0
  int FirstLit = 0, LastLit = -1;        // the first and last entries with opacity > 0
};

} // namespace orc

#endif
