// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The slab tests run in SIMD lanes along a row of pixels, compiled once per instruction set by
// Highway (foreach_target re-includes this file) and dispatched at run time. Every lane does what
// the scalar code does (subtractions, products, minima, maxima and comparisons, each exactly
// rounded), so the bounds are the same on any instruction set.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "orcPixelEntryBounds.cxx"
#include <hwy/foreach_target.h> // must come before highway.h

#include <hwy/highway.h>

#include "orcPixelEntryBounds.h"

#include <algorithm>
#include <cmath>

HWY_BEFORE_NAMESPACE();
namespace orc
{
namespace HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;

/**
 * Pixels first..last of a row: each keeps the lesser of its bound and where its ray enters the box
 * [lo, hi] (origin and inverse direction per axis, by column). Whole vectors only: the arrays run at
 * least a vector past `last`, and the lanes past it keep their bound.
 */
void EnterBoxLanes(const double lo[3], const double hi[3], const double* const origin[3],
  const double* const inverse[3], int first, int last, double* row)
{
  const hn::ScalableTag<double> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto lane = hn::Iota(d, 0.0);
  for (int i = first; i <= last; i += lanes)
  {
    auto enter = hn::Set(d, -HUGE_VAL), leave = hn::Set(d, HUGE_VAL);
    for (int k = 0; k < 3; ++k)
    {
      // The slab test: where the ray is inside the box on every axis.
      const auto o = hn::LoadU(d, origin[k] + i), inv = hn::LoadU(d, inverse[k] + i);
      const auto ta = hn::Mul(hn::Sub(hn::Set(d, lo[k]), o), inv);
      const auto tb = hn::Mul(hn::Sub(hn::Set(d, hi[k]), o), inv);
      enter = hn::Max(enter, hn::Min(ta, tb));
      leave = hn::Min(leave, hn::Max(ta, tb));
    }
    // Not missed, nor behind the eye, nearer than what the pixel had, and in the footprint.
    const auto bound = hn::LoadU(d, row + i);
    const auto inside = hn::Le(lane, hn::Set(d, static_cast<double>(last - i)));
    const auto meets = hn::And(hn::And(hn::Le(enter, leave), hn::Ge(leave, hn::Zero(d))),
      hn::And(hn::Lt(enter, bound), inside));
    hn::StoreU(hn::IfThenElse(meets, enter, bound), d, row + i);
  }
}

/// The lanes of a vector of doubles (how far the rows are padded).
int DoubleLanes()
{
  return static_cast<int>(hn::Lanes(hn::ScalableTag<double>()));
}

} // namespace HWY_NAMESPACE
} // namespace orc
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"

#include "vtkSMPTools.h"

#include <thread>

namespace orc
{

HWY_EXPORT(EnterBoxLanes);
HWY_EXPORT(DoubleLanes);

namespace
{

/// How many nodes of a level are not transparent.
std::int64_t CountSeen(const MinMaxOctree::NodeGrid& level)
{
  return std::count_if(level.State.begin(), level.State.end(),
    [](NodeState s) { return s != NodeState::Transparent; });
}

/// Whether node (a, b, c) may start or join a box: it is not transparent, and in no box yet.
bool IsFree(const MinMaxOctree::NodeGrid& level, const std::vector<std::uint8_t>& held, int a, int b, int c)
{
  const std::size_t n = level.Index(a, b, c);
  return level.State[n] != NodeState::Transparent && !held[n];
}

/**
 * The box of nodes from `first` (free: IsFree) to `last`, at most RunNodes a side: grown along x,
 * then by whole rows along y, then by whole layers along z, so that it holds only free nodes; they
 * are then held.
 */
void GrowBox(
  const MinMaxOctree::NodeGrid& level, const int first[3], std::vector<std::uint8_t>& held, int last[3])
{
  const auto free = [&](int a, int b, int c) { return IsFree(level, held, a, b, c); };
  const auto rowFree = [&](int b, int c) {
    for (int a = first[0]; a <= last[0]; ++a)
    {
      if (!free(a, b, c))
      {
        return false;
      }
    }
    return true;
  };
  const auto layerFree = [&](int c) {
    for (int b = first[1]; b <= last[1]; ++b)
    {
      if (!rowFree(b, c))
      {
        return false;
      }
    }
    return true;
  };
  const auto grows = [&](int axis) {
    return last[axis] + 1 < level.Dims[axis] && last[axis] + 1 - first[axis] < PixelEntryBounds::RunNodes;
  };
  for (int a = 0; a < 3; ++a) // a loop, not std::copy: GCC 12 calls memmove for it, once a box
  {
    last[a] = first[a];
  }
  while (grows(0) && free(last[0] + 1, first[1], first[2]))
  {
    ++last[0];
  }
  while (grows(1) && rowFree(last[1] + 1, first[2]))
  {
    ++last[1];
  }
  while (grows(2) && layerFree(last[2] + 1))
  {
    ++last[2];
  }
  for (int c = first[2]; c <= last[2]; ++c)
  {
    for (int b = first[1]; b <= last[1]; ++b)
    {
      for (int a = first[0]; a <= last[0]; ++a)
      {
        held[level.Index(a, b, c)] = 1;
      }
    }
  }
}

} // namespace

void PixelEntryBounds::Prepare(
  const RayCamera& camera, const MinMaxOctree& octree, int width, int height, bool onDemand)
{
  this->Camera = &camera;
  this->Width = width;
  this->Height = height;
  // On demand, square tiles; else bands of whole rows (a tile as wide as the image: one column).
  this->ShiftX = onDemand ? TileShift : 30;
  this->ShiftY = onDemand ? TileShift : BandShift;
  this->TilesX = ((width - 1) >> this->ShiftX) + 1;
  this->TilesY = ((height - 1) >> this->ShiftY) + 1;
  const std::size_t tiles = static_cast<std::size_t>(this->TilesX) * this->TilesY;
  this->TileDone.reset(new std::atomic<std::uint8_t>[tiles]);
  this->TileBoxes.assign(tiles, {});
  this->ChooseLevel(octree);
  this->Boxes.clear();
  if (!this->ProjectBoxes(camera, octree))
  {
    this->Bounds.assign(static_cast<std::size_t>(width) * height, -HUGE_VAL);
    for (std::size_t t = 0; t < tiles; ++t)
    {
      this->TileDone[t].store(Done, std::memory_order_relaxed);
    }
    return;
  }
  this->Bounds.assign(static_cast<std::size_t>(width) * height, HUGE_VAL);
  // Each tile's boxes, in the order of the level's nodes.
  for (std::uint32_t n = 0; n < this->Boxes.size(); ++n)
  {
    const int* footprint = this->Boxes[n].Footprint;
    for (int ty = footprint[2] >> this->ShiftY; ty <= footprint[3] >> this->ShiftY; ++ty)
    {
      for (int tx = footprint[0] >> this->ShiftX; tx <= footprint[1] >> this->ShiftX; ++tx)
      {
        this->TileBoxes[static_cast<std::size_t>(ty) * this->TilesX + tx].push_back(n);
      }
    }
  }
  for (std::size_t t = 0; t < tiles; ++t)
  {
    this->TileDone[t].store(this->TileBoxes[t].empty() ? Done : Untested, std::memory_order_relaxed);
  }
  if (!onDemand)
  {
    vtkSMPTools::For(0, static_cast<vtkIdType>(tiles), [&](vtkIdType first, vtkIdType last) {
      for (vtkIdType t = first; t < last; ++t)
      {
        this->ComputeTile(static_cast<std::size_t>(t));
      }
    });
  }
}

void PixelEntryBounds::ComputeTile(std::size_t tile) const
{
  std::uint8_t expected = Untested;
  if (this->TileDone[tile].compare_exchange_strong(expected, Testing, std::memory_order_acq_rel))
  {
    this->TestTile(tile);
    this->TileDone[tile].store(Done, std::memory_order_release);
    return;
  }
  while (this->TileDone[tile].load(std::memory_order_acquire) != Done)
  {
    std::this_thread::yield(); // another thread is testing it: a few microseconds
  }
}

void PixelEntryBounds::ChooseLevel(const MinMaxOctree& octree)
{
  // The occupancy blocks if there are few enough of them, else the finest level that has.
  this->Level = -1;
  if (octree.HasOccupancy() && CountSeen(octree.GetOccupancy()) <= MaximumBoxes)
  {
    return;
  }
  const int levels = octree.GetNumberOfLevels();
  for (this->Level = 0; this->Level + 1 < levels; ++this->Level)
  {
    if (CountSeen(octree.GetLevel(this->Level)) <= MaximumBoxes)
    {
      return;
    }
  }
}

bool PixelEntryBounds::ProjectBoxes(const RayCamera& camera, const MinMaxOctree& octree)
{
  const MinMaxOctree::NodeGrid& level = this->Level < 0
    ? static_cast<const MinMaxOctree::NodeGrid&>(octree.GetOccupancy())
    : octree.GetLevel(this->Level);
  std::vector<std::uint8_t> held(level.State.size(), 0); // nodes already in a box
  for (int c = 0; c < level.Dims[2]; ++c)
  {
    for (int b = 0; b < level.Dims[1]; ++b)
    {
      for (int a = 0; a < level.Dims[0]; ++a)
      {
        if (!IsFree(level, held, a, b, c))
        {
          continue;
        }
        const int first[3] = { a, b, c };
        int last[3];
        GrowBox(level, first, held, last);
        Box box;
        for (int axis = 0; axis < 3; ++axis)
        {
          this->NodeCells(octree, axis, first[axis], last[axis], box);
        }
        if (!this->CoveredPixels(camera, box))
        {
          return false;
        }
        if (box.Footprint[0] <= box.Footprint[1] && box.Footprint[2] <= box.Footprint[3])
        {
          this->Boxes.push_back(box);
        }
      }
    }
  }
  return true;
}

void PixelEntryBounds::NodeCells(const MinMaxOctree& octree, int axis, int first, int last, Box& box) const
{
  // In continuous index coordinates (a cell i spans [i, i + 1]), widened by BoxMargin.
  int lo, hi, unused;
  if (this->Level < 0)
  {
    lo = first * MinMaxOctree::BlockSize;
    hi = std::min((last + 1) * MinMaxOctree::BlockSize, octree.GetPointDimensions()[axis] - 1);
  }
  else
  {
    octree.NodeBounds(this->Level, first, axis, lo, unused);
    octree.NodeBounds(this->Level, last, axis, unused, hi);
  }
  const double margin = BoxMarginFor(octree);
  box.Lo[axis] = lo - margin;
  box.Hi[axis] = hi + margin;
}

double PixelEntryBounds::BoxMarginFor(const MinMaxOctree& octree)
{
  const int* dims = octree.GetPointDimensions();
  const double extent = std::max({ dims[0], dims[1], dims[2] }) - 1.0;
  return std::max(BoxMargin, std::ldexp(extent, -19));
}

bool PixelEntryBounds::CoveredPixels(const RayCamera& camera, Box& box) const
{
  double image[4];
  if (!camera.BoxImage(box.Lo, box.Hi, image))
  {
    return false;
  }
  // The pixel centres (at integers) in the image's rectangle, with FootprintSlack for rounding.
  const auto inside = [](double v, int n) { return static_cast<int>(std::max(-1.0, std::min<double>(n, v))); };
  box.Footprint[0] = std::max(0, inside(std::ceil(image[0] - FootprintSlack), this->Width));
  box.Footprint[1] = std::min(this->Width - 1, inside(std::floor(image[1] + FootprintSlack), this->Width));
  box.Footprint[2] = std::max(0, inside(std::ceil(image[2] - FootprintSlack), this->Height));
  box.Footprint[3] = std::min(this->Height - 1, inside(std::floor(image[3] + FootprintSlack), this->Height));
  return true;
}

void PixelEntryBounds::TestTile(std::size_t tile) const
{
  const int tx = static_cast<int>(tile % this->TilesX), ty = static_cast<int>(tile / this->TilesX);
  const int x0 = tx << this->ShiftX, x1 = std::min(this->Width - 1, x0 + (1 << this->ShiftX) - 1);
  const int y0 = ty << this->ShiftY, y1 = std::min(this->Height - 1, y0 + (1 << this->ShiftY) - 1);
  // The tile's bounds, and each pixel's ray of a row as the march makes it (its origin and the
  // inverse of its direction, an array per axis), padded by a vector: EnterBoxLanes takes whole
  // ones. A ray with a direction component of 0 gets no bound (-infinity), and inverse 0, which
  // keeps it so (its slab tests all give 0).
  const int stride = (x1 - x0 + 1) + HWY_DYNAMIC_DISPATCH(DoubleLanes)();
  std::vector<double> bounds(static_cast<std::size_t>(stride) * (y1 - y0 + 1), HUGE_VAL), rays(6 * stride, 0.0);
  double* origin[3];
  double* inverse[3];
  for (int k = 0; k < 3; ++k)
  {
    origin[k] = rays.data() + k * stride; // indexed by column - x0, as the tile's rows are
    inverse[k] = rays.data() + (3 + k) * stride;
  }
  const auto enterBox = HWY_DYNAMIC_DISPATCH(EnterBoxLanes);
  const std::vector<std::uint32_t>& over = this->TileBoxes[tile];
  for (int j = y0; j <= y1; ++j)
  {
    // The columns of this row that a box covers: only their rays are made.
    int first = x1 + 1, last = x0 - 1;
    for (const std::uint32_t n : over)
    {
      const int* footprint = this->Boxes[n].Footprint;
      if (j >= footprint[2] && j <= footprint[3])
      {
        first = std::min(first, std::max(x0, footprint[0]));
        last = std::max(last, std::min(x1, footprint[1]));
      }
    }
    double* row = bounds.data() + static_cast<std::size_t>(j - y0) * stride;
    for (int i = first; i <= last; ++i)
    {
      const Ray ray = this->Camera->PixelRay(i, j);
      const bool unbounded = ray.Direction[0] == 0.0 || ray.Direction[1] == 0.0 || ray.Direction[2] == 0.0;
      for (int k = 0; k < 3; ++k)
      {
        origin[k][i - x0] = ray.Origin[k];
        inverse[k][i - x0] = unbounded ? 0.0 : 1.0 / ray.Direction[k];
      }
      row[i - x0] = unbounded ? -HUGE_VAL : row[i - x0];
    }
    for (const std::uint32_t n : over)
    {
      const Box& box = this->Boxes[n];
      if (j >= box.Footprint[2] && j <= box.Footprint[3])
      {
        enterBox(box.Lo, box.Hi, origin, inverse, std::max(x0, box.Footprint[0]) - x0,
          std::min(x1, box.Footprint[1]) - x0, row);
      }
    }
    std::copy(row, row + (x1 - x0 + 1), this->Bounds.data() + static_cast<std::size_t>(j) * this->Width + x0);
  }
}

} // namespace orc
#endif
