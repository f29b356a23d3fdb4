// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Preintegrated classification (vtkOctreeRayCaster::PreIntegration): a spike of opacity narrower than
// a voxel on a linear ramp against its closed form, where a step of one voxel integrated whole beats
// point samples four times as dense; on the real CT head, a narrow band of the transfer function at a
// coarse step closer to a fine render than point sampling at that step; and the image the same bit
// for bit with the octree on or off, any leaf size, threads and early termination.
#include "orcReferenceRenderer.h" // for CameraRay
#include "orcTestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace
{

/// A volume whose value is its x index, 64 x 8 x 8, and a camera whose rays run close to +x through
/// it, entering at x = 0 and crossing every value up to 63 (as in TestHardCasesAgainstReference).
struct Ramp
{
  vtkSmartPointer<vtkImageData> Volume;
  vtkNew<vtkCamera> Camera;
  static constexpr int Width = 9, Height = 7;
  Ramp()
  {
    const int dims[3] = { 64, 8, 8 };
    this->Volume = orctest::MakeVolume(dims, [](int i, int, int) { return double(i); });
    this->Camera->SetPosition(-40, 3.3, 3.6);
    this->Camera->SetFocalPoint(32, 3.6, 3.4);
    this->Camera->SetViewAngle(4);
  }
};

// The spike: opacity per unit distance rising linearly from 0 at Centre - HalfWidth to Peak at Centre
// and back to 0, over a tenth of a value unit (a tenth of a voxel along the ramp); one colour.
constexpr double Centre = 30.37, HalfWidth = 0.05, Peak = 0.9, UnitDistance = 0.05;
constexpr double Colour[3] = { 1.0, 0.6, 0.2 };

vtkSmartPointer<vtkVolumeProperty> SpikeProperty()
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0, Colour[0], Colour[1], Colour[2]);
  color->AddRGBPoint(63, Colour[0], Colour[1], Colour[2]);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0);
  opacity->AddPoint(Centre - HalfWidth, 0);
  opacity->AddPoint(Centre, Peak);
  opacity->AddPoint(Centre + HalfWidth, 0);
  opacity->AddPoint(63, 0);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->SetScalarOpacityUnitDistance(UnitDistance);
  return property;
}

/**
 * The spike's closed form along a ray whose unit direction has x component dx: the value grows by dx
 * per unit of distance, so the optical depth is the integral of tau = -ln(1 - alpha(s)) / u over the
 * spike, divided by dx. On each side alpha is linear in s, and the integral of -ln(1 - a) from 0 to
 * p is (1 - p) ln(1 - p) + p.
 */
double SpikeOpacity(double dx)
{
  const double perSide = HalfWidth / Peak * ((1.0 - Peak) * std::log1p(-Peak) + Peak);
  return -std::expm1(-2.0 * perSide / UnitDistance / dx);
}

std::vector<float> Render(vtkImageData* volume, vtkVolumeProperty* property, vtkCamera* camera, int w,
  int h, double step, bool preintegrate, int leaf = 8, int threads = 0, bool early = true,
  int tableSize = 4096)
{
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(w, h);
  if (step > 0)
  {
    caster->SetSampleDistance(step);
  }
  caster->SetPreIntegration(preintegrate);
  caster->SetLeafSize(leaf);
  caster->SetNumberOfThreads(threads);
  caster->SetEarlyRayTermination(early);
  caster->SetTransferFunctionTableSize(tableSize);
  return orctest::RenderRGBA(caster);
}

/// The largest difference, in levels of 255, of any channel from the closed form.
double LargestErrorFromTheClosedForm(const Ramp& ramp, const std::vector<float>& rgba)
{
  double largest = 0;
  for (int j = 0; j < Ramp::Height; ++j)
    for (int i = 0; i < Ramp::Width; ++i)
    {
      const orctest::WorldRay ray = orctest::CameraRay(ramp.Camera, i, j, Ramp::Width, Ramp::Height);
      const double alpha = SpikeOpacity(ray.Direction[0]);
      const float* pixel = &rgba[4 * (static_cast<size_t>(j) * Ramp::Width + i)];
      for (int c = 0; c < 4; ++c)
      {
        const double expected = c < 3 ? alpha * Colour[c] : alpha;
        largest = std::max(largest, 255.0 * std::abs(pixel[c] - expected));
      }
    }
  return largest;
}

double PSNR(const std::vector<float>& a, const std::vector<float>& b)
{
  double squared = 0;
  for (size_t k = 0; k < a.size(); ++k)
  {
    squared += (a[k] - b[k]) * (a[k] - b[k]);
  }
  return 10.0 * std::log10(1.0 / std::max(squared / a.size(), 1e-30));
}

} // namespace

TEST(Preintegration, ASpikeNarrowerThanAVoxelAgainstItsClosedForm)
{
  Ramp ramp;
  vtkSmartPointer<vtkVolumeProperty> property = SpikeProperty();
  const double layer = 255.0 * SpikeOpacity(1.0);
  std::cout << "the spike's opacity along x: " << layer << " / 255\n";
  ASSERT_GT(layer, 150.0) << "the spike must matter";
  // A table fine enough to hold the spike, for both: what differs is how a step takes it.
  const int table = 1 << 17;
  const double sampled = LargestErrorFromTheClosedForm(
    ramp, Render(ramp.Volume, property, ramp.Camera, Ramp::Width, Ramp::Height, 0.25, false, 8, 0, false, table));
  double preintegrated = 0;
  for (double step : { 1.0, 2.0, 0.37 })
  {
    const double e = LargestErrorFromTheClosedForm(ramp,
      Render(ramp.Volume, property, ramp.Camera, Ramp::Width, Ramp::Height, step, true, 8, 0, false, table));
    std::cout << "preintegrated at step " << step << ": largest error " << e << " / 255\n";
    preintegrated = step == 1.0 ? e : preintegrated;
    EXPECT_LE(e, 2.0) << "step " << step;
  }
  std::cout << "point samples at step 1/4: largest error " << sampled << " / 255\n";
  EXPECT_LT(preintegrated, sampled);
  // The default table (4096 entries over 63 value units, the spike across 6 of them) is close too.
  const double coarseTable = LargestErrorFromTheClosedForm(
    ramp, Render(ramp.Volume, property, ramp.Camera, Ramp::Width, Ramp::Height, 1.0, true, 8, 0, false));
  std::cout << "preintegrated at step 1 with 4096 entries: largest error " << coarseTable << " / 255\n";
  EXPECT_LE(coarseTable, 6.0);
}

TEST(Preintegration, ANarrowBandOfTheCTHeadAtACoarseStepIsCloserToAFineRender)
{
  // A transfer function that picks one thin shell of the head (opacity in a band 30 units wide
  // around 500): point samples a step apart slice it into rings; intervals integrated whole keep it.
  // (Where the data, not the transfer function, is thinner than the step, as bone under the
  // ct-bone ramp at 2 voxels, intervals integrated from their ends miss it as their ends do: then
  // point sampling at the middle is as good. Both converge to the same image.)
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(-1024, 0.9, 0.8, 0.6);
  color->AddRGBPoint(3071, 0.9, 0.8, 0.6);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(-1024, 0);
  opacity->AddPoint(485, 0);
  opacity->AddPoint(500, 0.8);
  opacity->AddPoint(515, 0);
  opacity->AddPoint(3071, 0);
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(head, 30, 10, 1.0);
  const double voxel = 0.9570312;
  const std::vector<float> fine = Render(head, property, camera, 96, 96, voxel / 16, false, 8, 0, false);
  EXPECT_GT(orctest::PixelsWithOpacityAbove(fine, 0.3f), 96 * 96 / 20) << "the band is seen";
  EXPECT_GT(PSNR(Render(head, property, camera, 96, 96, voxel / 16, true, 8, 0, false), fine), 35.0)
    << "both converge to the same image";
  for (double steps : { 1.0, 2.0 })
  {
    const double sampled = PSNR(Render(head, property, camera, 96, 96, steps * voxel, false, 8, 0, false), fine);
    const double preintegrated =
      PSNR(Render(head, property, camera, 96, 96, steps * voxel, true, 8, 0, false), fine);
    std::cout << "CT head band at " << steps << " voxels: point samples " << sampled
              << " dB, preintegrated " << preintegrated << " dB against 1/16 voxel\n";
    EXPECT_GT(preintegrated, sampled + 3.0);
  }
}

TEST(Preintegration, SameImageWithOrWithoutTheOctreeOnAnyThreadsOnTheCTHead)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (bool shade : { false, true })
  {
    property->SetShade(shade);
    for (double step : { 0.0, 2.5 })
    {
      vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(head, 20, 10, 80.0 / 64.0);
      for (bool early : { true, false })
      {
        SCOPED_TRACE(testing::Message() << "shade " << shade << " step " << step << " early " << early);
        const std::vector<float> plain = Render(head, property, camera, 80, 64, step, true, 0, 1, early);
        EXPECT_GT(orctest::PixelsWithOpacityAbove(plain, 0.5f), 80 * 64 / 10);
        for (int leaf : { 2, 8 })
        {
          orctest::ExpectBitIdentical(plain, Render(head, property, camera, 80, 64, step, true, leaf, 2, early), "octree");
        }
      }
    }
  }
  property->SetShade(false);
}
