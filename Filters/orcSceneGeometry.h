// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::SceneGeometry
 * @brief   opaque triangles ray traced with the volume, through Embree's BVH
 *
 * The paper's caster (section 1.3) traces the simple geometry around a volume with the rays that
 * leave it with opacity to spare. This is that geometry, for any number of triangles: a mesh of
 * opaque triangles in world space, put once in an Embree scene (a BVH built by Embree's own builder,
 * robust mode: a ray through a shared edge meets one of its triangles), and asked, per ray, for its
 * first hit. The march then composites the volume up to the hit and the lit surface behind it:
 *
 *     pixel = C_volume + (1 - A_volume) C_surface,   opacity 1,
 *
 * so that a surface inside the volume hides what lies behind it, and rays that leave the volume go
 * on to the surfaces beyond. A surface is lit as VTK lights one with its surface defaults (ambient 0,
 * diffuse 1, no specular) under the same white headlight as the volume: C_surface = |n.l| C, with
 * n the point normals interpolated across the triangle where the mesh has them (and the triangle's
 * own normal where not, or where they cancel), both sides lit alike. C is the mesh's colour at the
 * hit: per point (interpolated) or per triangle, white where the mesh has none.
 *
 * Embree works in single precision. The mesh is stored relative to the centre of its bounds and each
 * ray is moved by the same offset in double precision first, so that meshes far from the origin
 * keep their precision; a hit's distance is good to about 1e-7 of the mesh's size.
 *
 * @warning Triangles with a non-finite corner are left out (Embree would ignore them anyway).
 *
 * @sa orc::RayMarcher vtkOctreeRayCaster
 */
#ifndef orcSceneGeometry_h
#define orcSceneGeometry_h

#include "OctreeRayCastFiltersModule.h" // for export macro

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace orc
{

/// Opaque triangles as plain arrays (world space).
struct SurfaceMesh
{
  std::vector<double> Points;          // x, y, z per point
  std::vector<std::uint32_t> Triangles; // three point ids per triangle
  std::vector<float> PointNormals;      // x, y, z per point; empty: each triangle's own normal
  std::vector<float> Colors;            // r, g, b in [0, 1] per point or per triangle; empty: white
  bool ColorsPerPoint = true;
};

/// Where a ray meets the geometry, and the colour it sees there.
struct SurfaceHit
{
  double Distance = 0.0; // along the ray, in its own units (world distance)
  float Color[3] = { 1, 1, 1 }; // lit: |n.l| C
};

class OCTREERAYCASTFILTERS_EXPORT SceneGeometry
{
public:
  /**
   * Put the mesh in an Embree scene. Null (and `problem` says why) if Embree cannot make a device
   * or the mesh is inconsistent (ids out of range, arrays of the wrong length).
   */
  static std::unique_ptr<SceneGeometry> Build(SurfaceMesh mesh, std::string& problem);
  ~SceneGeometry();
  SceneGeometry(const SceneGeometry&) = delete;
  SceneGeometry& operator=(const SceneGeometry&) = delete;

  /// Triangles in the scene (those with a non-finite corner are not).
  std::size_t GetNumberOfTriangles() const;

  /**
   * The first surface along the ray origin + t direction, for t in [start, end] (direction a unit
   * vector, so that t is a distance), lit from `towardsLight` (a unit vector). False if there is
   * none. Safe to call from any number of threads at once.
   */
  bool Trace(const double origin[3], const double direction[3], double start, double end,
    const double towardsLight[3], SurfaceHit& hit) const;

private:
  SceneGeometry();
  struct Scene; // Embree's device and scene, and the mesh's shading data
  std::unique_ptr<Scene> Impl;
};

} // namespace orc

#endif
