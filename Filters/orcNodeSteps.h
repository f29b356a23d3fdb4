// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::NodeSteps
 * @brief   the step of each octree leaf, for rendering to an error bound instead of at one step
 *
 * With a maximum error E (per channel of the premultiplied RGBA, on the 0-1 scale;
 * vtkOctreeRayCaster::MaximumError), rays do not take one step everywhere: each leaf of the min-max
 * octree gets its own, long where the transfer function is smooth (or constant) over the leaf's values
 * or the field changes slowly, short at edges, and orc::NodeStepMarcher marches each run of leaves of
 * one step as a segment of its own. Steps are h_m = FinestStep 2^(m/2) for m = 0 .. Levels - 1, so that
 * each has its tabulated, step-corrected transfer function (GetTable).
 *
 * The estimate. Along a ray the emission-absorption integrand f(t) is the extinction
 * tau(s) = -ln(1 - alpha(s)) / u of the scalar s(t) at t (alpha the opacity per unit distance u) and
 * the emissions c_k(s) tau(s) of the three colours; a march takes f once per interval of length h, at
 * its middle. In a leaf:
 *   - G bounds the field's rate of change along any ray, in scalar units per world unit: the
 *     trilinear field's partial derivative along index axis a is a bilinear blend of the voxel
 *     differences along a, so it is at most the largest |difference| g_a among the leaf's cells, and
 *     along a unit world direction, |ds/dt| <= sqrt(sum_a (g_a |r_a|)^2) for r_a the rows of the
 *     inverse index-to-world matrix (spacing and direction; times sqrt(3) if the rows are not
 *     orthogonal);
 *   - over the table entries the leaf's values can read, the channels of f change by at most sigma
 *     per scalar unit (the steepest table step) and by at most V in all (their total variation).
 * A feature of the transfer function crossed within one interval (sigma G h > V) is placed to within
 * half an interval: an error of up to V h / 2 in optical depth or emission. A smoother one is
 * resolved, and the midpoint rule errs only where f bends: by at most sigma G h^2 / 8 at a bend
 * from slope 0 to sigma G (a knot of a piecewise-linear transfer function crossed at the steepest
 * slope), less where the ray crosses more slowly or two bends cancel. So the estimate is
 *
 *     e(h) = min(kappa sigma G h, V / 2) h,
 *
 * with kappa = 1/8 the bound at one bend, and kappa = Kink = 1/32 what the caster uses: the errors
 * measured on the CT head and chest (bone and skin transfer functions, against float64 references)
 * are about 4 times below the bound at one bend.
 *
 * The budget. Errors add up along a ray, each scaled by the transmittance T in front of it, so a
 * leaf's share of E is what it can absorb: a leaf may err by
 *
 *     Budget E A / sqrt(T),   A = 1 - exp(-tau_max K voxels)
 *
 * (tau_max the largest extinction its values can read, K the leaf size): scaled by T, the shares of
 * the leaves along a ray add up to Budget E times the sum of sqrt(T) A, which is at most about 2
 * (the integral of sqrt(T) dA from 1 to 0): with Budget = 1/2, at most E. (A share of E / T each
 * would let a long translucent path add up its leaves' shares without end.) Each leaf gets the longest step h_m with
 * e(h_m) <= Budget E A (a leaf where the field or the transfer function over its values is constant,
 * G = 0 or V = 0, the longest step there is), and a segment that starts at transmittance T
 * floor(log2(1 / T) / 2) levels more (TransmittanceShift). vtkOctreeRayCaster stops rays at opacity
 * 1 - E/16, which leaves out at most E/16 per channel.
 *
 * Where it can fail (it is an estimate, not a proof): kappa is measured, not derived; e ignores how an interval's
 * opacity saturates (it only over-counts); a leaf is judged by its steepest cell and steepest table
 * step together (over-counting where they lie apart) and by its largest extinction (under-counting
 * the share of a ray that grazes it, which also crosses less of it). Measured on the CT head and
 * chest (README, benchmark section 1b).
 *
 * @sa orc::NodeStepMarcher orc::MinMaxOctree orc::TransferFunctionTable
 */
#ifndef orcNodeSteps_h
#define orcNodeSteps_h

#include "OctreeRayCastFiltersModule.h" // for export macro
#include "orcMinMaxOctree.h"
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace orc
{

class OCTREERAYCASTFILTERS_EXPORT NodeSteps
{
public:
  /// Steps from 1/16 of a voxel to 8 voxels, each sqrt(2) times the one before.
  static constexpr int Levels = 15;
  /// The share of E that a leaf which can absorb everything may take (see the budget above).
  static constexpr double Budget = 0.5;
  /// kappa in e(h): the share of sigma G h^2 that a smooth feature's crossing errs by (see above).
  static constexpr double Kink = 1.0 / 32.0;

  // -- The field's slopes: once per volume and leaf size -------------------------------------------

  /// Lay out the slopes for `octree`'s leaves (zero until computed).
  void InitializeSlopes(const MinMaxOctree& octree);

  /**
   * The largest voxel difference along each axis in the leaves with z index in [leafZBegin,
   * leafZEnd), from the whole volume (NaN differences left out), kept as floats rounded up (12 bytes
   * a leaf). Disjoint calls may run at once.
   */
  template <typename T>
  void ComputeSlopes(const T* voxels, int leafZBegin, int leafZEnd);

  /**
   * Widen the leaves' largest differences by those between the voxels of a box (inclusive voxel
   * bounds x0, x1, y0, y1, z0, z1, stored x fastest from `voxels`), as ComputeSlopes for the whole
   * volume. The union of boxes that hold every cell, as the ranks' own bricks do, gives every leaf
   * its differences; those of different ranks combine by max (GetDifferences).
   */
  template <typename T>
  void AccumulateSlopes(const T* voxels, const int box[6], int leafZBegin, int leafZEnd);
  std::vector<float>& GetDifferences() { return this->Differences; }

  /// Leaf l's largest voxel difference along axis a (index space).
  double GetDifference(std::size_t leaf, int a) const { return this->Differences[3 * leaf + a]; }

  // -- The steps: once per transfer function, error and volume matrix ------------------------------

  /**
   * Choose every leaf's step level at full transmittance for maximum error `maximumError`, with the
   * octree's ranges and states, `table`'s extinctions and colours (any step: they do not depend on
   * it), and `worldToIndex` (3 x 3, row major: the inverse of direction times spacing). `finestStep`
   * is h_0 in world units (1/16 voxel). Transparent leaves get level 0 (they are never marched). Then
   * tabulate the transfer function at each level's step, from `rgb` and `opacity` as
   * TransferFunctionTable::Build takes them (n = table's size, over `range`).
   */
  void Choose(const MinMaxOctree& octree, const TransferFunctionTable& table,
    const double worldToIndex[9], double maximumError, double finestStep, const double range[2],
    const float* rgb, const float* opacity, double unitDistance);

  /// Leaf l's step level at full transmittance: its step is GetStep(level).
  const std::uint8_t* GetLeafLevels() const { return this->LeafLevels.data(); }

  /**
   * How many levels more a segment may take where the ray's transmittance is T: its leaves may err
   * by their share over sqrt(T), which allows at least floor(log2(1 / T) / 2) levels more (each level
   * at most doubles e(h)). Exact arithmetic: the same on every path and thread.
   */
  static int TransmittanceShift(double transmittance)
  {
    int exponent; // T in [2^(e - 1), 2^e): log2(1 / T) > -e
    std::frexp(transmittance, &exponent);
    return exponent < 0 ? -exponent / 2 : 0;
  }

  /// Leaf l's step level with `shift` levels more (TransmittanceShift).
  int LevelAt(std::size_t leaf, int shift) const
  {
    const int level = this->LeafLevels[leaf] + shift;
    return level < Levels - 1 ? level : Levels - 1;
  }

  /// h_m = h_0 2^(m/2).
  double GetStep(int level) const
  {
    constexpr double Sqrt2 = 1.4142135623730951;
    return this->FinestStep * static_cast<double>(1 << (level / 2)) * (level % 2 ? Sqrt2 : 1.0);
  }
  double GetFinestStep() const { return this->FinestStep; }
  const TransferFunctionTable& GetTable(int level) const { return this->Tables[level]; }

  /// How many leaves take each level (the last Choose(), leaves that are not transparent).
  const std::int64_t* GetLevelCounts() const { return this->LevelCounts; }

private:
  /// The per-entry steps of the channels of f, their prefix sums and a sparse table of their maxima.
  void BuildVariation(const TransferFunctionTable& table);
  /// The level of the longest step h_m with e(h_m) = min(a h_m, b) h_m <= allowed.
  int LevelOf(double a, double b, double allowed) const;
  /// The steepest table step (per scalar unit), the total variation and the largest extinction over
  /// the entries that [minValue, maxValue] can read.
  void Variation(double minValue, double maxValue, double& steepest, double& total, double& densest) const;

  /// The largest of values i .. j in O(1), from a sparse table of the maxima of runs of 2^k.
  struct RangeMaximum
  {
    void Build(const std::vector<double>& values);
    double Of(int i, int j) const;
    std::vector<std::vector<double>> Levels;
  };

  std::vector<float> Differences; // 3 per leaf
  int LeafDims[3] = { 0, 0, 0 };
  int LeafSize = 0;
  int PointDims[3] = { 0, 0, 0 };

  std::vector<std::uint8_t> LeafLevels;

  std::vector<TransferFunctionTable> Tables;
  double FinestStep = 0.0;
  std::int64_t LevelCounts[Levels] = {};

  // The transfer function's variation: entry i's step is the largest change of a channel of f from
  // entry i to i + 1.
  std::vector<double> StepPrefix;            // Size prefix sums of the steps
  RangeMaximum Steepest; // of the steps
  RangeMaximum Densest;  // of the entries' extinctions
  double Lowest = 0.0, Scale = 1.0;
  int Entries = 0;
};

template <typename T>
void NodeSteps::ComputeSlopes(const T* voxels, int leafZBegin, int leafZEnd)
{
  const int whole[6] = { 0, this->PointDims[0] - 1, 0, this->PointDims[1] - 1, 0,
    this->PointDims[2] - 1 };
  this->AccumulateSlopes(voxels, whole, leafZBegin, leafZEnd);
}

template <typename T>
void NodeSteps::AccumulateSlopes(const T* voxels, const int box[6], int leafZBegin, int leafZEnd)
{
  const std::ptrdiff_t nx = box[1] - box[0] + 1, nxy = nx * (box[3] - box[2] + 1);
  const int k = this->LeafSize;
  for (int c = leafZBegin; c < leafZEnd; ++c)
  {
    for (int b = 0; b < this->LeafDims[1]; ++b)
    {
      for (int a = 0; a < this->LeafDims[0]; ++a)
      {
        // The leaf's voxels (its cells' corners, [lo, hi] per axis) that lie in the box.
        const int leafLo[3] = { a * k, b * k, c * k };
        int lo[3], hi[3];
        bool inside = true;
        for (int axis = 0; axis < 3; ++axis)
        {
          lo[axis] = std::max(leafLo[axis], box[2 * axis]);
          hi[axis] = std::min({ leafLo[axis] + k, this->PointDims[axis] - 1, box[2 * axis + 1] });
          inside = inside && lo[axis] <= hi[axis];
        }
        if (!inside)
        {
          continue;
        }
        double g[3] = { 0.0, 0.0, 0.0 };
        for (int z = lo[2]; z <= hi[2]; ++z)
        {
          for (int y = lo[1]; y <= hi[1]; ++y)
          {
            const T* row = voxels + (z - box[4]) * nxy + (y - box[2]) * nx;
            for (int x = lo[0]; x <= hi[0]; ++x)
            {
              const T* at = row + (x - box[0]);
              const double v = static_cast<double>(*at);
              // Differences to the next voxel along each axis, inside both (NaN fails each test).
              const double along[3] = { x < hi[0] ? std::fabs(static_cast<double>(at[1]) - v) : 0.0,
                y < hi[1] ? std::fabs(static_cast<double>(at[nx]) - v) : 0.0,
                z < hi[2] ? std::fabs(static_cast<double>(at[nxy]) - v) : 0.0 };
              for (int axis = 0; axis < 3; ++axis)
              {
                g[axis] = along[axis] > g[axis] ? along[axis] : g[axis];
              }
            }
          }
        }
        const std::size_t leaf =
          (static_cast<std::size_t>(c) * this->LeafDims[1] + b) * this->LeafDims[0] + a;
        for (int axis = 0; axis < 3; ++axis)
        {
          // As a float, rounded up: a bound stays a bound.
          const float d = static_cast<float>(g[axis]);
          const float up = d < g[axis] ? std::nextafter(d, HUGE_VALF) : d;
          float& kept = this->Differences[3 * leaf + axis];
          kept = up > kept ? up : kept;
        }
      }
    }
  }
}

} // namespace orc

#endif
