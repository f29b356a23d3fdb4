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
  return true;
}

Ray RayCamera::PixelRay(int i, int j) const
{
  const double u = (2.0 * (i + 0.5) / this->Width - 1.0) * this->HalfWidth;
  const double v = (2.0 * (j + 0.5) / this->Height - 1.0) * this->HalfHeight;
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
  // The planes are at distances Near and Far along Forward; along this ray they are 1/cos further.
  const double along = direction[0] * this->Forward[0] + direction[1] * this->Forward[1] +
    direction[2] * this->Forward[2];
  ray.Start = this->Near / along;
  ray.End = this->Far / along;
  double relative[3] = { start[0] - this->WorldOrigin[0], start[1] - this->WorldOrigin[1],
    start[2] - this->WorldOrigin[2] };
  Apply(this->WorldToIndex, relative, ray.Origin);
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
