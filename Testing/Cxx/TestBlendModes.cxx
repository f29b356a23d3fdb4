// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The intensity projections (BlendMode): maximum, minimum and average against their closed forms on a
// volume whose values along each ray are known exactly, and the same with the octree on or off, on
// any number of threads, on the real CT head.
#include "orcTestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace
{

constexpr int Side = 32; // cells across x and y; the image is Side x Side, one pixel per cell

/// s = f(x, y) g(z): f = 10 + x + 2y, g = 1 on z in [8, 12], 0.5 outside [4, 16], linear between.
/// Both are linear between voxels, so the trilinear field is exactly f g along every ray.
double Shape(int z)
{
  if (z >= 8 && z <= 12)
    return 1.0;
  if (z <= 4 || z >= 16)
    return 0.5;
  return z < 8 ? 0.5 + 0.125 * (z - 4) : 1.0 - 0.125 * (z - 12);
}

vtkSmartPointer<vtkImageData> ProfileVolume()
{
  const int dims[3] = { Side + 1, Side + 1, 21 };
  return orctest::MakeVolume(dims, [](int i, int j, int k) { return (10.0 + i + 2.0 * j) * Shape(k); });
}

/// White, opacity v / 120: a pixel's opacity tells the value the projection found.
vtkSmartPointer<vtkVolumeProperty> RampProperty()
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, 1, 1, 1);
  color->AddRGBPoint(120.0, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(120.0, 1.0);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  return property;
}

/// Looking down -z in parallel projection: pixel (i, j)'s ray runs through (i + 1/2, j + 1/2).
std::vector<float> Project(vtkImageData* volume, vtkVolumeProperty* property, int mode, int leaf = 8,
  int threads = 0, int size = Side)
{
  vtkNew<vtkCamera> camera;
  camera->SetPosition(Side / 2.0, Side / 2.0, 100.0);
  camera->SetFocalPoint(Side / 2.0, Side / 2.0, 10.0);
  camera->SetViewUp(0, 1, 0);
  camera->ParallelProjectionOn();
  camera->SetParallelScale(Side / 2.0);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(size, size);
  caster->SetSampleDistance(0.5); // intervals end on the voxel planes: the average is exact
  caster->SetBlendMode(mode);
  caster->SetLeafSize(leaf);
  caster->SetNumberOfThreads(threads);
  return orctest::RenderRGBA(caster);
}

void ExpectProjection(int mode, double factor)
{
  vtkSmartPointer<vtkImageData> volume = ProfileVolume();
  vtkSmartPointer<vtkVolumeProperty> property = RampProperty();
  const std::vector<float> rgba = Project(volume, property, mode);
  ASSERT_EQ(rgba.size(), 4u * Side * Side);
  double worst = 0.0;
  for (int j = 0; j < Side; ++j)
  {
    for (int i = 0; i < Side; ++i)
    {
      const double value = factor * (10.0 + (i + 0.5) + 2.0 * (j + 0.5));
      const float* pixel = &rgba[4 * (static_cast<std::size_t>(j) * Side + i)];
      worst = std::max(worst, std::fabs(pixel[3] - value / 120.0));
      EXPECT_FLOAT_EQ(pixel[0], pixel[3]); // white, premultiplied
    }
  }
  std::cout << "blend mode " << mode << ": largest opacity error " << worst << "\n";
  EXPECT_LE(worst, 1e-5);
}

} // namespace

TEST(BlendModes, MaximumIntensityIsTheLargestValueAlongEachRay)
{
  ExpectProjection(vtkOctreeRayCaster::MAXIMUM_INTENSITY_BLEND, 1.0);
}

TEST(BlendModes, MinimumIntensityIsTheSmallestValueAlongEachRay)
{
  ExpectProjection(vtkOctreeRayCaster::MINIMUM_INTENSITY_BLEND, 0.5);
}

TEST(BlendModes, AverageIntensityIsTheChordsMeanValue)
{
  // The mean of g over [0, 20]: (2 + 3 + 4 + 3 + 2) / 20 = 0.7.
  ExpectProjection(vtkOctreeRayCaster::AVERAGE_INTENSITY_BLEND, 0.7);
}

TEST(BlendModes, CompositeIsTheDefaultAndDiffers)
{
  vtkNew<vtkOctreeRayCaster> caster;
  EXPECT_EQ(caster->GetBlendMode(), vtkOctreeRayCaster::COMPOSITE_BLEND);
  vtkSmartPointer<vtkImageData> volume = ProfileVolume();
  vtkSmartPointer<vtkVolumeProperty> property = RampProperty();
  const std::vector<float> composite = Project(volume, property, vtkOctreeRayCaster::COMPOSITE_BLEND);
  const std::vector<float> maximum = Project(volume, property, vtkOctreeRayCaster::MAXIMUM_INTENSITY_BLEND);
  EXPECT_NE(0, std::memcmp(composite.data(), maximum.data(), composite.size() * sizeof(float)));
}

TEST(BlendModes, ProjectionsOfTheCTHeadAreTheSameWithOrWithoutTheOctreeAndOnAnyThreads)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  property->ShadeOn(); // projections are not lit: this must change nothing
  for (int mode : { vtkOctreeRayCaster::MAXIMUM_INTENSITY_BLEND, vtkOctreeRayCaster::MINIMUM_INTENSITY_BLEND,
         vtkOctreeRayCaster::AVERAGE_INTENSITY_BLEND })
  {
    SCOPED_TRACE(testing::Message() << "blend mode " << mode);
    std::vector<float> images[3];
    double skipped = 0;
    const int leaves[3] = { 0, 8, 8 }, threads[3] = { 1, 1, 2 };
    for (int r = 0; r < 3; ++r)
    {
      vtkNew<vtkOctreeRayCaster> caster;
      caster->SetInputData(head);
      caster->SetVolumeProperty(property);
      caster->SetImageSize(80, 80);
      caster->SetBlendMode(mode);
      caster->SetLeafSize(leaves[r]);
      caster->SetNumberOfThreads(threads[r]);
      images[r] = orctest::RenderRGBA(caster);
      ASSERT_EQ(images[r].size(), 4u * 80 * 80);
      if (r == 1)
      {
        skipped = orctest::Statistic(caster, "TransparentNodesSkipped");
      }
    }
    EXPECT_EQ(0, std::memcmp(images[0].data(), images[1].data(), images[0].size() * sizeof(float)))
      << "octree on and off differ";
    EXPECT_EQ(0, std::memcmp(images[1].data(), images[2].data(), images[1].size() * sizeof(float)))
      << "one and two threads differ";
    if (mode != vtkOctreeRayCaster::AVERAGE_INTENSITY_BLEND)
    {
      EXPECT_GT(skipped, 0) << "the octree skipped nothing";
    }
  }
}
