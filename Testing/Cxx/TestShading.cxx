// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Shading (orcShading.h): an opaque sphere against the closed form of its diffuse lighting, with
// isotropic and anisotropic spacing, and a shaded real CT head that stays bit for bit the same with
// the octree on or off and on any number of threads.
#include "orcTestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace
{

constexpr double Radius = 24.0;   // world units
constexpr double Centre = 32.0;   // the sphere's centre, on every axis
constexpr int ImageSide = 128;
constexpr double HalfView = 1.25 * Radius; // the parallel scale

/// s = distance from the sphere's centre (world), sampled on [0, 64]^3 with the given spacing.
vtkSmartPointer<vtkImageData> DistanceVolume(const double spacing[3], int type = VTK_FLOAT)
{
  int dims[3];
  for (int k = 0; k < 3; ++k)
  {
    dims[k] = static_cast<int>(std::lround(64.0 / spacing[k])) + 1;
  }
  vtkSmartPointer<vtkImageData> volume = orctest::MakeVolume(dims, [&](int i, int j, int k) {
    const double x = i * spacing[0] - Centre, y = j * spacing[1] - Centre, z = k * spacing[2] - Centre;
    return std::sqrt(x * x + y * y + z * z);
  }, type);
  volume->SetSpacing(spacing[0], spacing[1], spacing[2]);
  return volume;
}

/// White, opaque inside the sphere (s < Radius), empty outside; Ka 0.2, Kd 0.8, Ks 0.
vtkSmartPointer<vtkVolumeProperty> LitSphereProperty()
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, 1, 1, 1);
  color->AddRGBPoint(64.0, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 1.0);
  opacity->AddPoint(Radius, 1.0);
  opacity->AddPoint(Radius + 0.02, 0.0);
  opacity->AddPoint(64.0, 0.0);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->ShadeOn();
  property->SetAmbient(0.2);
  property->SetDiffuse(0.8);
  property->SetSpecular(0.0);
  return property;
}

/// The sphere seen along -z in parallel projection: every pixel's float RGBA.
std::vector<float> RenderSphere(vtkImageData* volume, vtkVolumeProperty* property)
{
  vtkNew<vtkCamera> camera;
  camera->SetPosition(Centre, Centre, Centre + 200.0);
  camera->SetFocalPoint(Centre, Centre, Centre);
  camera->SetViewUp(0, 1, 0);
  camera->ParallelProjectionOn();
  camera->SetParallelScale(HalfView);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(ImageSide, ImageSide);
  caster->SetSampleDistance(0.1);
  return orctest::RenderRGBA(caster);
}

void ExpectLitLikeTheClosedForm(const double spacing[3], int type = VTK_FLOAT)
{
  vtkSmartPointer<vtkImageData> volume = DistanceVolume(spacing, type);
  vtkSmartPointer<vtkVolumeProperty> property = LitSphereProperty();
  const std::vector<float> rgba = RenderSphere(volume, property);
  ASSERT_EQ(rgba.size(), 4u * ImageSide * ImageSide);
  double sum = 0.0, worst = 0.0;
  int counted = 0;
  for (int j = 0; j < ImageSide; ++j)
  {
    for (int i = 0; i < ImageSide; ++i)
    {
      // Pixel centres, as world offsets from the sphere's axis, over the sphere's radius.
      const double u = (2.0 * (i + 0.5) / ImageSide - 1.0) * HalfView / Radius;
      const double v = (2.0 * (j + 0.5) / ImageSide - 1.0) * HalfView / Radius;
      const double rho2 = u * u + v * v;
      if (rho2 >= 0.81)
      {
        continue;
      }
      const double expected = 0.2 + 0.8 * std::sqrt(1.0 - rho2);
      const float* pixel = &rgba[4 * (static_cast<std::size_t>(j) * ImageSide + i)];
      // Opaque: the ray ran to the early termination's opacity. Colour is premultiplied.
      EXPECT_GE(pixel[3], 0.998) << "pixel " << i << ", " << j << " is not opaque";
      const double error = std::fabs(pixel[0] / pixel[3] - expected);
      sum += error;
      worst = std::max(worst, error);
      ++counted;
    }
  }
  const double mean = sum / counted;
  std::cout << "lit sphere, spacing " << spacing[0] << " x " << spacing[1] << " x " << spacing[2]
            << ": " << counted << " pixels, mean error " << 255.0 * mean << " / 255, max "
            << 255.0 * worst << " / 255\n";
  EXPECT_LE(mean, 3.0 / 255.0);
  EXPECT_LE(worst, 12.0 / 255.0);
}

} // namespace

TEST(Shading, OpaqueSphereMatchesTheClosedFormOfItsDiffuseLighting)
{
  const double unit[3] = { 1.0, 1.0, 1.0 };
  ExpectLitLikeTheClosedForm(unit);
}

TEST(Shading, AnisotropicSpacingLightsTheWorldNormal)
{
  // In index space this sphere is an ellipsoid: only the world-space normal lights it as a sphere.
  const double spacing[3] = { 0.5, 1.0, 2.0 };
  ExpectLitLikeTheClosedForm(spacing);
}

TEST(Shading, DoubleVoxelsAreLitInDoublePrecisionAlike)
{
  // Doubles are lit as they are composited, in double precision; floats in the classifier's lanes.
  const double spacing[3] = { 0.5, 1.0, 2.0 };
  ExpectLitLikeTheClosedForm(spacing, VTK_DOUBLE);
}

TEST(Shading, ShadeOffIsTheFlatImage)
{
  // The flat image's colour is the transfer function's: white, 1 over the whole disc.
  const double unit[3] = { 1.0, 1.0, 1.0 };
  vtkSmartPointer<vtkImageData> volume = DistanceVolume(unit);
  vtkSmartPointer<vtkVolumeProperty> property = LitSphereProperty();
  property->ShadeOff();
  const std::vector<float> rgba = RenderSphere(volume, property);
  const std::size_t centre = 4 * (static_cast<std::size_t>(ImageSide / 2) * ImageSide + ImageSide / 2);
  EXPECT_NEAR(rgba[centre], 1.0, 1e-6);
  // And lit, the centre of the disc faces the light: Ka + Kd = 1, nearly.
  property->ShadeOn();
  const std::vector<float> lit = RenderSphere(volume, property);
  EXPECT_NEAR(lit[centre], 1.0, 2e-3);
  EXPECT_LT(lit[4 * (static_cast<std::size_t>(ImageSide / 2) * ImageSide + ImageSide / 2 + 45)],
    rgba[4 * (static_cast<std::size_t>(ImageSide / 2) * ImageSide + ImageSide / 2 + 45)] - 0.1)
    << "near the rim, a lit sphere is darker than a flat one";
}

TEST(Shading, ShadedCTHeadIsTheSameWithOrWithoutTheOctreeAndOnAnyThreads)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  property->ShadeOn(); // VTK's default coefficients, specular included
  std::vector<float> images[3];
  const int leaves[3] = { 0, 8, 8 }, threads[3] = { 1, 1, 2 };
  for (int r = 0; r < 3; ++r)
  {
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(head);
    caster->SetVolumeProperty(property);
    caster->SetImageSize(96, 96);
    caster->SetLeafSize(leaves[r]);
    caster->SetNumberOfThreads(threads[r]);
    images[r] = orctest::RenderRGBA(caster);
    ASSERT_EQ(images[r].size(), 4u * 96 * 96);
  }
  EXPECT_EQ(0, std::memcmp(images[0].data(), images[1].data(), images[0].size() * sizeof(float)))
    << "octree on and off differ";
  EXPECT_EQ(0, std::memcmp(images[1].data(), images[2].data(), images[1].size() * sizeof(float)))
    << "one and two threads differ";
  // And shading changed the picture (the flat render differs).
  property->ShadeOff();
  vtkNew<vtkOctreeRayCaster> flat;
  flat->SetInputData(head);
  flat->SetVolumeProperty(property);
  flat->SetImageSize(96, 96);
  EXPECT_NE(0, std::memcmp(images[1].data(), orctest::RenderRGBA(flat).data(), images[1].size() * sizeof(float)));
}
