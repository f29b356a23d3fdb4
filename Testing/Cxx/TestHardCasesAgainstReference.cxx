// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Hard cases whose answer has no closed form, each against the float64 reference renderer at a very
// fine step (orcReferenceRenderer.h: its own rays, index maps, trilinear interpolation and transfer
// function evaluation; no code shared with the caster): spacing of 0.3 x 0.3 x 5, the rotated
// direction matrix of a real volume, an opacity spike narrower than the step, and a step in opacity.
#include "orcReferenceRenderer.h"
#include "orcTestHelpers.h"

#include "vtkMatrix3x3.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <initializer_list>

namespace
{

vtkSmartPointer<vtkVolumeProperty> RampProperty(double lo, double hi, double unitDistance)
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(lo, 0.2, 0.3, 1.0);
  color->AddRGBPoint(hi, 1.0, 0.8, 0.3);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(lo, 0.0);
  opacity->AddPoint(lo + 0.3 * (hi - lo), 0.0);
  opacity->AddPoint(hi, 0.5);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->SetScalarOpacityUnitDistance(unitDistance);
  return property;
}

/// A volume whose value is its x index (a linear ramp), and rays that run along x through it: the
/// value along each ray then sweeps every value of the ramp, at one value unit per voxel.
struct Ramp
{
  vtkSmartPointer<vtkImageData> Volume;
  vtkSmartPointer<vtkCamera> Camera;
  int Width = 9, Height = 7;
  Ramp()
  {
    const int dims[3] = { 64, 8, 8 };
    this->Volume = orctest::MakeVolume(dims, [](int i, int, int) { return double(i); });
    this->Camera = vtkSmartPointer<vtkCamera>::New();
    this->Camera->SetPosition(-40, 3.3, 3.6); // a little off axis: rays cross the ramp obliquely
    this->Camera->SetFocalPoint(32, 3.6, 3.4);
    this->Camera->SetViewAngle(4);
  }
  /// Colour from `first` at value 0 to `last` at 63, opacity through (value, opacity) points.
  static vtkSmartPointer<vtkVolumeProperty> Property(const std::array<double, 3>& first,
    const std::array<double, 3>& last, std::initializer_list<std::array<double, 2>> opacityPoints,
    double unitDistance)
  {
    vtkNew<vtkColorTransferFunction> color;
    color->AddRGBPoint(0, first[0], first[1], first[2]);
    color->AddRGBPoint(63, last[0], last[1], last[2]);
    vtkNew<vtkPiecewiseFunction> opacity;
    for (const auto& point : opacityPoints)
    {
      opacity->AddPoint(point[0], point[1]);
    }
    auto property = vtkSmartPointer<vtkVolumeProperty>::New();
    property->SetColor(color);
    property->SetScalarOpacity(opacity);
    property->SetScalarOpacityUnitDistance(unitDistance);
    return property;
  }
};

} // namespace

TEST(HardCasesAgainstReference, StronglyAnisotropicSpacing)
{
  // Voxels 0.3 x 0.3 x 5 world units: steps are fractions of the smallest spacing, so a step crosses
  // a z voxel in dozens of samples; the error must still fall as the square of the step.
  const int dims[3] = { 28, 24, 9 };
  vtkSmartPointer<vtkImageData> volume = orctest::MakeVolume(dims, [](int i, int j, int k) {
    return 0.5 + 0.25 * std::sin(0.31 * i + 0.2 * j) + 0.25 * std::cos(0.9 * k - 0.15 * i);
  });
  volume->SetSpacing(0.3, 0.3, 5.0);
  vtkSmartPointer<vtkVolumeProperty> property = RampProperty(0.0, 1.0, 2.0);
  const int w = 32, h = 24;
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(volume, 40, 30, double(w) / h);
  const std::vector<double> reference = orctest::RenderReference(volume, property, camera, w, h, 0.3 / 64);
  std::vector<double> errors;
  for (double fraction : { 1.0, 0.5, 0.25 })
  {
    const orctest::ImageError e = orctest::Compare(orctest::RenderScene(volume, property, camera, w, h, 0.3 * fraction), reference);
    std::cout << "0.3 x 0.3 x 5, step " << fraction << " x 0.3: RMSE " << e.RMSE << ", max " << e.Max << " / 255\n";
    errors.push_back(e.RMSE);
  }
  for (size_t k = 1; k < errors.size(); ++k)
  {
    const double order = std::log2(errors[k - 1] / errors[k]);
    std::cout << "observed order " << order << "\n";
    EXPECT_GT(order, 1.7);
    EXPECT_LT(order, 2.3);
  }
  EXPECT_LT(errors.back(), 0.01); // seen: 0.0018
}

TEST(HardCasesAgainstReference, RotatedDirectionMatrixOfARealVolume)
{
  // VTK's headsq: 64 x 64 x 93 shorts, spacing 3.2 x 3.2 x 1.5, its direction matrix a rotation by 30
  // degrees about z. The same volume with the rotation dropped is the control: it must be far off,
  // or this test could not tell whether the direction matrix is honoured.
  vtkSmartPointer<vtkImageData> headsq = orctest::ReadDataset("headsq");
  if (!headsq)
  {
    GTEST_SKIP() << "headsq not fetched (Data/fetch_data.py headsq)";
  }
  ASSERT_GT(std::fabs(headsq->GetDirectionMatrix()->GetElement(0, 1)), 0.1) << "headsq has lost its rotation";
  vtkSmartPointer<vtkVolumeProperty> property = RampProperty(500, 3926, 20.0);
  const int w = 40, h = 40;
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(headsq, 25, 15, 1.0);
  const std::vector<double> reference = orctest::RenderReference(headsq, property, camera, w, h, 1.5 / 16);
  const orctest::ImageError e = orctest::Compare(orctest::RenderScene(headsq, property, camera, w, h, 1.5 / 4), reference);
  std::cout << "headsq, step 1/4 of 1.5: RMSE " << e.RMSE << ", max " << e.Max << " / 255\n";
  EXPECT_LT(e.RMSE, 0.05); // seen: 0.0021
  EXPECT_LT(e.Max, 0.5);

  vtkNew<vtkImageData> unrotated;
  unrotated->ShallowCopy(headsq);
  unrotated->SetDirectionMatrix(1, 0, 0, 0, 1, 0, 0, 0, 1);
  const orctest::ImageError control = orctest::Compare(orctest::RenderScene(unrotated, property, camera, w, h, 1.5 / 4), reference);
  std::cout << "headsq without its rotation (the control): RMSE " << control.RMSE << " / 255\n";
  EXPECT_GT(control.RMSE, 10 * e.RMSE + 2.0);
}

TEST(HardCasesAgainstReference, AnOpacitySpikeNarrowerThanTheStep)
{
  // Opacity 0 but for a triangle 0.1 value units wide (0.1 voxel along the ramp) peaking at 0.9 with a
  // short unit distance: a thin, strongly absorbing layer. Sampling converges to it once the step is
  // finer than the layer; a step of one voxel straddles it, and the error is then at most the
  // layer's own opacity (what a point sample can miss). Preintegration would keep it at coarse steps.
  Ramp ramp;
  vtkSmartPointer<vtkVolumeProperty> property = ramp.Property(
    { 1, 0.6, 0.2 }, { 1, 0.6, 0.2 }, { { 0, 0 }, { 30.32, 0 }, { 30.37, 0.9 }, { 30.42, 0 }, { 63, 0 } }, 0.05);
  const std::vector<double> reference =
    orctest::RenderReference(ramp.Volume, property, ramp.Camera, ramp.Width, ramp.Height, 1.0 / 1024);
  double layer = 0; // the layer's opacity, largest over the rays
  for (size_t p = 3; p < reference.size(); p += 4)
  {
    layer = std::max(layer, 255 * reference[p]);
  }
  std::cout << "the layer's opacity: " << layer << " / 255\n";
  ASSERT_GT(layer, 100.0) << "the spike must matter";
  double previous = 1e300;
  for (double step : { 1.0, 0.25, 1.0 / 64, 1.0 / 256 })
  {
    // A table fine enough to hold the spike (4096 entries over 63 value units would not).
    const orctest::ImageError e =
      orctest::Compare(orctest::RenderScene(ramp.Volume, property, ramp.Camera, ramp.Width, ramp.Height, step, 1 << 17), reference);
    std::cout << "spike, step " << step << " voxel: RMSE " << e.RMSE << ", max " << e.Max << " / 255\n";
    EXPECT_LE(e.Max, layer + 1.0);
    if (step < 0.05)
    {
      EXPECT_LT(e.RMSE, previous) << "finer than the layer, the error must fall with the step";
      EXPECT_LT(e.Max, step < 0.01 ? 2.0 : 12.0);
      previous = e.RMSE;
    }
  }
}

TEST(HardCasesAgainstReference, AStepInOpacity)
{
  // Opacity jumps from 0 to 0.4 at value 20.5 (not at a sample): the sample whose interval holds the
  // jump takes all or none of it, so the error is at most one interval's opacity; the rest of the
  // ray is smooth. (The reference's own error at the jump is one of its intervals, 0.016 / 255.)
  Ramp ramp;
  vtkSmartPointer<vtkVolumeProperty> property = ramp.Property(
    { 0.3, 0.9, 0.4 }, { 0.9, 0.3, 0.4 }, { { 0, 0 }, { 20.5, 0 }, { 20.50001, 0.4 }, { 63, 0.4 } }, 8.0);
  const std::vector<double> reference =
    orctest::RenderReference(ramp.Volume, property, ramp.Camera, ramp.Width, ramp.Height, 1.0 / 1024);
  for (double step : { 1.0, 0.5, 0.25, 0.125 })
  {
    const orctest::ImageError e =
      orctest::Compare(orctest::RenderScene(ramp.Volume, property, ramp.Camera, ramp.Width, ramp.Height, step, 1 << 17), reference);
    const double oneInterval = 255 * (1 - std::pow(1 - 0.4, step / 8.0));
    std::cout << "opacity step, step " << step << " voxel: RMSE " << e.RMSE << ", max " << e.Max
              << " / 255 (one interval's opacity: " << oneInterval << ")\n";
    EXPECT_LE(e.Max, oneInterval + 0.05);
    EXPECT_LT(e.RMSE, step < 0.75 ? 0.1 : 1.5);
  }
}
