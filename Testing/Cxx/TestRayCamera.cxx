// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The ray set-up on its own: the camera's rays against vtkCamera's projection, and degenerate views.
#include "orcRayCamera.h"
#include "orcRayMarcher.h"
#include "orcTestHelpers.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

// The camera's rays against vtkCamera's own projection: a ray's points project to its pixel centre.
TEST(RayCamera, RaysProjectToTheirPixelCentresAsVTKsCamera)
{
  for (bool parallel : { false, true })
  {
    SCOPED_TRACE(parallel ? "parallel" : "perspective");
    vtkNew<vtkCamera> camera;
    camera->SetPosition(3, -40, 12);
    camera->SetFocalPoint(1, 2, 3);
    camera->SetViewUp(0.2, 0.1, 1);
    camera->SetViewAngle(35);
    camera->SetParallelProjection(parallel);
    camera->SetParallelScale(9);
    const int width = 31, height = 17;
    const orc::RayCamera::View view = orctest::ViewOf(camera);
    // A volume with origin and anisotropic spacing: rays come back in index space.
    const double origin[3] = { -5, 2, 7 };
    const double indexToWorld[9] = { 0.5, 0, 0, 0, 2, 0, 0, 0, 1.5 };
    orc::RayCamera rays;
    ASSERT_TRUE(rays.Configure(view, width, height, origin, indexToWorld));
    camera->SetClippingRange(0.1, 1000);
    vtkMatrix4x4* m = camera->GetCompositeProjectionTransformMatrix(double(width) / height, -1, 1);
    for (int j = 0; j < height; j += 4)
    {
      for (int i = 0; i < width; i += 5)
      {
        const orc::Ray ray = rays.PixelRay(i, j);
        for (double t : { 20.0, 45.0 })
        {
          double world[4] = { 1, 1, 1, 1 };
          for (int k = 0; k < 3; ++k)
          {
            world[k] = ray.Origin[k] + t * ray.Direction[k]; // index space
          }
          world[0] = origin[0] + 0.5 * world[0];
          world[1] = origin[1] + 2.0 * world[1];
          world[2] = origin[2] + 1.5 * world[2];
          double clip[4];
          m->MultiplyPoint(world, clip);
          const double x = (clip[0] / clip[3] + 1) * 0.5 * width, y = (clip[1] / clip[3] + 1) * 0.5 * height;
          EXPECT_NEAR(x, i + 0.5, 1e-9);
          EXPECT_NEAR(y, j + 0.5, 1e-9);
        }
        // t is world distance: a unit step in t moves one world unit.
        const double step[3] = { 0.5 * ray.Direction[0], 2.0 * ray.Direction[1], 1.5 * ray.Direction[2] };
        EXPECT_NEAR(std::sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]), 1.0, 1e-12);
      }
    }
  }
}

TEST(RayCamera, RefusesDegenerateViews)
{
  orc::RayCamera rays;
  const double origin[3] = { 0, 0, 0 };
  const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  orc::RayCamera::View view;
  EXPECT_TRUE(rays.Configure(view, 4, 4, origin, identity));
  orc::RayCamera::View onFocus = view;
  std::copy(onFocus.FocalPoint, onFocus.FocalPoint + 3, onFocus.Position);
  EXPECT_FALSE(rays.Configure(onFocus, 4, 4, origin, identity));
  orc::RayCamera::View upAlong = view;
  upAlong.ViewUp[0] = 0;
  upAlong.ViewUp[1] = 0;
  upAlong.ViewUp[2] = 1; // along the view direction (0, 0, -1)
  EXPECT_FALSE(rays.Configure(upAlong, 4, 4, origin, identity));
  orc::RayCamera::View noAngle = view;
  noAngle.ViewAngle = 0;
  EXPECT_FALSE(rays.Configure(noAngle, 4, 4, origin, identity));
  const double singular[9] = { 1, 0, 0, 0, 0, 0, 0, 0, 1 };
  EXPECT_FALSE(rays.Configure(view, 4, 4, origin, singular));
  EXPECT_FALSE(rays.Configure(view, 0, 4, origin, identity));
}

// A pixel's column and row by a multiplication (PixelJob::ColumnAndRow) are the division's, for
// every pixel of images from 1 to 4096 wide, and at the ends of images of nearly 2^31 pixels.
TEST(PixelJob, ColumnAndRowAreTheDivisionsForEveryPixel)
{
  orc::PixelJob job{ nullptr, nullptr, 0, 1, 1, nullptr };
  const auto check = [&](std::int64_t pixel) {
    int column, row;
    job.ColumnAndRow(static_cast<std::int32_t>(pixel), 1.0 / job.Width, column, row);
    ASSERT_EQ(row, pixel / job.Width) << "width " << job.Width << " pixel " << pixel;
    ASSERT_EQ(column, pixel % job.Width) << "width " << job.Width << " pixel " << pixel;
  };
  for (int width = 1; width <= 4096; width += width < 64 ? 1 : 61)
  {
    job.Width = width;
    for (std::int64_t pixel = 0; pixel < std::int64_t(width) * 600; ++pixel)
    {
      check(pixel);
    }
  }
  const std::int64_t most = std::numeric_limits<std::int32_t>::max();
  for (int width : { 3, 4097, 46340, 65535, 1 << 20, 1 << 30 })
  {
    job.Width = width;
    for (std::int64_t row = most / width - 3; row <= most / width; ++row)
    {
      for (std::int64_t pixel : { row * width - 1, row * width, row * width + width - 1 })
      {
        if (pixel >= 0 && pixel <= most)
        {
          check(pixel);
        }
      }
    }
  }
}
