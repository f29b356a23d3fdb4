// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Gradient opacity (vtkVolumeProperty's): the factor of |grad s| against closed forms on ramps, the
// identity of a factor of 1, and a conservative octree (the same image with it on or off, and more
// skipped) on the real CT head, shaded.
#include "orcTestHelpers.h"

#include "orcTransferFunctionTable.h"

#include "vtkMatrix4x4.h"

#include <cmath>
#include <cstring>

namespace
{

// A ramp along x, s = Slope i (index), spacing Spacing along x: |grad s| = Slope / Spacing in the
// world everywhere (central differences of a linear function are exact, one-sided ones too).
constexpr double Slope = 2.0, Spacing = 0.5, Alpha = 0.2, UnitDistance = 4.0, Step = 0.25;
const double Color[3] = { 0.9, 0.6, 0.3 };

vtkSmartPointer<vtkImageData> Ramp(const std::function<double(int)>& along = nullptr)
{
  const int dims[3] = { 33, 9, 17 };
  vtkSmartPointer<vtkImageData> ramp =
    orctest::MakeVolume(dims, [&](int i, int, int) { return along ? along(i) : Slope * i; });
  ramp->SetSpacing(Spacing, 1.0, 1.0);
  return ramp;
}

/// One colour and opacity for every scalar, and the gradient opacity if one is given.
vtkSmartPointer<vtkVolumeProperty> RampProperty(vtkPiecewiseFunction* gradient)
{
  vtkSmartPointer<vtkVolumeProperty> property = orctest::ConstantProperty(Color, Alpha, UnitDistance);
  if (gradient)
  {
    property->SetGradientOpacity(gradient);
  }
  return property;
}

/// A parallel view down z through the ramp's 16 units of depth: 64 whole steps of 1/4.
vtkSmartPointer<vtkOctreeRayCaster> RampScene(vtkImageData* ramp, vtkVolumeProperty* property)
{
  vtkNew<vtkCamera> camera;
  camera->ParallelProjectionOn();
  camera->SetPosition(8, 4, 40);
  camera->SetFocalPoint(8, 4, 0);
  camera->SetViewUp(0, 1, 0);
  camera->SetParallelScale(4.5);
  auto caster = vtkSmartPointer<vtkOctreeRayCaster>::New();
  caster->SetInputData(ramp);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(32, 18);
  caster->SetSampleDistance(Step);
  caster->EarlyRayTerminationOff();
  return caster;
}

/// The ramp for i < 12, constant beyond: |grad s| = 4 on the ramp, 0 from i = 13 on.
double RampThenFlat(int i)
{
  return Slope * std::min(i, 12);
}

/**
 * The ramp that turns flat, with leaves of 4 and a gradient opacity of `flat` up to |grad s| = 0.5
 * and `steep` from 1 on.
 */
vtkSmartPointer<vtkOctreeRayCaster> RampThenFlatScene(double flat, double steep)
{
  vtkNew<vtkPiecewiseFunction> gradient;
  gradient->AddPoint(0.0, flat);
  gradient->AddPoint(0.5, flat);
  gradient->AddPoint(1.0, steep);
  gradient->AddPoint(100.0, steep);
  vtkSmartPointer<vtkOctreeRayCaster> caster = RampScene(Ramp(RampThenFlat), RampProperty(gradient));
  caster->SetLeafSize(4);
  return caster;
}

/// The pixel of a ray through 64 samples of opacity f alpha', alpha' = 1 - (1 - alpha)^(step / u).
void ExpectRampPixel(const float* p, double factor)
{
  const double corrected = 1.0 - std::pow(1.0 - Alpha, Step / UnitDistance);
  const double t = std::pow(1.0 - factor * corrected, 16.0 / Step);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(p[c], (1.0 - t) * Color[c], 2e-5);
  }
  EXPECT_NEAR(p[3], 1.0 - t, 2e-5);
}

} // namespace

TEST(GradientOpacity, ItsFactorAtTheRampsGradientScalesEverySample)
{
  // |grad s| = 4 everywhere: a factor of 0.35 there makes each sample's opacity 0.35 alpha' (the
  // function is flat around 4, where its table interpolates it exactly).
  vtkNew<vtkPiecewiseFunction> gradient;
  gradient->AddPoint(0.0, 1.0);
  gradient->AddPoint(0.5 * Slope / Spacing, 0.35);
  gradient->AddPoint(100.0, 0.35);
  vtkSmartPointer<vtkOctreeRayCaster> caster = RampScene(Ramp(), RampProperty(gradient));
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  ASSERT_EQ(rgba.size(), 4u * 32 * 18);
  for (int i : { 3, 16, 28 })
  {
    SCOPED_TRACE(testing::Message() << "pixel column " << i);
    ExpectRampPixel(&rgba[4 * (9 * 32 + i)], 0.35);
  }
  // Without it, the factor is 1.
  caster->SetVolumeProperty(RampProperty(nullptr));
  ExpectRampPixel(&orctest::RenderRGBA(caster)[4 * (9 * 32 + 16)], 1.0);
}

TEST(GradientOpacity, FlatPartsVanishAndTheOctreeSkipsThem)
{
  // The ramp that turns flat (|grad s| = 0 from i = 13 on): a factor of 0 at 0 empties the flat
  // part, exactly, and its nodes are transparent by their gradients though not by their scalars.
  vtkSmartPointer<vtkOctreeRayCaster> caster = RampThenFlatScene(0.0, 1.0);
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  ExpectRampPixel(&rgba[4 * (9 * 32 + 3)], 1.0); // x = 1.1: on the ramp, factor 1
  for (int i : { 24, 28, 31 })                    // x >= 11.6: i >= 23, flat
  {
    EXPECT_EQ(rgba[4 * (9 * 32 + i) + 3], 0.0f) << "pixel column " << i;
  }
  // The octree leaves the flat part out: its nodes are skipped by the walk, or the rays that meet
  // nothing else are not cast (orc::PixelEntryBounds).
  const double skipped = orctest::Statistic(caster, "TransparentNodesSkipped");
  const double samples = orctest::Statistic(caster, "Samples");
  const double rays = orctest::Statistic(caster, "Rays");
  caster->SetLeafSize(0);
  const std::vector<float> everything = orctest::RenderRGBA(caster);
  ASSERT_EQ(everything.size(), rgba.size());
  EXPECT_EQ(0, std::memcmp(everything.data(), rgba.data(), rgba.size() * sizeof(float)));
  EXPECT_LT(samples, 0.7 * orctest::Statistic(caster, "Samples"));
  EXPECT_GT(skipped + (orctest::Statistic(caster, "Rays") - rays), 0.0);
}

TEST(GradientOpacity, SteepPartsVanishAndTheOctreeSkipsThemByTheGradientsLowerBound)
{
  // The same volume, with the factor the other way: 1 where flat, 0 from |grad s| = 1 on. The
  // ramp's nodes, whose voxels' x differences are all positive, are transparent by their lower bound.
  vtkSmartPointer<vtkOctreeRayCaster> caster = RampThenFlatScene(1.0, 0.0);
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  EXPECT_EQ(rgba[4 * (9 * 32 + 3) + 3], 0.0f); // on the ramp: gone
  ExpectRampPixel(&rgba[4 * (9 * 32 + 28)], 1.0); // flat: factor 1
  const double samples = orctest::Statistic(caster, "Samples");
  caster->SetLeafSize(0);
  const std::vector<float> everything = orctest::RenderRGBA(caster);
  ASSERT_EQ(everything.size(), rgba.size());
  EXPECT_EQ(0, std::memcmp(everything.data(), rgba.data(), rgba.size() * sizeof(float)));
  EXPECT_LT(samples, 0.85 * orctest::Statistic(caster, "Samples"));

  // With y spacing 1/4 (the smallest axis, so the table's top stays), then stretched 8 times along
  // x by the volume's matrix, the ramp's gradient is 0.5 in the world: its factor is 1 and it shows
  // again. The nodes' bounds must be taken to the world anew (the octree itself is kept), or a stale
  // lower bound would still skip the ramp.
  vtkSmartPointer<vtkImageData> thin = Ramp(RampThenFlat);
  thin->SetSpacing(Spacing, 0.25, 1.0);
  caster->SetInputData(thin);
  caster->SetLeafSize(4);
  caster->Update();
  vtkNew<vtkMatrix4x4> stretch;
  stretch->SetElement(0, 0, 8.0);
  caster->SetVolumeMatrix(stretch);
  caster->SetImageSize(64, 64);
  caster->GetCamera()->SetParallelScale(64.0); // 2 units a pixel: row 32 is y = 1.5, x = 1 .. 127
  caster->GetCamera()->SetPosition(64, 0.5, 40);
  caster->GetCamera()->SetFocalPoint(64, 0.5, 0);
  const std::vector<float> stretched = orctest::RenderRGBA(caster);
  EXPECT_EQ(orctest::Statistic(caster, "OctreeBuildSeconds"), 0.0);
  caster->SetLeafSize(0);
  const std::vector<float> stretchedEverything = orctest::RenderRGBA(caster);
  ASSERT_EQ(stretched.size(), stretchedEverything.size());
  EXPECT_EQ(0, std::memcmp(stretched.data(), stretchedEverything.data(), stretched.size() * sizeof(float)));
  int shown = 0;
  for (int i = 0; i < 64; ++i)
  {
    shown += stretched[4 * (32 * 64 + i) + 3] > 0.0f ? 1 : 0;
  }
  EXPECT_EQ(shown, 64) << "the stretched ramp must show, and the flat part beside it";
}

TEST(GradientOpacity, AFactorOfOneIsTheImageWithoutIt)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn();
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(head);
  caster->SetVolumeProperty(bone);
  caster->SetImageSize(96, 96);
  const std::vector<float> without = orctest::RenderRGBA(caster);
  vtkNew<vtkPiecewiseFunction> one;
  one->AddPoint(0.0, 1.0);
  one->AddPoint(1.0, 1.0);
  bone->SetGradientOpacity(one);
  const std::vector<float> with = orctest::RenderRGBA(caster);
  ASSERT_EQ(with.size(), without.size());
  EXPECT_EQ(0, std::memcmp(with.data(), without.data(), with.size() * sizeof(float)));
  bone->DisableGradientOpacityOn(); // and a disabled one is not applied either
  one->AddPoint(0.5, 0.0);
  const std::vector<float> disabled = orctest::RenderRGBA(caster);
  EXPECT_EQ(0, std::memcmp(disabled.data(), without.data(), with.size() * sizeof(float)));
}

TEST(GradientOpacity, ShadedCTHeadIsTheSameWithOrWithoutTheOctreeAndSkipsMore)
{
  // Opacity only where the density changes fast (surfaces), none in homogeneous tissue, and the
  // other way round (interiors, skipped by their gradients' lower bound): with early termination
  // off, the octree on or off, any leaf size and threads give the same image, and the octree skips
  // nodes that the scalar transfer function alone would march.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn();
  vtkNew<vtkPiecewiseFunction> surfaces, interiors;
  surfaces->AddPoint(0.0, 0.0);
  surfaces->AddPoint(60.0, 0.0);
  surfaces->AddPoint(300.0, 1.0);
  interiors->AddPoint(0.0, 1.0);
  interiors->AddPoint(30.0, 1.0);
  interiors->AddPoint(150.0, 0.0);
  const auto render = [&](vtkPiecewiseFunction* gradient, int leaf, int threads, double& samples) {
    bone->SetGradientOpacity(gradient);
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(head);
    caster->SetVolumeProperty(bone);
    caster->SetImageSize(128, 128);
    caster->EarlyRayTerminationOff();
    caster->SetLeafSize(leaf);
    caster->SetNumberOfThreads(threads);
    const std::vector<float> rgba = orctest::RenderRGBA(caster);
    samples = orctest::Statistic(caster, "Samples");
    return rgba;
  };
  double scalarOnlySamples = 0, other = 0;
  const std::vector<float> scalarOnly = render(nullptr, 8, 2, scalarOnlySamples);
  for (vtkPiecewiseFunction* gradient : { surfaces.Get(), interiors.Get() })
  {
    SCOPED_TRACE(gradient == surfaces.Get() ? "surfaces" : "interiors");
    double samples = 0;
    const std::vector<float> reference = render(gradient, 8, 2, samples);
    for (const auto& variant : { std::make_pair(0, 2), std::make_pair(4, 1), std::make_pair(16, 2) })
    {
      const std::vector<float> image = render(gradient, variant.first, variant.second, other);
      ASSERT_EQ(image.size(), reference.size());
      EXPECT_EQ(0, std::memcmp(image.data(), reference.data(), image.size() * sizeof(float)))
        << "leaf " << variant.first << ", threads " << variant.second;
    }
    // Surfaces: the homogeneous nodes go (0.73 of the samples left, seen). Interiors: hardly a node
    // of a CT has gradients of one sign along an axis throughout, so none goes here; but none is
    // marched that the scalars alone would skip.
    if (gradient == surfaces.Get())
    {
      EXPECT_LT(samples, 0.9 * scalarOnlySamples) << "the gradient bounds made no node transparent";
    }
    else
    {
      EXPECT_LE(samples, scalarOnlySamples);
    }
    double changed = 0;
    for (size_t k = 3; k < reference.size(); k += 4)
    {
      changed += std::abs(reference[k] - scalarOnly[k]);
    }
    EXPECT_GT(changed / (reference.size() / 4), 0.01) << "gradient opacity changed little";
  }
}

TEST(GradientOpacity, TwoDimensionalClassificationIsTheProductOfTheOneDimensionalCounts)
{
  // Scalar entries with opacity on [0.25, 0.75] of the range, gradient factors above 0 from g = 2 on.
  orc::TransferFunctionTable scalars;
  const int n = 101;
  std::vector<float> rgb(3 * n, 1.0f), opacity(n, 0.0f), factor(n, 0.0f);
  for (int i = 25; i <= 75; ++i)
  {
    opacity[i] = 0.5f;
  }
  for (int i = 20; i < n; ++i)
  {
    factor[i] = 1.0f;
  }
  scalars.Build(rgb.data(), opacity.data(), n, 0.0, 100.0, 1.0, 1.0);
  orc::GradientOpacityTable gradient;
  gradient.Build(factor.data(), n, 10.0); // entry i at g = i / 10
  using orc::NodeState;
  EXPECT_EQ(gradient.Classify(scalars, 40, 60, 0.0, 1.0), NodeState::Transparent); // gradients too small
  EXPECT_EQ(gradient.Classify(scalars, 5, 15, 0.0, 9.0), NodeState::Transparent);  // scalars have none
  EXPECT_EQ(gradient.Classify(scalars, 40, 60, 0.0, 5.0), NodeState::Translucent);
  EXPECT_EQ(gradient.Classify(scalars, 40, 60, 3.0, 5.0), NodeState::Opaque); // steep enough everywhere
  EXPECT_EQ(gradient.Classify(scalars, 40, 60, 1.85, 5.0), NodeState::Translucent); // may read entry 18
  EXPECT_EQ(scalars.Classify(40, 60), NodeState::Opaque);
  EXPECT_EQ(gradient.At(1.0), 0.0);
  EXPECT_EQ(gradient.At(5.0), 1.0);
  EXPECT_EQ(gradient.At(std::nan("")), 0.0); // NaN reads the first entry
  EXPECT_EQ(gradient.At(1e9), 1.0);          // beyond the table, the last
}
