// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * A deliberately plain float64 volume renderer for the accuracy tests. It shares no code with the
 * caster: its rays come from vtkCamera's own projection matrix, points go to index space through
 * vtkImageData::TransformPhysicalPointToContinuousIndex, trilinear interpolation is written out
 * again, and the transfer function is evaluated by VTK at every sample (no table). It composites
 * the emission-absorption integral with a uniform fine step h: each interval of length l takes
 * opacity 1 - (1 - alpha)^(l / u) at its middle, which converges to the integral as h -> 0.
 */
#ifndef orcReferenceRenderer_h
#define orcReferenceRenderer_h

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace orctest
{

/// World-space ray through the centre of pixel (i, j), by unprojecting with vtkCamera's matrices.
struct WorldRay
{
  double Origin[3], Direction[3];
  double Near = 0, Far = 0; // distances from Origin to the camera's near and far planes along the ray
};

inline WorldRay CameraRay(vtkCamera* camera, int i, int j, int w, int h)
{
  vtkMatrix4x4* m = camera->GetCompositeProjectionTransformMatrix(double(w) / h, -1, 1);
  vtkNew<vtkMatrix4x4> inverse;
  vtkMatrix4x4::Invert(m, inverse);
  const double x = 2.0 * (i + 0.5) / w - 1.0, y = 2.0 * (j + 0.5) / h - 1.0;
  double nearPoint[4] = { x, y, -1, 1 }, farPoint[4] = { x, y, 1, 1 };
  inverse->MultiplyPoint(nearPoint, nearPoint);
  inverse->MultiplyPoint(farPoint, farPoint);
  WorldRay ray;
  double length = 0;
  for (int k = 0; k < 3; ++k)
  {
    nearPoint[k] /= nearPoint[3];
    farPoint[k] /= farPoint[3];
    ray.Direction[k] = farPoint[k] - nearPoint[k];
    length += ray.Direction[k] * ray.Direction[k];
  }
  length = std::sqrt(length);
  for (int k = 0; k < 3; ++k)
  {
    ray.Direction[k] /= length;
    // Start at the camera (perspective) or on the plane through it (parallel).
    ray.Origin[k] = camera->GetParallelProjection()
      ? nearPoint[k] - camera->GetClippingRange()[0] * ray.Direction[k]
      : camera->GetPosition()[k];
  }
  for (int k = 0; k < 3; ++k)
  {
    ray.Near += (nearPoint[k] - ray.Origin[k]) * ray.Direction[k];
    ray.Far += (farPoint[k] - ray.Origin[k]) * ray.Direction[k];
  }
  return ray;
}

/// The ray's chord [t0, t1] (world distance, t >= 0) through the volume's box; false if it misses.
inline bool Chord(vtkImageData* volume, const WorldRay& ray, double& t0, double& t1, double o[3],
  double d[3])
{
  double tip[3] = { ray.Origin[0] + ray.Direction[0], ray.Origin[1] + ray.Direction[1],
    ray.Origin[2] + ray.Direction[2] };
  double e[3];
  volume->TransformPhysicalPointToContinuousIndex(const_cast<double*>(ray.Origin), o);
  volume->TransformPhysicalPointToContinuousIndex(tip, e);
  int extent[6];
  volume->GetExtent(extent);
  t0 = 0;
  t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k)
  {
    d[k] = e[k] - o[k];
    const double lo = extent[2 * k], hi = extent[2 * k + 1];
    if (std::fabs(d[k]) < 1e-300)
    {
      if (o[k] < lo || o[k] > hi)
        return false;
      continue;
    }
    double a = (lo - o[k]) / d[k], b = (hi - o[k]) / d[k];
    if (a > b)
      std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 > t0;
}

inline double Trilinear(vtkImageData* volume, const double p[3])
{
  int extent[6];
  volume->GetExtent(extent);
  vtkDataArray* s = volume->GetPointData()->GetScalars();
  int i[3];
  double f[3];
  for (int k = 0; k < 3; ++k)
  {
    const double x = p[k] - extent[2 * k];
    i[k] = std::min(std::max(static_cast<int>(std::floor(x)), 0), extent[2 * k + 1] - extent[2 * k] - 1);
    f[k] = x - i[k];
  }
  const int nx = extent[1] - extent[0] + 1, ny = extent[3] - extent[2] + 1;
  double value = 0;
  for (int c = 0; c < 8; ++c)
  {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
    value += w * s->GetTuple1((static_cast<vtkIdType>(i[2] + dz) * ny + i[1] + dy) * nx + i[0] + dx);
  }
  return value;
}

/// Render premultiplied RGBA, 4 doubles per pixel, with step h (world units).
inline std::vector<double> RenderReference(
  vtkImageData* volume, vtkVolumeProperty* property, vtkCamera* camera, int w, int h, double step)
{
  std::vector<double> image(4 * static_cast<size_t>(w) * h, 0.0);
  vtkColorTransferFunction* color = property->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* opacity = property->GetScalarOpacity(0);
  const double u = property->GetScalarOpacityUnitDistance(0);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
    {
      const WorldRay ray = CameraRay(camera, i, j, w, h);
      double t0, t1, o[3], d[3];
      if (!Chord(volume, ray, t0, t1, o, d))
        continue;
      double C[3] = { 0, 0, 0 }, T = 1;
      for (double a = t0; a < t1; a += step)
      {
        const double l = std::min(step, t1 - a), t = a + 0.5 * l;
        const double p[3] = { o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2] };
        const double v = Trilinear(volume, p);
        const double alpha = 1 - std::pow(1 - std::min(1.0, opacity->GetValue(v)), l / u);
        double rgb[3];
        color->GetColor(v, rgb);
        for (int c = 0; c < 3; ++c)
          C[c] += T * alpha * rgb[c];
        T *= 1 - alpha;
      }
      double* px = &image[4 * (static_cast<size_t>(j) * w + i)];
      px[0] = C[0];
      px[1] = C[1];
      px[2] = C[2];
      px[3] = 1 - T;
    }
  return image;
}

/// Root-mean-square and maximum difference on the 0..255 scale over all channels.
struct ImageError
{
  double RMSE = 0, Max = 0;
};

template <typename A, typename B>
ImageError Compare(const std::vector<A>& a, const std::vector<B>& b)
{
  ImageError e;
  double sum = 0;
  for (size_t k = 0; k < a.size(); ++k)
  {
    const double diff = 255.0 * std::fabs(double(a[k]) - double(b[k]));
    sum += diff * diff;
    e.Max = std::max(e.Max, diff);
  }
  e.RMSE = std::sqrt(sum / a.size());
  return e;
}

} // namespace orctest

#endif
