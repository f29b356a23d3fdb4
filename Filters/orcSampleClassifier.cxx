// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The sample classifier, compiled once per instruction set by Highway (foreach_target re-includes this
// file), and dispatched at run time. See orcSampleClassifier.h for what it computes and why its lanes
// round exactly as RayMarcher::Sample does.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "orcSampleClassifier.cxx"
#include <hwy/foreach_target.h> // must come before highway.h

#include <hwy/highway.h>

#include "orcSampleClassifier.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

HWY_BEFORE_NAMESPACE();
namespace orc
{
namespace HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;

// On x86's AVX2 and AVX-512 targets, single-precision samples go 8 to a vector (256 bits), and each
// lane's voxel pairs and table entries are read by lane and transposed instead of gathered: the
// gathers of 16 lanes cost more than those of 8 on the CPUs measured (AMD's Zen 3 and Zen 5), and
// rows read by lane beat both (docs/benchmarks/reading.md). AVX-512 keeps its masks and encodings.
#undef ORC_READS_BY_LANE // defined once for each target that foreach_target compiles
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define ORC_READS_BY_LANE 1
using NarrowTag = hn::Full256<float>;
#else
#define ORC_READS_BY_LANE 0
using NarrowTag = hn::ScalableTag<float>;
#endif

/// Where each lane's cell's corner voxel is in the run's voxels (cells counted from CellOrigin).
template <class DI>
HWY_INLINE hn::Vec<DI> CornerIndex(DI di, const SampleRun& run, const hn::Vec<DI>* cell)
{
  const auto local = [&](int a) { return hn::Sub(cell[a], hn::Set(di, run.CellOrigin[a])); };
  return hn::Add(local(0),
    hn::Add(hn::Mul(local(1), hn::Set(di, static_cast<std::int32_t>(run.RowStride))),
      hn::Mul(local(2), hn::Set(di, static_cast<std::int32_t>(run.SliceStride)))));
}

/**
 * Over bricks (SampleRun::BrickSlots): each lane's brick id (`brick`; for a lane past the run's end,
 * whose cell may lie outside the volume, not a brick: such a lane reads the zero slot) and where its
 * cell's corner voxel is in that brick's slot.
 */
template <class DI>
HWY_INLINE hn::Vec<DI> BrickLaneIndex(
  DI di, const SampleRun& run, const hn::Vec<DI>* cell, hn::Vec<DI>& brick)
{
  hn::Vec<DI> local[3], of[3];
  const auto inBrick = hn::Set(di, (1 << run.BrickShift) - 1);
  for (int a = 0; a < 3; ++a)
  {
    of[a] = hn::ShiftRightSame(cell[a], run.BrickShift);
    if (run.BrickApron == 0)
    {
      local[a] = hn::And(cell[a], inBrick); // the slot starts at the brick's corner
      continue;
    }
    const auto first = hn::Max(
      hn::Sub(hn::ShiftLeftSame(of[a], run.BrickShift), hn::Set(di, run.BrickApron)), hn::Zero(di));
    local[a] = hn::Sub(cell[a], first);
  }
  const std::int32_t perRow = run.BrickCounts[0], perSlice = run.BrickCounts[0] * run.BrickCounts[1];
  brick = hn::Add(of[0], hn::Add(hn::Mul(of[1], hn::Set(di, perRow)), hn::Mul(of[2], hn::Set(di, perSlice))));
  return hn::Add(local[0],
    hn::Add(hn::Mul(local[1], hn::Set(di, static_cast<std::int32_t>(run.RowStride))),
      hn::Mul(local[2], hn::Set(di, static_cast<std::int32_t>(run.SliceStride)))));
}

/// Record which lanes j, j + 1, ... of `alpha` have opacity above 0, in out.Lit.
template <class D>
HWY_INLINE void RecordLitLanes(D d, hn::Vec<D> alpha, int j, ClassifiedSamples<hn::TFromD<D>>& out)
{
  std::uint8_t bits[8] = {};
  hn::StoreMaskBits(d, hn::Gt(alpha, hn::Zero(d)), bits);
  const std::uint32_t lanes = static_cast<std::uint32_t>(bits[0]) | (static_cast<std::uint32_t>(bits[1]) << 8);
  out.Lit |= lanes << j;
}

/// Record which lanes j, j + 1, ... of `cell` lie outside the run's box [BoxLo, BoxHi), in out.Outside.
template <class DI, typename V>
HWY_INLINE void RecordOutsideLanes(
  DI di, const SampleRun& run, const hn::Vec<DI>* cell, int j, ClassifiedSamples<V>& out)
{
  const auto outsideOn = [&](int a) {
    return hn::Or(hn::Lt(cell[a], hn::Set(di, run.BoxLo[a])), hn::Gt(cell[a], hn::Set(di, run.BoxHi[a] - 1)));
  };
  const auto outside = hn::Or(outsideOn(0), hn::Or(outsideOn(1), outsideOn(2)));
  std::uint8_t bits[8] = {};
  hn::StoreMaskBits(di, outside, bits);
  const std::uint32_t lanes = static_cast<std::uint32_t>(bits[0]) | (static_cast<std::uint32_t>(bits[1]) << 8);
  out.Outside |= lanes << j;
}

/// Whether a cell lies in the run's box (RecordOutsideLanes, one lane).
inline bool InRunBox(const SampleRun& run, const int cell[3])
{
  return cell[0] >= run.BoxLo[0] && cell[0] < run.BoxHi[0] && cell[1] >= run.BoxLo[1] &&
    cell[1] < run.BoxHi[1] && cell[2] >= run.BoxLo[2] && cell[2] < run.BoxHi[2];
}

/// BrickLaneIndex for one lane: the slot of the cell's brick (null if the run cannot read it), the
/// brick's id and the cell's corner voxel's index in the slot.
inline const void* BrickLaneVoxels(const SampleRun& run, const int cell[3], std::int32_t& brick,
  std::ptrdiff_t& index)
{
  int of[3], local[3];
  for (int a = 0; a < 3; ++a)
  {
    of[a] = cell[a] >> run.BrickShift;
    local[a] = cell[a] - std::max((of[a] << run.BrickShift) - run.BrickApron, 0);
  }
  brick = of[0] + run.BrickCounts[0] * (of[1] + run.BrickCounts[1] * of[2]);
  index = local[0] + local[1] * run.RowStride + local[2] * run.SliceStride;
  return run.BrickSlots[brick];
}

/// A run's SamplePoints (and the volume's far corner) as vectors, made once a call for all its
/// vectors of lanes.
template <class DF>
struct PointLanes
{
  hn::Vec<DF> Base[3], Stride[3], Upper[3];
  PointLanes(DF df, const SampleRun& run)
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Base[a] = hn::Set(df, run.Points.Base[a]);
      this->Stride[a] = hn::Set(df, run.Points.Stride[a]);
      this->Upper[a] = hn::Set(df, run.Upper[a]);
    }
  }
};

/**
 * The points of samples k, k + 1, ... (one per lane of df, floats), clamped into the volume, their
 * cells and their places in the cells: LocateInVolume, across lanes. Without Clamp the clamps are
 * left out, for lanes whose points all lie inside the volume, where they change nothing
 * (PointsInside).
 */
template <bool Clamp, class DF, class DI>
HWY_INLINE void LocateLanes(DF df, DI di, const SampleRun& run, const PointLanes<DF>& points,
  std::int64_t k, hn::Vec<DI>* cell, hn::Vec<DF>* place)
{
  // SampleU of each lane: its k converted to float, plus 1/2. (The lane numbers are a constant
  // Iota, added to k: an Iota from k was built through the stack, lane by lane, and its load
  // stalled on the stores.)
  const auto lane = hn::Add(hn::Set(di, static_cast<std::int32_t>(k)), hn::Iota(di, 0));
  const auto u = hn::Add(hn::ConvertTo(df, lane), hn::Set(df, 0.5f));
  for (int a = 0; a < 3; ++a)
  {
    // x > 0 ? x : 0, then x < upper ? x : upper, as LocateInVolume clamps (points are finite).
    auto x = hn::Add(points.Base[a], hn::Mul(u, points.Stride[a]));
    if constexpr (Clamp)
    {
      x = hn::Min(hn::Max(x, hn::Zero(df)), points.Upper[a]);
      cell[a] = hn::Min(hn::ConvertTo(di, x), hn::Set(di, run.LastCell[a]));
      place[a] = hn::Sub(x, hn::ConvertTo(df, cell[a]));
    }
    else
    {
      // x > 0: its cell (truncated) is its floor, which the place takes without waiting for the cell.
      cell[a] = hn::ConvertTo(di, x);
      place[a] = hn::Sub(x, hn::Floor(x));
    }
  }
}

/// LocateLanes for lanes of doubles d: the same points in floats, their places widened (exactly).
template <bool Clamp, class D, class DI>
HWY_INLINE void LocateWideLanes(D d, DI di, const SampleRun& run, std::int64_t k, hn::Vec<DI>* cell,
  hn::Vec<D>* place)
{
  using DF = hn::Rebind<float, D>;
  const DF df;
  hn::Vec<DF> narrow[3];
  LocateLanes<Clamp>(df, di, run, PointLanes<DF>(df, run), k, cell, narrow);
  for (int a = 0; a < 3; ++a)
  {
    place[a] = hn::PromoteTo(d, narrow[a]);
  }
}

/**
 * Whether a call for samples first .. last may leave out LocateLanes' clamps: those samples lie
 * inside the volume. Lanes past the run's end are left out of the test: their results are never
 * read (the march masks Lit and Outside to the run's count), and no unclamped point makes a read
 * outside the voxels, since every corner reader clamps its indices into the array.
 */
inline bool LanesInside(const SampleRun& run, std::int64_t first, std::int64_t last)
{
  return first >= run.InsideFirst && last <= run.InsideLast;
}

/// How a cell's eight corners are read: by pairs of x neighbours in one 32-bit gather for 8- and
/// 16-bit voxels, by 8 gathers for 32-bit ints and floats and for doubles, else one by one.
template <typename T>
struct CornerReader
{
  static constexpr bool Pairs = sizeof(T) <= 2 && std::is_integral<T>::value;
  static constexpr bool Gathers = std::is_same<T, float>::value || std::is_same<T, double>::value ||
    std::is_same<T, int>::value;
};

/// The two 8- or 16-bit voxels in the low bits of each lane of `word` (the first lowest), as int32.
template <typename T, class DI>
HWY_INLINE void SplitPair(DI di, hn::Vec<DI> word, hn::Vec<DI>& first, hn::Vec<DI>& second)
{
  const hn::RebindToUnsigned<DI> du;
  constexpr int bits = 8 * sizeof(T);
  if constexpr (std::is_signed<T>::value)
  {
    first = hn::ShiftRight<32 - bits>(hn::ShiftLeft<32 - bits>(word));
    second = sizeof(T) == 2 ? hn::ShiftRight<16>(word)
                            : hn::ShiftRight<32 - bits>(hn::ShiftLeft<32 - 2 * bits>(word));
  }
  else
  {
    const auto mask = hn::Set(di, (1 << bits) - 1);
    first = hn::And(word, mask);
    second = sizeof(T) == 2 ? hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, word)))
                            : hn::And(hn::BitCast(di, hn::ShiftRight<bits>(hn::BitCast(du, word))), mask);
  }
}

/// The voxels at byte offset `bytes` and the one after it, for 8- and 16-bit T, as int32 lanes.
template <typename T, class DI>
HWY_INLINE void GatherPair(DI di, const SampleRun& run, hn::Vec<DI> bytes, hn::Vec<DI>& first,
  hn::Vec<DI>& second)
{
  const hn::RebindToUnsigned<DI> du;
  const std::int32_t* words = static_cast<const std::int32_t*>(run.Voxels);
  hn::Vec<DI> word;
  if constexpr (sizeof(T) == 1)
  {
    // A 32-bit read of an 8-bit pair may pass the array's end by two bytes: read the last word
    // instead, and shift. (A 16-bit pair fills the word; its second voxel is never past the end.)
    const auto clamped = hn::Min(bytes, hn::Set(di, run.LastWord));
    const auto shift = hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(bytes, clamped)));
    word = hn::BitCast(di, hn::BitCast(du, hn::GatherOffset(di, words, clamped)) >> shift);
  }
  else
  {
    word = hn::GatherOffset(di, words, bytes);
  }
  SplitPair<T>(di, word, first, second);
}

/// The eight corners of each lane's cell (element index `index` of its corner voxel).
template <typename T, class D, class DI>
HWY_INLINE void ReadCorners(D d, DI di, const SampleRun& run, hn::Vec<DI> index, int j,
  const std::int32_t* lanesIndex, hn::Vec<D>* corner)
{
  const std::int32_t sy = static_cast<std::int32_t>(run.RowStride);
  const std::int32_t sz = static_cast<std::int32_t>(run.SliceStride);
  const hn::Vec<DI> rows[4] = { index, hn::Add(index, hn::Set(di, sy)), hn::Add(index, hn::Set(di, sz)),
    hn::Add(index, hn::Set(di, sy + sz)) };
  if constexpr (CornerReader<T>::Pairs)
  {
    const auto bytes = sizeof(T) == 2 ? hn::ShiftLeft<1>(index) : index;
    constexpr std::int32_t size = sizeof(T);
    const hn::Vec<DI> rowBytes[4] = { bytes, hn::Add(bytes, hn::Set(di, sy * size)),
      hn::Add(bytes, hn::Set(di, sz * size)), hn::Add(bytes, hn::Set(di, (sy + sz) * size)) };
    for (int r = 0; r < 4; ++r)
    {
      hn::Vec<DI> a, b;
      GatherPair<T>(di, run, rowBytes[r], a, b);
      corner[2 * r] = hn::PromoteTo(d, a);
      corner[2 * r + 1] = hn::PromoteTo(d, b);
    }
  }
  else if constexpr (std::is_same<T, double>::value)
  {
    const hn::Rebind<std::int64_t, D> d64;
    const double* v = static_cast<const double*>(run.Voxels);
    for (int r = 0; r < 4; ++r)
    {
      const auto i = hn::PromoteTo(d64, rows[r]);
      corner[2 * r] = hn::GatherIndex(d, v, i);
      corner[2 * r + 1] = hn::GatherIndex(d, v, hn::Add(i, hn::Set(d64, 1)));
    }
  }
  else if constexpr (CornerReader<T>::Gathers)
  {
    const hn::Rebind<T, D> dt;
    const T* v = static_cast<const T*>(run.Voxels);
    for (int r = 0; r < 4; ++r)
    {
      corner[2 * r] = hn::PromoteTo(d, hn::GatherIndex(dt, v, rows[r]));
      corner[2 * r + 1] = hn::PromoteTo(d, hn::GatherIndex(dt, v, hn::Add(rows[r], hn::Set(di, 1))));
    }
  }
  else
  {
    const std::ptrdiff_t offsets[8] = { 0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1 };
    const T* voxels = static_cast<const T*>(run.Voxels);
    HWY_ALIGN double lanes[8][ClassifiedSamples<double>::MaxSamples];
    const int n = static_cast<int>(hn::Lanes(d));
    for (int l = 0; l < n; ++l)
    {
      const T* v = voxels + lanesIndex[j + l];
      for (int c = 0; c < 8; ++c)
      {
        lanes[c][l] = static_cast<double>(v[offsets[c]]);
      }
    }
    for (int c = 0; c < 8; ++c)
    {
      corner[c] = hn::Load(d, lanes[c]);
    }
  }
}

/**
 * The per-sample work across the lanes: the sample's point, clamped into the volume, its cell and
 * its place there; the cell's corners; the trilinear value; its place in the table; opacity and
 * colour between the two table entries around it.
 */
template <typename T, bool Clamp>
void ClassifyWideIn(const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<double>& out)
{
  const hn::ScalableTag<double> d;
  const hn::Rebind<std::int32_t, decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const int used = (count + lanes - 1) / lanes * lanes; // whole vectors; the extra lanes are unused
  const auto zero = hn::Zero(d);
  out.Lit = 0;
  out.Outside = 0;
  const auto lerp = [](auto a, auto b, auto f) { return hn::Add(a, hn::Mul(f, hn::Sub(b, a))); };
  HWY_ALIGN std::int32_t cornerIndex[ClassifiedSamples<double>::MaxSamples];
  for (int j = 0; j < used; j += lanes)
  {
    // The point, its cell and its place in the cell.
    hn::Vec<decltype(d)> place[3];
    hn::Vec<decltype(di)> cell[3];
    LocateWideLanes<Clamp>(d, di, run, first + j, cell, place);
    if (run.MarksOutside)
    {
      RecordOutsideLanes(di, run, cell, j, out);
    }
    // Clamped so that a lane past the run's end (unused) reads nothing outside a brick's array; a
    // used lane's eight corners are always inside it.
    const auto index = hn::Min(hn::Max(CornerIndex(di, run, cell), hn::Zero(di)),
      hn::Set(di, run.LastPair - static_cast<std::int32_t>(run.RowStride + run.SliceStride)));
    hn::Store(index, di, cornerIndex + j);

    // The trilinear value.
    hn::Vec<decltype(d)> corner[8];
    ReadCorners<T>(d, di, run, index, j, cornerIndex, corner);
    const auto c00 = lerp(corner[0], corner[1], place[0]);
    const auto c10 = lerp(corner[2], corner[3], place[0]);
    const auto c01 = lerp(corner[4], corner[5], place[0]);
    const auto c11 = lerp(corner[6], corner[7], place[0]);
    const auto v = lerp(lerp(c00, c10, place[1]), lerp(c01, c11, place[1]), place[2]);

    // Its place in the table (NaN goes to 0 here, and is emptied below).
    auto x = hn::Mul(hn::Sub(v, hn::Set(d, run.Lowest)), hn::Set(d, run.Scale));
    x = hn::IfThenElse(hn::Gt(x, zero), x, zero);
    const auto top = hn::Set(d, run.Top);
    x = hn::IfThenElse(hn::Lt(x, top), x, top);
    const auto e = hn::Min(hn::DemoteTo(di, x), hn::Set(di, run.TopEntry));
    const auto f = hn::Sub(x, hn::PromoteTo(d, e));

    // Opacity between the entries e and e + 1, then colour, unless no lane has any opacity (as in
    // the empty parts of a translucent leaf): the colour of a sample of opacity 0 is never used.
    const hn::Rebind<std::int64_t, decltype(d)> d64;
    const auto entry = hn::ShiftLeft<2>(hn::PromoteTo(d64, e));
    const auto empty = hn::Ne(v, v);
    const auto between = [&](int c) {
      const auto below = hn::GatherIndex(d, run.WideEntries, hn::Add(entry, hn::Set(d64, c)));
      const auto above = hn::GatherIndex(d, run.WideEntries, hn::Add(entry, hn::Set(d64, c + 4)));
      return hn::IfThenZeroElse(empty, lerp(below, above, f));
    };
    const auto alpha = between(3);
    hn::Store(alpha, d, out.Alpha + j);
    RecordLitLanes(d, alpha, j, out);
    double* const colours[3] = { out.Red, out.Green, out.Blue };
    if (hn::AllTrue(d, hn::Eq(alpha, zero)))
    {
      for (double* colour : colours)
      {
        hn::Store(zero, d, colour + j);
      }
      continue;
    }
    for (int c = 0; c < 3; ++c)
    {
      hn::Store(between(c), d, colours[c] + j);
    }
  }
}

/// ClassifyWideIn without the points' clamps where every used lane's point lies inside the volume.
template <typename T>
void Classify(const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<double>& out)
{
  if (LanesInside(run, first, first + count - 1))
  {
    ClassifyWideIn<T, false>(run, first, count, out);
  }
  else
  {
    ClassifyWideIn<T, true>(run, first, count, out);
  }
}

#if HWY_TARGET != HWY_SCALAR
/**
 * Each lane's voxel at element index `at` of the run's voxels and the one after it along x, as
 * floats. Indices are clamped into the array: a lane past the run's end (unused) may point outside a
 * brick, and must read nothing outside it (a used lane's index is always inside).
 */
template <typename T, class DF, class DI>
HWY_INLINE void ReadPair(DF df, DI di, const SampleRun& run, hn::Vec<DI> at, hn::Vec<DF>& first,
  hn::Vec<DF>& second)
{
  at = hn::Min(hn::Max(at, hn::Zero(di)), hn::Set(di, run.LastPair));
  if constexpr (std::is_same<T, float>::value)
  {
    const float* v = static_cast<const float*>(run.Voxels);
    first = hn::GatherIndex(df, v, at);
    second = hn::GatherIndex(df, v, hn::Add(at, hn::Set(di, 1)));
  }
  else
  {
    hn::Vec<DI> a, b;
    GatherPair<T>(di, run, sizeof(T) == 2 ? hn::ShiftLeft<1>(at) : at, a, b);
    first = hn::ConvertTo(df, a);
    second = hn::ConvertTo(df, b);
  }
}

/**
 * The lanes' gradients in index space (`g`, one vector an axis), as orc::LightSampleColour takes
 * them: the voxels' central differences around each lane's cell, read as x pairs beside the cell's
 * corners (`corner`, [2 (y + 2 z) + x]), blended trilinearly at the lane's place.
 */
template <typename T, class DF, class DI>
HWY_INLINE void GradientLanes(DF df, DI di, const SampleRun& run, hn::Vec<DI> index, const hn::Vec<DI>* cell,
  const hn::Vec<DF>* place, const hn::Vec<DF>* corner, hn::Vec<DF> g[3])
{
  const LightingTerms<float>& l = *run.Lighting;
  const std::int32_t stride[3] = { 1, static_cast<std::int32_t>(run.RowStride),
    static_cast<std::int32_t>(run.SliceStride) };
  const auto lerp = [](auto a, auto b, auto f) { return hn::Add(a, hn::Mul(f, hn::Sub(b, a))); };
  const auto half = hn::Set(df, 0.5f), one = hn::Set(df, 1.0f);
  const auto voxel = [&](int x, int y, int z) { return corner[2 * (y + 2 * z) + x]; };
  for (int a = 0; a < 3; ++a)
  {
    const auto hasBefore = hn::Gt(cell[a], hn::Zero(di));
    const auto hasAfter = hn::Lt(cell[a], hn::Set(di, l.Dims[a] - 2));
    const auto nearScale = hn::IfThenElse(hn::RebindMask(df, hasBefore), half, one);
    const auto farScale = hn::IfThenElse(hn::RebindMask(df, hasAfter), half, one);
    // The element offsets of the voxel before the cell and of the one after it, along a, from a
    // corner (where there is none, the corner itself, or the cell's far corner).
    const auto before = hn::Neg(hn::IfThenElseZero(hasBefore, hn::Set(di, stride[a])));
    const auto after = hn::IfThenElse(hasAfter, hn::Set(di, 2 * stride[a]), hn::Set(di, stride[a]));
    hn::Vec<DF> edge[2][2]; // [along b][along c], with b, c the next two axes after a
    const auto end = [&](hn::Vec<DF> v0, hn::Vec<DF> v1, hn::Vec<DF> previous, hn::Vec<DF> next) {
      return lerp(hn::Mul(hn::Sub(v1, previous), nearScale), hn::Mul(hn::Sub(next, v0), farScale), place[a]);
    };
    for (int m = 0; m < 2; ++m)
    {
      for (int n = 0; n < 2; ++n)
      {
        hn::Vec<DF> previous, next, unused;
        if (a == 0) // edges along x at (y, z) = (m, n): pairs beside the cell on its row
        {
          const auto row = hn::Add(index, hn::Set(di, m * stride[1] + n * stride[2]));
          ReadPair<T>(df, di, run, hn::Add(row, before), previous, unused);
          ReadPair<T>(df, di, run, hn::Add(hn::Add(row, after), hn::Set(di, -1)), unused, next);
          edge[m][n] = end(voxel(0, m, n), voxel(1, m, n), previous, next);
        }
        else if (n == 0) // along y or z: one pair gives both x ends, for edges [m][0] and [m][1]
        {
          const int other = a == 1 ? m * stride[2] : m * stride[1]; // the z (for y) or y (for z) offset
          const auto row = hn::Add(index, hn::Set(di, other));
          hn::Vec<DF> previous1, next1;
          ReadPair<T>(df, di, run, hn::Add(row, before), previous, previous1);
          ReadPair<T>(df, di, run, hn::Add(row, after), next, next1);
          if (a == 1) // edges along y: [z][x]
          {
            edge[m][0] = end(voxel(0, 0, m), voxel(0, 1, m), previous, next);
            edge[m][1] = end(voxel(1, 0, m), voxel(1, 1, m), previous1, next1);
          }
          else // edges along z: [x][y], so this row (y = m) gives [0][m] and [1][m]
          {
            edge[0][m] = end(voxel(0, m, 0), voxel(0, m, 1), previous, next);
            edge[1][m] = end(voxel(1, m, 0), voxel(1, m, 1), previous1, next1);
          }
        }
      }
    }
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    g[a] = lerp(lerp(edge[0][0], edge[1][0], place[b]), lerp(edge[0][1], edge[1][1], place[b]), place[c]);
  }
}

/// |n.l| of each lane's gradient `g` (index space), as orc::Facing: 1 where the gradient is 0 or not
/// finite.
template <class DF>
HWY_INLINE hn::Vec<DF> FacingLanes(DF df, const LightingTerms<float>& l, const hn::Vec<DF> g[3])
{
  const auto one = hn::Set(df, 1.0f);
  const float* m = l.GradientToWorld;
  hn::Vec<DF> w[3];
  for (int r = 0; r < 3; ++r)
  {
    w[r] = hn::Add(hn::Add(hn::Mul(hn::Set(df, m[3 * r]), g[0]), hn::Mul(hn::Set(df, m[3 * r + 1]), g[1])),
      hn::Mul(hn::Set(df, m[3 * r + 2]), g[2]));
  }
  const auto squared = hn::Add(hn::Add(hn::Mul(w[0], w[0]), hn::Mul(w[1], w[1])), hn::Mul(w[2], w[2]));
  const auto dot = hn::Add(hn::Add(hn::Mul(w[0], hn::Set(df, l.ToLight[0])), hn::Mul(w[1], hn::Set(df, l.ToLight[1]))),
    hn::Mul(w[2], hn::Set(df, l.ToLight[2])));
  auto facing = hn::Div(hn::Abs(dot), hn::Sqrt(squared));
  facing = hn::IfThenElse(hn::Lt(facing, one), facing, one);
  const auto valid =
    hn::And(hn::Gt(squared, hn::Zero(df)), hn::Lt(squared, hn::Set(df, std::numeric_limits<float>::infinity())));
  return hn::IfThenElse(valid, facing, one);
}

/// The lanes' colours `rgb` lit by `facing` (|n.l|): (Ka + Kd |n.l|) C + Ks |n.l|^P, as
/// orc::LightColour and orc::Highlight.
template <class DF>
HWY_INLINE void LitColourLanes(DF df, const LightingTerms<float>& l, hn::Vec<DF> facing, hn::Vec<DF>* rgb)
{
  const auto one = hn::Set(df, 1.0f);
  const auto lit = hn::Add(hn::Set(df, l.Ambient), hn::Mul(hn::Set(df, l.Diffuse), facing));
  auto highlight = hn::Zero(df);
  if (l.Specular > 0.0f)
  {
    auto power = hn::Zero(df);
    if (l.WholePower >= 0)
    {
      power = one;
      auto square = facing;
      for (unsigned n = static_cast<unsigned>(l.WholePower); n != 0; n >>= 1)
      {
        power = (n & 1u) ? hn::Mul(power, square) : power;
        square = hn::Mul(square, square);
      }
    }
    else
    {
      HWY_ALIGN float lanes[ClassifiedSamples<float>::MaxSamples];
      hn::Store(facing, df, lanes);
      for (std::size_t i = 0; i < hn::Lanes(df); ++i)
      {
        lanes[i] = std::pow(lanes[i], l.SpecularPower);
      }
      power = hn::Load(df, lanes);
    }
    highlight = hn::Mul(hn::Set(df, l.Specular), power);
  }
  for (int c = 0; c < 3; ++c)
  {
    rgb[c] = hn::Add(hn::Mul(lit, rgb[c]), highlight);
  }
}

/**
 * Light the lanes' colours (orc::LightSampleColour across lanes, operation by operation): the
 * gradient (GradientLanes), |n.l| (FacingLanes), then (Ka + Kd |n.l|) C + Ks |n.l|^P
 * (LitColourLanes).
 */
template <typename T, class DF, class DI>
HWY_INLINE void LightLanes(DF df, DI di, const SampleRun& run, hn::Vec<DI> index, const hn::Vec<DI>* cell,
  const hn::Vec<DF>* place, const hn::Vec<DF>* corner, hn::Vec<DF>* rgb)
{
  hn::Vec<DF> g[3];
  GradientLanes<T>(df, di, run, index, cell, place, corner, g);
  LitColourLanes(df, *run.Lighting, FacingLanes(df, *run.Lighting, g), rgb);
}

/// Whether ReadCornersByLane reads the corners of vectors of DF for T voxels: 8- and 16-bit ones, on
/// AVX2 and AVX-512 (ORC_READS_BY_LANE).
template <typename T, class DF>
constexpr bool CornersByLane()
{
#if ORC_READS_BY_LANE
  return CornerReader<T>::Pairs && std::is_same<DF, hn::Full256<float>>::value;
#else
  return false;
#endif
}

/// The eight corners of a vector's lanes from their four x pairs, read lane by lane into rows of
/// words (`words[r][lane]`: row r's pair in the low bits), as floats ([2 (y + 2 z) + x]).
template <typename T, class DF>
HWY_INLINE void CornersFromPairWords(
  DF df, const std::int32_t (*words)[hn::MaxLanes(DF())], hn::Vec<DF>* corner)
{
  const hn::RebindToSigned<DF> di;
  for (int r = 0; r < 4; ++r)
  {
    hn::Vec<decltype(di)> a, b;
    SplitPair<T>(di, hn::Load(di, words[r]), a, b);
    corner[2 * r] = hn::ConvertTo(df, a);
    corner[2 * r + 1] = hn::ConvertTo(df, b);
  }
}

/**
 * The eight corners of each lane's cell (element index `index` of its corner voxel), for 8- and
 * 16-bit T, each lane's four x pairs read one at a time into rows of words and those loaded as
 * vectors: ReadPair's values, without its gathers. Lanes are clamped so that all four of a lane's
 * pairs lie in the array (a used lane's do already: its cell's far corner is a voxel).
 */
template <typename T, class DF>
HWY_INLINE void ReadCornersByLane(DF df, const SampleRun& run, hn::Vec<hn::RebindToSigned<DF>> index,
  const std::int32_t rowOffsets[4], hn::Vec<DF>* corner)
{
  const hn::RebindToSigned<DF> di;
  constexpr int lanes = static_cast<int>(hn::MaxLanes(DF()));
  HWY_ALIGN std::int32_t at[lanes];
  hn::Store(hn::Min(hn::Max(index, hn::Zero(di)), hn::Set(di, run.LastPair - rowOffsets[3])), di, at);
  // Each row's first voxel, so that a lane's read is one load from a row base and the lane's index.
  const T* voxels = static_cast<const T*>(run.Voxels);
  const T* const rows[4] = { voxels + rowOffsets[0], voxels + rowOffsets[1], voxels + rowOffsets[2],
    voxels + rowOffsets[3] };
  HWY_ALIGN std::int32_t words[4][lanes];
  for (int i = 0; i < lanes; ++i)
  {
    const std::ptrdiff_t lane = at[i];
    for (int r = 0; r < 4; ++r)
    {
      // The pair, as the low bits of a word (an 8-bit pair as 16 bits: nothing read past the end).
      using Pair = std::conditional_t<sizeof(T) == 2, std::uint32_t, std::uint16_t>;
      Pair pair;
      std::memcpy(&pair, rows[r] + lane, sizeof(pair));
      words[r][i] = static_cast<std::int32_t>(pair);
    }
  }
  CornersFromPairWords<T>(df, words, corner);
}

/**
 * ReadCornersByLane over bricks (SampleRun::BrickSlots), for any vector: each lane's pairs from its
 * own brick's slot (`brick`: the lanes' brick ids); a lane whose brick the run cannot read is marked
 * in out.Outside (from bit j) and reads the zero slot instead. The lanes past the run's `count`
 * samples, whose cells may lie anywhere (and a brick clipped by the volume's faces is stored only up
 * to its last voxel), read from index 0: a brick's first voxels, or the zero slot's.
 */
template <typename T, class DF>
HWY_INLINE void ReadCornersFromBricks(DF df, const SampleRun& run, hn::Vec<hn::RebindToSigned<DF>> index,
  hn::Vec<hn::RebindToSigned<DF>> brick, const std::int32_t rowOffsets[4], int j, int count,
  hn::Vec<DF>* corner, ClassifiedSamples<float>& out)
{
  const hn::RebindToSigned<DF> di;
  constexpr int lanes = static_cast<int>(hn::MaxLanes(DF()));
  // A lane past the run's end reads from index 0 of the first lane's brick (or the zero slot).
  const int used = std::max(0, std::min(lanes, count - j));
  const auto usedLanes = hn::FirstN(di, static_cast<std::size_t>(used));
  HWY_ALIGN std::int32_t at[lanes], ids[lanes];
  hn::Store(hn::IfThenElseZero(usedLanes,
              hn::Min(hn::Max(index, hn::Zero(di)), hn::Set(di, run.LastPair - rowOffsets[3]))),
    di, at);
  hn::Store(brick, di, ids);
  const T* const zeros = static_cast<const T*>(run.Voxels);
  HWY_ALIGN std::int32_t words[4][lanes];
  using Pair = std::conditional_t<sizeof(T) == 2, std::uint32_t, std::uint16_t>;
  const auto readPairs = [&](int i, const T* v) {
    for (int r = 0; r < 4; ++r)
    {
      Pair pair;
      std::memcpy(&pair, v + rowOffsets[r], sizeof(pair));
      words[r][i] = static_cast<std::int32_t>(pair);
    }
  };
  const std::int32_t first = hn::GetLane(brick);
  if (used == 0 || hn::AllTrue(di, hn::Or(hn::Not(usedLanes), hn::Eq(brick, hn::Set(di, first)))))
  {
    // Every used lane in one brick (most vectors, and at a coarse step the short last vector of a
    // run): one look at the table.
    const T* slot = used > 0 ? reinterpret_cast<const T*>(run.BrickSlots[first]) : zeros;
    out.Outside |= slot ? 0 : static_cast<std::uint32_t>((std::uint64_t(1) << used) - 1) << j;
    slot = slot ? slot : zeros;
    for (int i = 0; i < lanes; ++i)
    {
      readPairs(i, slot + at[i]);
    }
  }
  else if (const int split = static_cast<int>(hn::FindFirstTrue(
             di, hn::AndNot(hn::Eq(brick, hn::Set(di, first)), usedLanes)));
           hn::AllTrue(di, hn::Or(hn::Or(hn::Not(usedLanes), hn::FirstN(di, static_cast<std::size_t>(split))),
             hn::Eq(brick, hn::Set(di, ids[split])))))
  {
    // The ray crosses one face inside the vector: lanes before `split` in the first lane's brick,
    // the rest in the next (two looks at the table).
    const T* before = reinterpret_cast<const T*>(run.BrickSlots[first]);
    const T* after = reinterpret_cast<const T*>(run.BrickSlots[ids[split]]);
    const std::uint32_t lanesBefore = (std::uint32_t(1) << split) - 1;
    const std::uint32_t lanesAfter = ((std::uint32_t(1) << used) - 1) & ~lanesBefore;
    out.Outside |= ((before ? 0 : lanesBefore) | (after ? 0 : lanesAfter)) << j;
    before = before ? before : zeros;
    after = after ? after : zeros;
    for (int i = 0; i < lanes; ++i)
    {
      readPairs(i, (i < split ? before : after) + at[i]);
    }
  }
  else
  {
    std::uint32_t outside = 0;
    for (int i = 0; i < used; ++i)
    {
      const T* slot = reinterpret_cast<const T*>(run.BrickSlots[ids[i]]);
      outside |= static_cast<std::uint32_t>(slot == nullptr) << i;
      readPairs(i, (slot ? slot : zeros) + at[i]);
    }
    for (int i = used; i < lanes; ++i)
    {
      readPairs(i, zeros);
    }
    out.Outside |= outside << j;
  }
  CornersFromPairWords<T>(df, words, corner);
}

/// What one vector of single-precision samples holds between the stages of ClassifyNarrowVectors.
template <class DF>
struct NarrowLanes
{
  hn::Vec<hn::RebindToSigned<DF>> Cell[3], Index, Brick;
  hn::Vec<DF> Place[3], Corner[8], Value, Coordinate;
};

/// Whether ReadEntriesByLane reads the table entries of vectors of DF: whole vectors, on AVX2 and
/// AVX-512 (ORC_READS_BY_LANE).
template <class DF>
constexpr bool EntriesByLane()
{
#if ORC_READS_BY_LANE
  return std::is_same<DF, hn::Full256<float>>::value;
#else
  return false;
#endif
}

#if ORC_READS_BY_LANE
/**
 * The table's entries e and e + 1 around each lane's coordinate, all four channels of both: each
 * lane's eight floats from offset `entry` (r, g, b, a of e, then of e + 1) read as one row, and the
 * eight rows transposed: eight loads and 24 shuffles where one channel at a time takes eight
 * gathers, which are slow on some CPUs (AMD's Zen 3 and Zen 5 among them). The values are the
 * entries themselves, so the image does not change.
 */
HWY_INLINE void ReadEntriesByLane(hn::Full256<float> df, const float* entries,
  hn::Vec<hn::Full256<std::int32_t>> entry, hn::Vec<hn::Full256<float>> below[4],
  hn::Vec<hn::Full256<float>> above[4])
{
  using V = hn::Vec<decltype(df)>;
  const hn::Full256<std::int32_t> di;
  const hn::Full256<double> dd;
  HWY_ALIGN std::int32_t at[8];
  hn::Store(entry, di, at);
  V row[8];
  for (int i = 0; i < 8; ++i)
  {
    row[i] = hn::LoadU(df, entries + at[i]);
  }
  // Rows 2i and 2i + 1 interleaved by floats within each 128-bit half: [2i] holds elements 0, 1 | 4,
  // 5 of both rows, [2i + 1] elements 2, 3 | 6, 7.
  V pair[8];
  for (int i = 0; i < 4; ++i)
  {
    pair[2 * i] = hn::InterleaveLower(df, row[2 * i], row[2 * i + 1]);
    pair[2 * i + 1] = hn::InterleaveUpper(df, row[2 * i], row[2 * i + 1]);
  }
  // Then by pairs of floats: element c | c + 4 of four rows, for rows 0-3 (q) and 4-7 (p).
  const auto quad = [&](V a, V b, bool upper) {
    const auto x = hn::BitCast(dd, a), y = hn::BitCast(dd, b);
    return hn::BitCast(df, upper ? hn::InterleaveUpper(dd, x, y) : hn::InterleaveLower(dd, x, y));
  };
  for (int c = 0; c < 4; ++c)
  {
    const int first = c < 2 ? 0 : 1; // the pair vectors that hold element c
    const V q = quad(pair[first], pair[first + 2], c % 2 == 1);
    const V p = quad(pair[first + 4], pair[first + 6], c % 2 == 1);
    // Then by halves: lanes 0-3 from rows 0-3, lanes 4-7 from rows 4-7.
    below[c] = hn::ConcatLowerLower(df, p, q);
    above[c] = hn::ConcatUpperUpper(df, p, q);
  }
}
#endif

/// The last stage of ClassifyNarrowVectors for one vector, whose samples go to out from index j.
template <typename T, class DF>
HWY_INLINE void ClassifyNarrowEntries(
  DF df, const SampleRun& run, const NarrowLanes<DF>& l, int j, ClassifiedSamples<float>& out)
{
  const hn::RebindToSigned<DF> di;
  const auto zero = hn::Zero(df);
  const auto lerp = [](auto a, auto b, auto f) { return hn::Add(a, hn::Mul(f, hn::Sub(b, a))); };
  const auto x = l.Coordinate;
  const auto store = [&](hn::Vec<DF> w, float* to) { hn::Store(w, df, to + j); };
  float* const channels[4] = { out.Alpha, out.Red, out.Green, out.Blue };
  if (hn::AllTrue(df, hn::Or(hn::Lt(x, hn::Set(df, static_cast<float>(run.OpaqueLow))),
                        hn::Ge(x, hn::Set(df, static_cast<float>(run.OpaqueHigh))))))
  {
    // Every lane reads two entries of opacity 0 (as in the empty parts of a translucent leaf, or
    // where a run goes on past a node): opacity exactly 0, as the entries would give, without them.
    for (float* channel : channels)
    {
      store(hn::Zero(df), channel);
    }
    return;
  }
  const auto e = hn::Min(hn::ConvertTo(di, x), hn::Set(di, run.TopEntry));
  const auto f = hn::Sub(x, hn::ConvertTo(df, e));
  const auto entry = hn::ShiftLeft<2>(e);
  const auto empty = hn::Ne(l.Value, l.Value);
  constexpr bool byLane = EntriesByLane<DF>();
  hn::Vec<DF> entries[2][4]; // [below, above][channel], when read by lane
  if constexpr (byLane)
  {
    ReadEntriesByLane(df, run.Entries, entry, entries[0], entries[1]);
  }
  const auto between = [&](int c) {
    hn::Vec<DF> below, above;
    if constexpr (byLane)
    {
      below = entries[0][c];
      above = entries[1][c];
    }
    else
    {
      below = hn::GatherIndex(df, run.Entries, hn::Add(entry, hn::Set(di, c)));
      above = hn::GatherIndex(df, run.Entries, hn::Add(entry, hn::Set(di, c + 4)));
    }
    return hn::IfThenZeroElse(empty, lerp(below, above, f));
  };
  const auto alpha = between(3);
  store(alpha, out.Alpha);
  RecordLitLanes(df, alpha, j, out);
  float* const colours[3] = { out.Red, out.Green, out.Blue };
  if (hn::AllTrue(df, hn::Eq(alpha, zero)))
  {
    // No lane has any opacity (as in the empty parts of a translucent leaf): the colour of a sample
    // of opacity 0 is never used.
    for (float* colour : colours)
    {
      store(zero, colour);
    }
    return;
  }
  hn::Vec<DF> rgb[3] = { between(0), between(1), between(2) };
  if (run.Lighting)
  {
    LightLanes<T>(df, di, run, l.Index, l.Cell, l.Place, l.Corner, rgb);
  }
  for (int c = 0; c < 3; ++c)
  {
    store(rgb[c], colours[c]);
  }
}
/**
 * N vectors of single-precision samples (orc::SampledInSinglePrecision), first + j onward, one per
 * lane of df, vector by vector: the points (SamplePoints), their cells and places; then corners,
 * trilinear value, table coordinate and entries in float, as SampleInSinglePrecision does. Results
 * are widened to double (exactly) for compositing. Each stage runs for all N vectors before the next,
 * so that the reads of one vector wait while the others' are already under way (they are independent,
 * and the latency of a vector's chain of reads is what it costs).
 */
template <typename T, int N, bool Clamp, bool OverBricks, class DF>
HWY_INLINE void ClassifyNarrowVectors(
  DF df, const SampleRun& run, std::int64_t first, int j, int count, ClassifiedSamples<float>& out)
{
  const hn::RebindToSigned<DF> di;
  const int lanes = static_cast<int>(hn::Lanes(df));
  const auto lerp = [](auto a, auto b, auto f) { return hn::Add(a, hn::Mul(f, hn::Sub(b, a))); };
  NarrowLanes<DF> l[N];

  // The points, cells and places.
  const PointLanes<DF> points(df, run);
  for (int n = 0; n < N; ++n)
  {
    LocateLanes<Clamp>(df, di, run, points, first + j + n * lanes, l[n].Cell, l[n].Place);
    if constexpr (OverBricks)
    {
      l[n].Index = BrickLaneIndex(di, run, l[n].Cell, l[n].Brick);
      hn::Store(l[n].Brick, di, out.Bricks + j + n * lanes);
      continue;
    }
    l[n].Index = CornerIndex(di, run, l[n].Cell);
    if (run.MarksOutside)
    {
      RecordOutsideLanes(di, run, l[n].Cell, j + n * lanes, out);
    }
  }

  // The corners.
  const std::int32_t sy = static_cast<std::int32_t>(run.RowStride);
  const std::int32_t sz = static_cast<std::int32_t>(run.SliceStride);
  const std::int32_t rowOffsets[4] = { 0, sy, sz, sy + sz };
  for (int n = 0; n < N; ++n)
  {
    if constexpr (OverBricks)
    {
      ReadCornersFromBricks<T>(
        df, run, l[n].Index, l[n].Brick, rowOffsets, j + n * lanes, count, l[n].Corner, out);
      continue;
    }
    if constexpr (CornersByLane<T, DF>())
    {
      ReadCornersByLane<T>(df, run, l[n].Index, rowOffsets, l[n].Corner);
      continue;
    }
    for (int r = 0; r < 4; ++r)
    {
      ReadPair<T>(df, di, run, hn::Add(l[n].Index, hn::Set(di, rowOffsets[r])), l[n].Corner[2 * r],
        l[n].Corner[2 * r + 1]);
    }
  }

  // The trilinear value, and its place in the table (a NaN goes to 0 here, and is emptied below).
  for (int n = 0; n < N; ++n)
  {
    const hn::Vec<DF>* corner = l[n].Corner;
    const hn::Vec<DF>* place = l[n].Place;
    const auto c00 = lerp(corner[0], corner[1], place[0]);
    const auto c10 = lerp(corner[2], corner[3], place[0]);
    const auto c01 = lerp(corner[4], corner[5], place[0]);
    const auto c11 = lerp(corner[6], corner[7], place[0]);
    l[n].Value = lerp(lerp(c00, c10, place[1]), lerp(c01, c11, place[1]), place[2]);
    const auto x = hn::Mul(hn::Sub(l[n].Value, hn::Set(df, static_cast<float>(run.Lowest))),
      hn::Set(df, static_cast<float>(run.Scale)));
    l[n].Coordinate = hn::Min(hn::Max(x, hn::Zero(df)), hn::Set(df, static_cast<float>(run.Top)));
  }

  // The entries, opacity and colour.
  for (int n = 0; n < N; ++n)
  {
    ClassifyNarrowEntries<T>(df, run, l[n], j + n * lanes, out);
  }
}

/**
 * Single-precision classification: whole vectors of twice the lanes of double, up to four at a time
 * in lockstep, or, for a run that fits in half a vector (a short one), half a vector, whose gathers
 * cost half as much. A vector's stages form one long dependent chain (point, cell, eight corner reads,
 * value, two entry reads), so the processor overlaps as many vectors as are in flight at once: on
 * AMD's Zen 5, a run of 32 samples classified as four vectors in lockstep took 0.79x the time of two
 * pairs (AVX-512; 0.89x on AVX2, 0.84x on SSE4; orc-classifier-benchmark, reading.md). Each lane's
 * arithmetic is the same however many vectors go together. Clamp as LocateLanes.
 */
template <typename T, bool Clamp, bool OverBricks>
void ClassifyNarrowIn(const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<float>& out)
{
  const NarrowTag df;
  const hn::Half<decltype(df)> half;
  if (count <= static_cast<int>(hn::Lanes(half)))
  {
    ClassifyNarrowVectors<T, 1, Clamp, OverBricks>(half, run, first, 0, count, out);
    return;
  }
  const int lanes = static_cast<int>(hn::Lanes(df));
  int j = 0;
  for (; count - j > 3 * lanes; j += 4 * lanes) // four whole vectors at a time
  {
    ClassifyNarrowVectors<T, 4, Clamp, OverBricks>(df, run, first, j, count, out);
  }
  // The rest in as many whole vectors as it needs (extra lanes are unused).
  const int rest = count - j;
  if (rest > 2 * lanes)
  {
    ClassifyNarrowVectors<T, 3, Clamp, OverBricks>(df, run, first, j, count, out);
  }
  else if (rest > lanes)
  {
    ClassifyNarrowVectors<T, 2, Clamp, OverBricks>(df, run, first, j, count, out);
  }
  else if (rest > 0)
  {
    ClassifyNarrowVectors<T, 1, Clamp, OverBricks>(df, run, first, j, count, out);
  }
}
#endif

/**
 * ClassifyNarrowIn, without the points' clamps where every used lane's point lies inside the volume (on
 * the scalar target, the scalar arithmetic itself).
 */
template <typename T>
void ClassifyNarrow(const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<float>& out)
{
  out.Lit = 0;
  out.Outside = 0;
#if HWY_TARGET == HWY_SCALAR
  // One lane: the scalar arithmetic itself.
  const T* voxels = static_cast<const T*>(run.Voxels);
  for (int j = 0; j < count; ++j)
  {
    int cell[3];
    double place[3];
    LocateInVolume(run.Points, SampleU(first + j), run.Upper, run.LastCell, cell, place);
    // The cell's corner voxel; null where the run does not hold it (outside its box or brick).
    const T* corner = nullptr;
    if (run.BrickSlots)
    {
      std::ptrdiff_t index;
      const T* slot = static_cast<const T*>(BrickLaneVoxels(run, cell, out.Bricks[j], index));
      corner = slot ? slot + index : nullptr;
    }
    else if (!run.MarksOutside || InRunBox(run, cell))
    {
      corner = voxels + (cell[0] - run.CellOrigin[0]) + (cell[1] - run.CellOrigin[1]) * run.RowStride +
        (cell[2] - run.CellOrigin[2]) * run.SliceStride;
    }
    if (!corner)
    {
      out.Outside |= std::uint32_t(1) << j; // its voxels are not in the run's array: read nothing
      out.Red[j] = out.Green[j] = out.Blue[j] = out.Alpha[j] = 0.0f;
      continue;
    }
    float rgba[4] = { 0, 0, 0, 0 };
    if (!SampleInSinglePrecision(corner, run.RowStride, run.SliceStride, place, run.Entries,
          static_cast<float>(run.Lowest), static_cast<float>(run.Scale), static_cast<float>(run.Top),
          run.TopEntry, rgba))
    {
      rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
    }
    if (run.Lighting && rgba[3] > 0.0f)
    {
      const float at[3] = { static_cast<float>(place[0]), static_cast<float>(place[1]),
        static_cast<float>(place[2]) };
      LightSampleColour(corner, run.RowStride, run.SliceStride, *run.Lighting, cell, at, rgba);
    }
    out.Red[j] = rgba[0];
    out.Green[j] = rgba[1];
    out.Blue[j] = rgba[2];
    out.Alpha[j] = rgba[3];
    out.Lit |= rgba[3] > 0.0f ? std::uint32_t(1) << j : 0;
  }
#else
  const bool inside = LanesInside(run, first, first + count - 1);
  if constexpr (ReadsBricksByLane<T>())
  {
    if (run.BrickSlots)
    {
      // Its own instances, so that the flat runs' code is what it was without bricks.
      inside ? ClassifyNarrowIn<T, false, true>(run, first, count, out)
             : ClassifyNarrowIn<T, true, true>(run, first, count, out);
      return;
    }
  }
  inside ? ClassifyNarrowIn<T, false, false>(run, first, count, out)
         : ClassifyNarrowIn<T, true, false>(run, first, count, out);
#endif
}

/// Single precision for the types it holds exactly (and floats), double for the others.
template <typename T>
void ClassifyIn(const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<SampleValue<T>>& out)
{
  if constexpr (SampledInSinglePrecision<T>())
  {
    ClassifyNarrow<T>(run, first, count, out);
  }
  else
  {
    Classify<T>(run, first, count, out);
  }
}

// One entry point per VTK scalar type, for HWY_EXPORT (which takes names, not templates).
#define ORC_CLASSIFIER_ENTRY(Name, Type)                                                           \
  void Name(const SampleRun& run, std::int64_t first, int count,                                 \
    ClassifiedSamples<SampleValue<Type>>& out)                                                     \
  {                                                                                                \
    ClassifyIn<Type>(run, first, count, out);                                                      \
  }
ORC_CLASSIFIER_ENTRY(ClassifyChar, char)
ORC_CLASSIFIER_ENTRY(ClassifySignedChar, signed char)
ORC_CLASSIFIER_ENTRY(ClassifyUnsignedChar, unsigned char)
ORC_CLASSIFIER_ENTRY(ClassifyShort, short)
ORC_CLASSIFIER_ENTRY(ClassifyUnsignedShort, unsigned short)
ORC_CLASSIFIER_ENTRY(ClassifyInt, int)
ORC_CLASSIFIER_ENTRY(ClassifyUnsignedInt, unsigned int)
ORC_CLASSIFIER_ENTRY(ClassifyLong, long)
ORC_CLASSIFIER_ENTRY(ClassifyUnsignedLong, unsigned long)
ORC_CLASSIFIER_ENTRY(ClassifyLongLong, long long)
ORC_CLASSIFIER_ENTRY(ClassifyUnsignedLongLong, unsigned long long)
ORC_CLASSIFIER_ENTRY(ClassifyFloat, float)
ORC_CLASSIFIER_ENTRY(ClassifyDouble, double)
#undef ORC_CLASSIFIER_ENTRY

std::int64_t ThisTarget()
{
  return HWY_TARGET;
}

} // namespace HWY_NAMESPACE
} // namespace orc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace orc
{

HWY_EXPORT(ClassifyChar);
HWY_EXPORT(ClassifySignedChar);
HWY_EXPORT(ClassifyUnsignedChar);
HWY_EXPORT(ClassifyShort);
HWY_EXPORT(ClassifyUnsignedShort);
HWY_EXPORT(ClassifyInt);
HWY_EXPORT(ClassifyUnsignedInt);
HWY_EXPORT(ClassifyLong);
HWY_EXPORT(ClassifyUnsignedLong);
HWY_EXPORT(ClassifyLongLong);
HWY_EXPORT(ClassifyUnsignedLongLong);
HWY_EXPORT(ClassifyFloat);
HWY_EXPORT(ClassifyDouble);
HWY_EXPORT(ThisTarget);

#define ORC_CLASSIFIER_DISPATCH(Name, Type)                                                        \
  template <>                                                                                      \
  void ClassifySamples<Type>(                                                                      \
    const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<SampleValue<Type>>& out) \
  {                                                                                                \
    HWY_DYNAMIC_DISPATCH(Name)(run, first, count, out);                                            \
  }
ORC_CLASSIFIER_DISPATCH(ClassifyChar, char)
ORC_CLASSIFIER_DISPATCH(ClassifySignedChar, signed char)
ORC_CLASSIFIER_DISPATCH(ClassifyUnsignedChar, unsigned char)
ORC_CLASSIFIER_DISPATCH(ClassifyShort, short)
ORC_CLASSIFIER_DISPATCH(ClassifyUnsignedShort, unsigned short)
ORC_CLASSIFIER_DISPATCH(ClassifyInt, int)
ORC_CLASSIFIER_DISPATCH(ClassifyUnsignedInt, unsigned int)
ORC_CLASSIFIER_DISPATCH(ClassifyLong, long)
ORC_CLASSIFIER_DISPATCH(ClassifyUnsignedLong, unsigned long)
ORC_CLASSIFIER_DISPATCH(ClassifyLongLong, long long)
ORC_CLASSIFIER_DISPATCH(ClassifyUnsignedLongLong, unsigned long long)
ORC_CLASSIFIER_DISPATCH(ClassifyFloat, float)
ORC_CLASSIFIER_DISPATCH(ClassifyDouble, double)
#undef ORC_CLASSIFIER_DISPATCH

std::string ClassifierTarget()
{
  return hwy::TargetName(HWY_DYNAMIC_DISPATCH(ThisTarget)());
}

std::vector<std::string> AvailableClassifierTargets()
{
  std::vector<std::string> names;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets())
  {
    names.emplace_back(hwy::TargetName(target));
  }
  return names;
}

bool ForceClassifierTarget(const std::string& name)
{
  hwy::SetSupportedTargetsForTest(0); // every target again, then perhaps only one
  if (name.empty())
  {
    return true;
  }
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets())
  {
    if (name == hwy::TargetName(target))
    {
      hwy::SetSupportedTargetsForTest(target);
      return true;
    }
  }
  return false;
}

} // namespace orc
#endif
