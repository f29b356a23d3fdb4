// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::RayMarcher
 * @brief   octree-classified ray casting of one ray: skip, sample, composite, stop early
 *
 * The paper's section 1.3. A ray is clipped to the volume, then walked along its samples: at the next
 * sample not yet taken, the walk looks up the largest box of cells around the sample's cell that is
 * in one state: for a transparent leaf, the cube of transparent leaves ahead of the ray that the
 * leaf's transparent leap gives for the ray's octant (MinMaxOctree::GetTransparentLeaps); for an
 * opaque leaf, its largest ancestor in the same state (one load of the leaf's "reach"); inside a
 * translucent leaf, the cell's 4x4x4 occupancy block. A transparent box is
 * skipped whole; otherwise the walk goes on to where the ray leaves the node, and consecutive
 * non-transparent stretches are the segments that are marched, in runs. Because "over" is
 * associative, compositing the runs one after the other gives the same colour as compositing the
 * whole ray. (The paper walks the tree depth first, visiting every child; a walk along the samples
 * reads the same node states but touches only the nodes that the ray's samples fall in.)
 *
 * Sampling is fixed along the ray, whatever the octree does: with tEnter, tExit the ray's chord
 * through the volume and Δs the step, sample k sits at the middle of [tEnter + kΔs, tEnter + (k+1)Δs],
 * the last interval being cut at tExit. Each sample stands for its interval, so its opacity is
 * corrected to the interval's length: α' = 1 − (1 − α)^(ℓ / u). A sample is skipped only if its own
 * cell, found exactly as the march finds it, lies in a transparent node, and a node is a box while a
 * sample's cell index is monotone in k along each axis: so checking the first and last sample of a
 * skipped stretch checks them all. Skipped samples have opacity exactly 0 and would leave colour and
 * transmittance exactly as they were; so the image with the octree is bit for bit the image without
 * it, and early ray termination stops at the same sample in both.
 *
 * Runs are classified many samples at once by the SIMD classifier (orcSampleClassifier.h), whose
 * lanes round exactly as Sample() does, and composited here in order: a flat volume's runs whole, the
 * shared buffer's runs piece by piece, one piece per brick. Sample() takes the ray's last, shorter
 * sample, and every sample of a volume too large for the classifier's 32-bit lanes. Compositing
 * is front to back in double precision: C += T α c, T *= 1 − α; the result is premultiplied colour C
 * and opacity 1 − T. The ray stops once 1 − T reaches the termination opacity, or when T is exactly 0.
 *
 * With shading on (MarchSettings::Shading, orcShading.h), samples with opacity are lit before they
 * are composited: in the classifier's lanes for single-precision samples, here for the others.
 * With gradient opacity (MarchSettings::GradientOpacity), the opacity of each sample that has any is
 * multiplied by the table's factor at its gradient magnitude in world units, before it is
 * composited, as VTK's mappers apply it: the gradient is the shading's (double precision, from the
 * same cell and place on every path), taken to the world by the same inverse transpose. The octree's
 * nodes are then classified by both scalar and gradient ranges (MinMaxOctree::Classify), and a node
 * the gradient makes transparent is skipped as any other. The intensity projections (BlendMode) walk the same samples for their maximum, minimum or average, with
 * the octree skipping nodes whose range cannot change the result (the section after compositing).
 * With preintegration (MarchSettings::Preintegrated), each interval is integrated whole from the
 * values at its two ends (TransferFunctionTable::Preintegrate) instead of sampled at its middle: the
 * walk's points are then the intervals' fronts (and the chord's end), and a stretch of intervals is
 * skipped only if both ends of each lie in one transparent box, where its integral is exactly 0.
 * A ray may begin late and end early, at Ray::Start and Ray::End (the camera's clipping planes, an
 * opaque surface drawn there from a z-buffer).
 *
 * The walk is a state (RayWalk) advanced by Step(), so that MarchPixels can keep a few independent
 * rays in flight and interleave their steps. MarchPixels starts each walk where the ray may first
 * see anything (orc::PixelEntryBounds), and casts no ray where it cannot.
 *
 * Over bricks, a ray that reaches a brick its rank does not hold parks there (Parked(), with the
 * brick it awaits): its walk is put back to where the step that met the brick began, with what it
 * composited kept, and a later Step() (once the brick is there) takes that step again from the first
 * sample not yet composited. The samples are fixed along the ray, so a parked ray's image is the one
 * it would have had unparked, bit for bit, and so are its counts.
 *
 * Samples are trilinear in the volume's index space (voxel i at coordinate i). A sample whose stencil
 * touches a NaN voxel is empty.
 *
 * @warning The volume must have at least two voxels along each axis and the table at least two entries.
 *
 * @sa orc::MinMaxOctree orc::TransferFunctionTable orc::ClassifySamples
 */
#ifndef orcRayMarcher_h
#define orcRayMarcher_h

#include "orcMinMaxOctree.h"
#include "orcNodeSteps.h"
#include "orcRayCamera.h"
#include "orcSampleClassifier.h"
#include "orcSceneGeometry.h"
#include "orcShading.h"
#include "orcPixelEntryBounds.h"
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

namespace orc
{

/// How a ray's samples make its pixel: vtkVolumeMapper's blend modes of the same names.
enum class BlendMode
{
  Composite = 0, // "over", front to back, with the transfer function's opacity (the paper's)
  Maximum = 1,   // the transfer function at the largest sample value along the ray
  Minimum = 2,   // at the smallest
  Average = 3    // at the chord's average value (samples weighted by their intervals' lengths)
};

struct MarchSettings
{
  double Step = 1.0;               // world distance between samples
  double TerminationOpacity = 2.0; // stop once opacity reaches this; above 1: only at T == 0
  ShadingModel Shading;            // off by default; bricks need an apron of 1 (orc::BrickLayout)
  BlendMode Blend = BlendMode::Composite;
  // Opacity's factor of |grad s| (world units); null: none. Its gradients are Shading's (whose frame
  // is set even with Shade off), and bricks need the same apron.
  const GradientOpacityTable* GradientOpacity = nullptr;
  // Composite only: each interval between two points of the ray is integrated whole
  // (TransferFunctionTable::Preintegrate) instead of sampled at its middle.
  bool Preintegrated = false;
  // Composite, point samples and the octree only: each leaf's own step for a maximum error
  // (orc::NodeSteps; marched by orc::NodeStepMarcher); null: Step everywhere.
  const NodeSteps* ErrorBound = nullptr;
};

/**
 * The largest transmittance T >= 0 at which a ray is finished under a termination opacity: a ray is
 * finished once 1 - T (rounded) reaches `terminationOpacity`, or once T is 0. As 1 - T rounds to a
 * value that never grows with T, that is the same as T <= this bound, one comparison per sample
 * instead of a subtraction and two: "!(T > bound)" finishes exactly the rays that
 * "1 - T >= terminationOpacity || !(T > 0)" finishes. Found once per render, by bisection over the
 * doubles' bit patterns (ordered as the non-negative doubles are).
 */
inline double FinishingTransmittance(double terminationOpacity)
{
  const auto finished = [terminationOpacity](double t) { return 1.0 - t >= terminationOpacity; };
  if (!finished(0.0))
  {
    return 0.0; // only T == 0 finishes a ray
  }
  const auto bits = [](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  const auto value = [](std::uint64_t b) {
    double v;
    std::memcpy(&v, &b, sizeof v);
    return v;
  };
  std::uint64_t lo = bits(0.0), hi = bits(std::numeric_limits<double>::infinity()); // finished(lo)
  while (hi - lo > 1)
  {
    const std::uint64_t middle = lo + (hi - lo) / 2;
    (finished(value(middle)) ? lo : hi) = middle;
  }
  return finished(value(hi)) ? value(hi) : value(lo);
}

/// What marching did; summed over rays by the caller.
struct MarchCounters
{
  std::int64_t Rays = 0;                    // rays that met the volume
  std::int64_t Samples = 0;                 // trilinear samples taken
  std::int64_t SamplesClassified = 0;       // samples the SIMD classifier computed, taken or not
  std::int64_t Segments = 0;                // ray segments marched (opaque nodes and leaves)
  std::int64_t TransparentNodesSkipped = 0; // transparent nodes the rays stepped over
  std::int64_t EarlyTerminations = 0;       // rays stopped before leaving the volume

  MarchCounters& operator+=(const MarchCounters& o)
  {
    this->Rays += o.Rays;
    this->Samples += o.Samples;
    this->SamplesClassified += o.SamplesClassified;
    this->Segments += o.Segments;
    this->TransparentNodesSkipped += o.TransparentNodesSkipped;
    this->EarlyTerminations += o.EarlyTerminations;
    return *this;
  }
};

/**
 * Where the voxels come from: one flat array (a volume held whole). A source finds the trilinear
 * stencil of cell (i, j, k): a pointer to its corner voxel and the strides to the next row and slice,
 * or false when the cell is known to be empty (the sample is then skipped).
 */
template <typename T>
class FlatVolume
{
public:
  static constexpr bool IsFlat = true;        // one array: runs are classified in SIMD lanes

  FlatVolume(const T* voxels, const int dims[3])
    : Voxels(voxels)
    , RowStride(dims[0])
    , SliceStride(static_cast<std::ptrdiff_t>(dims[0]) * dims[1])
    , Slices(dims[2])
  {
  }
  bool Stencil(const int cell[3], const T*& corner, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    corner = this->Voxels + cell[0] + cell[1] * this->RowStride + cell[2] * this->SliceStride;
    row = this->RowStride;
    slice = this->SliceStride;
    return true;
  }
  const T* GetVoxels() const { return this->Voxels; }
  std::int64_t GetNumberOfVoxels() const { return this->SliceStride * this->Slices; }
  std::ptrdiff_t GetRowStride() const { return this->RowStride; }
  std::ptrdiff_t GetSliceStride() const { return this->SliceStride; }

private:
  const T* Voxels;
  std::ptrdiff_t RowStride, SliceStride, Slices;
};

/// Whether a source is one flat array (FlatVolume), whose runs the SIMD classifier can take.
template <typename Source, typename = void>
struct IsFlatSource : std::false_type
{
};
template <typename Source>
struct IsFlatSource<Source, std::void_t<decltype(Source::IsFlat)>>
  : std::integral_constant<bool, Source::IsFlat>
{
};

/// Whether a source is bricks (orc::BrickedVolume), whose runs inside one brick the classifier takes.
template <typename Source, typename = void>
struct IsBrickedSource : std::false_type
{
};
template <typename Source>
struct IsBrickedSource<Source, std::void_t<decltype(Source::IsBricked)>>
  : std::integral_constant<bool, Source::IsBricked>
{
};

/**
 * What a bricked source gives for a brick (its ReadBrick): its voxels; nothing because every sample
 * in it reads opacity 0 (a transparent brick, skipped unread); or nothing yet, because it is held on
 * another rank and not here (the ray then parks there: RayMarcher::Parked).
 */
enum class BrickRead
{
  Voxels,
  Empty,
  Absent
};

/**
 * Narrow [t0, t1] to the ray's chord through the volume's box [0, upper] (index space), and give the
 * inverse of its direction (infinite along an axis it does not move on); false if it misses.
 */
inline bool ClipRayToVolume(
  const Ray& ray, const double upper[3], double& t0, double& t1, double inverse[3])
{
  for (int k = 0; k < 3; ++k)
  {
    const double o = ray.Origin[k], d = ray.Direction[k];
    inverse[k] = 1.0 / d;
    if (d == 0.0)
    {
      if (o < 0.0 || o > upper[k])
      {
        return false;
      }
      continue;
    }
    double ta = (0.0 - o) * inverse[k];
    double tb = (upper[k] - o) * inverse[k];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
  }
  return t1 > t0;
}

/// The octant of a direction, as MinMaxOctree::GetTransparentLeaps numbers them.
inline int OctantOf(const double direction[3])
{
  return (direction[0] < 0.0 ? 1 : 0) | (direction[1] < 0.0 ? 2 : 0) | (direction[2] < 0.0 ? 4 : 0);
}

template <typename T, typename Source = FlatVolume<T>>
class RayMarcher
{
public:
  /// `octree` may be null: then every ray is one segment from entry to exit.
  RayMarcher(const Source& source, const int dims[3], const TransferFunctionTable& table,
    const MinMaxOctree* octree, const MarchSettings& settings)
    : Voxels(source)
    , Entries(table.GetEntries())
    , WideEntries(table.GetWideEntries())
    , TopEntry(table.GetSize() - 2)
    , Lowest(table.GetLowestScalar())
    , Scale(table.GetScale())
    , Top(table.GetSize() - 1)
    , Table(table)
    , Octree(octree)
    , Settings(settings)
    , FinishedAtOrBelow(FinishingTransmittance(settings.TerminationOpacity))
  {
    table.GetOpaqueSpan(this->OpaqueLow, this->OpaqueHigh);
    for (int k = 0; k < 3; ++k)
    {
      this->Dims[k] = dims[k];
      this->Upper[k] = dims[k] - 1.0;
      this->UpperPoint[k] = static_cast<float>(dims[k] - 1);
      this->LastCell[k] = dims[k] - 2;
    }
    if (octree)
    {
      // What the walk reads, flat: no pointer chasing through the levels per step.
      const MinMaxOctree::Level& leaves = octree->GetLevel(0);
      for (int k = 0; k < 3; ++k)
      {
        this->LeafOfCell[k] = octree->GetLeafOfCell(k);
        this->LeafDims[k] = leaves.Dims[k];
      }
      this->LeafState = leaves.State.data();
      octree->GetVisibleBox(this->VisibleBox.Lo, this->VisibleBox.Hi);
      this->LeafReach = octree->GetLeafReach();
      this->LeafSize = octree->GetLeafSize();
      const MinMaxOctree::Level& root = octree->GetLevel(octree->GetNumberOfLevels() - 1);
      this->VolumeMin = root.Min[0];
      this->VolumeMax = root.Max[0];
      if (octree->HasOccupancy())
      {
        const MinMaxOctree::NodeGrid& blocks = octree->GetOccupancy();
        this->BlockState = blocks.State.data();
        std::copy(blocks.Dims, blocks.Dims + 3, this->BlockDims);
      }
    }
    if constexpr (IsFlatSource<Source>::value)
    {
      // The classifier's lanes index voxel bytes in 32 bits.
      this->UsesClassifier =
        source.GetNumberOfVoxels() < (std::int64_t(1) << 31) / std::int64_t(sizeof(T));
    }
    else if constexpr (IsBrickedSource<Source>::value)
    {
      this->UsesClassifier = true; // bricks are small (BrickSize cubed)
      // Lanes read each sample's brick themselves (not for lit samples, whose gradients the lanes
      // read from one array).
      this->LanesCrossBricks = ReadsBricksByLane<T>() && !settings.Shading.On && source.LanesCanCrossBricks();
    }
    if (settings.Preintegrated && settings.Blend == BlendMode::Composite)
    {
      this->Preintegrated = true;
      this->UsesClassifier = false; // intervals are integrated one at a time
    }
    if (settings.Shading.On)
    {
      this->Shaded = true;
      this->SingleLighting = settings.Shading.Terms<float>(dims);
      this->DoubleLighting = settings.Shading.Terms<double>(dims);
    }
    if (settings.GradientOpacity && settings.Blend == BlendMode::Composite)
    {
      this->GradientOpacity = settings.GradientOpacity;
      this->GradientTerms = settings.Shading.Terms<double>(dims);
    }
  }

  /// One ray in flight: its chord, what it has composited, and where its walk is.
  struct RayWalk;

  /// Cast one ray; writes premultiplied (r, g, b) and opacity.
  void March(const Ray& ray, float rgba[4], MarchCounters& counters) const
  {
    RayWalk walk;
    for (bool going = this->Begin(ray, walk, counters); going;)
    {
      going = this->Step(walk, counters);
    }
    this->Finish(walk, rgba, counters);
  }

  /**
   * Start a ray; false if it is finished already (it misses the volume, or all it meets is empty).
   * With the octree, `seenFrom` may bound where the ray can first meet a node that is not
   * transparent (orc::PixelEntryBounds): the walk then starts a sample before it.
   */
  bool Begin(const Ray& ray, RayWalk& w, MarchCounters& counters, double seenFrom = -HUGE_VAL) const
  {
    Clear(w);
    return this->BeginWalk(ray, w, counters, seenFrom, true);
  }

  /// Nothing composited yet, and no walk under way.
  static void Clear(RayWalk& w)
  {
    w.C.Count = 0;
    w.Comp = Composite();
    w.Finished = false;
    w.NeighbourStoppedAt = w.StoppedAt;
    w.StoppedAt = HUGE_VAL;
    w.Sum = w.Weight = 0.0;
  }

  /**
   * Start the walk over one segment of a ray, [segment.Start, segment.End], at this marcher's step,
   * carrying on with what `w` has composited so far (Clear() first, for a new ray): so that a ray can
   * be marched in segments of different steps (orc::NodeStepMarcher). Composite blend only; false if
   * the segment leaves nothing to take. The segment's last interval is cut at its end.
   */
  bool BeginSegment(const Ray& segment, RayWalk& w, MarchCounters& counters) const
  {
    w.Comp.Next = 0;
    return this->BeginWalk(segment, w, counters, -HUGE_VAL, false);
  }

  /**
   * BeginSegment for a later segment of the same ray, [from, to] inside the volume: the chord's
   * terms of the ray's direction are kept from the segment before, only the samples laid out anew.
   */
  bool NextSegment(double from, double to, RayWalk& w) const
  {
    w.Comp.Next = 0;
    RestartWalk(w);
    if (!(to > from))
    {
      return false;
    }
    this->LayOutSamples(w.C, from, to);
    w.Last = w.C.Count - 1;
    StartStretches(w);
    return true;
  }

private:
  /// The walk's state at the start of a chord: nothing looked at, marched or finished yet.
  static void RestartWalk(RayWalk& w)
  {
    w.K = 0;
    w.RunStart = -1;
    w.RunLength = ShortestRun;
    w.Stretch = ShortestStretch;
    w.Finished = false;
    // No brick found yet: the first sample marched finds its brick (FindBrickSpan sets the rest).
    // Not a BrickSpan() copied in, whose reloads stalled store-to-load forwarding on every ray.
    w.Brick.Last = -1;
    w.Brick.Absent = false;
  }

  bool BeginWalk(const Ray& ray, RayWalk& w, MarchCounters& counters, double seenFrom, bool newRay) const
  {
    w.C.Count = 0;
    RestartWalk(w);
    if (!this->SetUpChord(ray, w.C))
    {
      return false;
    }
    counters.Rays += newRay ? 1 : 0;
    w.Last = w.C.Count - 1;
    if (this->Settings.Blend != BlendMode::Composite)
    {
      w.Extreme = this->Settings.Blend == BlendMode::Maximum ? -std::numeric_limits<double>::infinity()
                                                             : std::numeric_limits<double>::infinity();
      return true; // every sample may matter, whatever the transfer function
    }
    if (!this->Octree)
    {
      ++counters.Segments;
      w.RunStart = 0; // one segment, marched whole by the first step
      w.K = w.C.Count;
      return true;
    }
    StartStretches(w);
    // Segments lie in visible leaves. Where the pixel's entry bound lies on the chord, it starts
    // the walk, and the box only ends it.
    const bool bounded = seenFrom > w.C.Enter;
    if (newRay && !this->ClipToVisibleBox(w.C, w.K, w.Last, !bounded))
    {
      return false;
    }
    if (bounded)
    {
      // LastSampleBefore errs by one sample at most: samples before the one before it lie a whole
      // step before the bound, outside every node that is not transparent, in transparent cells.
      w.K = std::max(w.K, LastSampleBefore(w.C, seenFrom) - 1);
    }
    return w.K <= w.Last;
  }

public:
  /**
   * One step of the paper's classified ray casting, as a walk along the samples: at the next sample
   * not yet taken, find the largest transparent node that holds it and skip every sample inside; or
   * go on to where the ray leaves the non-transparent node or block. Consecutive non-transparent
   * stretches make one segment, marched in runs. Skipping is exact: a sample is skipped only if its
   * own cell (found as the march finds it) lies in a transparent node, and since a sample's cell
   * index is monotone in k along each axis, samples between two such samples of one node (a box)
   * lie in it too. Samples marched are taken whole, so a walk that looks again too early or too late
   * changes the work, never the image. Returns false once the ray is finished.
   */
  bool Step(RayWalk& w, MarchCounters& counters) const
  {
    if constexpr (IsBrickedSource<Source>::value)
    {
      // A step that meets an absent brick is taken again once it is there: from the same place of
      // the walk and the same counts, with what it composited before the brick kept.
      const WalkPlace before = PlaceOf(w, counters);
      if (this->StepWalk(w, counters))
      {
        return true;
      }
      if (w.Brick.Absent)
      {
        ReturnTo(before, w, counters);
      }
      return false;
    }
    return this->StepWalk(w, counters);
  }

  /// Whether the ray waits at a brick its rank does not hold (over bricks only): AwaitedBrick().
  static bool Parked(const RayWalk& w) { return w.Brick.Absent; }
  static int AwaitedBrick(const RayWalk& w) { return w.Brick.Brick; }
  /// The awaited brick is here (or on its way, for a parked ray's next Step to find out).
  static void Unpark(RayWalk& w) { w.Brick.Absent = false; }

private:
  /// Where a walk is, and the counts of its steps: what a parked step returns to.
  struct WalkPlace
  {
    std::int64_t K, RunStart, RunLength, Stretch, Segments, TransparentNodesSkipped;
  };
  static WalkPlace PlaceOf(const RayWalk& w, const MarchCounters& counters)
  {
    return WalkPlace{ w.K, w.RunStart, w.RunLength, w.Stretch, counters.Segments,
      counters.TransparentNodesSkipped };
  }
  static void ReturnTo(const WalkPlace& place, RayWalk& w, MarchCounters& counters)
  {
    w.K = place.K;
    w.RunStart = place.RunStart;
    w.RunLength = place.RunLength;
    w.Stretch = place.Stretch;
    w.Finished = false;
    counters.Segments = place.Segments;
    counters.TransparentNodesSkipped = place.TransparentNodesSkipped;
  }

  /// Step() itself (a parked step is put back by Step).
  bool StepWalk(RayWalk& w, MarchCounters& counters) const
  {
    // Runs grow from ShortestRun to 64 samples: most opaque rays end within the first, and the walk
    // need not run far ahead of a ray that is about to terminate.
    constexpr std::int64_t LongestRun = 64;
    if (this->Settings.Blend != BlendMode::Composite)
    {
      return this->StepProjection(w, counters);
    }
    const Chord& c = w.C;
    if (w.K > w.Last)
    {
      w.Finished = w.RunStart >= 0 && w.RunStart < w.K &&
        this->MarchRun(w, w.RunStart, w.K - 1, counters);
      return false;
    }
    int cell[3];
    double p[3];
    this->Locate(c, PointU(c, w.K), cell, p);
    NodeBox box;
    const std::int64_t after =
      this->FindNode(c, cell, box) == NodeState::Transparent ? this->FirstAfter(c, box, w.K) : w.K;
    if (after > w.K)
    {
      if (w.RunStart >= 0 && this->MarchRun(w, w.RunStart, w.K - 1, counters))
      {
        w.Finished = true;
        return false;
      }
      w.RunStart = -1;
      ++counters.TransparentNodesSkipped;
      w.K = after;
      w.Stretch = w.FirstStretch;
      return true;
    }
    if (w.RunStart < 0)
    {
      ++counters.Segments;
      w.RunStart = w.K;
    }
    // To one sample past the exit (it is most likely still to be marched), or the stretch on.
    w.K = std::min(w.Last,
            std::max(w.K + w.Stretch - 1, LastSampleBefore(c, ExitT(c, box)) + 1)) + 1;
    w.Stretch = std::min(2 * w.Stretch, LongestStretch);
    if (w.K - w.RunStart >= w.RunLength)
    {
      if (this->MarchRun(w, w.RunStart, w.K - 1, counters))
      {
        w.Finished = true;
        return false;
      }
      w.RunStart = w.K;
      w.RunLength = std::min(LongestRun, 2 * w.RunLength);
    }
    return true;
  }

public:
  /// The finished ray's premultiplied (r, g, b) and opacity.
  void Finish(const RayWalk& w, float rgba[4], MarchCounters& counters) const
  {
    if (this->Settings.Blend != BlendMode::Composite)
    {
      this->FinishProjection(w, rgba, counters);
      return;
    }
    if (w.Finished && w.Comp.Next < w.C.Count)
    {
      ++counters.EarlyTerminations;
    }
    rgba[0] = static_cast<float>(w.Comp.Color[0]);
    rgba[1] = static_cast<float>(w.Comp.Color[1]);
    rgba[2] = static_cast<float>(w.Comp.Color[2]);
    rgba[3] = static_cast<float>(1.0 - w.Comp.Transmittance);
  }

private:
  using Batch = ClassifiedSamples<SampleValue<T>>; // what the classifier hands over

  /// The ray's chord through the volume and where its samples sit on it.
  struct Chord
  {
    double Origin[3], Direction[3], Inverse[3];
    double Enter = 0, Step = 1, InverseStep = 1;
    // Where the points are (orc::SamplePoints): u steps from Enter is Base + u Stride. The walk's
    // guesses (LastSampleBefore, ExitT) work in t = Enter + u Step, in double; what a sample's point
    // is, only the points say.
    SamplePoints Points;
    std::int64_t Count = 0; // samples on the chord
    std::int64_t InsideFirst = 0, InsideLast = -1; // samples strictly inside the volume (PointsInside)
    float LastU = 0;         // the last, possibly shorter, interval's sample
    float ExitU = 0;         // the chord's end (preintegration's last point)
    double LastFraction = 1; // that interval's length over the step
    // Where the walk's point k sits in interval k, in steps: 1/2 (sample k at its middle), or 0
    // with preintegration (the interval's front; point Count is the chord's end).
    double Offset = 0.5;
    const std::uint8_t* Leaps = nullptr; // the octree's transparent leaps for this ray's octant
  };

  /// What has been composited so far.
  struct Composite
  {
    double Color[3] = { 0, 0, 0 };
    double Transmittance = 1.0;
    std::int64_t Next = 0; // first sample not yet taken (after termination: the one after the last)
  };

  /// A node (or occupancy block) of the walk: its box of cells [Lo, Hi) per axis.
  struct NodeBox
  {
    int Lo[3], Hi[3];
    bool Holds(const int cell[3]) const
    {
      return cell[0] >= this->Lo[0] && cell[0] < this->Hi[0] && cell[1] >= this->Lo[1] &&
        cell[1] < this->Hi[1] && cell[2] >= this->Lo[2] && cell[2] < this->Hi[2];
    }
  };

  /**
   * Over bricks: the brick the ray's samples are in, and the last of its samples that may lie in it
   * (found once per brick, not once per run: a sample's cell is monotone along the ray, so the
   * samples in one brick are consecutive; exact once the classifier has found the first sample past
   * it, or where the brick is skipped). The brick's voxels are looked up again for each run, as a
   * faulting march may have evicted them in between.
   */
  struct BrickSpan
  {
    std::int64_t Last = -1; // samples up to Last may lie in Brick (-1: not found yet) ...
    bool Exact = false;     // ... or do, all of them, and sample Last + 1 does not
    int Brick = -1;
    int Corner[3] = { 0, 0, 0 }; // the cell at the brick's corner voxel
    NodeBox Box;                 // the brick's cells
    bool Absent = false;         // the ray is parked at Brick, which this rank does not hold yet
  };

public:
  /**
   * A look at the octree costs a few samples' time (about 28 ns against 8-11 ns a sample, measured
   * on the CT chest on a Zen 3 core): a coarse step does not pay for one look per small block. So a
   * look at a node that is not transparent goes on at least a stretch of samples, past the node's
   * exit if need be (those samples are marched; any in transparent cells have opacity 0). The
   * stretch doubles from ShortestStretch to LongestStretch while the walk stays in space that is not
   * transparent, and starts again at a transparent node: a thin shell (bone at a coarse step) costs
   * few samples past it, thick translucent tissue few looks. Where a step is shorter than a cell, it
   * starts at StretchCells of the ray's length instead (FirstStretchOf), as a look costs the same
   * and a sample less: 1.02-1.05x faster at 1/2 and 1/4 voxel on the CT head and chest
   * (reading.md); a shorter stretch at coarse steps was 0.85-0.94x.
   */
  static constexpr std::int64_t ShortestStretch = 16, LongestStretch = 64;
  static constexpr float StretchCells = 16.0f;
  /**
   * The samples of a segment's first run (then 64). 32 fills the classifier's four vectors in
   * lockstep, where 16 filled two: on the Zen 5 machine 0.94x the time of 16 on the CT head with
   * bone at 2 and at 1/2 voxel, 0.99x on the chest at 1 voxel (least frames of alternated rounds;
   * reading.md); the image is the same, since where a run ends changes no sample.
   */
  static constexpr std::int64_t ShortestRun = 32;
  struct RayWalk
  {
    Chord C;
    Composite Comp;
    BrickSpan Brick; // over bricks only
    std::int64_t K = 0, Last = -1; // the next sample to look at, and the last that may be seen
    std::int64_t RunStart = -1;    // the segment's samples not yet marched: RunStart .. K - 1
    std::int64_t RunLength = ShortestRun;
    std::int64_t Stretch = ShortestStretch; // the next look's stretch, in samples
    std::int64_t FirstStretch = ShortestStretch; // the stretch after a transparent node (FirstStretchOf)
    bool Finished = false; // stopped early (or transmittance 0)
    // Where this ray stopped early (its parameter t), or never; and where the ray marched before it
    // in this walk did (a neighbour, in the pixel order): where this one is likely to stop.
    double StoppedAt = HUGE_VAL, NeighbourStoppedAt = HUGE_VAL;
    // The intensity projections: the extreme value so far, or the length-weighted sum and weight.
    double Extreme = 0, Sum = 0, Weight = 0;
  };

private:
  bool SetUpChord(const Ray& ray, Chord& c) const
  {
    for (int a = 0; a < 3; ++a) // loops, not std::copy: GCC 12 calls memmove for these
    {
      c.Origin[a] = ray.Origin[a];
      c.Direction[a] = ray.Direction[a];
    }
    double t0 = ray.Start, t1 = ray.End;
    if (!ClipRayToVolume(ray, this->Upper, t0, t1, c.Inverse))
    {
      return false;
    }
    this->LayOutSamples(c, t0, t1);
    c.Offset = this->Preintegrated ? 0.0 : 0.5;
    if (this->Octree)
    {
      c.Leaps = this->Octree->GetTransparentLeaps(OctantOf(c.Direction));
    }
    return true;
  }

  /// The chord's samples over [t0, t1], t1 > t0: one step apart from t0, the last interval cut at t1.
  void LayOutSamples(Chord& c, double t0, double t1) const
  {
    const double step = this->Settings.Step;
    c.Enter = t0;
    c.Step = step;
    c.InverseStep = 1.0 / step;
    // ceil((t1 - t0) / step), at least 1 (the quotient is positive: no call to ceil needed).
    const double steps = (t1 - t0) / step;
    c.Count = static_cast<std::int64_t>(steps);
    c.Count += static_cast<double>(c.Count) < steps ? 1 : 0;
    c.Count = std::max<std::int64_t>(c.Count, 1);
    const double lastStart = t0 + (c.Count - 1) * step;
    c.LastFraction = std::max(0.0, std::min(1.0, (t1 - lastStart) / step));
    for (int a = 0; a < 3; ++a)
    {
      c.Points.Base[a] = static_cast<float>(c.Origin[a] + t0 * c.Direction[a]);
      c.Points.Stride[a] = static_cast<float>(step * c.Direction[a]);
    }
    const double lastFront = static_cast<double>(c.Count - 1);
    c.LastU = static_cast<float>(lastFront + 0.5 * c.LastFraction);
    c.ExitU = static_cast<float>(lastFront + c.LastFraction);
    // For the classifier's runs (no other path reads it; they never take the last sample, Sample()
    // does): the chord is clipped to the volume, so its samples lie inside it, but for rounding, a ray
    // along a face, or a first sample at the volume's edge: checked, by the two ends, with the first
    // sample and without it.
    c.InsideFirst = 0;
    c.InsideLast = this->UsesClassifier ? c.Count - 2 : -1;
    if (c.InsideFirst <= c.InsideLast && !this->SamplesInside(c))
    {
      c.InsideFirst = 1;
      if (!this->SamplesInside(c))
      {
        c.InsideLast = c.InsideFirst - 1; // none
      }
    }
  }

  /// Whether the chord's samples InsideFirst .. InsideLast lie inside the volume (PointsInside).
  bool SamplesInside(const Chord& c) const
  {
    return PointsInside(c.Points, this->UpperPoint, this->LastCell, c.InsideFirst, c.InsideLast);
  }

  /// The stretches of a walk over a chord just laid out: the first (FirstStretchOf), and the next
  /// look's, which starts there.
  static void StartStretches(RayWalk& w)
  {
    w.FirstStretch = FirstStretchOf(w.C);
    w.Stretch = w.FirstStretch;
  }

  /// A walk's first stretch (see ShortestStretch): StretchCells along the chord, in its samples, at
  /// least ShortestStretch and at most LongestStretch.
  static std::int64_t FirstStretchOf(const Chord& c)
  {
    const float* d = c.Points.Stride; // cells a sample
    const float squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    constexpr float coarse = (StretchCells / ShortestStretch) * (StretchCells / ShortestStretch);
    if (squared >= coarse)
    {
      return ShortestStretch; // a step of a cell or more, found without a root
    }
    constexpr float finest = (StretchCells / LongestStretch) * (StretchCells / LongestStretch);
    if (!(squared > finest))
    {
      return LongestStretch; // a tiny step (and nothing below converts a NaN)
    }
    return std::max(ShortestStretch, static_cast<std::int64_t>(StretchCells / std::sqrt(squared)));
  }

  /// Where the walk's point k is on the chord (its u, SamplePoints): sample k, or with
  /// preintegration interval k's front.
  static float PointU(const Chord& c, std::int64_t k)
  {
    if (c.Offset == 0.0)
    {
      return k >= c.Count ? c.ExitU : FrontU(k);
    }
    return MiddleU(c, k);
  }

  /// The middle of interval k (where its sample is without preintegration).
  static float MiddleU(const Chord& c, std::int64_t k)
  {
    return k == c.Count - 1 ? c.LastU : SampleU(k);
  }

  /// The cell of the point at u, and the point's place in it. Points are clamped into the volume.
  ORC_ALWAYS_INLINE void Locate(const Chord& c, float u, int cell[3], double p[3]) const
  {
    LocateInVolume(c.Points, u, this->UpperPoint, this->LastCell, cell, p);
  }

  /// About the last sample whose position is at most t: a guess, which callers verify where it
  /// matters. (A multiplication and a truncation, not a division and a floor: it is only a guess.)
  static std::int64_t LastSampleBefore(const Chord& c, double t)
  {
    const double k = (t - c.Enter) * c.InverseStep - c.Offset;
    return k >= static_cast<double>(c.Count - 1) ? c.Count - 1
                                                 : (k < 0.0 ? 0 : static_cast<std::int64_t>(k));
  }

  /// Where the ray leaves a box of cells.
  ORC_ALWAYS_INLINE static double ExitT(const Chord& c, const NodeBox& box)
  {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
    {
      if (c.Direction[a] != 0.0)
      {
        const double plane = c.Direction[a] > 0.0 ? box.Hi[a] : box.Lo[a];
        const double ta = (plane - c.Origin[a]) * c.Inverse[a];
        t = ta < t ? ta : t;
      }
    }
    return t;
  }

  /**
   * The largest node of one state that holds `cell`: its leaf, and the ancestors of a transparent or
   * opaque leaf in the same state (an opaque node's parts are all opaque, so the ray marches it
   * whole); inside a translucent leaf, the cell's occupancy block. Returns that node's state and box.
   */
  NodeState FindNode(const Chord& c, const int cell[3], NodeBox& box) const
  {
    int node[3] = { this->LeafOfCell[0][cell[0]], this->LeafOfCell[1][cell[1]],
      this->LeafOfCell[2][cell[2]] };
    const std::size_t leaf =
      (static_cast<std::size_t>(node[2]) * this->LeafDims[1] + node[1]) * this->LeafDims[0] + node[0];
    NodeState state = this->LeafState[leaf];
    int span;
    if (state == NodeState::Transparent && c.Leaps)
    {
      // The cube of transparent leaves in front of the ray, from this leaf on (its leap).
      const int leap = c.Leaps[leaf];
      for (int a = 0; a < 3; ++a)
      {
        const int lo = c.Direction[a] < 0.0 ? node[a] - leap + 1 : node[a];
        box.Lo[a] = std::max(0, lo * this->LeafSize);
        box.Hi[a] = std::min((lo + leap) * this->LeafSize, this->Dims[a] - 1);
      }
      return state;
    }
    if (state != NodeState::Translucent)
    {
      const int reach = this->LeafReach[leaf];
      for (int& n : node)
      {
        n >>= reach;
      }
      span = this->LeafSize << reach;
    }
    else if (this->BlockState)
    {
      for (int a = 0; a < 3; ++a)
      {
        node[a] = cell[a] >> MinMaxOctree::BlockShift;
      }
      state = this->BlockState[(static_cast<std::size_t>(node[2]) * this->BlockDims[1] + node[1]) *
          this->BlockDims[0] + node[0]];
      span = MinMaxOctree::BlockSize;
    }
    else
    {
      span = this->LeafSize;
    }
    for (int a = 0; a < 3; ++a)
    {
      box.Lo[a] = node[a] * span;
      box.Hi[a] = std::min(box.Lo[a] + span, this->Dims[a] - 1);
    }
    return state;
  }

  /**
   * Narrow the samples first..last to those that may lie in the visible box (the octree's box
   * around every leaf that is not transparent); false if none do. Exact, by the cells of the samples
   * just outside: if a sample's cell is outside the box on an axis along which the ray moves towards
   * the box (or not at all), so are the cells of all samples before it, as cell indices are
   * monotone along the ray; and likewise after the ray leaves. `clipFront` false leaves `first` as
   * it is: for a ray whose pixel has an entry bound (orc::PixelEntryBounds), which starts the walk
   * no earlier than the box would, so that the two points the front's check finds are not found.
   */
  bool ClipToVisibleBox(const Chord& c, std::int64_t& first, std::int64_t& last, bool clipFront) const
  {
    const NodeBox& box = this->VisibleBox;
    double tEnter = -std::numeric_limits<double>::infinity();
    double tExit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
    {
      if (box.Lo[a] >= box.Hi[a])
      {
        return false; // nothing is visible
      }
      if (c.Direction[a] != 0.0)
      {
        const double ta = (box.Lo[a] - c.Origin[a]) * c.Inverse[a];
        const double tb = (box.Hi[a] - c.Origin[a]) * c.Inverse[a];
        tEnter = std::max(tEnter, std::min(ta, tb));
        tExit = std::min(tExit, std::max(ta, tb));
      }
    }
    const auto outside = [&](std::int64_t k, bool before) {
      int cell[3];
      double p[3];
      this->Locate(c, PointU(c, k), cell, p);
      for (int a = 0; a < 3; ++a)
      {
        const bool below = cell[a] < box.Lo[a], above = cell[a] >= box.Hi[a];
        const bool towards = before ? c.Direction[a] > 0.0 : c.Direction[a] < 0.0;
        const bool away = before ? c.Direction[a] < 0.0 : c.Direction[a] > 0.0;
        if ((below && !away) || (above && !towards))
        {
          return true;
        }
      }
      return false;
    };
    // The last sample before the box, and the first after it, each checked (or a step further).
    std::int64_t before = clipFront && tEnter > c.Enter ? LastSampleBefore(c, tEnter) : -1;
    for (int tries = 0; before >= first && tries < 3 && !outside(before, true); ++tries)
    {
      --before;
    }
    std::int64_t after = tExit < std::numeric_limits<double>::infinity()
      ? LastSampleBefore(c, tExit) + 1
      : last + 1;
    for (int tries = 0; after <= last && tries < 3 && !outside(after, false); ++tries)
    {
      ++after;
    }
    if (before >= first && outside(before, true))
    {
      first = c.Offset == 0.0 ? before : before + 1; // interval `before` may end inside the box
    }
    if (after <= last && outside(after, false))
    {
      last = after - 1;
    }
    return first <= last;
  }

  /**
   * The first sample after those from k on that a transparent box holds (sample k's cell is in it).
   * With preintegration, interval j spans points j and j + 1, so the last point in the box ends no
   * interval that may be skipped: the first after may be k itself (a box too thin for an interval).
   */
  std::int64_t FirstAfter(const Chord& c, const NodeBox& box, std::int64_t k) const
  {
    const std::int64_t inside = this->LastSampleInside(c, box, k, LastSampleBefore(c, ExitT(c, box)));
    return c.Offset == 0.0 ? inside : inside + 1;
  }

  /**
   * The sample after which this ray's batches had better end: a couple of samples past where its
   * neighbour (the ray marched before it in the same walk) stopped early, or -1 if it did not.
   * Neighbouring rays stop at about the same depth (the same bone, seen from one side), and a batch
   * that ends there does not classify up to 31 samples behind what stops the ray. Only where batches
   * end changes, never a sample: the image is the same whatever the neighbour was (a new walk, as
   * for the first ray of a task, has none). On the CT head with bone at 2 voxels it classifies 12.6 %
   * fewer samples (5.5 % at 1/2 voxel, 32 % at 8) for 1.6 % more batches.
   */
  static std::int64_t ExpectedStop(const RayWalk& w)
  {
    constexpr std::int64_t Margin = 2; // of 0, 2, 4 and 8 samples, the fewest classified in all
    return w.NeighbourStoppedAt < HUGE_VAL ? LastSampleBefore(w.C, w.NeighbourStoppedAt) + Margin : -1;
  }

  /// The last of samples first..guess that lies in `box` (sample `first` does), checked.
  std::int64_t LastSampleInside(
    const Chord& c, const NodeBox& box, std::int64_t first, std::int64_t guess) const
  {
    std::int64_t k = std::max(first, guess);
    for (int tries = 0; k > first; ++tries)
    {
      int cell[3];
      double p[3];
      this->Locate(c, PointU(c, k), cell, p);
      if (box.Holds(cell))
      {
        return k;
      }
      k = tries < 2 ? k - 1 : first; // rounding put the guess outside: step back, then give up
    }
    return first;
  }

  /**
   * Take samples first..last (the ray's last sample, of its own length, included if it is among
   * them). True if the ray is finished after them.
   */
  bool MarchRun(RayWalk& w, std::int64_t first, std::int64_t last, MarchCounters& counters) const
  {
    const Chord& c = w.C;
    Composite& composite = w.Comp;
    const std::int64_t lastOfRay = c.Count - 1;
    const std::int64_t full = last < lastOfRay ? last : lastOfRay - 1; // samples of a whole step
    if constexpr (IsBrickedSource<Source>::value)
    {
      first = std::max(first, composite.Next); // a parked step taken again: on from where it parked
    }
    // The state in locals: nothing the loop reads can alias it.
    Composite s = composite;
    std::int64_t k = first;
    bool finished = false;
    if (this->Preintegrated)
    {
      finished = this->MarchIntervals(c, k, last, s);
      counters.Samples += k - first;
      s.Next = k;
      composite = s;
      return finished;
    }
    if (this->UsesClassifier)
    {
      const std::int64_t expectedStop = ExpectedStop(w);
      if constexpr (IsFlatSource<Source>::value)
      {
        finished = this->MarchFlatRun(c, k, full, s, expectedStop, counters);
      }
      else if constexpr (IsBrickedSource<Source>::value)
      {
        finished = this->MarchBrickedRun(c, k, full, s, w.Brick, expectedStop, counters);
      }
      if (finished && k < c.Count && !w.Brick.Absent)
      {
        w.StoppedAt = c.Enter + (static_cast<double>(k - 1) + c.Offset) * c.Step; // its last sample
      }
    }
    else
    {
      for (; k <= full && !finished; ++k)
      {
        finished = this->Sample<false>(c, SampleU(k), s);
      }
    }
    if (!finished && last == lastOfRay && k == lastOfRay)
    {
      if (this->ParksAtBrickOf(c, c.LastU, w.Brick))
      {
        finished = true; // unwound as finished; Step() puts the walk back
      }
      else
      {
        finished = this->Sample<true>(c, c.LastU, s);
        ++k;
      }
    }
    counters.Samples += k - first;
    s.Next = k;
    composite = s;
    return finished;
  }

  /**
   * Samples k..last of a flat volume, classified in batches by the SIMD classifier and composited
   * here in order (ClassifyAndComposite, with `expectedStop`); k ends after the last sample
   * composited. True if the ray finished.
   */
  bool MarchFlatRun(const Chord& c, std::int64_t& k, std::int64_t last, Composite& s,
    std::int64_t expectedStop, MarchCounters& counters) const
  {
    SampleRun run = this->RunOf(c);
    run.Voxels = this->Voxels.GetVoxels();
    run.RowStride = this->Voxels.GetRowStride();
    run.SliceStride = this->Voxels.GetSliceStride();
    run.LastWord = static_cast<std::int32_t>(this->Voxels.GetNumberOfVoxels() * sizeof(T) - 4);
    run.LastPair = static_cast<std::int32_t>(this->Voxels.GetNumberOfVoxels() - 2);
    std::fill(run.CellOrigin, run.CellOrigin + 3, 0);
    // Single-precision samples are lit in the classifier's lanes; the others as they are composited.
    run.Lighting = this->Shaded && SampledInSinglePrecision<T>() ? &this->SingleLighting : nullptr;
    return this->ClassifyAndComposite(run, k, last, s, expectedStop, counters);
  }

  /**
   * Samples k..last over bricks. Where the lanes can read each sample's brick themselves
   * (LanesCrossBricks: 8- and 16-bit voxels, unlit, bricks of a power of two), the run goes to the
   * classifier whole, across brick faces (SampleRun::BrickSlots), and stops only at a sample whose
   * brick the source does not hold; that brick's piece then goes as below, and the run on after it.
   * Otherwise it is split where the samples change brick (a sample's cell is monotone in k, so the
   * samples in one brick are consecutive), each piece classified in SIMD lanes straight from its
   * brick (MarchBrickPiece). Pieces in transparent bricks not held are skipped, as Sample() skips
   * each of their samples; at a brick the source does not hold (BrickRead::Absent) the ray parks,
   * and true is returned with brick.Absent set (Step() puts the walk back). A piece goes to the
   * classifier up to where the ray is expected to leave the brick's box, and the classifier marks
   * the samples whose cells lie outside it (SampleRun::MarksOutside): the piece ends before the
   * first of them, exactly where the brick's samples end, with no point found twice. `brick`
   * carries the ray's brick from one run to the next. k ends after the last sample composited.
   * Where a run or piece ends changes no sample, only which batch takes it (as where a batch ends
   * at `expectedStop`: ClassifyAndComposite).
   */
  bool MarchBrickedRun(const Chord& c, std::int64_t& k, std::int64_t last, Composite& s,
    BrickSpan& brick, std::int64_t expectedStop, MarchCounters& counters) const
  {
    SampleRun run = this->RunOf(c);
    run.Lighting = this->Shaded && SampledInSinglePrecision<T>() ? &this->SingleLighting : nullptr;
    run.MarksOutside = true;
    while (k <= last)
    {
      if (this->LanesCrossBricks)
      {
        // Across brick faces, each lane in its own brick, up to the first sample whose brick is not
        // held (absent, or transparent and never fetched): that one goes by its brick.
        this->Voxels.PrepareLaneRun(run);
        if (this->ClassifyAndComposite(run, k, last, s, expectedStop, counters))
        {
          return true;
        }
        if (k > last)
        {
          break;
        }
        brick.Last = -1;
        run.BrickSlots = nullptr; // the piece reads its own brick's array
      }
      if (this->MarchBrickPiece(c, run, k, last, s, brick, expectedStop, counters))
      {
        return true;
      }
    }
    return false;
  }

  /**
   * The piece of samples k..last that lies in sample k's brick (MarchBrickedRun): skipped if its
   * samples are known empty, else classified from the brick's slot; at a brick the source does not
   * hold, the ray parks (brick.Absent). True if the ray finished or parked; else k ends after the
   * piece.
   */
  bool MarchBrickPiece(const Chord& c, SampleRun& run, std::int64_t& k, std::int64_t last, Composite& s,
    BrickSpan& brick, std::int64_t expectedStop, MarchCounters& counters) const
  {
    if (k > brick.Last)
    {
      this->FindBrickSpan(c, k, brick);
    }
    const T* voxels;
    std::ptrdiff_t count;
    const BrickRead read = this->Voxels.ReadBrick(brick.Brick, voxels, run.RowStride, run.SliceStride, count);
    if (read == BrickRead::Absent)
    {
      brick.Absent = true; // parked here: unwound as a finished run, and put back by Step()
      return true;
    }
    if (read == BrickRead::Empty)
    {
      // Empty: every sample in the brick reads opacity 0. Skipped unclassified, so its end must
      // be exact.
      if (!brick.Exact)
      {
        brick.Last = this->LastSampleInside(c, brick.Box, k, brick.Last);
        brick.Exact = true;
      }
      k = std::min(last, brick.Last) + 1;
      return false;
    }
    const std::int64_t hi = std::min(last, brick.Last);
    const std::ptrdiff_t bytes = count * static_cast<std::ptrdiff_t>(sizeof(T));
    if (bytes >= (std::ptrdiff_t(1) << 31)) // a huge brick: lanes index bytes in 32 bits
    {
      // One sample at a time, each finding its own brick: past this one's end is no harm.
      for (; k <= hi; ++k)
      {
        if (this->Sample<false>(c, SampleU(k), s))
        {
          ++k;
          return true;
        }
      }
      return false;
    }
    for (int a = 0; a < 3; ++a) // a loop, not std::copy: GCC 12 calls memmove for these, per piece
    {
      run.CellOrigin[a] = brick.Corner[a];
      run.BoxLo[a] = brick.Box.Lo[a];
      run.BoxHi[a] = brick.Box.Hi[a];
    }
    run.Voxels = voxels;
    run.LastWord = static_cast<std::int32_t>(bytes - 4);
    run.LastPair = static_cast<std::int32_t>(count - 2);
    if (this->ClassifyAndComposite(run, k, hi, s, expectedStop, counters))
    {
      return true;
    }
    if (k <= hi)
    {
      brick.Last = k - 1; // sample k is the first outside the brick
      brick.Exact = true;
    }
    return false;
  }

  /**
   * Whether the ray parks at the point at u, because a source that parks rays does not hold its
   * brick (BrickRead::Absent); then `brick` is that brick, to be found again after it (Last -1).
   */
  bool ParksAtBrickOf(const Chord& c, float u, BrickSpan& brick) const
  {
    if constexpr (IsBrickedSource<Source>::value)
    {
      if (!this->Voxels.ParksRays())
      {
        return false;
      }
      int cell[3];
      double p[3];
      this->Locate(c, u, cell, p);
      const int id = this->Voxels.BrickOf(cell);
      const T* voxels;
      std::ptrdiff_t row, slice, count;
      if (this->Voxels.ReadBrick(id, voxels, row, slice, count) == BrickRead::Absent)
      {
        brick.Brick = id;
        brick.Last = -1;
        brick.Absent = true;
        return true;
      }
    }
    return false;
  }

  /**
   * The brick that holds sample k (of a whole step: not the ray's last), and the last sample of a
   * whole step that is expected to lie in it (where the ray leaves its box, a sample further than
   * LastSampleBefore may err by): at least k, not checked (Exact false).
   */
  void FindBrickSpan(const Chord& c, std::int64_t k, BrickSpan& brick) const
  {
    int cell[3];
    double p[3];
    this->Locate(c, PointU(c, k), cell, p);
    this->Voxels.BrickCells(cell, brick.Box.Lo, brick.Box.Hi);
    const std::int64_t lastWhole = c.Count - 2;
    brick.Last = std::max(k, std::min(lastWhole, LastSampleBefore(c, ExitT(c, brick.Box)) + 1));
    brick.Exact = false;
    brick.Brick = this->Voxels.BrickOf(cell);
    this->Voxels.BrickCorner(cell, brick.Corner);
  }

  /// The run's ray and table; the caller gives the voxels.
  SampleRun RunOf(const Chord& c) const
  {
    SampleRun run;
    run.Points = c.Points;
    for (int a = 0; a < 3; ++a)
    {
      run.LastCell[a] = this->LastCell[a];
      run.Upper[a] = this->UpperPoint[a];
    }
    run.InsideFirst = c.InsideFirst;
    run.InsideLast = c.InsideLast;
    run.Entries = this->Entries;
    run.WideEntries = this->WideEntries;
    run.Lowest = this->Lowest;
    run.Scale = this->Scale;
    run.Top = this->Top;
    run.TopEntry = this->TopEntry;
    run.OpaqueLow = this->OpaqueLow;
    run.OpaqueHigh = this->OpaqueHigh;
    return run;
  }

  /**
   * Samples k..last of the run, classified in batches by the SIMD classifier and composited here in
   * order; k ends after the last sample composited. True if the ray finished. If the run marks
   * samples outside its box, it stops before the first of them (then k <= last). A batch that would
   * reach past `expectedStop` (ExpectedStop; -1: none) ends with the vector that holds it.
   */
  bool ClassifyAndComposite(const SampleRun& run, std::int64_t& k, std::int64_t last, Composite& s,
    std::int64_t expectedStop, MarchCounters& counters) const
  {
    // Whole batches from the first: the classifier takes up to four vectors in lockstep for little
    // more than one (their chains of reads overlap), so the samples a ray does not outlive cost less
    // than the second, dependent batch that a small first one needs. (Batches that grew from one vector were 5-15 %
    // slower on the CT head and chest, bit for bit the same image.) Where the ray is expected to stop,
    // though, the lanes past it are classified for nothing: its batch ends there.
    Batch batch;
    const bool litHere = this->Shaded && !SampledInSinglePrecision<T>();
    while (k <= last)
    {
      int count = static_cast<int>(std::min<std::int64_t>(Batch::MaxSamples, last - k + 1));
      if (expectedStop >= k && expectedStop < k + count - 1)
      {
        count = BatchThrough(static_cast<int>(expectedStop - k + 1), count);
      }
      ClassifySamples<T>(run, k, count, batch);
      counters.SamplesClassified += count;
      const std::uint32_t outside = batch.Outside & LowBits(count);
      if (outside != 0)
      {
        count = __builtin_ctz(outside); // the samples before the first outside the box
      }
      if (this->GradientOpacity)
      {
        this->ApplyGradientOpacity(run, k, count, batch);
      }
      const int used = litHere ? this->CompositeLitBatch(run, k, count, batch, s)
                               : this->CompositeBatch(count, batch, s);
      if constexpr (IsBrickedSource<Source>::value)
      {
        if (run.BrickSlots)
        {
          this->Voxels.MarkLaneReads(batch.Bricks, used < 0 ? -used : count);
        }
      }
      k += used < 0 ? -used : count;
      if (used < 0)
      {
        return true;
      }
      if (outside != 0)
      {
        return false; // at the first sample outside the box
      }
    }
    return false;
  }

  /**
   * How many of a batch of `count` samples to classify so that the first `needed` are among them:
   * `needed` itself in half a vector or less (which the classifier takes as half a vector), else whole
   * vectors of 8 samples (AVX2's lanes, whose cost the unused ones share), at most `count`.
   */
  static int BatchThrough(int needed, int count)
  {
    return std::min(count, needed <= 4 ? needed : (needed + 7) & ~7);
  }

  /// Bits 0 .. count - 1.
  static std::uint32_t LowBits(int count)
  {
    return count < 32 ? (std::uint32_t(1) << count) - 1 : ~std::uint32_t(0);
  }

  /**
   * Multiply the opacity of each sample of the batch that has any by the gradient opacity at its
   * gradient (found from its cell and place as Sample() finds them, so every path gets the same).
   */
  void ApplyGradientOpacity(const SampleRun& run, std::int64_t k, int count, Batch& batch) const
  {
    std::uint32_t lit = batch.Lit & LowBits(count);
    for (; lit != 0; lit &= lit - 1)
    {
      const int j = __builtin_ctz(lit);
      int cell[3];
      double place[3];
      LocateInVolume(run.Points, SampleU(k + j), run.Upper, run.LastCell, cell, place);
      batch.Alpha[j] = static_cast<SampleValue<T>>(batch.Alpha[j] * this->GradientFactor(cell, place));
    }
  }

  /// The gradient opacity of a sample at `place` in `cell`: the table at |M^-T grad s|.
  double GradientFactor(const int cell[3], const double place[3]) const
  {
    const T* corner;
    std::ptrdiff_t row, slice;
    if (!this->Voxels.Stencil(cell, corner, row, slice))
    {
      return 0.0; // known empty
    }
    double g[3];
    InterpolatedGradient(corner, row, slice, this->GradientTerms.Dims, cell, place, g);
    const double* m = this->GradientTerms.GradientToWorld;
    const double w[3] = { m[0] * g[0] + m[1] * g[1] + m[2] * g[2], m[3] * g[0] + m[4] * g[1] + m[5] * g[2],
      m[6] * g[0] + m[7] * g[1] + m[8] * g[2] };
    return this->GradientOpacity->At(std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
  }

  /**
   * Composite a classified batch in order; -(samples used) if the ray finished in it, else count.
   * Only the samples with opacity are visited: one of opacity 0 leaves colour and transmittance
   * exactly as they are, and cannot finish the ray (only a change of transmittance can).
   */
  int CompositeBatch(int count, const Batch& batch, Composite& s) const
  {
    const std::uint32_t all = LowBits(count);
    const std::uint32_t lit = batch.Lit & all;
    // Every sample lit (a run through translucent matter): walked in order, without finding the
    // next lit one. Else only the lit ones, which are all that change the composite.
    return lit == all ? this->CompositeSamples<true>(count, batch, s, lit)
                      : this->CompositeSamples<false>(count, batch, s, lit);
  }

  /// CompositeBatch's loop: CompositeSample on each of the batch's samples in order (Dense) or on
  /// those whose bit is set in `lit`.
  template <bool Dense>
  ORC_ALWAYS_INLINE int CompositeSamples(int count, const Batch& batch, Composite& s, std::uint32_t lit) const
  {
    for (int j = Dense || lit == 0 ? 0 : __builtin_ctz(lit); Dense ? j < count : lit != 0;)
    {
      if (CompositeSample(s, batch.Alpha[j], batch.Red[j], batch.Green[j], batch.Blue[j],
            this->FinishedAtOrBelow))
      {
        return -(j + 1);
      }
      if constexpr (Dense)
      {
        ++j;
      }
      else
      {
        lit &= lit - 1;
        j = lit == 0 ? 0 : __builtin_ctz(lit);
      }
    }
    return count;
  }

  /**
   * CompositeBatch for samples lit here (double precision), in two passes with the same arithmetic in
   * the same order: opacity first (each sample's weight, and where the ray finishes), then the lighting of the
   * samples used, which are independent of each other and so overlap in the processor, and their
   * colours. Samples past the termination are never lit.
   */
  int CompositeLitBatch(const SampleRun& run, std::int64_t k, int count, Batch& batch, Composite& s) const
  {
    double weight[Batch::MaxSamples];
    int used = count;
    bool finished = false;
    for (int j = 0; j < count && !finished; ++j)
    {
      weight[j] = s.Transmittance * batch.Alpha[j];
      s.Transmittance *= 1.0 - batch.Alpha[j];
      finished = Finished(s, this->FinishedAtOrBelow);
      used = finished ? j + 1 : used;
    }
    for (int j = 0; j < used; ++j)
    {
      if (batch.Alpha[j] > 0.0)
      {
        // The sample's cell and place, found as the classifier found them.
        int cell[3];
        double place[3];
        LocateInVolume(run.Points, SampleU(k + j), run.Upper, run.LastCell, cell, place);
        double rgb[3] = { batch.Red[j], batch.Green[j], batch.Blue[j] };
        this->LightWide(cell, place, rgb);
        batch.Red[j] = static_cast<SampleValue<T>>(rgb[0]); // double here: T is not sampled in float
        batch.Green[j] = static_cast<SampleValue<T>>(rgb[1]);
        batch.Blue[j] = static_cast<SampleValue<T>>(rgb[2]);
      }
    }
    for (int j = 0; j < used; ++j)
    {
      s.Color[0] += weight[j] * batch.Red[j];
      s.Color[1] += weight[j] * batch.Green[j];
      s.Color[2] += weight[j] * batch.Blue[j];
    }
    return finished ? -used : count;
  }

  // -- The intensity projections (BlendMode Maximum, Minimum, Average) --------------------------
  //
  // The same samples as compositing takes, each a trilinear value in double precision clamped to its
  // cell's corner range (which it lies in exactly; the clamp makes rounding unable to step out, so
  // that a node's range bounds its samples' values bit for bit). The octree skips, for the maximum, a
  // node whose maximum is at most the ray's largest value so far (it cannot raise it), likewise for
  // the minimum; and the ray stops once it holds the volume's own extreme. So the result is the same
  // with the octree on or off. The average takes every sample, in order, each weighted by its
  // interval's length (the last one's is shorter). The transfer function is read once, at the
  // result, with the table's opacity as given (not corrected for the step): what one sample of
  // that value would show, as vtkGPUVolumeRayCastMapper shows it.

  /// One step of a projection's walk; false once the ray is finished.
  bool StepProjection(RayWalk& w, MarchCounters& counters) const
  {
    const Chord& c = w.C;
    if (w.K > w.Last)
    {
      return false;
    }
    const bool maximum = this->Settings.Blend == BlendMode::Maximum;
    if (this->Settings.Blend == BlendMode::Average || !this->Octree)
    {
      ++counters.Segments;
      this->TakeValues(c, w.K, w.Last, w, counters);
      w.K = w.Last + 1;
      return false;
    }
    int cell[3];
    double p[3];
    this->Locate(c, PointU(c, w.K), cell, p);
    NodeBox box;
    if (this->FindUnchangingNode(cell, w.Extreme, maximum, box))
    {
      ++counters.TransparentNodesSkipped;
      w.K = this->LastSampleInside(c, box, w.K, LastSampleBefore(c, ExitT(c, box))) + 1;
      return true;
    }
    ++counters.Segments;
    const std::int64_t end =
      std::min(w.Last, std::max(w.K + ShortestStretch - 1, LastSampleBefore(c, ExitT(c, box))));
    this->TakeValues(c, w.K, end, w, counters);
    w.K = end + 1;
    const bool extreme = maximum ? w.Extreme >= this->VolumeMax : w.Extreme <= this->VolumeMin;
    w.Finished = extreme && w.K <= w.Last;
    return !extreme;
  }

  /**
   * The largest node around `cell` whose samples cannot change the ray's extreme (its maximum at most
   * the ray's largest value, for the maximum; its minimum at least the smallest, for the minimum):
   * from the cell's occupancy block (or leaf) up through the levels while that holds. False (with the
   * finest node's box) if even that node may change it.
   */
  bool FindUnchangingNode(const int cell[3], double extreme, bool maximum, NodeBox& box) const
  {
    const auto unchanging = [&](const auto& level, const int node[3]) {
      const std::size_t i = level.Index(node[0], node[1], node[2]);
      return level.Min[i] > level.Max[i] || (maximum ? level.Max[i] <= extreme : level.Min[i] >= extreme);
    };
    const auto boxOf = [&](const int node[3], int span) {
      for (int a = 0; a < 3; ++a)
      {
        box.Lo[a] = node[a] * span;
        box.Hi[a] = std::min(box.Lo[a] + span, this->Dims[a] - 1);
      }
    };
    int leaf[3] = { this->LeafOfCell[0][cell[0]], this->LeafOfCell[1][cell[1]], this->LeafOfCell[2][cell[2]] };
    if (this->Octree->HasOccupancy())
    {
      const int block[3] = { cell[0] >> MinMaxOctree::BlockShift, cell[1] >> MinMaxOctree::BlockShift,
        cell[2] >> MinMaxOctree::BlockShift };
      boxOf(block, MinMaxOctree::BlockSize);
      if (!unchanging(this->Octree->GetOccupancy(), block))
      {
        return false;
      }
    }
    if (!unchanging(this->Octree->GetLevel(0), leaf))
    {
      if (this->Octree->HasOccupancy())
      {
        return true; // the block alone
      }
      boxOf(leaf, this->LeafSize);
      return false;
    }
    int level = 0;
    for (; level + 1 < this->Octree->GetNumberOfLevels(); ++level)
    {
      const int parent[3] = { leaf[0] >> (level + 1), leaf[1] >> (level + 1), leaf[2] >> (level + 1) };
      if (!unchanging(this->Octree->GetLevel(level + 1), parent))
      {
        break;
      }
    }
    const int node[3] = { leaf[0] >> level, leaf[1] >> level, leaf[2] >> level };
    boxOf(node, this->LeafSize << level);
    return true;
  }

  /// Take the values of samples first..last into the ray's extreme, or its sum.
  void TakeValues(const Chord& c, std::int64_t first, std::int64_t last, RayWalk& w,
    MarchCounters& counters) const
  {
    const BlendMode mode = this->Settings.Blend;
    for (std::int64_t k = first; k <= last; ++k)
    {
      double value;
      if (!this->ClampedValue(c, PointU(c, k), value))
      {
        continue; // NaN, or a brick known empty
      }
      const double weight = k == c.Count - 1 ? c.LastFraction : 1.0;
      w.Extreme = mode == BlendMode::Maximum ? (value > w.Extreme ? value : w.Extreme)
                                             : (value < w.Extreme ? value : w.Extreme);
      w.Sum += weight * value;
      w.Weight += weight;
    }
    counters.Samples += last - first + 1;
  }

  /// The trilinear value at u, clamped to its cell's corner range; false for a NaN (or absent) one.
  bool ClampedValue(const Chord& c, float u, double& value) const
  {
    double p[3];
    int cell[3];
    this->Locate(c, u, cell, p);
    const T* v;
    std::ptrdiff_t sy, sz;
    if (!this->Voxels.Stencil(cell, v, sy, sz))
    {
      return false;
    }
    value = Trilinear(v, sy, sz, p);
    if (!(value == value))
    {
      return false;
    }
    const double corners[8] = { static_cast<double>(v[0]), static_cast<double>(v[1]),
      static_cast<double>(v[sy]), static_cast<double>(v[sy + 1]), static_cast<double>(v[sz]),
      static_cast<double>(v[sz + 1]), static_cast<double>(v[sz + sy]), static_cast<double>(v[sz + sy + 1]) };
    const auto range = std::minmax_element(corners, corners + 8);
    value = value < *range.first ? *range.first : (value > *range.second ? *range.second : value);
    return true;
  }

  /// The projection's pixel: the table at the ray's value, premultiplied; transparent if it has none.
  void FinishProjection(const RayWalk& w, float rgba[4], MarchCounters& counters) const
  {
    if (w.Finished)
    {
      ++counters.EarlyTerminations;
    }
    std::fill(rgba, rgba + 4, 0.0f);
    if (!(w.Weight > 0.0))
    {
      return;
    }
    const double value = this->Settings.Blend == BlendMode::Average ? w.Sum / w.Weight : w.Extreme;
    double alpha, rgb[3];
    this->TableAt(value, alpha, rgb);
    for (int k = 0; k < 3; ++k)
    {
      rgba[k] = static_cast<float>(alpha * rgb[k]);
    }
    rgba[3] = static_cast<float>(alpha);
  }

  /// The table's opacity and colour at a scalar value, in double precision (as the classifier's
  /// double lanes read it): its coordinate clamped to the table, then between the two entries.
  void TableAt(double value, double& alpha, double rgb[3]) const
  {
    double x = (value - this->Lowest) * this->Scale;
    x = x > 0.0 ? x : 0.0;
    x = x < this->Top ? x : this->Top;
    int e = static_cast<int>(x);
    e = e < this->TopEntry ? e : this->TopEntry;
    const double f = x - e;
    const double* lo = this->WideEntries + 4 * static_cast<std::ptrdiff_t>(e);
    const auto between = [f](double a, double b) { return a + f * (b - a); }; // as the classifier
    alpha = between(lo[3], lo[7]);
    for (int k = 0; k < 3; ++k)
    {
      rgb[k] = between(lo[k], lo[k + 4]);
    }
  }

  /// "Over", front to back; true if the ray is finished after it. Opacity 0 changes nothing.
  static bool CompositeSample(
    Composite& s, double alpha, double red, double green, double blue, double finishedAtOrBelow)
  {
    const double weight = s.Transmittance * alpha;
    s.Color[0] += weight * red;
    s.Color[1] += weight * green;
    s.Color[2] += weight * blue;
    s.Transmittance *= 1.0 - alpha;
    return Finished(s, finishedAtOrBelow);
  }

  /// Whether a ray is finished: its opacity reached the termination opacity, or nothing shows through.
  static bool Finished(const Composite& s, double finishedAtOrBelow)
  {
    return !(s.Transmittance > finishedAtOrBelow);
  }

  /**
   * Intervals k..last, each integrated whole from the values at its two ends (preintegration); k ends
   * after the last interval composited. An interval with an end where the voxels are unknown (a NaN
   * in the stencil, or a brick known empty) is empty. With shading or gradient opacity, the
   * interval's colour is lit, and its opacity weighted, at its middle, as its sample would be.
   */
  bool MarchIntervals(const Chord& c, std::int64_t& k, std::int64_t last, Composite& s) const
  {
    double front = 0.0, back = 0.0;
    bool frontKnown = this->PointValue(c, k, front);
    for (; k <= last; ++k)
    {
      const bool backKnown = this->PointValue(c, k + 1, back);
      if (frontKnown && backKnown)
      {
        const double length = k == c.Count - 1 ? c.LastFraction * c.Step : c.Step;
        double alpha, rgb[3];
        this->Table.Preintegrate(front, back, length, alpha, rgb);
        if (alpha > 0.0 && (this->GradientOpacity || this->Shaded))
        {
          int cell[3];
          double p[3];
          this->Locate(c, MiddleU(c, k), cell, p);
          alpha *= this->GradientOpacity ? this->GradientFactor(cell, p) : 1.0;
          if (this->Shaded)
          {
            this->LightWide(cell, p, rgb);
          }
        }
        if (CompositeSample(s, alpha, rgb[0], rgb[1], rgb[2], this->FinishedAtOrBelow))
        {
          ++k;
          return true;
        }
      }
      front = back;
      frontKnown = backKnown;
    }
    return false;
  }

  /// The trilinear value at the walk's point k; false where it is unknown (as an empty sample).
  bool PointValue(const Chord& c, std::int64_t k, double& value) const
  {
    double p[3];
    int cell[3];
    this->Locate(c, PointU(c, k), cell, p);
    const T* corner;
    std::ptrdiff_t sy, sz;
    if (!this->Voxels.Stencil(cell, corner, sy, sz))
    {
      return false;
    }
    value = Trilinear(corner, sy, sz, p);
    return value == value;
  }

  /// Take the sample at u; true if the ray is finished after it. The last one has its own length.
  template <bool LastOfRay>
  bool Sample(const Chord& c, float u, Composite& s) const
  {
    double p[3];
    int cell[3];
    this->Locate(c, u, cell, p);
    const T* corner;
    std::ptrdiff_t sy, sz;
    if (!this->Voxels.Stencil(cell, corner, sy, sz))
    {
      return false; // known empty
    }
    double alpha, red, green, blue;
    if constexpr (SampledInSinglePrecision<T>())
    {
      float rgba[4];
      if (!SampleInSinglePrecision(corner, sy, sz, p, this->Entries, static_cast<float>(this->Lowest),
            static_cast<float>(this->Scale), static_cast<float>(this->Top), this->TopEntry, rgba))
      {
        return false; // NaN stencil: empty
      }
      if (this->GradientOpacity && rgba[3] > 0.0f)
      {
        rgba[3] = static_cast<float>(rgba[3] * this->GradientFactor(cell, p));
      }
      if (this->Shaded && rgba[3] > 0.0f)
      {
        this->LightNarrow(cell, p, rgba);
      }
      red = rgba[0];
      green = rgba[1];
      blue = rgba[2];
      alpha = rgba[3];
    }
    else
    {
      const double value = Trilinear(corner, sy, sz, p);
      if constexpr (std::numeric_limits<T>::has_quiet_NaN)
      {
        if (value != value)
        {
          return false; // NaN stencil: empty
        }
      }
      double rgb[3];
      this->TableAt(value, alpha, rgb);
      if (this->GradientOpacity && alpha > 0.0)
      {
        alpha *= this->GradientFactor(cell, p);
      }
      if (this->Shaded && alpha > 0.0)
      {
        this->LightWide(cell, p, rgb);
      }
      red = rgb[0];
      green = rgb[1];
      blue = rgb[2];
    }
    if (LastOfRay && c.LastFraction < 1.0 && alpha > 0.0) // (an opacity of 0 stays 0: no pow)
    {
      alpha = 1.0 - std::pow(1.0 - alpha, c.LastFraction);
    }
    // No test for alpha = 0: compositing it changes neither colour nor transmittance (the colours
    // are finite), and a branch that the data decides costs more than the arithmetic it saves.
    return CompositeSample(s, alpha, red, green, blue, this->FinishedAtOrBelow);
  }

  /**
   * Light a double-precision sample's colour in place (orcShading.h), as CompositeLitBatch does.
   * Only samples with opacity are lit, and their cell's voxels (with the apron a gradient reads) are
   * always there: a flat volume, or a brick that is neither transparent nor absent.
   */
  void LightWide(const int cell[3], const double place[3], double rgb[3]) const
  {
    const T* corner;
    std::ptrdiff_t row, slice;
    if (this->Voxels.Stencil(cell, corner, row, slice))
    {
      LightSampleColour(corner, row, slice, this->DoubleLighting, cell, place, rgb);
    }
  }

  /// Light a single-precision sample's colour in place, as the classifier's lanes do.
  void LightNarrow(const int cell[3], const double place[3], float rgba[4]) const
  {
    const T* corner;
    std::ptrdiff_t row, slice;
    if (this->Voxels.Stencil(cell, corner, row, slice))
    {
      const float at[3] = { static_cast<float>(place[0]), static_cast<float>(place[1]),
        static_cast<float>(place[2]) };
      LightSampleColour(corner, row, slice, this->SingleLighting, cell, at, rgba);
    }
  }

  static double Trilinear(const T* v, std::ptrdiff_t sy, std::ptrdiff_t sz, const double p[3])
  {
    const double c00 = Lerp(v[0], v[1], p[0]);
    const double c10 = Lerp(v[sy], v[sy + 1], p[0]);
    const double c01 = Lerp(v[sz], v[sz + 1], p[0]);
    const double c11 = Lerp(v[sz + sy], v[sz + sy + 1], p[0]);
    return Lerp(Lerp(c00, c10, p[1]), Lerp(c01, c11, p[1]), p[2]);
  }

  static double Lerp(double a, double b, double f) { return a + f * (b - a); }

  const Source& Voxels;
  const TransferFunctionTable& Table;
  bool Preintegrated = false; // intervals are integrated whole (MarchSettings::Preintegrated)
  int Dims[3];
  double Upper[3];  // the volume's far corner in index space
  float UpperPoint[3]; // the same, for the points (SamplePoints): exact below 2^24 voxels an axis
  int LastCell[3];  // the last cell along each axis: Dims - 2
  const float* Entries;
  const double* WideEntries;
  int TopEntry;
  double OpaqueLow, OpaqueHigh; // table coordinates outside [low, high) read opacity 0
  double Lowest, Scale, Top; // the table's coordinate: (v - Lowest) Scale, clamped to [0, Top]
  const int* LeafOfCell[3] = { nullptr, nullptr, nullptr };
  int LeafDims[3] = { 0, 0, 0 }, BlockDims[3] = { 0, 0, 0 };
  int LeafSize = 0;
  const NodeState* LeafState = nullptr;
  const std::uint8_t* LeafReach = nullptr;
  const NodeState* BlockState = nullptr; // null without occupancy blocks
  NodeBox VisibleBox;
  const MinMaxOctree* Octree;
  MarchSettings Settings;
  double FinishedAtOrBelow; // a ray is finished once its transmittance is at most this
  bool UsesClassifier = false; // runs are classified in SIMD lanes (flat volumes under 2 GiB)
  bool LanesCrossBricks = false; // over bricks: runs go on across brick faces (SampleRun::BrickSlots)
  bool Shaded = false;         // samples are lit (Shade on)
  double VolumeMin = -std::numeric_limits<double>::infinity(); // the octree's root range, if any
  double VolumeMax = std::numeric_limits<double>::infinity();
  LightingTerms<float> SingleLighting{};
  LightingTerms<double> DoubleLighting{};
  const GradientOpacityTable* GradientOpacity = nullptr; // null: no gradient opacity
  LightingTerms<double> GradientTerms{};                 // its frame: GradientToWorld and Dims
};

/// One composited pixel over an opaque background, to 8 bits: c + (1 - a) background, and a.
inline void PixelOverBackground(const float rgba[4], const double background[3], unsigned char out[4])
{
  const auto level = [](double v) {
    v = v > 0.0 ? v : 0.0;
    v = v < 1.0 ? v : 1.0;
    return static_cast<unsigned char>(255.0 * v + 0.5);
  };
  const double transmittance = 1.0 - rgba[3];
  for (int c = 0; c < 3; ++c)
  {
    out[c] = level(rgba[c] + transmittance * background[c]);
  }
  out[3] = level(1.0 - transmittance);
}

/**
 * The image's share of a render: the rays, the pixel order (the Hilbert curve or scan lines) cut
 * into tasks of SegmentLength pixels, and where results go: 4 floats per pixel (Result), and/or
 * 4 bytes per pixel composited over the background (Image). Either may be null.
 */
struct PixelJob
{
  const RayCamera* Camera;
  const std::int32_t* Order;
  std::size_t Pixels;
  int Width;
  int SegmentLength;
  float* Result;
  unsigned char* Image = nullptr;
  // Result indexed by the pixel's position in Order, not by the pixel: each task's results then lie
  // together (several ranks, which send the pixels of their tasks).
  bool ResultByPosition = false;
  double Background[3] = { 0, 0, 0 }; // set with SetBackground
  unsigned char EmptyPixel[4] = { 0, 0, 0, 0 }; // what an empty ray's pixel is over it, to 8 bits
  const float* RayEnds = nullptr; // per pixel, where its ray stops (world distance); null: nowhere
  const SceneGeometry* Geometry = nullptr; // opaque surfaces behind which rays stop; null: none
  double TowardsLight[3] = { 0, 0, 1 };     // the headlight that lights them (world, unit)
  // The pixels whose rays may meet the volume (RayCamera::BoxFootprint, inclusive x0, x1, y0, y1):
  // the others are empty, and no ray is made for them. Everything by default.
  int Footprint[4] = { 0, std::numeric_limits<int>::max(), 0, std::numeric_limits<int>::max() };
  // Where each pixel's ray may first see something (composite blend, no geometry); null: anywhere.
  const PixelEntryBounds* EntryBounds = nullptr;

  /**
   * The column and row of a pixel, by a multiplication with `perRow` (1.0 / Width) instead of a
   * division, which costs more per pixel: (pixel + 1/2) / Width lies at least 1/(2 Width) from a
   * whole number, far beyond the product's rounding for images of fewer than 2^31 pixels.
   */
  void ColumnAndRow(std::int32_t pixel, double perRow, int& column, int& row) const
  {
    row = static_cast<int>((pixel + 0.5) * perRow);
    column = pixel - row * this->Width;
  }

  bool MaySeeVolume(int i, int j) const
  {
    return i >= this->Footprint[0] && i <= this->Footprint[1] && j >= this->Footprint[2] &&
      j <= this->Footprint[3];
  }

  std::int64_t NumberOfTasks() const
  {
    return static_cast<std::int64_t>((this->Pixels + this->SegmentLength - 1) / this->SegmentLength);
  }
  std::size_t TaskBegin(std::int64_t task) const
  {
    return static_cast<std::size_t>(task) * this->SegmentLength;
  }
  std::size_t TaskEnd(std::int64_t task) const
  {
    return std::min(this->Pixels, this->TaskBegin(task) + this->SegmentLength);
  }
  /**
   * Shorten the ray to the first surface of the geometry on it, if there is one: true, and the
   * surface's lit colour in `hit`.
   */
  bool TraceGeometry(Ray& ray, SurfaceHit& hit) const
  {
    if (!this->Geometry ||
      !this->Geometry->Trace(
        ray.WorldOrigin, ray.WorldDirection, ray.Start, ray.End, this->TowardsLight, hit))
    {
      return false;
    }
    ray.End = hit.Distance;
    return true;
  }

  /// A ray's premultiplied result over the opaque surface that ended it: c + (1 - a) surface, 1.
  static void OverSurface(const SurfaceHit& hit, float rgba[4])
  {
    const float transmittance = 1.0f - rgba[3];
    for (int c = 0; c < 3; ++c)
    {
      rgba[c] += transmittance * hit.Color[c];
    }
    rgba[3] = 1.0f;
  }

  /// The background behind the volume, and the bytes of a pixel that nothing covers (Write of a
  /// transparent result, made once).
  void SetBackground(const double background[3])
  {
    std::copy(background, background + 3, this->Background);
    const float empty[4] = { 0.0f, 0.0f, 0.0f, 0.0f };
    PixelOverBackground(empty, this->Background, this->EmptyPixel);
  }

  /// Write of a transparent result (0, 0, 0, 0) at `position`: a pixel whose ray meets nothing.
  void WriteEmpty(std::size_t position) const
  {
    const std::int32_t pixel = this->Order[position];
    const std::size_t at = 4 * static_cast<std::size_t>(pixel);
    // Element by element, not std::fill and std::copy: GCC 12 calls memmove for these.
    if (this->Result)
    {
      float* out = this->Result + (this->ResultByPosition ? 4 * position : at);
      for (int c = 0; c < 4; ++c)
      {
        out[c] = 0.0f;
      }
    }
    if (this->Image)
    {
      for (int c = 0; c < 4; ++c)
      {
        this->Image[at + c] = this->EmptyPixel[c];
      }
    }
  }

  /// Put the premultiplied (r, g, b) and opacity of the pixel at `position` in Order wherever this
  /// job's results go.
  void Write(std::size_t position, const float rgba[4]) const
  {
    const std::int32_t pixel = this->Order[position];
    const std::size_t at = 4 * static_cast<std::size_t>(pixel);
    if (this->Result)
    {
      std::copy(rgba, rgba + 4, this->Result + (this->ResultByPosition ? 4 * position : at));
    }
    if (this->Image)
    {
      PixelOverBackground(rgba, this->Background, this->Image + at);
    }
  }
};

/// A ray parked at a brick its rank does not hold (RayMarcher::Parked): its walk and its pixel.
template <typename Walk>
struct ParkedRay
{
  Walk W;
  std::size_t Position = 0; // in the job's pixel order
  bool OnSurface = false;   // over a surface (geometry) in front of the volume ...
  SurfaceHit Surface;       // ... this one
};

/// A finished ray's pixel: its walk's result, over the surface it ends at, if any.
template <typename Marcher>
void WriteRay(const Marcher& marcher, const PixelJob& job, const typename Marcher::RayWalk& walk,
  std::size_t position, bool onSurface, const SurfaceHit& surface, MarchCounters& counters)
{
  float rgba[4];
  marcher.Finish(walk, rgba, counters);
  if (onSurface)
  {
    PixelJob::OverSurface(surface, rgba);
  }
  job.Write(position, rgba);
}

/**
 * March the pixels at positions [first, last) of the job's pixel order, a few rays in flight at
 * once: each step of one ray's walk is a chain of dependent loads and arithmetic, and interleaving
 * the steps of independent rays lets the processor overlap them. Each ray is still computed whole,
 * in its own order, so the image is the same as one ray at a time. `marcher` is an orc::RayMarcher or
 * an orc::NodeStepMarcher (anything with their RayWalk, Begin, Step, Finish and Parked). Over bricks
 * that park rays, a ray that parks goes to `parked` (ResumeParkedRays goes on with it later) and
 * its pixel is not written yet.
 */
template <typename Marcher>
void MarchPixels(const Marcher& marcher, const PixelJob& job, std::size_t first, std::size_t last,
  MarchCounters& counters, std::vector<ParkedRay<typename Marcher::RayWalk>>* parked = nullptr)
{
  using Walk = typename Marcher::RayWalk;
  constexpr int InFlight = 2;
  Walk walks[InFlight];
  std::int32_t pixels[InFlight];
  std::size_t positions[InFlight]; // in the job's order
  bool going[InFlight] = {}, onSurface[InFlight] = {};
  SurfaceHit surfaces[InFlight];
  std::size_t next = first;
  const double perRow = 1.0 / job.Width;
  const auto write = [&](int s) {
    if (parked && Marcher::Parked(walks[s]))
    {
      parked->push_back(ParkedRay<Walk>{ walks[s], positions[s], onSurface[s], surfaces[s] });
      return;
    }
    WriteRay(marcher, job, walks[s], positions[s], onSurface[s], surfaces[s], counters);
  };
  // Put the next pixel's ray in slot s (finishing at once the rays that are done at their start, and
  // the pixels outside the volume's footprint without a ray: they are what a ray that misses gives).
  const auto start = [&](int s) {
    while (next < last)
    {
      positions[s] = next;
      pixels[s] = job.Order[next++];
      int column, row;
      job.ColumnAndRow(pixels[s], perRow, column, row);
      if (!job.MaySeeVolume(column, row))
      {
        job.WriteEmpty(positions[s]);
        continue;
      }
      const double seenFrom = job.EntryBounds ? job.EntryBounds->At(column, row) : -HUGE_VAL;
      if (seenFrom == HUGE_VAL)
      {
        job.WriteEmpty(positions[s]); // nothing but transparent cells lies on this ray
        continue;
      }
      Ray ray = job.Camera->PixelRay(column, row);
      if (job.RayEnds)
      {
        ray.End = std::min<double>(ray.End, job.RayEnds[pixels[s]]);
      }
      onSurface[s] = job.TraceGeometry(ray, surfaces[s]);
      if (marcher.Begin(ray, walks[s], counters, seenFrom))
      {
        going[s] = true;
        return;
      }
      write(s);
    }
    going[s] = false;
  };
  for (int s = 0; s < InFlight; ++s)
  {
    start(s);
  }
  for (bool any = true; any;)
  {
    any = false;
    for (int s = 0; s < InFlight; ++s)
    {
      if (going[s] && !marcher.Step(walks[s], counters))
      {
        write(s);
        start(s);
      }
      any = any || going[s];
    }
  }
}

/**
 * Go on with parked rays [begin, end) of `rays`, whose awaited bricks the caller has fetched: each
 * marches on until it finishes (its pixel written) or parks again, at a brick further on (then it
 * is appended to `again`).
 */
template <typename Marcher>
void ResumeParkedRays(const Marcher& marcher, const PixelJob& job,
  std::vector<ParkedRay<typename Marcher::RayWalk>>& rays, std::size_t begin, std::size_t end,
  MarchCounters& counters, std::vector<ParkedRay<typename Marcher::RayWalk>>& again)
{
  for (std::size_t r = begin; r < end; ++r)
  {
    ParkedRay<typename Marcher::RayWalk>& ray = rays[r];
    Marcher::Unpark(ray.W);
    while (marcher.Step(ray.W, counters))
    {
    }
    if (Marcher::Parked(ray.W))
    {
      again.push_back(ray);
    }
    else
    {
      WriteRay(marcher, job, ray.W, ray.Position, ray.OnSurface, ray.Surface, counters);
    }
  }
}

} // namespace orc

#endif
