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

// A ray's batches end a little past where the ray marched before it stopped (RayMarcher::
// ExpectedStop), so that the classifier computes fewer samples behind the bone it stops at. Tasks of
// one pixel leave every ray without a neighbour: the same image and samples, more classified.
TEST(OctreeEquivalence, BatchesEndWhereTheNeighbouringRayStoppedWithoutChangingTheImage)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  const double* spacing = head->GetSpacing();
  vtkNew<vtkOctreeRayCaster> neighbours, alone;
  for (vtkOctreeRayCaster* c : { neighbours.Get(), alone.Get() })
  {
    c->SetInputData(head);
    c->SetVolumeProperty(property);
    c->SetImageSize(160, 160);
    c->SetSampleDistance(2.0 * spacing[0]);
    c->SetNumberOfThreads(1);
  }
  alone->SetSegmentLength(1);
  orctest::ExpectBitIdentical(orctest::RenderRGBA(alone), orctest::RenderRGBA(neighbours), "CT head");
  const double samples = orctest::Statistic(neighbours, "Samples");
  const double classified = orctest::Statistic(neighbours, "SamplesClassified");
  const double classifiedAlone = orctest::Statistic(alone, "SamplesClassified");
  std::cout << "CT head, bone, 2 voxels: " << samples << " samples taken, " << classified
            << " classified (" << classifiedAlone << " without neighbours)\n";
  EXPECT_EQ(samples, orctest::Statistic(alone, "Samples"));
  // Every sample but a ray's last (taken alone) is classified, and only the last batch of a
  // ray may hold samples it does not take.
  const double rays = orctest::Statistic(neighbours, "Rays");
  EXPECT_GE(classified, samples - rays);
  EXPECT_LE(classified, samples + 31.0 * rays);
  EXPECT_LT(classified, 0.95 * classifiedAlone);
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

/// A random volume of T (20 x 18 x 16), a random table over [0, 100] and a ray's run through both.
template <typename T>
struct RandomVolumeRun
{
  static constexpr int Dims[3] = { 20, 18, 16 };
  std::vector<T> Volume;
  std::vector<float> Entries;
  std::vector<double> WideEntries;
  orc::SampleRun Run;

  RandomVolumeRun(std::mt19937& rng, const double origin[3], const double direction[3], double step)
    : Volume(static_cast<std::size_t>(Dims[0]) * Dims[1] * Dims[2])
    , Entries(4 * 64)
  {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (T& v : this->Volume)
    {
      v = static_cast<T>(100.0 * u(rng));
    }
    for (float& e : this->Entries)
    {
      e = static_cast<float>(u(rng));
    }
    this->WideEntries.assign(this->Entries.begin(), this->Entries.end());
    orc::SampleRun& run = this->Run;
    for (int a = 0; a < 3; ++a)
    {
      run.Points.Base[a] = static_cast<float>(origin[a]);
      run.Points.Stride[a] = static_cast<float>(step * direction[a]);
      run.CellOrigin[a] = 0;
      run.LastCell[a] = Dims[a] - 2;
      run.Upper[a] = Dims[a] - 1.0f;
    }
    run.Voxels = this->Volume.data();
    run.RowStride = Dims[0];
    run.SliceStride = static_cast<std::ptrdiff_t>(Dims[0]) * Dims[1];
    run.LastWord = static_cast<std::int32_t>(this->Volume.size() * sizeof(T) - 4);
    run.LastPair = static_cast<std::int32_t>(this->Volume.size() - 2);
    const int n = static_cast<int>(this->Entries.size() / 4);
    run.Entries = this->Entries.data();
    run.WideEntries = this->WideEntries.data();
    run.Lowest = 0.0;
    run.Scale = (n - 1) / 100.0;
    run.Top = n - 1;
    run.TopEntry = n - 2;
    run.OpaqueLow = 0.0;
    run.OpaqueHigh = n;
  }
};

/// Sample j of two classified batches, bit for bit: opacity, colour and whether it is lit.
template <typename Samples>
void ExpectSameSample(const Samples& expected, const Samples& got, int j)
{
  ASSERT_EQ(expected.Alpha[j], got.Alpha[j]);
  ASSERT_EQ(expected.Red[j], got.Red[j]);
  ASSERT_EQ(expected.Green[j], got.Green[j]);
  ASSERT_EQ(expected.Blue[j], got.Blue[j]);
  ASSERT_EQ(((expected.Lit >> j) & 1u), ((got.Lit >> j) & 1u));
}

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
  const double origin[3] = { -3.1, 1.7, 2.3 }, direction[3] = { 0.83, 0.41, 0.37 };
  const RandomVolumeRun<T> random(rng, origin, direction, 0.37);
  const orc::SampleRun& whole = random.Run;
  const std::vector<T>& volume = random.Volume;
  const int* dims = RandomVolumeRun<T>::Dims;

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
        orc::LocateInVolume(whole.Points, orc::SampleU(first + j), whole.Upper, whole.LastCell, cell, place);
        const bool outside = cell[0] < box[0] || cell[0] >= box[1] || cell[1] < box[2] ||
          cell[1] >= box[3] || cell[2] < box[4] || cell[2] >= box[5];
        ASSERT_EQ(outside, ((got.Outside >> j) & 1u) != 0) << "sample " << first + j;
        marked += outside;
        if (!outside)
        {
          ASSERT_NO_FATAL_FAILURE(ExpectSameSample(expected, got, j)) << "sample " << first + j;
        }
      }
    }
  }
  EXPECT_GT(marked, 0) << "the ray never left the box";
}

/**
 * Classify every sample of a ray through a volume of T voxels twice: from the whole volume, and over
 * bricks of `size` (a power of two) cells lane by lane (orc::SampleRun::BrickSlots), each brick in
 * a slot of its own on the heap (strides of size + 1 + 2 apron voxels an axis, from the voxel
 * max(0, corner - apron)), allocated only up to the brick's last voxel, and every other brick (a
 * checkerboard) not held. Every sample names its brick, is marked exactly when that brick is not held, and is
 * otherwise the same bit for bit. Runs start at every sample and take from 1 to 32 samples.
 */
template <typename T>
void ExpectBrickLanesExact(std::mt19937& rng, int size, int apron)
{
  using Samples = orc::ClassifiedSamples<orc::SampleValue<T>>;
  const double origin[3] = { -3.1, 1.7, 2.3 }, direction[3] = { 0.83, 0.41, 0.37 };
  const RandomVolumeRun<T> random(rng, origin, direction, 0.37);
  const orc::SampleRun& whole = random.Run;
  const int* dims = RandomVolumeRun<T>::Dims;
  int counts[3], slot[3], shift = 0;
  while ((1 << shift) < size)
  {
    ++shift;
  }
  for (int a = 0; a < 3; ++a)
  {
    counts[a] = (dims[a] - 2) / size + 1;
    slot[a] = std::min(size + 1 + 2 * apron, dims[a]);
  }
  const std::size_t slotVoxels = static_cast<std::size_t>(slot[0]) * slot[1] * slot[2];
  std::vector<std::unique_ptr<T[]>> slots(static_cast<std::size_t>(counts[0]) * counts[1] * counts[2]);
  std::vector<const char*> table(slots.size(), nullptr);
  for (std::size_t b = 0; b < slots.size(); ++b)
  {
    const int of[3] = { static_cast<int>(b % counts[0]), static_cast<int>(b / counts[0] % counts[1]),
      static_cast<int>(b / counts[0] / counts[1]) };
    int first[3];
    for (int a = 0; a < 3; ++a)
    {
      first[a] = std::max(0, of[a] * size - apron);
    }
    // Stored up to the brick's last voxel, as orc::BrickLayout::SlotVoxels says.
    int last[3];
    for (int a = 0; a < 3; ++a)
    {
      last[a] = std::min(first[a] + slot[a], dims[a]) - 1 - first[a];
    }
    slots[b].reset(new T[(static_cast<std::size_t>(last[2]) * slot[1] + last[1]) * slot[0] + last[0] + 1]());
    for (int z = 0; z < slot[2] && first[2] + z < dims[2]; ++z)
      for (int y = 0; y < slot[1] && first[1] + y < dims[1]; ++y)
        for (int x = 0; x < slot[0] && first[0] + x < dims[0]; ++x)
          slots[b][(static_cast<std::size_t>(z) * slot[1] + y) * slot[0] + x] = random.Volume
            [(static_cast<std::size_t>(z + first[2]) * dims[1] + y + first[1]) * dims[0] + x + first[0]];
    const bool held = (of[0] + of[1] + of[2]) % 2 == 0; // a checkerboard: a ray meets both kinds
    table[b] = held ? reinterpret_cast<const char*>(slots[b].get()) : nullptr;
  }
  const std::unique_ptr<T[]> zeros(new T[slotVoxels]());
  orc::SampleRun lanes = whole;
  lanes.BrickSlots = table.data();
  lanes.BrickShift = shift;
  lanes.BrickApron = apron;
  std::copy(counts, counts + 3, lanes.BrickCounts);
  lanes.Voxels = zeros.get();
  lanes.RowStride = slot[0];
  lanes.SliceStride = static_cast<std::ptrdiff_t>(slot[0]) * slot[1];
  lanes.LastWord = static_cast<std::int32_t>(slotVoxels * sizeof(T) - 4);
  lanes.LastPair = static_cast<std::int32_t>(slotVoxels - 2);

  const int samples = 60; // the ray leaves the volume after about 52
  int marked = 0, read = 0;
  for (int first = 0; first < samples; ++first)
  {
    for (int length = 1; length <= Samples::MaxSamples && first + length <= samples; length += 3)
    {
      Samples expected, got;
      orc::ClassifySamples<T>(whole, first, length, expected);
      orc::ClassifySamples<T>(lanes, first, length, got);
      for (int j = 0; j < length; ++j)
      {
        int cell[3];
        double place[3];
        orc::LocateInVolume(whole.Points, orc::SampleU(first + j), whole.Upper, whole.LastCell, cell, place);
        const int brick = cell[0] / size + counts[0] * (cell[1] / size + counts[1] * (cell[2] / size));
        ASSERT_EQ(brick, got.Bricks[j]) << "sample " << first + j;
        const bool outside = table[brick] == nullptr;
        ASSERT_EQ(outside, ((got.Outside >> j) & 1u) != 0) << "sample " << first + j;
        marked += outside;
        read += !outside;
        if (!outside)
        {
          ASSERT_NO_FATAL_FAILURE(ExpectSameSample(expected, got, j)) << "sample " << first + j;
        }
      }
    }
  }
  EXPECT_GT(marked, 0) << "the ray met no brick that is not held";
  EXPECT_GT(read, 0) << "the ray met no brick that is held";
}

/**
 * Sample k of the run one at a time, as the march's scalar code defines it: the point clamped into
 * the volume (orc::LocateInVolume), the trilinear value and the table's entries, in single precision
 * (orc::SampleInSinglePrecision) or, for the other voxel types, in double precision written out here.
 */
template <typename T>
void ReferenceSample(const orc::SampleRun& run, std::int64_t k, double rgba[4])
{
  int cell[3];
  double place[3];
  orc::LocateInVolume(run.Points, orc::SampleU(k), run.Upper, run.LastCell, cell, place);
  const T* v = static_cast<const T*>(run.Voxels) + cell[0] + cell[1] * run.RowStride +
    cell[2] * run.SliceStride;
  const std::ptrdiff_t sy = run.RowStride, sz = run.SliceStride;
  if constexpr (orc::SampledInSinglePrecision<T>())
  {
    float single[4];
    ASSERT_TRUE(orc::SampleInSinglePrecision(v, sy, sz, place, run.Entries, static_cast<float>(run.Lowest),
      static_cast<float>(run.Scale), static_cast<float>(run.Top), run.TopEntry, single));
    std::copy(single, single + 4, rgba);
    return;
  }
  const auto lerp = [](double a, double b, double f) { return a + f * (b - a); };
  const auto at = [&](std::ptrdiff_t i) { return static_cast<double>(v[i]); };
  const double c00 = lerp(at(0), at(1), place[0]), c10 = lerp(at(sy), at(sy + 1), place[0]);
  const double c01 = lerp(at(sz), at(sz + 1), place[0]), c11 = lerp(at(sz + sy), at(sz + sy + 1), place[0]);
  const double value = lerp(lerp(c00, c10, place[1]), lerp(c01, c11, place[1]), place[2]);
  const double x = std::min(std::max((value - run.Lowest) * run.Scale, 0.0), run.Top);
  const int e = std::min(static_cast<int>(x), run.TopEntry);
  const double* below = run.WideEntries + 4 * e;
  for (int c = 0; c < 4; ++c)
  {
    rgba[c] = lerp(below[c], below[c + 4], x - e);
  }
}

/**
 * Classify runs of a ray with the samples that orc::PointsInside finds inside the volume declared so
 * (SampleRun::InsideFirst, InsideLast), where the classifier leaves out the clamps of the points, and
 * compare every lane with ReferenceSample, which always clamps. Runs start at every sample and take
 * from 1 to 32 samples, so that lanes past a run's end and the samples on both sides of the range
 * meet each batch shape. Only a run's own samples decide: the lanes past its end may lie outside the
 * volume, unclamped, and must change nothing (nor read outside the voxels, which AddressSanitizer
 * would see). Counts in `clampFree` the runs that were wholly inside.
 */
template <typename T>
void ExpectClampFreeLanesExact(
  std::mt19937& rng, const double origin[3], const double direction[3], int& clampFree)
{
  using Samples = orc::ClassifiedSamples<orc::SampleValue<T>>;
  const RandomVolumeRun<T> random(rng, origin, direction, 0.37);
  orc::SampleRun run = random.Run;
  const int samples = 60; // the ray leaves the volume after about 52
  // The longest stretch of samples inside (lanes past the last run's end included), found one by one.
  for (std::int64_t k = 0; k < samples + Samples::MaxSamples; ++k)
  {
    const bool in = orc::PointsInside(run.Points, run.Upper, run.LastCell, k, k);
    if (in && run.InsideLast < run.InsideFirst)
    {
      run.InsideFirst = run.InsideLast = k;
    }
    else if (in && k == run.InsideLast + 1)
    {
      run.InsideLast = k;
    }
  }
  EXPECT_TRUE(run.InsideLast < run.InsideFirst ||
    orc::PointsInside(run.Points, run.Upper, run.LastCell, run.InsideFirst, run.InsideLast))
    << "the two ends decide for the samples between them";
  for (int first = 0; first < samples; ++first)
  {
    for (int length = 1; length <= Samples::MaxSamples && first + length <= samples; ++length)
    {
      Samples got;
      orc::ClassifySamples<T>(run, first, length, got);
      clampFree += first >= run.InsideFirst && first + length - 1 <= run.InsideLast;
      for (int j = 0; j < length; ++j)
      {
        double expected[4];
        ReferenceSample<T>(run, first + j, expected);
        ASSERT_EQ(static_cast<orc::SampleValue<T>>(expected[0]), got.Red[j]) << "sample " << first + j;
        ASSERT_EQ(static_cast<orc::SampleValue<T>>(expected[1]), got.Green[j]) << "sample " << first + j;
        ASSERT_EQ(static_cast<orc::SampleValue<T>>(expected[2]), got.Blue[j]) << "sample " << first + j;
        ASSERT_EQ(static_cast<orc::SampleValue<T>>(expected[3]), got.Alpha[j]) << "sample " << first + j;
      }
    }
  }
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

// The march over bricks classifies runs across brick faces, each lane reading its own brick's slot
// (orc::SampleRun::BrickSlots): on every instruction set, for 8- and 16-bit voxels, bricks of 4 and
// 8 cells, with and without the shading apron, each sample names its brick, the samples in bricks
// not held are marked, and the others are what the whole volume gives, with nothing read outside a
// slot (AddressSanitizer would see it: each slot is a heap array of its own size).
TEST(Classifier, ReadsEachLanesOwnBrickAndMarksTheBricksNotHeldOnEveryInstructionSet)
{
  std::mt19937 rng(13);
  for (const std::string& target : orc::AvailableClassifierTargets())
  {
    SCOPED_TRACE(target);
    ASSERT_TRUE(orc::ForceClassifierTarget(target));
    for (const int size : { 4, 8 })
      for (const int apron : { 0, 1 })
      {
        SCOPED_TRACE(testing::Message() << "bricks of " << size << " apron " << apron);
        ExpectBrickLanesExact<unsigned char>(rng, size, apron);
        ExpectBrickLanesExact<signed char>(rng, size, apron);
        ExpectBrickLanesExact<short>(rng, size, apron);
        ExpectBrickLanesExact<unsigned short>(rng, size, apron);
      }
  }
  ASSERT_TRUE(orc::ForceClassifierTarget(""));
}

// Inside the volume the classifier leaves out the clamps of a sample's point (LocateInVolume's),
// which change nothing there: on every instruction set and for 8-, 16-bit, float, int and double
// voxels, classifying with and without them gives the same samples bit for bit, on a ray that enters
// and leaves the volume (its first samples lie outside, clamped to the face) and on one along a
// face (x = 0 exactly: never declared inside).
TEST(Classifier, LeavesOutThePointClampsOnlyWhereTheyChangeNothing)
{
  std::mt19937 rng(12);
  const double across[3] = { -3.1, 1.7, 2.3 }, acrossDirection[3] = { 0.83, 0.41, 0.37 };
  const double alongFace[3] = { 0.0, -2.0, 1.5 }, alongFaceDirection[3] = { 0.0, 0.7, 0.45 };
  for (const std::string& target : orc::AvailableClassifierTargets())
  {
    SCOPED_TRACE(target);
    ASSERT_TRUE(orc::ForceClassifierTarget(target));
    int clampFree = 0;
    ExpectClampFreeLanesExact<unsigned char>(rng, across, acrossDirection, clampFree);
    ExpectClampFreeLanesExact<short>(rng, across, acrossDirection, clampFree);
    ExpectClampFreeLanesExact<float>(rng, across, acrossDirection, clampFree);
    ExpectClampFreeLanesExact<int>(rng, across, acrossDirection, clampFree);
    ExpectClampFreeLanesExact<double>(rng, across, acrossDirection, clampFree);
    EXPECT_GT(clampFree, 0) << "no run was classified without the clamps";
    int alongFaceClampFree = 0;
    ExpectClampFreeLanesExact<short>(rng, alongFace, alongFaceDirection, alongFaceClampFree);
    EXPECT_EQ(0, alongFaceClampFree) << "a ray along a face has no sample strictly inside";
  }
  ASSERT_TRUE(orc::ForceClassifierTarget(""));
}
