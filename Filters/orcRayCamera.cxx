// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcRayCamera.h"

#include <algorithm>
#include <cmath>

namespace orc
{
namespace
{

double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

bool Normalize(double v[3])
{
  const double n = std::sqrt(Dot(v, v));
  if (!(n > 0.0) || !std::isfinite(n))
  {
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    v[k] /= n;
  }
  return true;
}

bool Invert3x3(const double m[9], double inv[9])
{
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
    m[2] * (m[3] * m[7] - m[4] * m[6]);
  if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
  {
    return false;
  }
  inv[0] = (m[4] * m[8] - m[5] * m[7]) / det;
  inv[1] = (m[2] * m[7] - m[1] * m[8]) / det;
  inv[2] = (m[1] * m[5] - m[2] * m[4]) / det;
  inv[3] = (m[5] * m[6] - m[3] * m[8]) / det;
  inv[4] = (m[0] * m[8] - m[2] * m[6]) / det;
  inv[5] = (m[2] * m[3] - m[0] * m[5]) / det;
  inv[6] = (m[3] * m[7] - m[4] * m[6]) / det;
  inv[7] = (m[1] * m[6] - m[0] * m[7]) / det;
  inv[8] = (m[0] * m[4] - m[1] * m[3]) / det;
  return true;
}

void Apply(const double m[9], const double v[3], double out[3])
{
  for (int r = 0; r < 3; ++r)
  {
    out[r] = m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2];
  }
}

} // namespace

bool RayCamera::Configure(const View& view, int width, int height, const double worldOrigin[3],
  const double indexToWorld[9])
{
  if (width <= 0 || height <= 0 || !Invert3x3(indexToWorld, this->WorldToIndex))
  {
    return false;
  }
  std::copy(indexToWorld, indexToWorld + 9, this->IndexToWorld);
  this->Width = width;
  this->Height = height;
  this->Parallel = view.ParallelProjection;
  this->ClipToRange = view.ClipToRange;
  this->Near = view.ClipToRange ? view.ClippingRange[0] : 0.0;
  this->Far = view.ClipToRange ? view.ClippingRange[1] : HUGE_VAL;
  if (view.ClipToRange && !(this->Near >= 0.0 && this->Far > this->Near))
  {
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    this->Eye[k] = view.Position[k];
    this->Forward[k] = view.FocalPoint[k] - view.Position[k];
    this->WorldOrigin[k] = worldOrigin[k];
  }
  if (!Normalize(this->Forward))
  {
    return false;
  }
  // As vtkCamera::OrthogonalizeViewUp: right = forward x up, up = right x forward.
  Cross(this->Forward, view.ViewUp, this->Right);
  if (!Normalize(this->Right))
  {
    return false;
  }
  Cross(this->Right, this->Forward, this->Up);

  const double aspect = static_cast<double>(width) / height;
  if (this->Parallel)
  {
    if (!(view.ParallelScale > 0.0))
    {
      return false;
    }
    this->HalfHeight = view.ParallelScale;
    this->HalfWidth = view.ParallelScale * aspect;
  }
  else
  {
    if (!(view.ViewAngle > 0.0 && view.ViewAngle < 180.0))
    {
      return false;
    }
    const double halfAngle = std::tan(0.5 * view.ViewAngle * M_PI / 180.0);
    this->HalfHeight = view.HorizontalViewAngle ? halfAngle / aspect : halfAngle;
    this->HalfWidth = this->HalfHeight * aspect;
  }
  // Each column's u and each row's v, once: a ray then costs no division for them.
  this->ColumnU.resize(width);
  this->RowV.resize(height);
  for (int i = 0; i < width; ++i)
  {
    this->ColumnU[i] = (2.0 * (i + 0.5) / width - 1.0) * this->HalfWidth;
  }
  for (int j = 0; j < height; ++j)
  {
    this->RowV[j] = (2.0 * (j + 0.5) / height - 1.0) * this->HalfHeight;
  }
  // In perspective every ray starts at the eye: its index-space origin once, as PixelRay made it.
  const double relative[3] = { this->Eye[0] - this->WorldOrigin[0], this->Eye[1] - this->WorldOrigin[1],
    this->Eye[2] - this->WorldOrigin[2] };
  Apply(this->WorldToIndex, relative, this->EyeIndex);
  return true;
}

Ray RayCamera::PixelRay(int i, int j) const
{
  const double u = this->ColumnU[i], v = this->RowV[j];
  double start[3], direction[3];
  for (int k = 0; k < 3; ++k)
  {
    if (this->Parallel)
    {
      start[k] = this->Eye[k] + u * this->Right[k] + v * this->Up[k];
      direction[k] = this->Forward[k];
    }
    else
    {
      start[k] = this->Eye[k];
      direction[k] = this->Forward[k] + u * this->Right[k] + v * this->Up[k];
    }
  }
  Normalize(direction);
  Ray ray;
  if (this->ClipToRange)
  {
    // The planes are at distances Near and Far along Forward; along this ray they are 1/cos further.
    const double along = direction[0] * this->Forward[0] + direction[1] * this->Forward[1] +
      direction[2] * this->Forward[2];
    ray.Start = this->Near / along;
    ray.End = this->Far / along;
  } // else from the eye (0), without end (HUGE_VAL): what 0 / along and HUGE_VAL / along are

  if (this->Parallel)
  {
    const double relative[3] = { start[0] - this->WorldOrigin[0], start[1] - this->WorldOrigin[1],
      start[2] - this->WorldOrigin[2] };
    Apply(this->WorldToIndex, relative, ray.Origin);
  }
  else
  {
    for (int k = 0; k < 3; ++k) // a loop, not std::copy: GCC 12 calls memcpy for it
    {
      ray.Origin[k] = this->EyeIndex[k];
    }
  }
  Apply(this->WorldToIndex, direction, ray.Direction);
  std::copy(start, start + 3, ray.WorldOrigin);
  std::copy(direction, direction + 3, ray.WorldDirection);
  return ray;
}

void RayCamera::GetTowardsCamera(double towards[3]) const
{
  for (int k = 0; k < 3; ++k)
  {
    towards[k] = -this->Forward[k];
  }
}

void RayCamera::GetWorldToIndex(double m[9]) const
{
  std::copy(this->WorldToIndex, this->WorldToIndex + 9, m);
}

bool RayCamera::BoxImage(const double lo[3], const double hi[3], double rectangle[4]) const
{
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (int corner = 0; corner < 8; ++corner)
  {
    const double ijk[3] = { corner & 1 ? hi[0] : lo[0], corner & 2 ? hi[1] : lo[1],
      corner & 4 ? hi[2] : lo[2] };
    double pixel[2];
    if (!this->ProjectIndexPoint(ijk, pixel) || !std::isfinite(pixel[0]) || !std::isfinite(pixel[1]))
    {
      return false;
    }
    x0 = std::min(x0, pixel[0]);
    x1 = std::max(x1, pixel[0]);
    y0 = std::min(y0, pixel[1]);
    y1 = std::max(y1, pixel[1]);
  }
  rectangle[0] = x0;
  rectangle[1] = x1;
  rectangle[2] = y0;
  rectangle[3] = y1;
  return true;
}

bool RayCamera::BoxFootprint(const double lo[3], const double hi[3], int footprint[4]) const
{
  double image[4];
  if (!this->BoxImage(lo, hi, image))
  {
    return false; // a corner behind the eye: the box's image is not the hull of its corners'
  }
  // A pixel at least one pixel outside is missed however the ray's arithmetic rounds.
  const auto clamp = [](double v, int n) { return static_cast<int>(std::max(-1.0, std::min<double>(n, v))); };
  footprint[0] = clamp(std::floor(image[0]) - 1.0, this->Width);
  footprint[1] = clamp(std::ceil(image[1]) + 1.0, this->Width);
  footprint[2] = clamp(std::floor(image[2]) - 1.0, this->Height);
  footprint[3] = clamp(std::ceil(image[3]) + 1.0, this->Height);
  return true;
}

double RayCamera::BoxNearestDistance(const double lo[3], const double hi[3]) const
{
  double nearest = HUGE_VAL, scale = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    const double ijk[3] = { corner & 1 ? hi[0] : lo[0], corner & 2 ? hi[1] : lo[1],
      corner & 4 ? hi[2] : lo[2] };
    double world[3], d[3];
    Apply(this->IndexToWorld, ijk, world);
    for (int k = 0; k < 3; ++k)
    {
      d[k] = this->WorldOrigin[k] + world[k] - this->Eye[k];
      scale = std::max({ scale, std::abs(this->WorldOrigin[k]), std::abs(world[k]), std::abs(this->Eye[k]) });
    }
    nearest = std::min(nearest, Dot(d, this->Forward));
  }
  // The terms above round by about 1e-16 of the largest coordinate; a ray's own arithmetic as much.
  return nearest - 1e-9 * scale;
}

bool RayCamera::ProjectIndexPoint(const double ijk[3], double pixel[2]) const
{
  double world[3];
  Apply(this->IndexToWorld, ijk, world);
  double d[3];
  for (int k = 0; k < 3; ++k)
  {
    d[k] = this->WorldOrigin[k] + world[k] - this->Eye[k];
  }
  double u = Dot(d, this->Right), v = Dot(d, this->Up);
  if (!this->Parallel)
  {
    const double z = Dot(d, this->Forward);
    if (!(z > 0.0))
    {
      return false;
    }
    u /= z;
    v /= z;
  }
  // PixelRay's u = (2 (i + 1/2) / W - 1) HalfWidth, solved for i (and likewise j).
  pixel[0] = (u / this->HalfWidth + 1.0) * 0.5 * this->Width - 0.5;
  pixel[1] = (v / this->HalfHeight + 1.0) * 0.5 * this->Height - 0.5;
  return true;
}

} // namespace orc
