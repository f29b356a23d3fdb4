// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Rendering to an error bound (vtkOctreeRayCaster::MaximumError, orc::NodeSteps, orc::NodeStepMarcher):
// the field's slope bounds that the steps rest on, against finite differences of an independent
// trilinear interpolation; the bound on the real CT head against the float64 reference renderer
// (orcReferenceRenderer.h) at 1/8 voxel; the same image on any number of threads; steps that follow
// the data; and clear errors for the settings it does not take.
#include "orcNodeSteps.h"
#include "orcReferenceRenderer.h"
#include "orcTestHelpers.h"

#include "vtkCommand.h"
#include "vtkExecutive.h"

#include <functional>
#include <string>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace
{

/// The caster on `volume` with the CT bone transfer function and early termination as by default.
vtkSmartPointer<vtkOctreeRayCaster> BoundedCaster(vtkImageData* volume, vtkVolumeProperty* property,
  vtkCamera* camera, int w, int h, double maximumError)
{
  auto caster = vtkSmartPointer<vtkOctreeRayCaster>::New();
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(w, h);
  caster->SetMaximumError(maximumError);
  return caster;
}

/// Keeps the first error a caster (or its executive) reports.
class FirstError : public vtkCommand
{
public:
  static FirstError* New() { return new FirstError; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    if (this->Message.empty())
    {
      this->Message = static_cast<const char*>(data);
    }
  }
  std::string Message;
};

} // namespace

TEST(MaximumError, LeafSlopesBoundTheTrilinearFieldAlongAnyRay)
{
  // A noisy volume with a sharp step: along random rays, the trilinear field (written out again here)
  // changes no faster per unit of world length than the bound G of the leaves the ray is in.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-30.0, 30.0);
  const int dims[3] = { 20, 17, 13 };
  std::vector<double> values(dims[0] * dims[1] * dims[2]);
  for (size_t k = 0; k < values.size(); ++k)
  {
    values[k] = noise(rng) + ((k % dims[0]) > 9 ? 1000.0 : 0.0);
  }
  orc::MinMaxOctree octree;
  octree.Initialize(dims, 4);
  octree.ComputeLeaves(values.data(), 0, octree.GetLevel(0).Dims[2]);
  orc::NodeSteps steps;
  steps.InitializeSlopes(octree);
  steps.ComputeSlopes(values.data(), 0, octree.GetLevel(0).Dims[2]);
  const double spacing[3] = { 0.7, 1.3, 2.0 };
  const auto at = [&](const double p[3]) {
    int c[3];
    double f[3];
    for (int a = 0; a < 3; ++a)
    {
      c[a] = std::min(static_cast<int>(p[a]), dims[a] - 2);
      f[a] = p[a] - c[a];
    }
    double v = 0;
    for (int corner = 0; corner < 8; ++corner)
    {
      const int i = c[0] + (corner & 1), j = c[1] + ((corner >> 1) & 1), k = c[2] + (corner >> 2);
      const double w = ((corner & 1) ? f[0] : 1 - f[0]) * (((corner >> 1) & 1) ? f[1] : 1 - f[1]) *
        ((corner >> 2) ? f[2] : 1 - f[2]);
      v += w * values[(static_cast<size_t>(k) * dims[1] + j) * dims[0] + i];
    }
    return v;
  };
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial)
  {
    double p[3], d[3], length = 0;
    for (int a = 0; a < 3; ++a)
    {
      p[a] = unit(rng) * (dims[a] - 1.001);
      d[a] = unit(rng) - 0.5;
      length += d[a] * d[a] * spacing[a] * spacing[a];
    }
    length = std::sqrt(length); // world length of the index step d
    const double h = 1e-4;
    double q[3];
    for (int a = 0; a < 3; ++a)
    {
      q[a] = p[a] + h * d[a];
    }
    int leafOf[2][3];
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      inside = inside && q[a] >= 0 && q[a] <= dims[a] - 1;
      leafOf[0][a] = std::min(static_cast<int>(p[a]), dims[a] - 2) / 4;
      leafOf[1][a] = std::min(static_cast<int>(q[a]), dims[a] - 2) / 4;
    }
    if (!inside || !std::equal(leafOf[0], leafOf[0] + 3, leafOf[1]))
    {
      continue;
    }
    const orc::MinMaxOctree::Level& leaves = octree.GetLevel(0);
    const size_t leaf = leaves.Index(leafOf[0][0], leafOf[0][1], leafOf[0][2]);
    double bound = 0;
    for (int a = 0; a < 3; ++a)
    {
      const double g = steps.GetDifference(leaf, a) / spacing[a];
      bound += g * g;
    }
    bound = std::sqrt(bound);
    const double rate = std::fabs(at(q) - at(p)) / (h * length);
    EXPECT_LE(rate, bound * (1 + 1e-6) + 1e-6) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(MaximumError, TheBoundHoldsOnTheCTHeadAgainstAFloat64Reference)
{
  // The test: on the real CT head, against a float64 render at 1/8 voxel, 99.9 % of the
  // pixel channels are within E and none is beyond 2E.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  if (!head)
  {
    GTEST_SKIP() << "cthead not fetched (Data/fetch_data.py cthead)";
  }
  const double voxel = head->GetSpacing()[0];
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  property->SetScalarOpacityUnitDistance(voxel);
  const int w = 160, h = 160;
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(head, 20, 10, 1.0);
  const std::vector<double> reference = orctest::RenderReference(head, property, camera, w, h, voxel / 8);
  for (const auto& [leaf, e] : { std::pair<int, double>(8, 0.04), { 8, 0.01 }, { 4, 0.04 } })
  {
    vtkSmartPointer<vtkOctreeRayCaster> caster = BoundedCaster(head, property, camera, w, h, e);
    caster->SetLeafSize(leaf);
    const std::vector<float> image = orctest::RenderRGBA(caster);
    ASSERT_EQ(image.size(), reference.size());
    size_t within = 0, beyond = 0;
    double worst = 0;
    for (size_t k = 0; k < image.size(); ++k)
    {
      const double error = std::fabs(image[k] - reference[k]);
      within += error <= e ? 1 : 0;
      beyond += error > 2 * e ? 1 : 0;
      worst = std::max(worst, error);
    }
    const double share = double(within) / image.size();
    std::cout << "leaf " << leaf << ", E " << e << ": " << 100 * share << " % within E, " << beyond << " beyond 2E, largest "
              << worst << ", " << orctest::Statistic(caster, "Samples") << " samples\n";
    EXPECT_GE(share, 0.999);
    EXPECT_EQ(beyond, 0u);
    EXPECT_GT(orctest::PixelsWithOpacityAbove(image, 0.5f), w * h / 10); // the head is there
  }
}

TEST(MaximumError, StepsFollowTheDataAndTheError)
{
  // A smooth ramp with a sharp step: the leaves at the step get shorter steps than the smooth ones,
  // a smaller error gives shorter steps, and a transfer function constant over the values (opacity
  // the same everywhere) the longest.
  const int dims[3] = { 64, 16, 16 };
  vtkSmartPointer<vtkImageData> volume =
    orctest::MakeVolume(dims, [](int i, int, int) { return i < 40 ? 2.0 * i : 200.0 + i; });
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0, 1, 1, 1);
  color->AddRGBPoint(300, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0.0);
  opacity->AddPoint(300, 0.3);
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(volume, 30, 20, 1.0);
  const auto leaves = [&](double e) {
    vtkSmartPointer<vtkOctreeRayCaster> caster = BoundedCaster(volume, property, camera, 16, 16, e);
    caster->SetLeafSize(8);
    caster->Update();
    vtkDataArray* levels = caster->GetOutput()->GetFieldData()->GetArray("NodeStepLeaves");
    std::vector<double> counts;
    for (vtkIdType l = 0; levels && l < levels->GetNumberOfTuples(); ++l)
    {
      counts.push_back(levels->GetTuple1(l));
    }
    return counts;
  };
  const auto used = [](double c) { return c > 0; };
  const auto finest = [&](const std::vector<double>& counts) {
    return static_cast<int>(std::find_if(counts.begin(), counts.end(), used) - counts.begin());
  };
  const auto coarsest = [&](const std::vector<double>& counts) {
    return static_cast<int>(counts.rend() - std::find_if(counts.rbegin(), counts.rend(), used)) - 1;
  };
  const auto mean = [](const std::vector<double>& counts) {
    double sum = 0, n = 0;
    for (size_t l = 0; l < counts.size(); ++l)
    {
      sum += l * counts[l];
      n += counts[l];
    }
    return sum / n;
  };
  const std::vector<double> coarse = leaves(0.05), fine = leaves(0.005);
  ASSERT_EQ(coarse.size(), static_cast<size_t>(orc::NodeSteps::Levels));
  EXPECT_LT(finest(coarse), coarsest(coarse)); // the step's leaves finer than the ramp's
  EXPECT_LT(finest(fine), finest(coarse));     // a smaller error: shorter steps
  EXPECT_LT(mean(fine), mean(coarse) - 1.0);

  opacity->RemoveAllPoints();
  opacity->AddPoint(0, 0.2);
  opacity->AddPoint(300, 0.2);
  const std::vector<double> constant = leaves(0.005);
  EXPECT_EQ(finest(constant), orc::NodeSteps::Levels - 1);
}

TEST(MaximumError, SameImageOnAnyNumberOfThreadsAndInAnyPixelOrder)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  if (!head)
  {
    GTEST_SKIP() << "cthead not fetched (Data/fetch_data.py cthead)";
  }
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(head, 200, -15, 1.0);
  std::vector<float> images[3];
  for (int run = 0; run < 3; ++run)
  {
    vtkSmartPointer<vtkOctreeRayCaster> caster = BoundedCaster(head, property, camera, 80, 64, 0.02);
    caster->SetNumberOfThreads(run == 0 ? 1 : 2);
    caster->SetPixelOrder(run == 2 ? vtkOctreeRayCaster::SCANLINE : vtkOctreeRayCaster::HILBERT);
    caster->SetSegmentLength(run == 2 ? 37 : 256);
    images[run] = orctest::RenderRGBA(caster);
  }
  orctest::ExpectBitIdentical(images[0], images[1], "1 and 2 threads");
  orctest::ExpectBitIdentical(images[0], images[2], "Hilbert order and scan lines");
  EXPECT_GT(orctest::PixelsWithOpacityAbove(images[0], 0.5f), 80 * 64 / 10);
}

TEST(MaximumError, SettingsItDoesNotTakeAreClearErrors)
{
  const int dims[3] = { 8, 8, 8 };
  vtkSmartPointer<vtkImageData> volume =
    orctest::MakeVolume(dims, [](int i, int j, int k) { return double(i + j + k); });
  const double white[3] = { 1, 1, 1 };
  vtkSmartPointer<vtkVolumeProperty> property = orctest::ConstantProperty(white, 0.1, 1.0);
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(volume, 0, 0, 1.0);
  const auto errorOf = [&](const std::function<void(vtkOctreeRayCaster*)>& configure) {
    vtkSmartPointer<vtkOctreeRayCaster> caster = BoundedCaster(volume, property, camera, 8, 8, 0.01);
    configure(caster);
    vtkNew<FirstError> error;
    caster->AddObserver(vtkCommand::ErrorEvent, error);
    caster->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, error);
    caster->Update();
    return error->Message;
  };
  const std::string withoutOctree = errorOf([](vtkOctreeRayCaster* c) { c->SetLeafSize(0); });
  EXPECT_NE(withoutOctree.find("needs the octree"), std::string::npos) << withoutOctree;
  const std::string preintegrated = errorOf([](vtkOctreeRayCaster* c) { c->PreIntegrationOn(); });
  EXPECT_NE(preintegrated.find("PreIntegration"), std::string::npos) << preintegrated;
  EXPECT_EQ(errorOf([](vtkOctreeRayCaster*) {}), "");
  // The projections read one sample per value and take the SampleDistance: no error.
  EXPECT_EQ(errorOf([](vtkOctreeRayCaster* c) { c->SetBlendModeToMaximumIntensity(); }), "");
}
