// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::NodeStepMarcher
 * @brief   a ray marched in segments, each at the step its octree leaves ask for
 *
 * Rendering to an error bound (orc::NodeSteps): every leaf of the octree has a step level. The walk
 * goes through the leaves the ray crosses, in order (a 3-D DDA over the leaf grid, Amanatides and
 * Woo 1987; cubes of transparent leaves crossed in one leap), and gathers them into segments: a
 * segment runs from the entry of a leaf that is not transparent over the leaves whose levels lie
 * within one of each other (at the finest of them), until a leaf of another level comes or it holds
 * LeavesPerSegment (transparent leaves between them are taken in and skipped by the segment's own
 * walk; transparent leaves between segments are not marched at all). The levels are the leaves'
 * at the transmittance where the segment begins (NodeSteps::TransmittanceShift). Each segment is
 * marched by the RayMarcher of its level, with its own samples, one step apart from the segment's
 * start, over a whole number of steps (BeginSegment says how it ends), each sample's opacity
 * corrected for the step (the level's table), composited on where the segment before left off.
 * The segments' samples depend only on the ray, the leaves' levels and the transmittance, so the
 * image is the same for any number of threads, ranks and any schedule.
 *
 * The interface is RayMarcher's (RayWalk, Begin, Step, Finish), so MarchPixels drives either. The
 * march is the composite blend with point samples; the octree is needed (its leaves carry the steps).
 *
 * @sa orc::NodeSteps orc::RayMarcher
 */
#ifndef orcNodeStepMarcher_h
#define orcNodeStepMarcher_h

#include "orcNodeSteps.h"
#include "orcRayMarcher.h"

#include <cmath>
#include <limits>
#include <vector>

namespace orc
{

template <typename T, typename Source = FlatVolume<T>>
class NodeStepMarcher
{
public:
  using LevelMarcher = RayMarcher<T, Source>;

  /// `settings.ErrorBound` gives the levels; `octree` must be the one they were chosen for.
  NodeStepMarcher(
    const Source& source, const int dims[3], const MinMaxOctree* octree, const MarchSettings& settings)
    : Steps(*settings.ErrorBound)
    , Octree(octree)
  {
    this->Marchers.reserve(NodeSteps::Levels);
    for (int level = 0; level < NodeSteps::Levels; ++level)
    {
      MarchSettings at = settings;
      at.Step = this->Steps.GetStep(level);
      at.ErrorBound = nullptr;
      this->Marchers.emplace_back(source, dims, this->Steps.GetTable(level), octree, at);
    }
    const MinMaxOctree::Level& leaves = octree->GetLevel(0);
    std::copy(leaves.Dims, leaves.Dims + 3, this->LeafDims);
    this->LeafState = leaves.State.data();
    this->LeafSize = octree->GetLeafSize();
    for (int a = 0; a < 3; ++a)
    {
      this->Upper[a] = dims[a] - 1.0;
    }
  }

  /// One ray in flight: the walk over its leaves, and the segment being marched.
  struct RayWalk
  {
    typename LevelMarcher::RayWalk Segment; // its walk, and what the ray has composited so far
    Ray Whole;                              // the ray
    bool Marching = false;                  // Segment is under way ...
    int Level = 0;                          // ... at this level's step
    // The walk over the leaves (a DDA): the leaf the ray is in from At on, where it crosses the next
    // leaf plane along each axis, the distance between such planes, and the way it goes.
    int Leaf[3] = { 0, 0, 0 }, Stride[3] = { 0, 0, 0 };
    double Next[3] = { 0, 0, 0 }, Across[3] = { 0, 0, 0 };
    double At = 0, End = 0;
    double Carry = -HUGE_VAL; // where the last segment ended: the next one starts there at the earliest,
    bool CarryOn = false;     // or exactly (the last one ended short of its leaves)
    bool LeavesDone = true;
    const std::uint8_t* Leaps = nullptr; // the octree's transparent leaps for the ray's octant
  };

  /// Start a ray (see RayMarcher::Begin); false if it is finished already.
  bool Begin(const Ray& ray, RayWalk& w, MarchCounters& counters, double seenFrom = -HUGE_VAL) const
  {
    LevelMarcher::Clear(w.Segment);
    w.Marching = false;
    w.Whole = ray;
    w.LeavesDone = true;
    w.Carry = -HUGE_VAL;
    w.CarryOn = false;
    double t0 = ray.Start, t1 = ray.End, inverse[3];
    if (!ClipRayToVolume(ray, this->Upper, t0, t1, inverse)) // as the segments' chords are clipped
    {
      return false;
    }
    ++counters.Rays;
    w.Leaps = this->Octree->GetTransparentLeaps(OctantOf(ray.Direction));
    this->StartLeaves(w, std::max(t0, seenFrom), t1);
    return this->Step(w, counters);
  }

  /// One step: of the segment under way, or on to the next segment. False once the ray is finished.
  bool Step(RayWalk& w, MarchCounters& counters) const
  {
    if (w.Marching)
    {
      if (this->Marchers[w.Level].Step(w.Segment, counters))
      {
        return true;
      }
      if (LevelMarcher::Parked(w.Segment))
      {
        return false; // at an absent brick: the segment goes on when it is there
      }
      w.Marching = false;
      if (w.Segment.Finished)
      {
        return false; // stopped early
      }
    }
    int level, next;
    double from, to;
    while (this->NextSegment(w, level, next, from, to))
    {
      if (this->BeginSegment(w, level, next, from, to, counters))
      {
        return true;
      }
    }
    return false;
  }

  /// The finished ray's premultiplied (r, g, b) and opacity.
  void Finish(const RayWalk& w, float rgba[4], MarchCounters& counters) const
  {
    this->Marchers[0].Finish(w.Segment, rgba, counters);
  }

  /// Whether the ray waits at a brick its rank does not hold (RayMarcher::Parked).
  static bool Parked(const RayWalk& w) { return LevelMarcher::Parked(w.Segment); }
  static int AwaitedBrick(const RayWalk& w) { return LevelMarcher::AwaitedBrick(w.Segment); }
  static void Unpark(RayWalk& w) { LevelMarcher::Unpark(w.Segment); }

private:
  /**
   * Begin marching the segment [from, to] at `level` (`next`: the next segment's level, -1 if none
   * follows). It ends on a whole number of its steps, so that no interval is cut short: up to a step
   * past its last leaf if the next segment is not finer (this finer step takes a little of it), else
   * a step before (the finer one then takes what is left), or at its last leaf's exit if it is
   * shorter than a step. False if it leaves nothing to take.
   */
  bool BeginSegment(RayWalk& w, int level, int next, double from, double to, MarchCounters& counters) const
  {
    const double h = this->Steps.GetStep(level), steps = (to - from) / h;
    const bool finerNext = next >= 0 && next < level;
    const double end = !finerNext ? from + std::ceil(steps) * h
                                  : (steps >= 1.0 ? from + std::floor(steps) * h : to);
    w.Carry = end;
    w.CarryOn = finerNext; // then the next segment takes what is left, from the end of this one
    const LevelMarcher& marcher = this->Marchers[level];
    bool begun;
    if (w.Segment.C.Count == 0) // the ray's first: its chord from scratch
    {
      Ray segment = w.Whole;
      segment.Start = from;
      segment.End = end;
      begun = marcher.BeginSegment(segment, w.Segment, counters);
    }
    else
    {
      begun = marcher.NextSegment(from, std::min(end, w.End), w.Segment);
    }
    w.Marching = begun;
    w.Level = level;
    return begun;
  }

  /**
   * Jump across the cube of transparent leaves ahead of the ray from `leaf` (its transparent leap,
   * MinMaxOctree::GetTransparentLeaps) to the cube's far faces; false if that is no way on.
   */
  bool Leap(RayWalk& w, std::size_t leaf) const
  {
    const int leap = w.Leaps[leaf];
    double exit = w.End;
    for (int a = 0; a < 3; ++a)
    {
      const double d = w.Whole.Direction[a];
      if (d != 0.0)
      {
        const int face = d > 0.0 ? w.Leaf[a] + leap : w.Leaf[a] - leap + 1;
        exit = std::min(exit, (face * static_cast<double>(this->LeafSize) - w.Whole.Origin[a]) / d);
      }
    }
    if (!(exit > w.At))
    {
      return false;
    }
    this->StartLeaves(w, exit, w.End);
    return true;
  }

  /// Put the leaf walk at t (inside the volume), to go on to `end`.
  void StartLeaves(RayWalk& w, double t, double end) const
  {
    w.At = t;
    w.End = end;
    w.LeavesDone = !(t < end);
    for (int a = 0; a < 3; ++a)
    {
      const double o = w.Whole.Origin[a], d = w.Whole.Direction[a];
      const double p = std::min(std::max(o + t * d, 0.0), this->Upper[a]);
      int at = std::min(static_cast<int>(p / this->LeafSize), this->LeafDims[a] - 1);
      if (d < 0.0 && at > 0 && at * static_cast<double>(this->LeafSize) == p)
      {
        --at; // on a leaf's face, going down: in the leaf below
      }
      w.Leaf[a] = at;
      if (d > 0.0)
      {
        w.Stride[a] = 1;
        w.Next[a] = ((w.Leaf[a] + 1) * static_cast<double>(this->LeafSize) - o) / d;
        w.Across[a] = this->LeafSize / d;
      }
      else if (d < 0.0)
      {
        w.Stride[a] = -1;
        w.Next[a] = (w.Leaf[a] * static_cast<double>(this->LeafSize) - o) / d;
        w.Across[a] = -this->LeafSize / d;
      }
      else
      {
        w.Stride[a] = 0;
        w.Next[a] = w.Across[a] = std::numeric_limits<double>::infinity();
      }
    }
  }

  /**
   * Walk the leaves to the next segment: its level and [from, to], from the entry of its first leaf
   * that is not transparent (or where the segment before ended, if later) to the exit of its last.
   * The walk stops at the first leaf of another level (where the next segment begins; `next` is its
   * level, -1 if no such leaf was met). False when no leaf that is not transparent is left.
   */
  bool NextSegment(RayWalk& w, int& level, int& next, double& from, double& to) const
  {
    level = next = -1;
    const int shift = NodeSteps::TransmittanceShift(w.Segment.Comp.Transmittance);
    int taken = 0;
    while (!w.LeavesDone)
    {
      const int axis = w.Next[0] <= w.Next[1] ? (w.Next[0] <= w.Next[2] ? 0 : 2)
                                               : (w.Next[1] <= w.Next[2] ? 1 : 2);
      const double exit = std::min(w.Next[axis], w.End);
      const std::size_t leaf =
        (static_cast<std::size_t>(w.Leaf[2]) * this->LeafDims[1] + w.Leaf[1]) * this->LeafDims[0] +
        w.Leaf[0];
      if (this->LeafState[leaf] != NodeState::Transparent)
      {
        const int at = this->Steps.LevelAt(leaf, shift);
        if (level >= 0 && (at > level + 1 || at < level - 1 || taken == LeavesPerSegment))
        {
          next = at;
          return true; // this leaf begins the next segment
        }
        ++taken;
        if (level < 0)
        {
          level = at;
          // The segment before may have taken a little of this leaf, or left a little of its own.
          from = w.CarryOn ? w.Carry : std::max(w.At, w.Carry);
        }
        level = std::min(level, at); // a leaf a level apart joins the segment, at the finer step
        to = exit;
      }
      else if (w.Leaps && w.Leaps[leaf] > 1 && this->Leap(w, leaf))
      {
        continue; // across a cube of transparent leaves
      }
      w.At = exit;
      w.Leaf[axis] += w.Stride[axis];
      w.Next[axis] += w.Across[axis];
      w.LeavesDone =
        !(exit < w.End) || w.Leaf[axis] < 0 || w.Leaf[axis] >= this->LeafDims[axis];
    }
    return level >= 0;
  }

  /**
   * At most this many leaves that are not transparent go into one segment: the walk over the leaves
   * then runs only a little ahead of a ray that is about to stop, and the next segment starts behind
   * a newer transmittance (and so perhaps with longer steps).
   */
  static constexpr int LeavesPerSegment = 64;

  const NodeSteps& Steps;
  const MinMaxOctree* Octree;
  std::vector<LevelMarcher> Marchers; // one per step level
  int LeafDims[3] = { 0, 0, 0 };
  int LeafSize = 1;
  double Upper[3] = { 0, 0, 0 };
  const NodeState* LeafState = nullptr;
};

/// Whether `settings` ask for a NodeStepMarcher: a maximum error, the octree, composite, point samples.
inline bool MarchesByNodeSteps(const MarchSettings& settings, const MinMaxOctree* octree)
{
  return settings.ErrorBound && octree && settings.Blend == BlendMode::Composite &&
    !settings.Preintegrated;
}

/// Call `march` with the marcher `settings` ask for: a NodeStepMarcher, else a RayMarcher.
template <typename T, typename Source, typename March>
void WithMarcher(const Source& source, const int dims[3], const TransferFunctionTable& table,
  const MinMaxOctree* octree, const MarchSettings& settings, March&& march)
{
  if (MarchesByNodeSteps(settings, octree))
  {
    march(NodeStepMarcher<T, Source>(source, dims, octree, settings));
    return;
  }
  march(RayMarcher<T, Source>(source, dims, table, octree, settings));
}

} // namespace orc

#endif
