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

#include <algorithm>
#include <cmath>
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

  /**
   * Preintegrated classification (Engel, Kraus and Ertl 2001): the opacity and colour of a whole
   * interval of `length` world units along which the scalar goes linearly from `front` to `back`,
   * instead of a sample at its middle. So a feature of the transfer function narrower than the step
   * (a spike of opacity crossed between two samples) is integrated, not missed.
   *
   * The model is the continuous one that point samples converge to: extinction tau(s) = -ln(1 -
   * alpha(s)) / unitDistance from the tabulated opacity per unit distance, and colour c(s), both
   * linear between the table's entries; opacity 1 reads tau = MaximumOpticalDepth / unitDistance.
   * The interval's optical depth is length times the mean of tau over [front, back], from the exact
   * integral D(x) of tau along the table (Engel et al.'s integral functions, which give their
   * (front, back) table without storing it); its opacity is -expm1(-depth). Its colour is the mean
   * of c weighted by tau, E / D with E the integral of c tau: exact for a constant colour, and
   * otherwise blind only to the order of colours inside one interval. Where front and back are
   * within 1e-6 entries, the integrals' quotients become the values at their middle.
   *
   * An interval whose two ends lie where a node is transparent (in one connected region of such
   * nodes) gets opacity and colour exactly 0, as a sample there does: entries without opacity have
   * tau = 0, so D and E are constant, bit for bit, along every run of them.
   */
  void Preintegrate(double front, double back, double length, double& alpha, double rgb[3]) const
  {
    const double xf = this->Coordinate(front), xb = this->Coordinate(back);
    const double span = xb - xf;
    double tau, colour[3]; // the interval's mean of tau, and its tau-weighted mean colour
    if (span > 1e-6 || span < -1e-6)
    {
      double f[4], b[4];
      this->IntegralsAt(xf, f);
      this->IntegralsAt(xb, b);
      const double integral = b[0] - f[0]; // of tau over [xf, xb], with the sign of span
      tau = integral / span;
      const double weight = tau > 0.0 ? 1.0 / integral : 0.0;
      for (int c = 0; c < 3; ++c)
      {
        colour[c] = (b[c + 1] - f[c + 1]) * weight;
      }
    }
    else
    {
      this->ValuesAt(0.5 * (xf + xb), tau, colour);
    }
    if (!(tau > 0.0)) // none (or a rounding below none): exactly empty
    {
      alpha = rgb[0] = rgb[1] = rgb[2] = 0.0;
      return;
    }
    alpha = -std::expm1(-length * tau);
    std::copy(colour, colour + 3, rgb);
  }

  /// Entry i's extinction per world unit, as Preintegrate reads it (0 where the entry has no opacity).
  double GetExtinction(int i) const { return this->Integrals[8 * static_cast<std::size_t>(i)]; }

  /// Opacity 1 has no finite extinction: it reads this optical depth per unit distance.
  static constexpr double MaximumOpticalDepth = 40.0;

  /// Table coordinate of a scalar, clamped to [0, n - 1]; NaN stays NaN (callers test for it).
  double Coordinate(double v) const
  {
    double x = (v - this->Lowest) * this->Scale;
    x = x < 0.0 ? 0.0 : x;
    return x > this->Top ? this->Top : x;
  }

private:
  int EntryIndex(double v) const;

  /// tau and colour at table coordinate x, each linear between entries.
  void ValuesAt(double x, double& tau, double colour[3]) const
  {
    const int e = std::min(static_cast<int>(x), this->Size - 2);
    const double f = x - e;
    const double* lo = &this->Integrals[8 * static_cast<std::size_t>(e)];
    tau = lo[0] + f * (lo[8] - lo[0]);
    for (int c = 0; c < 3; ++c)
    {
      colour[c] = lo[c + 1] + f * (lo[c + 9] - lo[c + 1]);
    }
  }

  /// D and E (per channel) at table coordinate x: the exact integrals, from 0, of tau and c tau.
  void IntegralsAt(double x, double v[4]) const
  {
    const int e = std::min(static_cast<int>(x), this->Size - 2);
    const double f = x - e;
    const double* lo = &this->Integrals[8 * static_cast<std::size_t>(e)];
    const double tau = lo[0], dtau = lo[8] - lo[0];
    v[0] = lo[4] + f * (tau + 0.5 * f * dtau);
    for (int c = 0; c < 3; ++c)
    {
      // The integral over [e, e + f] of (c + g dc)(tau + g dtau) dg.
      const double colour = lo[c + 1], dcolour = lo[c + 9] - lo[c + 1];
      v[c + 1] = lo[c + 5] +
        f * (colour * tau + f * (0.5 * (colour * dtau + tau * dcolour) + f * (dcolour * dtau / 3.0)));
    }
  }

  /// Fill Integrals from the entries (Build's last step).
  void BuildIntegrals(const float* opacity, double unitDistance);

  int Size = 0;
  double Lowest = 0.0;
  double Scale = 1.0;
  double Top = 0.0;
  std::vector<float> Entries;
  std::vector<double> WideEntries;
  std::vector<std::int32_t> SummedArea; // Size + 1 prefix counts of entries with opacity > 0
  // Per entry, for Preintegrate: tau, colour (3), then D and E (3) from coordinate 0 to the entry.
  std::vector<double> Integrals;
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
