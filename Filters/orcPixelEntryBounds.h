// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::PixelEntryBounds
 * @brief   per pixel of the image, how far its ray travels before anything can be seen
 *
 * The octree's classification, carried to the image once per frame: each node that is not
 * transparent is projected onto the image, and for each pixel of its image the pixel's own ray is
 * tested against the node's box (a slab test). The nodes are the octree's occupancy blocks, the
 * finest parts the walk tells apart, if there are at most MaximumBoxes of them that are not
 * transparent, else the nodes of the finest level that has so few. They are joined greedily into
 * boxes of up to RunNodes a side that hold only such nodes, each tested as one: a box is their union
 * exactly, so a ray enters it where it enters the first of them. A pixel keeps the least distance at
 * which its ray enters any such box, and +infinity where its ray meets none: then it meets only
 * transparent cells, and its result is exactly empty.
 *
 * The ray caster starts each ray's walk at the sample just before its pixel's bound instead of at
 * the volume's face, so the transparent space in front of the volume's content costs no walk at
 * all, and casts no ray where the bound is +infinity. The samples left out lie outside every node
 * that is not transparent, so each is in a transparent leaf and would have been skipped, and the
 * image does not change by one bit. Rounding cannot make a left-out sample's cell fall into a box:
 * the boxes are tested widened by BoxMargin cells, far more than a sample's point rounds by (its
 * single-precision coordinates, orc::SamplePoints, err by at most about 2^-21 of the volume's
 * largest extent, and the margin is at least 2^-19 of it), and the walk starts a whole step before
 * the bound. A pixel whose ray has a direction component of
 * exactly 0 (where a slab test divides by it) gets no bound, as does every pixel when a box has a
 * corner behind the eye (its image is not the hull of its corners').
 *
 * The tests are made a tile of the image at a time, when a ray of the tile first asks for its bound,
 * by whichever thread asks (so that a rank of several tests only the tiles of its own tasks), and
 * in SIMD lanes along each row (Highway, dispatched at run time). Each pixel's bound is a minimum
 * over the same boxes whatever the thread and lanes, so it is the same on any thread count, rank
 * count and instruction set.
 *
 * @warning Only for the composite blend mode without geometry: an intensity projection takes every
 * sample, and a ray that meets nothing may still end on a surface behind the volume.
 *
 * @sa orc::MinMaxOctree orc::RayCamera::BoxImage
 */
#ifndef orcPixelEntryBounds_h
#define orcPixelEntryBounds_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace orc
{
class MinMaxOctree;
class RayCamera;

class OCTREERAYCASTFILTERS_EXPORT PixelEntryBounds
{
public:
  /// Testing more nodes than this a frame costs more than it saves: coarser levels are used.
  static constexpr std::int64_t MaximumBoxes = 65536;
  /// Nodes joined into one box, at most, along each axis: fewer boxes to test, but a large box's
  /// image rectangle covers more pixels that its image does not. (Runs of up to 4 along x alone made
  /// frames 1.03-1.06x as long on the CT head at 2 and 1/2 voxel, the images the same; 16 measured as 8.)
  static constexpr int RunNodes = 8;
  /// How far (in cells, on each side) a box is widened for its slab tests, against rounding, at
  /// least: on a volume more than 512 cells across, 2^-19 of its largest extent (SamplePoints).
  static constexpr double BoxMargin = 1.0 / 1024.0;
  static double BoxMarginFor(const MinMaxOctree& octree);
  /// How far (in pixels) past a box's projected corners its pixels are looked for, against rounding.
  static constexpr double FootprintSlack = 1.0 / 1024.0;
  /// On demand, pixels are bounded by tiles of 2^TileShift x 2^TileShift, each when one of its
  /// pixels is first asked for: a task of 256 pixels along the Hilbert curve is one tile. Else all at
  /// once, in parallel bands of 2^BandShift rows.
  static constexpr int TileShift = 4;
  static constexpr int BandShift = 3;

  PixelEntryBounds() = default;
  PixelEntryBounds(const PixelEntryBounds&) = delete;
  PixelEntryBounds& operator=(const PixelEntryBounds&) = delete;

  /**
   * Prepare the bounds for a width x height image of `camera`'s view under `octree`'s
   * classification: the boxes are projected and sorted into tiles here. `onDemand`: each tile's
   * pixels are tested when At() first asks for one of them (for a rank of several, which marches
   * only some tasks); else every pixel now, in parallel bands (vtkSMPTools), which costs less for an
   * image that is marched whole. The camera must outlive the bounds' use.
   */
  void Prepare(const RayCamera& camera, const MinMaxOctree& octree, int width, int height, bool onDemand);

  /// The bound of pixel (i, j): a distance along its ray, -infinity (none), or +infinity (nothing
  /// to see). Safe to call from several threads at once; a tile's first call tests its pixels.
  double At(int i, int j) const
  {
    const std::size_t tile =
      static_cast<std::size_t>(j >> this->ShiftY) * this->TilesX + static_cast<std::size_t>(i >> this->ShiftX);
    if (this->TileDone[tile].load(std::memory_order_acquire) != Done)
    {
      this->ComputeTile(tile);
    }
    return this->Bounds[static_cast<std::size_t>(j) * this->Width + i];
  }

  /// The nodes tested in the last Prepare(): the octree level, or -1 for the occupancy blocks.
  int GetLevel() const { return this->Level; }

  /// The boxes tested in the last Prepare() (those that cover a pixel), each the union of nodes.
  std::size_t GetNumberOfBoxes() const { return this->Boxes.size(); }

private:
  /// A node that is not transparent: its box (index space, widened) and the pixels it may cover.
  struct Box
  {
    double Lo[3], Hi[3];
    int Footprint[4]; // inclusive x0, x1, y0, y1, inside the image (empty if x0 > x1 or y0 > y1)
  };

  /// The finest nodes that are few enough (MaximumBoxes): the occupancy blocks, else a level.
  void ChooseLevel(const MinMaxOctree& octree);

  /// The boxes of the chosen nodes that are not transparent and cover a pixel, joined into boxes of
  /// up to RunNodes a side; false if one has a corner behind the eye (then no pixel gets a bound).
  bool ProjectBoxes(const RayCamera& camera, const MinMaxOctree& octree);

  /// Along one axis, the cells of the chosen nodes first..last, into the box.
  void NodeCells(const MinMaxOctree& octree, int axis, int first, int last, Box& box) const;

  /// The box's footprint: the pixels whose centres lie in its image's rectangle; false if a corner
  /// is not in front of the eye.
  bool CoveredPixels(const RayCamera& camera, Box& box) const;

  /// Test a tile's pixels (once: a thread that finds another testing it waits for it).
  void ComputeTile(std::size_t tile) const;

  /// The tile's pixels: each pixel's ray against the boxes over the tile.
  void TestTile(std::size_t tile) const;

  static constexpr std::uint8_t Untested = 0, Testing = 1, Done = 2;

  const RayCamera* Camera = nullptr;
  std::vector<Box> Boxes;
  std::vector<std::vector<std::uint32_t>> TileBoxes; // per tile, the boxes over it (in node order)
  mutable std::vector<double> Bounds;                // per pixel, rows of Width
  mutable std::unique_ptr<std::atomic<std::uint8_t>[]> TileDone;
  int Width = 0, Height = 0, TilesX = 0, TilesY = 0;
  int ShiftX = TileShift, ShiftY = TileShift; // a tile is 2^ShiftX x 2^ShiftY pixels
  int Level = 0;
};

} // namespace orc

#endif
