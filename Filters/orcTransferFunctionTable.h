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
 * The transfer function may also depend on the gradient, as the paper's does: vtkVolumeProperty's
 * gradient opacity multiplies the opacity by a factor of |grad s| (GradientOpacityTable below), and the
 * summed-area table becomes two-dimensional.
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

  /**
   * The entries a sample of the closed range [minValue, maxValue] may read (with one more on each
   * side for the rounding of trilinear interpolation): how many there are, and how many of them
   * have opacity. Classify() is this, compared.
   */
  void CountEntries(double minValue, double maxValue, int& entries, int& withOpacity) const;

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

/**
 * vtkVolumeProperty's gradient opacity: a factor of opacity that depends on the gradient magnitude
 * g = |grad s| in world units, tabulated at n magnitudes i top / (n - 1) over [0, top] and read with
 * linear interpolation (NaN reads the first entry; beyond top, the last). As in VTK's mappers, it
 * multiplies the step-corrected scalar opacity: alpha = alpha_s'(s) alpha_g(g).
 *
 * The transfer function is then two-dimensional, and so is the paper's summed-area table over the
 * indicator [alpha(s, g) > 0] (its section 1.2). Since alpha is a product, that indicator is the
 * product of [alpha_s'(s) > 0] and [alpha_g(g) > 0], and its 2-D prefix sums are the product of the
 * two 1-D ones: S(i, j) = S_s(i) S_g(j). So a rectangle of (scalar, gradient) entries is counted, and
 * a node of scalar range [min, max] and gradient magnitudes in [g_min, g_max] classified, in O(1)
 * from the scalar table's prefix sums and this table's: Classify().
 */
class OCTREERAYCASTFILTERS_EXPORT GradientOpacityTable
{
public:
  /// Build from n >= 2 factors (clamped to [0, 1]) at magnitudes i top / (n - 1), top > 0.
  void Build(const float* factor, int n, double top);

  int GetSize() const { return static_cast<int>(this->Factors.size()); }
  double GetTop() const { return this->TopMagnitude; }

  /// The factor at a gradient magnitude (world units).
  double At(double magnitude) const
  {
    double x = magnitude * this->Scale;
    x = x > 0.0 ? x : 0.0; // NaN too
    x = x < this->Top ? x : this->Top;
    int e = static_cast<int>(x);
    e = e < this->TopEntry ? e : this->TopEntry;
    const double f = x - e;
    const double* lo = this->Factors.data() + e;
    return lo[0] + f * (lo[1] - lo[0]);
  }

  /**
   * Classify a node of scalar range [minValue, maxValue] (under `scalars`) whose samples' gradient
   * magnitudes lie in [minMagnitude, maxMagnitude]: transparent if no (scalar, gradient) entry of
   * that rectangle has opacity, opaque if all have.
   */
  NodeState Classify(const TransferFunctionTable& scalars, double minValue, double maxValue,
    double minMagnitude, double maxMagnitude) const;

private:
  std::vector<double> Factors;
  std::vector<std::int32_t> SummedArea; // n + 1 prefix counts of factors > 0
  double TopMagnitude = 0.0, Scale = 0.0, Top = 0.0;
  int TopEntry = 0;
};

} // namespace orc

#endif
