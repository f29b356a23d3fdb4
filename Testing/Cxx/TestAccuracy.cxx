// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Accuracy against references that share no code with the caster.
#include "orcRayMarcher.h"
#include "orcReferenceRenderer.h"
#include "orcTestHelpers.h"

#include "vtkMatrix3x3.h"
#include "vtkTransform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace
{

/// A volume with anisotropic spacing, an offset origin, an extent not starting at 0, and a
/// direction matrix rotated about an oblique axis: every part of the index-to-world map matters.
vtkSmartPointer<vtkImageData> MakeOrientedVolume(
  const int dims[3], const std::function<double(int, int, int)>& f)
{
  vtkSmartPointer<vtkImageData> volume = orctest::MakeVolume(dims, f);
  volume->SetExtent(2, 2 + dims[0] - 1, -3, -3 + dims[1] - 1, 5, 5 + dims[2] - 1);
  volume->SetSpacing(0.7, 1.1, 1.6);
  volume->SetOrigin(3.0, -2.0, 1.0);
  vtkNew<vtkTransform> rotation;
  rotation->RotateWXYZ(30.0, 1.0, 2.0, 0.5);
  double m[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m[3 * r + c] = rotation->GetMatrix()->GetElement(r, c);
  volume->SetDirectionMatrix(m);
  return volume;
}

vtkSmartPointer<vtkCamera> ObliqueCamera(vtkImageData* volume, bool parallel, double aspect)
{
  auto camera = vtkSmartPointer<vtkCamera>::New();
  double bounds[6];
  vtkOctreeRayCaster::ComputeWorldBounds(volume, bounds);
  vtkOctreeRayCaster::ResetCamera(camera, bounds, aspect);
  camera->Azimuth(35.0);
  camera->Elevation(25.0);
  camera->OrthogonalizeViewUp();
  camera->Roll(10.0);
  camera->SetParallelProjection(parallel);
  camera->Zoom(1.3); // the silhouette crosses the image: rays that miss, graze and cross
  camera->SetClippingRange(1e-3, 1e3);
  return camera;
}

} // namespace

TEST(Accuracy, ConstantVolumeMatchesTheClosedFormChordIntegral)
{
  const int dims[3] = { 20, 14, 9 };
  vtkSmartPointer<vtkImageData> volume = MakeOrientedVolume(dims, [](int, int, int) { return 5.0; });
  const double rgb[3] = { 0.2, 0.6, 0.9 }, alpha = 0.3, unit = 2.3;
  vtkSmartPointer<vtkVolumeProperty> property = orctest::ConstantProperty(rgb, alpha, unit);

  const int w = 61, h = 47;
  for (bool parallel : { false, true })
  {
    for (double step : { 0.37, 1.0, 2.9 })
    {
      SCOPED_TRACE(testing::Message() << (parallel ? "parallel" : "perspective") << ", step " << step);
      vtkSmartPointer<vtkCamera> camera = ObliqueCamera(volume, parallel, double(w) / h);
      const std::vector<float> image = orctest::RenderScene(volume, property, camera, w, h, step);
      ASSERT_EQ(image.size(), 4u * w * h);

      std::vector<double> exact(image.size(), 0.0);
      int hits = 0;
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
        {
          const orctest::WorldRay ray = orctest::CameraRay(camera, i, j, w, h);
          double t0, t1, o[3], d[3];
          if (!orctest::Chord(volume, ray, t0, t1, o, d))
            continue;
          ++hits;
          const double a = 1.0 - std::pow(1.0 - alpha, (t1 - t0) / unit);
          double* px = &exact[4 * (static_cast<size_t>(j) * w + i)];
          px[0] = rgb[0] * a;
          px[1] = rgb[1] * a;
          px[2] = rgb[2] * a;
          px[3] = a;
        }
      EXPECT_GT(hits, w * h / 4);
      EXPECT_LT(hits, w * h); // some rays miss
      const orctest::ImageError e = orctest::Compare(image, exact);
      std::cout << (parallel ? "parallel" : "perspective") << " step " << step
                << ": max error " << e.Max << " / 255, RMSE " << e.RMSE << "\n";
      EXPECT_LE(e.Max, 1.0);  // the bar: within 1/255
      EXPECT_LE(e.Max, 0.01); // what float32 output allows; seen: 1.6e-5
    }
  }
}

TEST(Accuracy, TheCameraClippingRangeCutsTheChordAsTheClosedFormSays)
{
  // The constant volume again, with rays clipped to a clipping range whose near plane cuts through
  // the volume and whose far plane cuts off its back: the chord integral over what is left.
  const int dims[3] = { 20, 14, 9 };
  vtkSmartPointer<vtkImageData> volume = MakeOrientedVolume(dims, [](int, int, int) { return 5.0; });
  const double white[3] = { 1, 1, 1 }, alpha = 0.3, unit = 2.3;
  vtkSmartPointer<vtkVolumeProperty> property = orctest::ConstantProperty(white, alpha, unit);
  const int w = 61, h = 47;
  for (bool parallel : { false, true })
  {
    SCOPED_TRACE(parallel ? "parallel" : "perspective");
    vtkSmartPointer<vtkCamera> camera = ObliqueCamera(volume, parallel, double(w) / h);
    const double middle = camera->GetDistance(); // the focal point, inside the volume
    camera->SetClippingRange(middle - 3.0, middle + 6.0);
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(volume);
    caster->SetVolumeProperty(property);
    caster->SetCamera(camera);
    caster->SetImageSize(w, h);
    caster->SetSampleDistance(0.37);
    caster->EarlyRayTerminationOff();
    caster->ClipToCameraRangeOn();
    const std::vector<float> image = orctest::RenderRGBA(caster);
    std::vector<double> exact(image.size(), 0.0);
    int clipped = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
      {
        const orctest::WorldRay ray = orctest::CameraRay(camera, i, j, w, h);
        double t0, t1, o[3], d[3];
        if (!orctest::Chord(volume, ray, t0, t1, o, d))
          continue;
        const double from = std::max(t0, ray.Near), to = std::min(t1, ray.Far);
        clipped += from > t0 || to < t1 ? 1 : 0;
        const double a = to > from ? 1.0 - std::pow(1.0 - alpha, (to - from) / unit) : 0.0;
        double* px = &exact[4 * (static_cast<size_t>(j) * w + i)];
        px[0] = px[1] = px[2] = px[3] = a;
      }
    EXPECT_GT(clipped, w * h / 5); // the planes cut many of the rays (seen: 698 and 672 of 2867)
    const orctest::ImageError e = orctest::Compare(image, exact);
    std::cout << (parallel ? "parallel" : "perspective") << ", clipped: max error " << e.Max
              << " / 255\n";
    EXPECT_LE(e.Max, 0.01);
    // Off, the same camera renders the whole chord: brighter where the planes cut.
    caster->ClipToCameraRangeOff();
    const std::vector<float> whole = orctest::RenderRGBA(caster);
    double gained = 0;
    for (size_t k = 3; k < whole.size(); k += 4)
      gained += whole[k] - image[k];
    EXPECT_GT(gained / (w * h), 0.02); // seen: 0.032 and 0.028
  }
}

TEST(Accuracy, SmoothFieldConvergesToFloat64QuadratureAtSecondOrder)
{
  const int dims[3] = { 24, 20, 16 };
  vtkSmartPointer<vtkImageData> volume = MakeOrientedVolume(dims, [](int i, int j, int k) {
    return 0.5 + 0.25 * std::sin(0.31 * i + 0.2 * j) + 0.25 * std::cos(0.27 * k - 0.15 * i);
  });
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, 0.1, 0.2, 0.9);
  color->AddRGBPoint(0.5, 0.9, 0.4, 0.1);
  color->AddRGBPoint(1.0, 1.0, 1.0, 0.8);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(0.35, 0.0);
  opacity->AddPoint(0.7, 0.25);
  opacity->AddPoint(1.0, 0.6);
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->SetScalarOpacityUnitDistance(1.5);

  const int w = 40, h = 32;
  vtkSmartPointer<vtkCamera> camera = ObliqueCamera(volume, false, double(w) / h);
  const double voxel = 0.7; // smallest spacing
  const std::vector<double> reference =
    orctest::RenderReference(volume, property, camera, w, h, voxel / 64.0);

  std::vector<double> errors;
  for (double fraction : { 1.0, 0.5, 0.25, 0.125 })
  {
    const orctest::ImageError e =
      orctest::Compare(orctest::RenderScene(volume, property, camera, w, h, fraction * voxel), reference);
    std::cout << "step " << fraction << " voxel: RMSE " << e.RMSE << ", max " << e.Max << " / 255\n";
    errors.push_back(e.RMSE);
  }
  for (size_t k = 1; k < errors.size(); ++k)
  {
    const double order = std::log2(errors[k - 1] / errors[k]);
    std::cout << "observed order " << order << "\n";
    // Each sample stands for the middle of its interval (the midpoint rule): second order.
    EXPECT_GT(order, 1.7) << "the error must fall as the square of the step";
    EXPECT_LT(order, 2.3) << "faster than second order: the reference is not fine enough";
  }
  EXPECT_LT(errors.back(), 0.25);
}

TEST(Accuracy, OneComparisonFinishesExactlyTheRaysThatTheTerminationRuleFinishes)
{
  // The march tests "T <= bound" (orc::FinishingTransmittance) where the rule is "1 - T reaches the
  // termination opacity, or T is 0": both must stop every ray at the same sample. Tried at the
  // bound and its neighbouring doubles, where rounding decides, and at random transmittances, for
  // the default threshold, thresholds near 0 and 1, and those that only T == 0 or every T meets.
  const double thresholds[] = { 0.998046875, 0.95, 0.5, 1e-300, 0.0, -0.5, 1.0, 1.0 - 1e-16, 2.0,
    std::nextafter(1.0, 0.0) };
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const double threshold : thresholds)
  {
    const double bound = orc::FinishingTransmittance(threshold);
    const auto rule = [threshold](double t) { return 1.0 - t >= threshold || !(t > 0.0); };
    std::vector<double> tried = { 0.0, std::numeric_limits<double>::denorm_min(), 1e-300, 1.0,
      bound, std::nextafter(bound, 0.0), std::nextafter(bound, 2.0), 1.0 - threshold };
    for (int i = 0; i < 20000; ++i)
    {
      tried.push_back(unit(random));
      tried.push_back(std::ldexp(unit(random), -static_cast<int>(random() % 60)));
    }
    for (const double t : tried)
    {
      if (t >= 0.0 && t <= 1.0)
      {
        ASSERT_EQ(!(t > bound), rule(t)) << "T = " << t << ", threshold " << threshold;
      }
    }
  }
  EXPECT_EQ(orc::FinishingTransmittance(2.0), 0.0); // no early termination: only T == 0
}

TEST(Accuracy, EarlyTerminationStaysWithinItsBound)
{
  // A ray stops once its opacity reaches the threshold A, so what it leaves out is at most its
  // transmittance then, 1 - A, times a colour of at most 1: every channel of the float image is
  // within 1 - A of the image without early termination (the default A = 1 - 2^-9 keeps that under
  // half a level of 255). On the real CT head with the skin-and-bone transfer function, whose rays
  // cross long translucent stretches before they stop.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  property->GetScalarOpacity(0)->AddPoint(-500, 0.0);
  property->GetScalarOpacity(0)->AddPoint(-100, 0.05); // a skin
  property->GetScalarOpacity(0)->AddPoint(100, 0.0);
  const auto render = [&](bool early, double threshold, double* terminated) {
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(head);
    caster->SetVolumeProperty(property);
    caster->SetImageSize(96, 96);
    caster->SetEarlyRayTermination(early);
    caster->SetEarlyRayTerminationThreshold(threshold);
    std::vector<float> image = orctest::RenderRGBA(caster);
    if (terminated)
    {
      *terminated = orctest::Statistic(caster, "EarlyTerminations");
    }
    return image;
  };
  const std::vector<float> whole = render(false, 1.0, nullptr);
  for (const double threshold : { 0.5, 0.9, 0.99, 1.0 - 1.0 / 512 })
  {
    double terminated = 0;
    const std::vector<float> early = render(true, threshold, &terminated);
    ASSERT_EQ(early.size(), whole.size());
    double worst = 0;
    for (std::size_t k = 0; k < whole.size(); ++k)
    {
      worst = std::max(worst, std::fabs(double(early[k]) - double(whole[k])));
    }
    std::cout << "termination at opacity " << threshold << ": " << terminated
              << " rays stopped early, largest difference " << worst << " (bound " << 1 - threshold << ")\n";
    EXPECT_GT(terminated, 100);
    EXPECT_LE(worst, (1 - threshold) * (1 + 1e-6) + 1e-7); // the float image's own rounding on top
    if (threshold < 0.95)
    {
      EXPECT_GT(worst, 0.1 * (1 - threshold)) << "the bound should be near what is seen, or the test says little";
    }
  }
}
