// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The image does not depend on the octree, the leaf size, the threads or the task order: bit for bit.
#include "orcTestHelpers.h"

#include "orcSampleClassifier.h"
#include "vtkSMPTools.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>

namespace
{

/// Blobs of dense material in empty space, so that the octree has much to skip.
vtkSmartPointer<vtkImageData> RandomBlobVolume(std::mt19937& rng, const int dims[3], int type)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Blob
  {
    double c[3], r, v;
  };
  std::vector<Blob> blobs(6);
  for (Blob& b : blobs)
  {
    for (int k = 0; k < 3; ++k)
      b.c[k] = u(rng) * (dims[k] - 1);
    b.r = 2.0 + 0.25 * u(rng) * dims[0];
    b.v = 40.0 + 200.0 * u(rng);
  }
  return orctest::MakeVolume(
    dims,
    [&](int i, int j, int k) {
      double v = 5.0 * u(rng); // noise floor
      for (const Blob& b : blobs)
      {
        const double d2 = (i - b.c[0]) * (i - b.c[0]) + (j - b.c[1]) * (j - b.c[1]) +
          (k - b.c[2]) * (k - b.c[2]);
        if (d2 < b.r * b.r)
          v = std::max(v, b.v * (1.0 - d2 / (b.r * b.r)));
      }
      return v;
    },
    type);
}

std::vector<float> Render(vtkImageData* volume, vtkVolumeProperty* property, int leaf, bool early,
  vtkCamera* camera = nullptr, int threads = 0, int order = vtkOctreeRayCaster::HILBERT,
  int segment = 256)
{
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetImageSize(67, 53);
  caster->SetLeafSize(leaf);
  caster->SetEarlyRayTermination(early);
  caster->SetCamera(camera);
  caster->SetNumberOfThreads(threads);
  caster->SetPixelOrder(order);
  caster->SetSegmentLength(segment);
  return orctest::RenderRGBA(caster);
}

} // namespace

TEST(OctreeEquivalence, OctreeOnEqualsOffOnRandomVolumes)
{
  std::mt19937 rng(2024);
  const int sizes[][3] = { { 33, 29, 21 }, { 17, 40, 9 } };
  const int types[] = { VTK_FLOAT, VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_DOUBLE };
  int trial = 0;
  for (const auto& dims : sizes)
    for (int type : types)
    {
      vtkSmartPointer<vtkImageData> volume = RandomBlobVolume(rng, dims, type);
      double range[2];
      volume->GetScalarRange(range);
      vtkSmartPointer<vtkVolumeProperty> property = orctest::RandomProperty(rng, range[0], range[1]);
      for (bool early : { false, true })
      {
        const std::vector<float> plain = Render(volume, property, 0, early);
        for (int leaf : { 1, 2, 3, 8, 64 })
        {
          SCOPED_TRACE(testing::Message() << "trial " << trial << " leaf " << leaf << " early " << early);
          orctest::ExpectBitIdentical(plain, Render(volume, property, leaf, early), "octree vs none");
        }
      }
      ++trial;
    }
}

TEST(OctreeEquivalence, OctreeSkipsSpaceOnTheRealCTHead)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();

  for (bool early : { false, true })
  {
    vtkNew<vtkOctreeRayCaster> plain, octree;
    for (vtkOctreeRayCaster* c : { plain.Get(), octree.Get() })
    {
      c->SetInputData(head);
      c->SetVolumeProperty(property);
      c->SetImageSize(160, 160);
      c->SetEarlyRayTermination(early);
    }
    plain->SetLeafSize(0);
    octree->SetLeafSize(8);
    SCOPED_TRACE(testing::Message() << "early termination " << early);
    orctest::ExpectBitIdentical(orctest::RenderRGBA(plain), orctest::RenderRGBA(octree), "CT head");
    // And the octree earns its keep: fewer samples for the same image.
    const double withTree = orctest::Statistic(octree, "Samples");
    const double without = orctest::Statistic(plain, "Samples");
    std::cout << "CT head, early termination " << early << ": samples " << without
              << " without octree, " << withTree << " with, transparent nodes skipped "
              << orctest::Statistic(octree, "TransparentNodesSkipped") << "\n";
    EXPECT_LT(withTree, 0.8 * without);
    EXPECT_GT(orctest::Statistic(octree, "TransparentNodesSkipped"), 0);
  }
}

// The walk starts where each pixel's ray may first see something (orc::PixelEntryBounds), and the
// pixels whose rays see nothing get no ray at all: the image stays the one without the octree, from
// outside the head, from inside it and in a parallel projection.
TEST(OctreeEquivalence, RaysStartingAtTheirEntryBoundsKeepTheImageFromAnyView)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkSmartPointer<vtkCamera> outside = orctest::FramingCamera(head, 20, 10, 96.0 / 80.0);
  vtkSmartPointer<vtkCamera> parallel = orctest::FramingCamera(head, 110, -20, 96.0 / 80.0);
  parallel->ParallelProjectionOn();
  parallel->SetParallelScale(80.0);
  vtkNew<vtkCamera> inside;
  inside->SetPosition(122, 122, 80);
  inside->SetFocalPoint(122, -300, 100);
  inside->SetViewUp(0, 0, 1);
  inside->SetViewAngle(70);
  for (vtkCamera* camera : { outside.Get(), parallel.Get(), inside.Get() })
  {
    vtkNew<vtkOctreeRayCaster> plain, octree;
    for (vtkOctreeRayCaster* c : { plain.Get(), octree.Get() })
    {
      c->SetInputData(head);
      c->SetVolumeProperty(property);
      c->SetCamera(camera);
      c->SetImageSize(96, 80);
    }
    plain->SetLeafSize(0);
    octree->SetLeafSize(8);
    SCOPED_TRACE(testing::Message() << "camera at " << camera->GetPosition()[0] << ","
                                    << camera->GetPosition()[1] << "," << camera->GetPosition()[2]);
    const std::vector<float> image = orctest::RenderRGBA(plain);
    orctest::ExpectBitIdentical(image, orctest::RenderRGBA(octree), "CT head");
    EXPECT_GT(orctest::PixelsWithOpacityAbove(image, 0.5f), 96 * 80 / 10) << "the view sees bone";
    if (camera == outside.Get())
    {
      EXPECT_LT(orctest::Statistic(octree, "Rays"), 0.8 * orctest::Statistic(plain, "Rays"))
        << "the rays of pixels beside the bone are not cast";
    }
  }
}

TEST(OctreeEquivalence, ImageIndependentOfThreadsOrderAndTasks)
{
  std::mt19937 rng(99);
  const int dims[3] = { 30, 26, 22 };
  vtkSmartPointer<vtkImageData> volume = RandomBlobVolume(rng, dims, VTK_FLOAT);
  double range[2];
  volume->GetScalarRange(range);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::RandomProperty(rng, range[0], range[1]);
  const std::vector<float> reference = Render(volume, property, 8, true, nullptr, 2);
  const std::string backend = vtkSMPTools::GetBackend();
  for (const char* name : { "Sequential", "STDThread", backend.c_str() })
  {
    ASSERT_TRUE(vtkSMPTools::SetBackend(name)) << name;
    SCOPED_TRACE(name);
    for (int threads : { 1, 2, 3, 4 })
    {
      orctest::ExpectBitIdentical(reference, Render(volume, property, 8, true, nullptr, threads), "threads");
    }
  }
  orctest::ExpectBitIdentical(reference,
    Render(volume, property, 8, true, nullptr, 2, vtkOctreeRayCaster::SCANLINE), "scan lines");
  orctest::ExpectBitIdentical(reference,
    Render(volume, property, 8, true, nullptr, 2, vtkOctreeRayCaster::HILBERT, 1), "tasks of 1");
  orctest::ExpectBitIdentical(reference,
    Render(volume, property, 8, true, nullptr, 2, vtkOctreeRayCaster::HILBERT, 100000), "one task");
}

TEST(OctreeEquivalence, ReusesTheOctreeWhenOnlyViewOrTransferFunctionChange)
{
  std::mt19937 rng(5);
  const int dims[3] = { 20, 20, 20 };
  vtkSmartPointer<vtkImageData> volume = RandomBlobVolume(rng, dims, VTK_FLOAT);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::RandomProperty(rng, 0, 240);
  vtkNew<vtkCamera> camera;
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetImageSize(32, 32);
  caster->Update();
  caster->GetLastCamera()->GetPosition();
  camera->DeepCopy(caster->GetLastCamera());
  caster->SetCamera(camera);
  caster->Update(); // same view, explicitly set: no octree rebuild
  EXPECT_EQ(orctest::Statistic(caster, "OctreeBuildSeconds"), 0.0);
  camera->Azimuth(40);
  caster->Update();
  EXPECT_EQ(orctest::Statistic(caster, "OctreeBuildSeconds"), 0.0);
  property->GetScalarOpacity()->AddPoint(120, 0.9);
  caster->Update();
  EXPECT_EQ(orctest::Statistic(caster, "OctreeBuildSeconds"), 0.0);
  // ... and the new transfer function is used: compare with a fresh filter.
  vtkNew<vtkOctreeRayCaster> fresh;
  fresh->SetInputData(volume);
  fresh->SetVolumeProperty(property);
  fresh->SetImageSize(32, 32);
  fresh->SetCamera(camera);
  orctest::ExpectBitIdentical(orctest::RenderRGBA(fresh), orctest::RenderRGBA(caster), "reused octree");
  // A changed volume rebuilds it.
  volume->GetPointData()->GetScalars()->SetTuple1(0, 200.0);
  volume->GetPointData()->GetScalars()->Modified();
  volume->Modified();
  caster->Update();
  EXPECT_GT(orctest::Statistic(caster, "OctreeBuildSeconds"), 0.0);
}

// The SIMD classifier rounds as the scalar march does: every instruction set this CPU runs gives the
// same image, bit for bit, flat and shaded, for every voxel type (8- and 16-bit voxels are read by pairs, 32-bit ones
// and doubles by gathers, the rest one by one), and so does the bricked march of several ranks.
TEST(OctreeEquivalence, ImageIndependentOfTheInstructionSet)
{
  const std::vector<std::string> targets = orc::AvailableClassifierTargets();
  ASSERT_FALSE(targets.empty());
  std::cout << "classifier instruction sets:";
  for (const std::string& t : targets)
  {
    std::cout << " " << t;
  }
  std::cout << " (in use: " << orc::ClassifierTarget() << ")\n";
  std::mt19937 rng(5);
  const int dims[3] = { 23, 19, 17 };
  for (int type : { VTK_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_UNSIGNED_SHORT,
         VTK_INT, VTK_UNSIGNED_INT, VTK_LONG, VTK_UNSIGNED_LONG, VTK_LONG_LONG,
         VTK_UNSIGNED_LONG_LONG, VTK_FLOAT, VTK_DOUBLE })
  {
    SCOPED_TRACE(vtkImageScalarTypeNameMacro(type));
    vtkSmartPointer<vtkImageData> volume = RandomBlobVolume(rng, dims, type);
    double range[2];
    volume->GetScalarRange(range);
    vtkSmartPointer<vtkVolumeProperty> property = orctest::RandomProperty(rng, range[0], range[1]);
    std::vector<float> flat;
    // Lit samples too (in the lanes for 8-, 16-bit and float voxels, or as composited), then lit
    // samples whose opacity the gradient scales, with nodes classified by their gradients as well.
    for (int shade : { 0, 1, 2 })
    {
      SCOPED_TRACE(shade == 0 ? "flat" : shade == 1 ? "shaded" : "shaded, gradient opacity");
      property->SetShade(shade > 0);
      if (shade == 2)
      {
        vtkNew<vtkPiecewiseFunction> gradient;
        gradient->AddPoint(0.0, 0.0);
        gradient->AddPoint(0.1 * (range[1] - range[0]), 1.0);
        property->SetGradientOpacity(gradient);
      }
      const std::vector<float> best = Render(volume, property, 4, true);
      for (const std::string& target : targets)
      {
        SCOPED_TRACE(target);
        ASSERT_TRUE(orc::ForceClassifierTarget(target));
        EXPECT_EQ(orc::ClassifierTarget(), target);
        orctest::ExpectBitIdentical(best, Render(volume, property, 4, true), "instruction set");
      }
      ASSERT_TRUE(orc::ForceClassifierTarget(""));
      orctest::ExpectBitIdentical(best, Render(volume, property, 0, true), "octree off");
      if (shade)
      {
        EXPECT_NE(0, std::memcmp(best.data(), flat.data(), best.size() * sizeof(float)))
          << "shading (or gradient opacity) changed nothing";
      }
      flat = best;
    }
  }
}

namespace
{

/**
 * Classify every sample of a ray through a volume of T voxels twice: from the whole volume, and from
 * a brick's array alone (the cells of `box` and the voxels at their far corners, a heap array of just
 * that size, as orc::BrickedVolume holds it) with the samples outside the box marked. Every sample
 * is marked exactly when its cell (LocateInVolume's) lies outside the box, and every other is the
 * same bit for bit. Runs start at every sample and take from 1 to 32 samples, so that each of the
 * classifier's batch shapes (half a vector, one, two in lockstep) crosses the box's faces.
 */
template <typename T>
void ExpectOutsideMarksExact(std::mt19937& rng, const int box[6])
{
  using Samples = orc::ClassifiedSamples<orc::SampleValue<T>>;
  const int dims[3] = { 20, 18, 16 };
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<T> volume(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  for (T& v : volume)
  {
    v = static_cast<T>(100.0 * u(rng));
  }
  const int n = 64; // table entries over [0, 100]
  std::vector<float> entries(4 * n);
  for (float& e : entries)
  {
    e = static_cast<float>(u(rng));
  }
  const std::vector<double> wide(entries.begin(), entries.end());
  orc::SampleRun whole;
  const double origin[3] = { -3.1, 1.7, 2.3 }, direction[3] = { 0.83, 0.41, 0.37 };
  for (int a = 0; a < 3; ++a)
  {
    whole.Origin[a] = origin[a];
    whole.Direction[a] = direction[a];
    whole.CellOrigin[a] = 0;
    whole.LastCell[a] = dims[a] - 2;
    whole.Upper[a] = dims[a] - 1.0;
  }
  whole.Enter = 0.0;
  whole.Step = 0.37;
  whole.Voxels = volume.data();
  whole.RowStride = dims[0];
  whole.SliceStride = static_cast<std::ptrdiff_t>(dims[0]) * dims[1];
  whole.LastWord = static_cast<std::int32_t>(volume.size() * sizeof(T) - 4);
  whole.LastPair = static_cast<std::int32_t>(volume.size() - 2);
  whole.Entries = entries.data();
  whole.WideEntries = wide.data();
  whole.Lowest = 0.0;
  whole.Scale = (n - 1) / 100.0;
  whole.Top = n - 1;
  whole.TopEntry = n - 2;
  whole.OpaqueLow = 0.0;
  whole.OpaqueHigh = n;

  // The brick: the box's cells and the voxels of their far corners, in an array of its own.
  const int size[3] = { box[1] - box[0] + 1, box[3] - box[2] + 1, box[5] - box[4] + 1 };
  std::unique_ptr<T[]> brick(new T[static_cast<std::size_t>(size[0]) * size[1] * size[2]]);
  for (int z = 0; z < size[2]; ++z)
    for (int y = 0; y < size[1]; ++y)
      for (int x = 0; x < size[0]; ++x)
        brick[(static_cast<std::size_t>(z) * size[1] + y) * size[0] + x] =
          volume[(static_cast<std::size_t>(z + box[4]) * dims[1] + y + box[2]) * dims[0] + x + box[0]];
  orc::SampleRun inBrick = whole;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(size[0]) * size[1] * size[2];
  inBrick.Voxels = brick.get();
  inBrick.RowStride = size[0];
  inBrick.SliceStride = static_cast<std::ptrdiff_t>(size[0]) * size[1];
  inBrick.LastWord = static_cast<std::int32_t>(count * static_cast<std::ptrdiff_t>(sizeof(T)) - 4);
  inBrick.LastPair = static_cast<std::int32_t>(count - 2);
  inBrick.MarksOutside = true;
  for (int a = 0; a < 3; ++a)
  {
    inBrick.CellOrigin[a] = inBrick.BoxLo[a] = box[2 * a];
    inBrick.BoxHi[a] = box[2 * a + 1];
  }

  const int samples = 60; // the ray leaves the volume after about 52
  int marked = 0;
  for (int first = 0; first < samples; ++first)
  {
    for (int length = 1; length <= Samples::MaxSamples && first + length <= samples; length += 3)
    {
      Samples expected, got;
      orc::ClassifySamples<T>(whole, first, length, expected);
      orc::ClassifySamples<T>(inBrick, first, length, got);
      ASSERT_EQ(0u, expected.Outside) << "a run without a box marks nothing";
      for (int j = 0; j < length; ++j)
      {
        int cell[3];
        double place[3];
        orc::LocateInVolume(whole.Origin, whole.Direction,
          whole.Enter + (static_cast<double>(first + j) + 0.5) * whole.Step, whole.Upper, whole.LastCell,
          cell, place);
        const bool outside = cell[0] < box[0] || cell[0] >= box[1] || cell[1] < box[2] ||
          cell[1] >= box[3] || cell[2] < box[4] || cell[2] >= box[5];
        ASSERT_EQ(outside, ((got.Outside >> j) & 1u) != 0) << "sample " << first + j;
        marked += outside;
        if (!outside)
        {
          ASSERT_EQ(expected.Alpha[j], got.Alpha[j]) << "sample " << first + j;
          ASSERT_EQ(expected.Red[j], got.Red[j]) << "sample " << first + j;
          ASSERT_EQ(expected.Green[j], got.Green[j]) << "sample " << first + j;
          ASSERT_EQ(expected.Blue[j], got.Blue[j]) << "sample " << first + j;
          ASSERT_EQ(((expected.Lit >> j) & 1u), ((got.Lit >> j) & 1u)) << "sample " << first + j;
        }
      }
    }
  }
  EXPECT_GT(marked, 0) << "the ray never left the box";
}

} // namespace

// The march over bricks learns where a ray leaves a brick from the classifier's own cells
// (orc::SampleRun::MarksOutside): on every instruction set, exactly the samples outside are marked,
// the others are what the whole volume gives, and nothing outside the brick's array is read
// (AddressSanitizer would see it: the brick is a heap array of its own size).
TEST(Classifier, MarksExactlyTheSamplesOutsideABrickOnEveryInstructionSet)
{
  std::mt19937 rng(11);
  const int box[6] = { 4, 12, 3, 11, 5, 13 }; // cells [lo, hi) per axis
  const std::vector<std::string> targets = orc::AvailableClassifierTargets();
  for (const std::string& target : targets)
  {
    SCOPED_TRACE(target);
    ASSERT_TRUE(orc::ForceClassifierTarget(target));
    ExpectOutsideMarksExact<unsigned char>(rng, box);
    ExpectOutsideMarksExact<short>(rng, box);
    ExpectOutsideMarksExact<float>(rng, box);
    ExpectOutsideMarksExact<int>(rng, box);
    ExpectOutsideMarksExact<double>(rng, box);
  }
  ASSERT_TRUE(orc::ForceClassifierTarget(""));
}
