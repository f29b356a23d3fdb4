// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::RayCamera
 * @brief   primary rays of a vtkCamera-like view, expressed in the volume's index space
 *
 * The view follows vtkCamera: a position, a focal point, a view up (made orthogonal to the view
 * direction), a view angle (vertical unless `horizontalAngle`), or for a parallel projection a
 * parallel scale (half the image height in world units). Pixel (i, j) of a W x H image is sampled
 * through its centre, ((i + 1/2) / W, (j + 1/2) / H), with row 0 at the bottom.
 *
 * Rays are returned in the volume's continuous index coordinates: world = origin + M ijk, with M the
 * direction matrix times the spacing. The ray's parameter stays world distance from the eye (or from
 * the image plane for parallel projection), so sample steps and opacity units keep their world
 * meaning whatever the spacing or orientation.
 */
#ifndef orcRayCamera_h
#define orcRayCamera_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <cmath>  // for HUGE_VAL
#include <vector> // for std::vector

namespace orc
{

struct Ray
{
  double Origin[3];    // index space
  double Direction[3]; // index space, per unit of world distance
  double Start = 0.0;    // where the ray begins (world distance from Origin): the near clipping plane
  double End = HUGE_VAL; // where it stops: the far clipping plane, or an opaque surface drawn there
  double WorldOrigin[3];    // the same ray in the world: the eye (or its image-plane point) ...
  double WorldDirection[3]; // ... and a unit vector, for the geometry (orc::SceneGeometry)
};

class OCTREERAYCASTFILTERS_EXPORT RayCamera
{
public:
  struct View
  {
    double Position[3] = { 0, 0, 1 };
    double FocalPoint[3] = { 0, 0, 0 };
    double ViewUp[3] = { 0, 1, 0 };
    double ViewAngle = 30.0; // degrees
    bool HorizontalViewAngle = false;
    bool ParallelProjection = false;
    double ParallelScale = 1.0;
    // Rays begin at the near plane and end at the far plane (distances along the direction of
    // projection from Position), when ClipToRange is on; else they run from the eye without end.
    bool ClipToRange = false;
    double ClippingRange[2] = { 0.0, HUGE_VAL };
  };

  /**
   * Set the view, the image size and the volume's index-to-world map. Returns false (and leaves the
   * camera unusable) for a degenerate view: position on the focal point, view up along the view
   * direction, non-positive angle or scale, or a singular index-to-world matrix.
   */
  bool Configure(const View& view, int width, int height, const double worldOrigin[3],
    const double indexToWorld[9]);

  /// The primary ray through the centre of pixel (i, j).
  Ray PixelRay(int i, int j) const;

  /**
   * Where a point given in index space appears on the image: pixel coordinates (x, y) with pixel
   * (i, j)'s centre at (i, j), the inverse of PixelRay. False if the point is not in front of the eye
   * (perspective only), where no such place exists.
   */
  bool ProjectIndexPoint(const double ijk[3], double pixel[2]) const;

  /**
   * The rectangle around the images of the box [lo, hi]'s corners (index space), in pixel
   * coordinates as ProjectIndexPoint gives them: x0, x1, y0, y1. False if a corner is not in front
   * of the eye (or projects to no finite place): then the box's image is not the hull of its corners'.
   */
  bool BoxImage(const double lo[3], const double hi[3], double rectangle[4]) const;

  /**
   * The pixels whose rays may meet the box [lo, hi] (index space): an inclusive rectangle x0, x1, y0,
   * y1, one pixel wider on each side than the box's image (so that a pixel outside it is missed,
   * however its ray rounds). False if the box has a corner that is not in front of the eye: then any
   * pixel may see it.
   */
  bool BoxFootprint(const double lo[3], const double hi[3], int footprint[4]) const;

  /**
   * A lower bound of the distance at which any primary ray meets the box [lo, hi] (index space): the
   * least depth of its corners along the direction of projection, less a margin for rounding (a
   * ray's distance from the eye is at least the depth of where it is, and equal to it in a parallel
   * projection). Negative if a corner is behind the eye.
   */
  double BoxNearestDistance(const double lo[3], const double hi[3]) const;

  /// The unit vector, in world space, opposite the direction of projection: towards a headlight.
  void GetTowardsCamera(double towards[3]) const;

  /// The map from world to index space (linear part): the inverse of direction times spacing.
  void GetWorldToIndex(double m[9]) const;

private:
  double Eye[3], Forward[3], Right[3], Up[3];
  double HalfWidth = 0, HalfHeight = 0; // tangents for perspective, world lengths for parallel
  bool Parallel = false;
  bool ClipToRange = false;
  double Near = 0.0, Far = HUGE_VAL; // clipping planes (world distances along Forward)
  std::vector<double> ColumnU, RowV;  // each column's and row's offset in the image plane
  int Width = 0, Height = 0;
  double WorldOrigin[3];
  double WorldToIndex[9], IndexToWorld[9];
  double EyeIndex[3] = { 0, 0, 0 }; // the eye in index space (perspective rays' origin)
};

} // namespace orc

#endif
