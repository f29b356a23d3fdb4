// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   the samples of a ray run, classified many at once: opacity and colour of each
 *
 * The inner loop of the march, taken apart so that it can run in SIMD lanes along the ray: for a run
 * of consecutive samples k of one ray, find each sample's point, its trilinear value and its entry in
 * the transfer-function table, and return opacity and colour per sample. Compositing them, which is
 * sequential along the ray, stays with the caller (orc::RayMarcher), who stops at the same sample as a
 * one-at-a-time march would: samples classified past the termination are simply not used.
 * It is exported for the march over bricks (OctreeRayCast::Parallel); the library binds its own calls
 * to it directly (-Bsymbolic-functions), not through the PLT.
 *
 * The arithmetic is exactly RayMarcher::Sample's, operation by operation, with no fused multiply-add
 * (the module is built with -ffp-contract=off): every lane rounds as the scalar code does, so the
 * image is the same bit for bit with and without SIMD, on any instruction set, and across the serial
 * and the distributed paths (whose bricked march samples one at a time). Points are in single
 * precision (SamplePoints), values in single precision for 8- and 16-bit voxels and floats, in double
 * for the others.
 *
 * The instruction set is chosen at run time among those this build carries (Highway's dynamic
 * dispatch: SSE4, AVX2, AVX-512 on x86-64); the default build assumes only x86-64. The voxels and
 * the table's entries are gathered, but on AVX2 and AVX-512, whose gathers are slow on some CPUs
 * (AMD's Zen 3 and Zen 5), single-precision samples go 8 to a vector, each lane's two entries are
 * read as one row and the rows transposed, and 8- and 16-bit voxels' pairs are read lane by lane.
 * The same values either way, and on every instruction set.
 *
 * @sa orc::RayMarcher
 */
#ifndef orcSampleClassifier_h
#define orcSampleClassifier_h

#include "OctreeRayCastFiltersModule.h" // for export macro
#include "orcShading.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

/// Inlined wherever it is called: for the few small functions of the walk's and the sample's chain,
/// whose calls the compiler would otherwise keep once they have many callers.
#if defined(__GNUC__) || defined(__clang__)
#define ORC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ORC_ALWAYS_INLINE inline
#endif

namespace orc
{

/**
 * Where a chord's points are, in index space: the point at u (steps from the chord's entry) is
 * Base + u Stride on each axis, in single precision, two roundings and no fused multiply-add. Base
 * is the entry point and Stride the step along the ray, each rounded to float once per chord; sample
 * k sits at u = SampleU(k) = k + 1/2, an interval's front at u = k. In single precision, the
 * classifier's lanes take a whole vector of points per operation (in double, half a vector, and
 * conversions back to float for the interpolation). A point errs against the exact ray by a few
 * roundings of its coordinates, at most about 2^-21 of the volume's extent (1e-4 of a voxel on
 * 512 voxels), far below what the 8-bit image resolves; the march and the lanes compute the same
 * floats, so every path puts a sample in the same cell at the same place.
 */
struct SamplePoints
{
  float Base[3];
  float Stride[3];
};

/// Interval k's front on its chord: u = k, converted to float as the lanes convert it (exact below
/// 2^24 samples, which vtkOctreeRayCaster keeps a ray under).
ORC_ALWAYS_INLINE float FrontU(std::int64_t k)
{
  return static_cast<float>(static_cast<std::int32_t>(k));
}

/// Sample k's u on its chord: the middle of interval k, k + 1/2.
ORC_ALWAYS_INLINE float SampleU(std::int64_t k)
{
  return FrontU(k) + 0.5f;
}

/// A run of samples on one ray through a flat volume, and the table that classifies them.
struct SampleRun
{
  // The ray, in index space: sample k sits at Points.Base + SampleU(k) Points.Stride.
  SamplePoints Points;
  // The volume: voxels x fastest, clamped to [0, Upper] per axis, cells [0, Dims - 2].
  const void* Voxels;               // fewer than 2^31 of them: lanes index them in 32 bits
  std::ptrdiff_t RowStride, SliceStride;
  int CellOrigin[3];                // the cell at Voxels: 0 for the whole volume, a brick's corner
  std::int32_t LastWord;            // byte offset of the last 32-bit word in the voxels
  std::int32_t LastPair;            // element index of the last x pair (voxel count - 2)
  int LastCell[3]; // Dims - 2
  float Upper[3];  // Dims - 1
  // The transfer-function table: (r, g, b, a) entries, coordinate (v - Lowest) Scale in [0, Top].
  const float* Entries;      // for single-precision samples
  const double* WideEntries; // the same widened to double, for double-precision samples
  double Lowest, Scale, Top;
  int TopEntry; // entries - 2: a coordinate's lower entry
  double OpaqueLow = 0, OpaqueHigh = 0; // coordinates outside [low, high) read opacity 0 (GetOpaqueSpan)
  // Lighting, for single-precision samples of a flat volume (orcShading.h); null: colours as tabulated.
  const LightingTerms<float>* Lighting = nullptr;
  // Over bricks: the cells [BoxLo, BoxHi) whose voxels the run's array holds (a brick's). With
  // MarksOutside, the samples whose cell lies outside are marked in ClassifiedSamples::Outside (their
  // values are not the samples'), so that the march learns where the ray leaves the brick from the
  // cells the lanes find anyway, not from points of its own.
  bool MarksOutside = false;
  int BoxLo[3] = { 0, 0, 0 }, BoxHi[3] = { 0, 0, 0 };
  // Samples InsideFirst .. InsideLast lie strictly inside the volume (PointsInside), where the
  // classifier leaves out the clamps of LocateInVolume, which change nothing there.
  std::int64_t InsideFirst = 0, InsideLast = -1;
  // Over bricks, lane by lane (ReadsBricksByLane): each lane finds its brick from its cell, so a run
  // goes on across brick faces. The bricks are cubes of 2^BrickShift cells, BrickCounts along each
  // axis, each stored in a slot with the run's RowStride and SliceStride whose first voxel is the
  // cell max(0, brick corner - BrickApron) (orc::BrickLayout). BrickSlots[id] is brick id's slot, or
  // null where the run cannot read it (absent, or left to the march): those lanes are marked in
  // ClassifiedSamples::Outside and read from Voxels, a zero slot. Each lane's brick id goes to
  // ClassifiedSamples::Bricks.
  const char* const* BrickSlots = nullptr;
  int BrickShift = 0, BrickApron = 0;
  int BrickCounts[3] = { 0, 0, 0 };
};

/**
 * Whether runs of T voxels can be classified over bricks lane by lane (SampleRun::BrickSlots): 8- and
 * 16-bit integers, whose corners the lanes read as pairs, one lane at a time.
 */
template <typename T>
constexpr bool ReadsBricksByLane()
{
  return std::is_integral<T>::value && sizeof(T) <= 2;
}

/**
 * The point at u on a chord (SamplePoints), clamped into the volume [0, upper]: its cell (clamped to
 * lastCell) and its place in the cell (x - cell, exact in float; widened exactly to double). The
 * march and the classifier's scalar lanes both call this, and the SIMD lanes do the same
 * operations, so every path puts a sample in the same cell at the same place.
 */
ORC_ALWAYS_INLINE void LocateInVolume(const SamplePoints& points, float u, const float upper[3],
  const int lastCell[3], int cell[3], double place[3])
{
  for (int a = 0; a < 3; ++a)
  {
    float x = points.Base[a] + u * points.Stride[a];
    x = x > 0.0f ? x : 0.0f;
    x = x < upper[a] ? x : upper[a];
    int i = static_cast<int>(x);
    i = i < lastCell[a] ? i : lastCell[a];
    place[a] = x - static_cast<float>(i);
    cell[a] = i;
  }
}

/**
 * Whether the points of samples first .. last of a chord lie strictly inside the volume on every
 * axis, with cells at most lastCell: there LocateInVolume's clamps change nothing. The two ends
 * decide, as a point's coordinate Base + SampleU(k) Stride is monotone in k (each of its roundings is).
 */
inline bool PointsInside(const SamplePoints& points, const float upper[3], const int lastCell[3],
  std::int64_t first, std::int64_t last)
{
  for (const std::int64_t k : { first, last })
  {
    const float u = SampleU(k);
    for (int a = 0; a < 3; ++a)
    {
      const float x = points.Base[a] + u * points.Stride[a];
      if (!(x > 0.0f && x < upper[a] && x < static_cast<float>(lastCell[a] + 1)))
      {
        return false;
      }
    }
  }
  return true;
}

/**
 * Whether samples of T voxels are interpolated and classified in single precision: voxels that float
 * holds exactly (8- and 16-bit integers) and floats. Twice the lanes per vector of the
 * double-precision path; the points (SamplePoints) are floats on both.
 */
template <typename T>
constexpr bool SampledInSinglePrecision()
{
  return (std::is_integral<T>::value && sizeof(T) <= 2) || std::is_same<T, float>::value;
}

/**
 * The precision a sample of T voxels is interpolated and classified in (SampledInSinglePrecision):
 * float or double. Classified samples are handed over in it, and widened exactly where composited.
 */
template <typename T>
using SampleValue = std::conditional_t<SampledInSinglePrecision<T>(), float, double>;

/// Classified samples: opacity and colour of up to MaxSamples samples, and which have opacity.
template <typename V>
struct ClassifiedSamples
{
  static constexpr int MaxSamples = 32;
  std::uint32_t Lit; // bit j: sample j has opacity above 0 (the only ones that change a composite)
  std::uint32_t Outside; // bit j: sample j's cell is outside the run's box (SampleRun::MarksOutside)
                         // or its brick not readable (SampleRun::BrickSlots)
  alignas(64) V Alpha[MaxSamples];
  alignas(64) V Red[MaxSamples];
  alignas(64) V Green[MaxSamples];
  alignas(64) V Blue[MaxSamples];
  alignas(64) std::int32_t Bricks[MaxSamples]; // with SampleRun::BrickSlots: each sample's brick id
};

/**
 * One sample in single precision, as the classifier's lanes compute it (the scalar march calls this
 * too, so that both round alike): the trilinear value at `place` in the cell whose corner voxel is
 * v, its coordinate in the table (v - lowest) scale clamped to [0, top], and opacity and colour
 * between the two entries around it. False for a NaN value (an empty sample).
 */
template <typename T>
inline bool SampleInSinglePrecision(const T* v, std::ptrdiff_t sy, std::ptrdiff_t sz,
  const double place[3], const float* entries, float lowest, float scale, float top, int topEntry,
  float rgba[4])
{
  const auto lerp = [](float a, float b, float f) { return a + f * (b - a); };
  const float px = static_cast<float>(place[0]), py = static_cast<float>(place[1]),
              pz = static_cast<float>(place[2]);
  const float c00 = lerp(static_cast<float>(v[0]), static_cast<float>(v[1]), px);
  const float c10 = lerp(static_cast<float>(v[sy]), static_cast<float>(v[sy + 1]), px);
  const float c01 = lerp(static_cast<float>(v[sz]), static_cast<float>(v[sz + 1]), px);
  const float c11 = lerp(static_cast<float>(v[sz + sy]), static_cast<float>(v[sz + sy + 1]), px);
  const float value = lerp(lerp(c00, c10, py), lerp(c01, c11, py), pz);
  if (value != value)
  {
    return false;
  }
  float x = (value - lowest) * scale;
  x = x > 0.0f ? x : 0.0f;
  x = x < top ? x : top;
  int e = static_cast<int>(x);
  e = e < topEntry ? e : topEntry;
  const float f = x - static_cast<float>(e);
  const float* lo = entries + 4 * static_cast<std::ptrdiff_t>(e);
  for (int c = 0; c < 4; ++c)
  {
    rgba[c] = lerp(lo[c], lo[c + 4], f);
  }
  return true;
}

/**
 * Classify samples first .. first + count - 1 (count <= MaxSamples) of the run, none of them the
 * ray's last (shorter) one; the volume must have fewer than 2^31 voxels. A NaN value (floating-point
 * voxels only) classifies as empty: opacity and colour 0. With run.MarksOutside, the samples whose
 * cells lie outside the run's box are marked (their opacity and colour are not the samples'; nothing
 * outside the array is read for them). T is the voxels' type, one of VTK's scalar types.
 */
template <typename T>
OCTREERAYCASTFILTERS_EXPORT void ClassifySamples(
  const SampleRun& run, std::int64_t first, int count, ClassifiedSamples<SampleValue<T>>& out);

/// The instruction set the classifier runs on now (Highway's name for it: "AVX2", "AVX3", ...).
OCTREERAYCASTFILTERS_EXPORT std::string ClassifierTarget();

/// The instruction sets this build carries and this CPU runs (for tests that force each in turn);
/// while one is forced, only that one.
OCTREERAYCASTFILTERS_EXPORT std::vector<std::string> AvailableClassifierTargets();

/// Use only the named instruction set from now on ("" for the best again); false if unavailable.
OCTREERAYCASTFILTERS_EXPORT bool ForceClassifierTarget(const std::string& name);

} // namespace orc

#endif
