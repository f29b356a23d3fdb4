// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcSceneGeometry.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace orc
{

namespace
{

double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// |n.l| for an unnormalised n; 1 where n vanishes (no normal: lit as if it faced the light).
double Facing(const double n[3], const double towardsLight[3])
{
  const double length = std::sqrt(Dot(n, n));
  return length > 0.0 ? std::min(1.0, std::abs(Dot(n, towardsLight)) / length) : 1.0;
}

bool FiniteCorners(const std::vector<double>& points, const std::uint32_t* corners)
{
  for (int c = 0; c < 3; ++c)
  {
    for (int k = 0; k < 3; ++k)
    {
      if (!std::isfinite(points[3 * static_cast<std::size_t>(corners[c]) + k]))
      {
        return false;
      }
    }
  }
  return true;
}

std::string CheckMesh(const SurfaceMesh& mesh)
{
  std::ostringstream problem;
  const std::size_t points = mesh.Points.size() / 3, triangles = mesh.Triangles.size() / 3;
  if (mesh.Points.size() % 3 != 0 || mesh.Triangles.size() % 3 != 0)
  {
    problem << "a mesh needs three coordinates per point and three ids per triangle";
  }
  else if (std::any_of(mesh.Triangles.begin(), mesh.Triangles.end(),
             [points](std::uint32_t id) { return id >= points; }))
  {
    problem << "a triangle refers to a point the mesh does not have (" << points << " points)";
  }
  else if (!mesh.PointNormals.empty() && mesh.PointNormals.size() != 3 * points)
  {
    problem << "the mesh has " << mesh.PointNormals.size() / 3 << " normals for " << points
            << " points";
  }
  else if (!mesh.Colors.empty() &&
    mesh.Colors.size() != 3 * (mesh.ColorsPerPoint ? points : triangles))
  {
    problem << "the mesh has " << mesh.Colors.size() / 3 << " colours for "
            << (mesh.ColorsPerPoint ? points : triangles)
            << (mesh.ColorsPerPoint ? " points" : " triangles");
  }
  return problem.str();
}

} // namespace

struct SceneGeometry::Scene
{
  RTCDevice Device = nullptr;
  RTCScene Handle = nullptr;
  SurfaceMesh Mesh;          // the triangles kept (finite corners), in the scene's order
  double Offset[3] = { 0, 0, 0 }; // what the scene's single-precision coordinates are relative to

  ~Scene()
  {
    if (this->Handle)
    {
      rtcReleaseScene(this->Handle);
    }
    if (this->Device)
    {
      rtcReleaseDevice(this->Device);
    }
  }

  /// Keep only the triangles whose corners are finite, with their colours if those are per triangle.
  void DropNonFiniteTriangles()
  {
    std::vector<std::uint32_t> kept;
    std::vector<float> keptColors;
    const bool perTriangle = !this->Mesh.Colors.empty() && !this->Mesh.ColorsPerPoint;
    for (std::size_t t = 0; 3 * t < this->Mesh.Triangles.size(); ++t)
    {
      const std::uint32_t* corners = &this->Mesh.Triangles[3 * t];
      if (FiniteCorners(this->Mesh.Points, corners))
      {
        kept.insert(kept.end(), corners, corners + 3);
        if (perTriangle)
        {
          keptColors.insert(
            keptColors.end(), &this->Mesh.Colors[3 * t], &this->Mesh.Colors[3 * t] + 3);
        }
      }
    }
    this->Mesh.Triangles.swap(kept);
    if (perTriangle)
    {
      this->Mesh.Colors.swap(keptColors);
    }
  }

  /// The centre of the kept triangles' bounds: single precision is best around it.
  void CentreOffset()
  {
    double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
    for (std::uint32_t id : this->Mesh.Triangles)
    {
      for (int k = 0; k < 3; ++k)
      {
        lo[k] = std::min(lo[k], this->Mesh.Points[3 * static_cast<std::size_t>(id) + k]);
        hi[k] = std::max(hi[k], this->Mesh.Points[3 * static_cast<std::size_t>(id) + k]);
      }
    }
    for (int k = 0; k < 3; ++k)
    {
      this->Offset[k] = this->Mesh.Triangles.empty() ? 0.0 : 0.5 * (lo[k] + hi[k]);
    }
  }

  /// Embree's triangle geometry over the kept triangles, attached to the scene and committed.
  bool Commit()
  {
    this->Handle = rtcNewScene(this->Device);
    if (!this->Handle)
    {
      return false;
    }
    rtcSetSceneFlags(this->Handle, RTC_SCENE_FLAG_ROBUST);
    const std::size_t points = this->Mesh.Points.size() / 3,
                      triangles = this->Mesh.Triangles.size() / 3;
    if (triangles > 0)
    {
      RTCGeometry geometry = rtcNewGeometry(this->Device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX,
        0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), points));
      auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geometry,
        RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), triangles));
      if (!vertices || !indices)
      {
        rtcReleaseGeometry(geometry);
        return false;
      }
      for (std::size_t p = 0; p < points; ++p)
      {
        for (int k = 0; k < 3; ++k)
        {
          vertices[3 * p + k] = static_cast<float>(this->Mesh.Points[3 * p + k] - this->Offset[k]);
        }
      }
      std::copy(this->Mesh.Triangles.begin(), this->Mesh.Triangles.end(), indices);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(this->Handle, geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(this->Handle);
    return rtcGetDeviceError(this->Device) == RTC_ERROR_NONE;
  }

  /// The lit colour at (u, v) of triangle t, seen from towardsLight.
  void Shade(std::size_t t, double u, double v, const double towardsLight[3], float color[3]) const
  {
    const std::uint32_t* corners = &this->Mesh.Triangles[3 * t];
    const double w[3] = { 1.0 - u - v, u, v };
    double n[3] = { 0, 0, 0 };
    if (!this->Mesh.PointNormals.empty())
    {
      for (int c = 0; c < 3; ++c)
      {
        for (int k = 0; k < 3; ++k)
        {
          n[k] += w[c] * this->Mesh.PointNormals[3 * static_cast<std::size_t>(corners[c]) + k];
        }
      }
    }
    if (!(Dot(n, n) > 0.0))
    {
      this->TriangleNormal(corners, n);
    }
    const double facing = Facing(n, towardsLight);
    for (int k = 0; k < 3; ++k)
    {
      double c = 1.0; // white
      if (!this->Mesh.Colors.empty() && this->Mesh.ColorsPerPoint)
      {
        c = 0.0;
        for (int i = 0; i < 3; ++i)
        {
          c += w[i] * this->Mesh.Colors[3 * static_cast<std::size_t>(corners[i]) + k];
        }
      }
      else if (!this->Mesh.Colors.empty())
      {
        c = this->Mesh.Colors[3 * t + k];
      }
      color[k] = static_cast<float>(facing * c);
    }
  }

  /// The triangle's own normal, from its corners in double precision.
  void TriangleNormal(const std::uint32_t* corners, double n[3]) const
  {
    const double* p0 = &this->Mesh.Points[3 * static_cast<std::size_t>(corners[0])];
    const double* p1 = &this->Mesh.Points[3 * static_cast<std::size_t>(corners[1])];
    const double* p2 = &this->Mesh.Points[3 * static_cast<std::size_t>(corners[2])];
    const double a[3] = { p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2] };
    const double b[3] = { p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2] };
    n[0] = a[1] * b[2] - a[2] * b[1];
    n[1] = a[2] * b[0] - a[0] * b[2];
    n[2] = a[0] * b[1] - a[1] * b[0];
  }
};

SceneGeometry::SceneGeometry()
  : Impl(new Scene)
{
}

SceneGeometry::~SceneGeometry() = default;

std::unique_ptr<SceneGeometry> SceneGeometry::Build(SurfaceMesh mesh, std::string& problem)
{
  problem = CheckMesh(mesh);
  if (!problem.empty())
  {
    return nullptr;
  }
  std::unique_ptr<SceneGeometry> geometry(new SceneGeometry);
  Scene& scene = *geometry->Impl;
  scene.Mesh = std::move(mesh);
  scene.DropNonFiniteTriangles();
  scene.CentreOffset();
  scene.Device = rtcNewDevice(nullptr);
  if (!scene.Device)
  {
    problem = "Embree could not make a device (rtcNewDevice failed)";
    return nullptr;
  }
  if (!scene.Commit())
  {
    problem = "Embree could not build the geometry's scene (error " +
      std::to_string(static_cast<int>(rtcGetDeviceError(scene.Device))) + ")";
    return nullptr;
  }
  return geometry;
}

std::size_t SceneGeometry::GetNumberOfTriangles() const
{
  return this->Impl->Mesh.Triangles.size() / 3;
}

bool SceneGeometry::Trace(const double origin[3], const double direction[3], double start,
  double end, const double towardsLight[3], SurfaceHit& hit) const
{
  const Scene& scene = *this->Impl;
  if (scene.Mesh.Triangles.empty() || !(end >= start))
  {
    return false;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit query;
  query.ray.org_x = static_cast<float>(origin[0] - scene.Offset[0]);
  query.ray.org_y = static_cast<float>(origin[1] - scene.Offset[1]);
  query.ray.org_z = static_cast<float>(origin[2] - scene.Offset[2]);
  query.ray.dir_x = static_cast<float>(direction[0]);
  query.ray.dir_y = static_cast<float>(direction[1]);
  query.ray.dir_z = static_cast<float>(direction[2]);
  query.ray.tnear = static_cast<float>(std::max(start, 0.0));
  query.ray.tfar = end < static_cast<double>(std::numeric_limits<float>::max())
    ? static_cast<float>(end)
    : std::numeric_limits<float>::infinity();
  query.ray.time = 0.0f;
  query.ray.mask = ~0u;
  query.ray.id = 0;
  query.ray.flags = 0;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene.Handle, &context, &query);
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID)
  {
    return false;
  }
  hit.Distance = query.ray.tfar;
  scene.Shade(query.hit.primID, query.hit.u, query.hit.v, towardsLight, hit.Color);
  return true;
}

} // namespace orc
