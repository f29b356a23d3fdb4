// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::TileEntryBounds
 * @brief   per tile of the image, how far its rays travel before anything can be seen
 *
 * The octree's classification, carried to the image once per frame: each node that is not
 * transparent (of the finest octree level that has at most MaximumBoxes of them) is projected onto
 * the image, and each tile of TileSize x TileSize pixels that its image touches keeps the least
 * distance along the view direction of the node's corners. That is a lower bound of where any ray
 * through the tile can first meet the node: along a ray the distance from the eye grows at least as
 * fast as the depth (and equals it in a parallel projection). So a tile keeps a lower bound of where
 * its rays may first see anything, and +infinity where no node that is not transparent lies in front
 * of it: such a pixel's ray meets only transparent cells, and its result is exactly empty.
 *
 * The ray caster starts each ray's walk at the sample just before its tile's bound instead of at the
 * volume's face, so the transparent space in front of the volume's content costs no walk at all. The
 * samples left out before the bound are skipped exactly as the walk would skip them (each lies
 * outside every node that is not transparent, so its cell lies in a transparent leaf), and the image
 * does not change by one bit. The images of the nodes are taken one pixel wider, as
 * RayCamera::BoxFootprint takes them, so rounding cannot matter. A node with a corner behind the eye
 * covers the whole image from distance 0.
 *
 * @warning Only for the composite blend mode without geometry: an intensity projection takes every
 * sample, and a ray that meets nothing may still end on a surface behind the volume.
 *
 * @sa orc::MinMaxOctree orc::RayCamera::BoxFootprint
 */
#ifndef orcTileEntryBounds_h
#define orcTileEntryBounds_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <cstdint>
#include <vector>

namespace orc
{
class MinMaxOctree;
class RayCamera;

class OCTREERAYCASTFILTERS_EXPORT TileEntryBounds
{
public:
  static constexpr int TileShift = 2; // tiles of 4 x 4 pixels
  static constexpr int TileSize = 1 << TileShift;
  /// Projecting more nodes than this a frame costs more than it saves: coarser levels are used.
  static constexpr std::int64_t MaximumBoxes = 16384;

  /// The bounds for a width x height image of `camera`'s view under `octree`'s classification.
  void Compute(const RayCamera& camera, const MinMaxOctree& octree, int width, int height);

  /// The bound of pixel (i, j)'s tile: a distance along its ray, or +infinity (nothing to see).
  double At(int i, int j) const
  {
    return this->Bounds[static_cast<std::size_t>(j >> TileShift) * this->TilesX + (i >> TileShift)];
  }

  /// The octree level whose nodes were projected, and how many of them were, in the last Compute().
  int GetLevel() const { return this->Level; }
  std::int64_t GetNumberOfBoxes() const { return this->Boxes; }

private:
  std::vector<double> Bounds; // per tile, rows of TilesX
  int TilesX = 0, TilesY = 0;
  int Level = 0;
  std::int64_t Boxes = 0;
};

} // namespace orc

#endif
