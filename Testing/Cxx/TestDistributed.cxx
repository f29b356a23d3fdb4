// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The distributed shared buffer and task stealing over MPI: run by ctest under mpiexec with 1, 2,
// 3, 4 and 8 ranks. Every rank runs every test; a test fails if it fails on any rank.
#include "orcTaskQueue.h"
#include "orcTestHelpers.h"

#include "vtkAppendPolyData.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkCubeSource.h"
#include "vtkImageShiftScale.h"
#include "vtkInformation.h"
#include "vtkMPIController.h"
#include "vtkMath.h"
#include "vtkPOctreeRayCaster.h"
#include "vtkSphereSource.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkXMLImageDataWriter.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib> // setenv, unsetenv
#include <unistd.h> // getppid
#include <fstream>

#include <limits>

#include <cmath>
#include <cstring>

namespace
{

vtkMPIController* Ranks()
{
  return vtkMPIController::SafeDownCast(vtkMultiProcessController::GetGlobalController());
}

int Rank()
{
  return Ranks()->GetLocalProcessId();
}

int NumberOfRanks()
{
  return Ranks()->GetNumberOfProcesses();
}

/// Blobs in empty space, as in the octree tests, deterministic on every rank.
vtkSmartPointer<vtkImageData> BlobVolume(const int dims[3])
{
  return orctest::MakeVolume(dims, [&](int i, int j, int k) {
    const double x = double(i) / dims[0] - 0.45, y = double(j) / dims[1] - 0.5,
                 z = double(k) / dims[2] - 0.55;
    const double r2 = x * x + y * y + z * z;
    return r2 < 0.16 ? 100.0 * (1.0 - r2 / 0.16) + 20.0 * std::sin(0.7 * i + 0.3 * k) : 0.0;
  });
}

vtkSmartPointer<vtkVolumeProperty> BlobProperty()
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0, 0.2, 0.3, 0.9);
  color->AddRGBPoint(120, 1.0, 0.8, 0.3);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0);
  opacity->AddPoint(10, 0);
  opacity->AddPoint(120, 0.5);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  return property;
}

struct Render
{
  std::vector<float> RGBA;
  vtkSmartPointer<vtkPOctreeRayCaster> Caster;
};

/// Render with a configured caster; distributed over all ranks unless `serial`. Host sharing is off:
/// bricks move by message, as in the paper (HostSharingReadsTheHostsBricksAndMovesNone turns it on).
Render RenderWith(vtkImageData* volume, vtkVolumeProperty* property, bool serial,
  const std::function<void(vtkPOctreeRayCaster*)>& configure = nullptr)
{
  Render r;
  r.Caster = vtkSmartPointer<vtkPOctreeRayCaster>::New();
  if (volume)
  {
    r.Caster->SetInputData(volume); // else `configure` connects an input
  }
  r.Caster->SetVolumeProperty(property);
  r.Caster->SetImageSize(72, 64);
  r.Caster->SetSegmentLength(64);
  r.Caster->GatherToAllOn();
  r.Caster->HostSharingOff();
  r.Caster->SetController(serial ? nullptr : Ranks());
  if (configure)
  {
    configure(r.Caster);
  }
  r.RGBA = orctest::RenderRGBA(r.Caster);
  return r;
}

/// Render serially and on all ranks with the same settings, expect the same bits; the serial render.
Render ExpectDistributedIsSerial(vtkImageData* volume, vtkVolumeProperty* property,
  const std::function<void(vtkPOctreeRayCaster*)>& configure)
{
  Render serial = RenderWith(volume, property, true, configure);
  const Render distributed = RenderWith(volume, property, false, configure);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  return serial;
}

/// As RenderWith on all ranks, from a reader of `path`: each rank's pipeline reads only its piece.
Render RenderPieces(const std::string& path, vtkVolumeProperty* property, int brick)
{
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  return RenderWith(nullptr, property, false, [&](vtkPOctreeRayCaster* c) {
    c->SetInputConnection(reader->GetOutputPort());
    c->SetBrickSize(brick);
  });
}

double Total(vtkPOctreeRayCaster* caster, const char* perRankName)
{
  vtkDataArray* a = caster->GetOutput()->GetFieldData()->GetArray(perRankName);
  double sum = 0;
  for (vtkIdType r = 0; a && r < a->GetNumberOfTuples(); ++r)
  {
    sum += a->GetTuple1(r);
  }
  return sum;
}

/// This rank's value of a per-rank statistic (rank 0 holds all rows, the others their own).
double Mine(vtkPOctreeRayCaster* caster, const char* perRankName)
{
  vtkDataArray* a = caster->GetOutput()->GetFieldData()->GetArray(perRankName);
  if (!a)
  {
    if (NumberOfRanks() == 1)
    {
      return 0.0; // one rank has no shared buffer, and no per-rank statistics
    }
    ADD_FAILURE() << "the render reported no statistic " << perRankName;
    return std::numeric_limits<double>::quiet_NaN();
  }
  return a->GetTuple1(a->GetNumberOfTuples() == 1 ? 0 : Rank());
}

} // namespace

TEST(Distributed, CTHeadIsBitIdenticalForEveryScheduleAndOrder)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (int order : { vtkPOctreeRayCaster::HILBERT, vtkPOctreeRayCaster::SCANLINE })
  {
    const Render serial = RenderWith(head, property, true, [&](vtkPOctreeRayCaster* c) { c->SetPixelOrder(order); });
    for (int schedule : { vtkPOctreeRayCaster::CONTIGUOUS, vtkPOctreeRayCaster::INTERLEAVED,
           vtkPOctreeRayCaster::STEALING, vtkPOctreeRayCaster::INTERLEAVED_STEALING })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " schedule " << schedule
                                      << " order " << order);
      const Render distributed = RenderWith(head, property, false, [&](vtkPOctreeRayCaster* c) {
        c->SetPixelOrder(order);
        c->SetSchedule(schedule);
      });
      orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
      EXPECT_EQ(orctest::Statistic(distributed.Caster, "Samples"),
        orctest::Statistic(serial.Caster, "Samples"));
      if (NumberOfRanks() > 1)
      {
        EXPECT_EQ(Total(distributed.Caster, "PerRank_tasks_done"),
          orctest::Statistic(distributed.Caster, "Tasks"));
        EXPECT_EQ(orctest::Statistic(distributed.Caster, "Total_tasks_done"),
          orctest::Statistic(distributed.Caster, "Tasks"));
        EXPECT_EQ(orctest::Statistic(distributed.Caster, "Total_bricks_fetched"),
          Total(distributed.Caster, "PerRank_bricks_fetched"));
        // The image travels as its lit pixels, each once (its RGBA, 16 bytes), in runs of
        // consecutive positions along the curve (each run's position and length, 16 bytes): far
        // fewer runs than pixels on the head, whose lit pixels lie together.
        double lit = 0;
        for (std::size_t p = 0; p < serial.RGBA.size(); p += 4)
        {
          lit += serial.RGBA[p] != 0 || serial.RGBA[p + 1] != 0 || serial.RGBA[p + 2] != 0 ||
              serial.RGBA[p + 3] != 0 ? 1 : 0;
        }
        const double sent = Total(distributed.Caster, "PerRank_image_bytes_sent");
        const double runs = (sent - 16.0 * lit) / 16.0;
        EXPECT_EQ(runs, std::floor(runs)) << "not 16 bytes a pixel and 16 a run";
        EXPECT_GE(runs, 1.0);
        EXPECT_LE(runs, lit / 8.0) << "the lit pixels travel in short runs";
      }
    }
  }
}

TEST(Distributed, EachRankReadsOnlyItsPieceOfTheVolume)
{
  // A reader, as in pvbatch or orc-render: each rank's pipeline reads one piece, and the bricks
  // are assembled from the pieces by messages.
  const std::string path = orctest::DataDirectory() + "/cthead.vti";
  vtkSmartPointer<vtkImageData> whole = orctest::ReadDataset("cthead");
  ASSERT_TRUE(whole);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  const Render serial = RenderWith(whole, property, true);
  for (int brick : { 32, 13 }) // bricks aligned with the pieces' boundaries or not
  {
    const Render pieces = RenderPieces(path, property, brick);
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " brick " << brick);
    orctest::ExpectBitIdentical(serial.RGBA, pieces.RGBA);
    vtkImageData* piece = vtkImageData::SafeDownCast(pieces.Caster->GetInputDataObject(0, 0));
    ASSERT_TRUE(piece);
    if (NumberOfRanks() > 1)
    {
      EXPECT_LT(piece->GetNumberOfPoints(), whole->GetNumberOfPoints());
    }
    else
    {
      EXPECT_EQ(piece->GetNumberOfPoints(), whole->GetNumberOfPoints());
    }
  }
}

TEST(Distributed, AReleasedPieceIsReadAgainOnlyWhenTheBricksMustChange)
{
  // With the reader's ReleaseDataFlag on (as orc-render sets it), each rank lets its piece go once
  // its bricks are built, and asks for no voxels while they stay current; a change upstream, or to
  // what the bricks hold, reads the piece again. Every frame is the serial one, bit for bit.
  const std::string path = orctest::DataDirectory() + "/cthead.vti";
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkImageShiftScale> scale; // a filter upstream, to change the volume with
  scale->SetInputConnection(reader->GetOutputPort());
  scale->SetScale(1.0);
  scale->ReleaseDataFlagOn();
  vtkNew<vtkImageShiftScale> serialScale;
  serialScale->SetInputData(head);
  serialScale->SetScale(1.0);
  const bool several = NumberOfRanks() > 1;
  auto piecePoints = [&]() { return scale->GetOutput()->GetNumberOfPoints(); };
  Render pieces = RenderWith(nullptr, property, false, [&](vtkPOctreeRayCaster* c) {
    c->SetInputConnection(scale->GetOutputPort());
    c->SetBrickSize(16);
  });
  vtkPOctreeRayCaster* caster = pieces.Caster;
  // While it marches, the caster holds no piece: released right after the bricks were built.
  vtkIdType heldWhileMarching = -1;
  vtkNew<vtkCallbackCommand> duringMarch;
  duringMarch->SetClientData(&heldWhileMarching);
  duringMarch->SetCallback([](vtkObject* c, unsigned long, void* held, void*) {
    vtkAlgorithm* algorithm = vtkAlgorithm::SafeDownCast(c);
    if (algorithm->GetProgress() == 0.0)
    {
      return; // the executive's, before RequestData
    }
    auto* input = vtkImageData::SafeDownCast(algorithm->GetInputDataObject(0, 0));
    *static_cast<vtkIdType*>(held) = std::max(*static_cast<vtkIdType*>(held), input->GetNumberOfPoints());
  });
  caster->AddObserver(vtkCommand::ProgressEvent, duringMarch);
  auto expectSerial = [&](const char* what, bool built) {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << ": " << what);
    serialScale->Update();
    const Render serial = RenderWith(serialScale->GetOutput(), property, true,
      [&](vtkPOctreeRayCaster* c) { c->SetCamera(caster->GetCamera()); });
    orctest::ExpectBitIdentical(serial.RGBA, pieces.RGBA);
    EXPECT_EQ(orctest::Statistic(caster, "OctreeBuildSeconds") > 0.0, built);
    EXPECT_EQ(piecePoints(), 0) << "the piece is held after the render";
    if (several)
    {
      EXPECT_EQ(heldWhileMarching, 0) << "the piece was held while marching";
    }
    heldWhileMarching = -1;
  };
  vtkNew<vtkCamera> camera;
  camera->DeepCopy(caster->GetLastCamera());
  caster->SetCamera(camera);
  scale->Modified(); // the first frame again, now observed
  pieces.RGBA = orctest::RenderRGBA(caster);
  expectSerial("first frame", true);

  // A new view and transfer function: the bricks stand for the piece, which is not read.
  camera->Azimuth(40);
  camera->OrthogonalizeViewUp();
  property->GetScalarOpacity()->AddPoint(300, 0.05);
  pieces.RGBA = orctest::RenderRGBA(caster);
  expectSerial("a new view and transfer function", !several);
  if (several)
  {
    int extent[6];
    scale->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent);
    EXPECT_TRUE(extent[0] > extent[1] && extent[2] > extent[3] && extent[4] > extent[5])
      << "the caster asked for voxels although its bricks were current";
  }

  // Shading needs bricks with an apron: the piece is read again, and released again.
  property->ShadeOn();
  pieces.RGBA = orctest::RenderRGBA(caster);
  expectSerial("shaded", true);

  // A change upstream (the volume scaled): read again, and the bricks hold the new voxels.
  scale->SetScale(0.5);
  serialScale->SetScale(0.5);
  pieces.RGBA = orctest::RenderRGBA(caster);
  expectSerial("the volume changed upstream", true);
  property->ShadeOff();
}

TEST(Distributed, InfinitiesInOneRanksPieceClampToTheRangeAllRanksAgreeOn)
{
  // Infinite voxels at one end of the volume only: read in pieces, one rank sees them and the others
  // do not; every rank clamps to the range over all ranks, and the image is the serial one.
  const int dims[3] = { 37, 29, 33 };
  vtkSmartPointer<vtkImageData> blobs = BlobVolume(dims);
  vtkDataArray* values = blobs->GetPointData()->GetScalars();
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 10; i < 20; ++i)
  {
    values->SetTuple1(i + dims[0] * (14 + dims[1] * 1), i % 2 ? inf : -inf); // slice k = 1
  }
  values->Modified();
  // One file for this job: every rank's parent is the same mpiexec.
  const std::string path = "/tmp/octreeraycast-infinities-" + std::to_string(getppid()) + ".vti";
  if (Rank() == 0)
  {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(blobs);
    writer->SetFileName(path.c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  Ranks()->Barrier();
  vtkSmartPointer<vtkVolumeProperty> property = BlobProperty();
  const Render serial = RenderWith(blobs, property, true);
  SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks());
  orctest::ExpectBitIdentical(serial.RGBA, RenderPieces(path, property, 9).RGBA);
  Ranks()->Barrier();
  if (Rank() == 0)
  {
    std::remove(path.c_str());
  }
}

TEST(Distributed, ShadedRendersAreBitIdenticalToTheSerialOnes)
{
  // Gradients read a voxel past a sample's cell: bricks then keep an apron of one more voxel, so a
  // lit sample's stencil lies in its own brick, whatever the brick size and wherever the pieces end.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn(); // VTK's default coefficients, specular included
  const int dims[3] = { 37, 29, 33 };
  vtkSmartPointer<vtkImageData> blobs = BlobVolume(dims); // floats: lit in the classifier's lanes
  vtkSmartPointer<vtkImageData> doubles = orctest::MakeVolume(dims, [&](int i, int j, int k) {
    return blobs->GetPointData()->GetScalars()->GetTuple1(i + dims[0] * (j + dims[1] * k));
  }, VTK_DOUBLE); // lit as composited, in double precision
  vtkSmartPointer<vtkVolumeProperty> blob = BlobProperty();
  blob->ShadeOn();
  blob->SetSpecularPower(7.5); // not a whole power: std::pow
  const std::pair<vtkImageData*, vtkVolumeProperty*> scenes[] = { { head, bone }, { blobs, blob },
    { doubles, blob } };
  for (const auto& scene : scenes)
  {
    const Render serial = RenderWith(scene.first, scene.second, true);
    for (int brick : { 13, 7 })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " brick " << brick << " type "
                                      << scene.first->GetScalarTypeAsString());
      const Render distributed = RenderWith(scene.first, scene.second, false, [&](vtkPOctreeRayCaster* c) {
        c->SetBrickSize(brick);
        c->SetCacheFraction(0.5);
      });
      orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
    }
  }
  // And lighting is on: the flat render of the head differs.
  bone->ShadeOff();
  const Render flat = RenderWith(head, bone, false);
  bone->ShadeOn();
  const Render lit = RenderWith(head, bone, false);
  EXPECT_NE(0, std::memcmp(flat.RGBA.data(), lit.RGBA.data(), flat.RGBA.size() * sizeof(float)));
}

TEST(Distributed, ImageBytesGatheredAreTheSerialOnesOverAnyBackground)
{
  // Without float output the ranks send their lit pixels as bytes over the background, and the
  // gatherers start from the background: the bytes must be the serial render's, on every gatherer.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  const auto bytesOf = [](vtkPOctreeRayCaster* c) {
    c->Update();
    vtkDataArray* a = c->GetOutput()->GetPointData()->GetScalars();
    std::vector<double> v;
    for (vtkIdType i = 0; a && i < a->GetNumberOfValues(); ++i)
    {
      v.push_back(a->GetComponent(i / 4, static_cast<int>(i % 4)));
    }
    return v;
  };
  for (bool toAll : { true, false })
  {
    for (const double grey : { 0.0, 0.3 })
    {
      SCOPED_TRACE(testing::Message() << "gather to all " << toAll << ", background " << grey);
      const auto configure = [&](vtkPOctreeRayCaster* c, bool serial) {
        c->SetInputData(head);
        c->SetVolumeProperty(bone);
        c->SetImageSize(72, 64);
        c->SetSegmentLength(64);
        c->SetBackground(grey, 0.5 * grey, 1.0);
        c->SetGatherToAll(toAll);
        c->SetController(serial ? nullptr : Ranks());
      };
      vtkNew<vtkPOctreeRayCaster> serial, distributed;
      configure(serial, true);
      configure(distributed, false);
      const std::vector<double> expected = bytesOf(serial), got = bytesOf(distributed);
      if (toAll || Rank() == 0 || NumberOfRanks() == 1)
      {
        ASSERT_EQ(expected.size(), got.size());
        EXPECT_TRUE(expected == got) << "the gathered bytes differ from the serial image";
        EXPECT_EQ(0, distributed->GetOutput()->GetPointData()->GetArray("RGBA") ? 1 : 0);
      }
    }
  }
}

TEST(Distributed, GradientOpacityRendersAreBitIdenticalToTheSerialOnes)
{
  // The ranks' octree classifies by scalars alone and the serial one by gradients too: the same
  // image all the same, since a node is skipped only where every sample has opacity 0.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  vtkNew<vtkPiecewiseFunction> surfaces;
  surfaces->AddPoint(0.0, 0.0);
  surfaces->AddPoint(60.0, 0.0);
  surfaces->AddPoint(300.0, 1.0);
  bone->SetGradientOpacity(surfaces);
  for (int shade : { 0, 1 })
  {
    bone->SetShade(shade);
    const Render serial = RenderWith(head, bone, true);
    for (int brick : { 13, 32 })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " brick " << brick << " shade " << shade);
      const Render distributed = RenderWith(head, bone, false, [&](vtkPOctreeRayCaster* c) {
        c->SetBrickSize(brick);
      });
      orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
    }
  }
}

TEST(Distributed, AVolumeOneVoxelThickIsTheSameSlabOnEveryRank)
{
  // Each rank extrudes its piece of the slice alike: the serial image, bit for bit.
  const int dims[3] = { 37, 29, 1 }; // a disc of BlobProperty's values, seen face on (down z)
  vtkSmartPointer<vtkImageData> blobs = orctest::MakeVolume(dims, [](int i, int j, int) {
    const double r2 = ((i - 18) * (i - 18) + (j - 14) * (j - 14)) / 150.0;
    return r2 < 1.0 ? 120.0 * (1.0 - r2) + 10.0 * std::sin(0.7 * i) : 0.0;
  });
  blobs->SetSpacing(1.0, 1.0, 4.0);
  const Render serial = RenderWith(blobs, BlobProperty(), true);
  for (int brick : { 13, 7 })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " brick " << brick);
    const Render distributed = RenderWith(blobs, BlobProperty(), false, [&](vtkPOctreeRayCaster* c) {
      c->SetBrickSize(brick);
    });
    orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  }
  EXPECT_GT(orctest::PixelsWithOpacityAbove(serial.RGBA, 0.0f), 100) << "the slab must show";
}

TEST(Distributed, GeometryRendersAreBitIdenticalToTheSerialOnes)
{
  // Every rank traces the same opaque geometry for the rays it marches: a slab through the head,
  // and a sphere beside it that rays reach after leaving the volume; with shading and gradient
  // opacity on as well (everything at once).
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  double b[6];
  vtkPOctreeRayCaster::ComputeWorldBounds(head, b);
  vtkNew<vtkCubeSource> slab;
  slab->SetBounds(b[0] + 30, b[1] - 30, 0.5 * (b[2] + b[3]) - 4, 0.5 * (b[2] + b[3]) + 4, b[4], b[5]);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(b[1] + 20, 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
  sphere->SetRadius(40);
  vtkNew<vtkAppendPolyData> both;
  both->AddInputConnection(slab->GetOutputPort());
  both->AddInputConnection(sphere->GetOutputPort());
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn();
  vtkNew<vtkPiecewiseFunction> surfaces;
  surfaces->AddPoint(0.0, 0.0);
  surfaces->AddPoint(300.0, 1.0);
  bone->SetGradientOpacity(surfaces);
  const auto withGeometry = [&](vtkPOctreeRayCaster* c) {
    c->SetGeometryConnection(both->GetOutputPort());
    vtkNew<vtkCamera> camera;
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(0.3, 1, 0.2);
    camera->SetViewUp(0, 0, 1);
    vtkPOctreeRayCaster::ResetCamera(camera, b, 72.0 / 64.0);
    camera->Zoom(0.8);
    c->SetCamera(camera);
  };
  const Render serial = RenderWith(head, bone, true, withGeometry);
  int opaque = 0;
  for (size_t k = 3; k < serial.RGBA.size(); k += 4)
  {
    opaque += serial.RGBA[k] == 1.0f ? 1 : 0;
  }
  EXPECT_GT(opaque, 500) << "the geometry must show";
  for (int schedule : { vtkPOctreeRayCaster::INTERLEAVED_STEALING, vtkPOctreeRayCaster::CONTIGUOUS })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " schedule " << schedule);
    const Render distributed = RenderWith(head, bone, false, [&](vtkPOctreeRayCaster* c) {
      withGeometry(c);
      c->SetBrickSize(13);
      c->SetSchedule(schedule);
    });
    orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  }
}

TEST(Distributed, IntensityProjectionsAreBitIdenticalToTheSerialOnes)
{
  // A projection reads bricks whatever their opacity (the maximum may lie where it is 0).
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (int mode : { vtkPOctreeRayCaster::MAXIMUM_INTENSITY_BLEND, vtkPOctreeRayCaster::MINIMUM_INTENSITY_BLEND,
         vtkPOctreeRayCaster::AVERAGE_INTENSITY_BLEND })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " blend mode " << mode);
    const auto configure = [&](vtkPOctreeRayCaster* c) {
      c->SetBlendMode(mode);
      c->SetBrickSize(24);
    };
    ExpectDistributedIsSerial(head, property, configure);
  }
}

TEST(Distributed, PreintegratedRendersAreBitIdenticalToTheSerialOnes)
{
  // An interval's end may lie in a brick whose own samples are all empty: every brick with a value is
  // seen, shaded or not, at a step finer and one coarser than a brick's apron.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (bool shade : { false, true })
  {
    property->SetShade(shade);
    for (double step : { 0.0, 3.0 })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " shade " << shade << " step " << step);
      const auto configure = [&](vtkPOctreeRayCaster* c) {
        c->PreIntegrationOn();
        c->SetBrickSize(24);
        if (step > 0)
        {
          c->SetSampleDistance(step);
        }
      };
      const Render serial = ExpectDistributedIsSerial(head, property, configure);
      EXPECT_GT(orctest::PixelsWithOpacityAbove(serial.RGBA, 0.5f), 72 * 64 / 10);
    }
  }
  property->SetShade(false);
}

TEST(Distributed, ErrorBoundedRendersAreBitIdenticalToTheSerialOnes)
{
  // Each leaf's step comes from its differences, which every rank finds in its own bricks and the
  // ranks combine: the same steps, segments and samples as one rank's, so the same bits.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (bool shade : { false, true })
  {
    property->SetShade(shade);
    for (double e : { 0.05, 0.01 })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " shade " << shade << " E " << e);
      const auto configure = [&](vtkPOctreeRayCaster* c) {
        c->SetMaximumError(e);
        c->SetBrickSize(24);
      };
      const Render serial = ExpectDistributedIsSerial(head, property, configure);
      EXPECT_GT(orctest::PixelsWithOpacityAbove(serial.RGBA, 0.5f), 72 * 64 / 10);
    }
  }
  property->SetShade(false);
}

/// This process's resident memory, bytes (from /proc/self/statm).
double ResidentBytes()
{
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0;
}

TEST(Distributed, AHundredRendersDoNotGrowMemoryOrLeaveMessages)
{
  // Each render ends with a probe for messages of the exchange left over (an error if any); here
  // 100 renders with a turning camera, after 10 to warm up, must not grow the resident memory.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkNew<vtkCamera> camera;
  vtkNew<vtkPOctreeRayCaster> caster;
  caster->SetInputData(head);
  caster->SetVolumeProperty(property);
  caster->SetImageSize(48, 48);
  caster->SetSegmentLength(64);
  caster->SetBrickSize(24);
  caster->SetCacheFraction(0.1); // evictions too
  // Bricks by message, through the cache. (With host sharing, the turning views would touch more of
  // the host's shared window frame by frame, which counts in the resident size without being a leak.)
  caster->HostSharingOff();
  caster->GatherToAllOn();
  caster->SetCamera(camera);
  caster->SetAutoCamera(true);
  caster->SetController(Ranks());
  double before = 0;
  for (int frame = 0; frame < 110; ++frame)
  {
    camera->SetPosition(std::cos(0.3 * frame), std::sin(0.3 * frame), 0.2);
    camera->SetFocalPoint(0, 0, 0);
    camera->SetViewUp(0, 0, 1);
    caster->Update();
    ASSERT_EQ(caster->GetOutput()->GetNumberOfPoints(), 48 * 48) << "frame " << frame << " failed";
    if (frame == 9)
    {
      before = ResidentBytes();
    }
  }
  const double growth = ResidentBytes() - before;
  std::cout << "rank " << Rank() << ": resident memory grew " << growth / 1e6 << " MB over 100 renders\n";
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's quarantine and shadow memory make the resident size swing by tens of MB; it
  // checks the renders' memory itself (and the leftover probe runs either way).
#else
  EXPECT_LT(growth, 4e6);
#endif
}

TEST(Distributed, BrickCountNotAMultipleOfRanksAndMoreRanksThanBricks)
{
  const int odd[3] = { 36, 8, 50 }; // bricks of 7: 5 x 1 x 7 = 35
  const int few[3] = { 40, 8, 8 };  // bricks of 8: 5 x 1 x 1 = 5
  for (const int* dims : { odd, few })
  {
    vtkSmartPointer<vtkImageData> volume = BlobVolume(dims);
    const int brick = dims == odd ? 7 : 8;
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << ", volume " << dims[0] << "x"
                                    << dims[1] << "x" << dims[2] << ", brick " << brick);
    const Render serial = RenderWith(volume, BlobProperty(), true);
    for (double cache : { 0.5, 1.0 }) // a brick of the small volume is 11 % of it
    {
      const Render distributed = RenderWith(volume, BlobProperty(), false, [&](vtkPOctreeRayCaster* c) {
        c->SetBrickSize(brick);
        c->SetCacheFraction(cache);
        c->SetLeafSize(4);
      });
      orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
      if (NumberOfRanks() > 1)
      {
        EXPECT_EQ(orctest::Statistic(distributed.Caster, "Bricks"), dims == odd ? 35 : 5);
      }
    }
  }
}

TEST(Distributed, RaysAlongBrickFacesAreBitIdenticalToTheSerialOnes)
{
  // A parallel view straight down x whose pixel centres lie on every inner voxel plane y = j, z = k,
  // among them the faces of the bricks (of 8 cells: planes 8, 16, 24) and of the octree's nodes: each
  // ray runs along faces where two or four bricks meet, and must take the serial image's samples
  // from whichever brick holds them.
  const int dims[3] = { 33, 33, 33 };
  vtkSmartPointer<vtkImageData> volume = BlobVolume(dims);
  auto alongFaces = [](vtkPOctreeRayCaster* c) {
    vtkNew<vtkCamera> camera;
    camera->ParallelProjectionOn();
    camera->SetPosition(-50, 16, 16);
    camera->SetFocalPoint(0, 16, 16);
    camera->SetViewUp(0, 0, 1);
    camera->SetParallelScale(15.5); // 31 pixels a side, 1 apart: centres at 1 .. 31
    c->SetCamera(camera);
    c->SetImageSize(31, 31);
    c->SetSegmentLength(32);
    c->SetLeafSize(4);
  };
  for (double step : { 0.5, 1.0 })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << ", step " << step);
    const Render distributed = RenderWith(volume, BlobProperty(), false, [&](vtkPOctreeRayCaster* c) {
      alongFaces(c);
      c->SetBrickSize(8);
      c->SetCacheFraction(0.3);
      c->SetSampleDistance(step);
    });
    const Render again = RenderWith(volume, BlobProperty(), true, [&](vtkPOctreeRayCaster* c) {
      alongFaces(c);
      c->SetSampleDistance(step);
    });
    orctest::ExpectBitIdentical(again.RGBA, distributed.RGBA);
    EXPECT_GT(orctest::PixelsWithOpacityAbove(again.RGBA, 0.0f), 100) << "the view must see the blob";
  }
}

TEST(Distributed, MoreRanksThanTasks)
{
  const int dims[3] = { 20, 18, 16 };
  vtkSmartPointer<vtkImageData> volume = BlobVolume(dims);
  auto tiny = [](vtkPOctreeRayCaster* c) {
    c->SetImageSize(6, 5);
    c->SetSegmentLength(16); // 2 tasks
  };
  const Render serial = RenderWith(volume, BlobProperty(), true, tiny);
  for (int schedule : { vtkPOctreeRayCaster::CONTIGUOUS, vtkPOctreeRayCaster::INTERLEAVED_STEALING })
  {
    const Render distributed = RenderWith(volume, BlobProperty(), false, [&](vtkPOctreeRayCaster* c) {
      tiny(c);
      c->SetSchedule(schedule);
      c->SetBrickSize(4);
    });
    orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  }
}

TEST(Distributed, CacheStaysWithinBudgetAndFetchesEachBrickOnceWhenWhole)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  const Render serial = RenderWith(head, property, true);
  for (double cache : { 0.03, 0.1, 1.0 })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " cache " << cache);
    const Render distributed = RenderWith(head, property, false, [&](vtkPOctreeRayCaster* c) {
      c->SetCacheFraction(cache);
      c->SetBrickSize(16);
    });
    orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
    if (NumberOfRanks() == 1)
    {
      continue;
    }
    const double budget = orctest::Statistic(distributed.Caster, "CacheBudgetBytes");
    EXPECT_LE(Mine(distributed.Caster, "PerRank_peak_cache_bytes"), budget);
    EXPECT_GT(Mine(distributed.Caster, "PerRank_peak_cache_bytes"), 0);
    if (cache == 1.0)
    {
      // Every remote brick at most once, and never one the transfer function makes transparent.
      const double bricks = orctest::Statistic(distributed.Caster, "Bricks");
      const double remote = bricks - std::ceil((bricks - Rank()) / NumberOfRanks());
      EXPECT_LE(Mine(distributed.Caster, "PerRank_bricks_fetched"), remote);
      EXPECT_EQ(Mine(distributed.Caster, "PerRank_evictions"), 0);
    }
  }
}

TEST(Distributed, HostSharingReadsTheHostsBricksAndMovesNone)
{
  // Every rank of this test runs on one host: with host sharing, each reads the others' bricks from
  // the host's shared window, so no brick moves, no task faults even with a cache of one brick, and
  // the image is the serial one, flat and shaded (whose bricks keep a wider apron).
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  for (bool shade : { false, true })
  {
    property->SetShade(shade);
    const Render serial = RenderWith(head, property, true);
    for (double cache : { 0.001, 0.2 })
    {
      SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " shade " << shade << " cache " << cache);
      const auto shared = [&](vtkPOctreeRayCaster* c) {
        c->HostSharingOn();
        c->SetBrickSize(16);
        c->SetCacheFraction(cache);
      };
      const Render distributed = RenderWith(head, property, false, shared);
      orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
      if (NumberOfRanks() == 1)
      {
        continue;
      }
      EXPECT_EQ(Mine(distributed.Caster, "PerRank_bytes_received"), 0);
      EXPECT_EQ(Mine(distributed.Caster, "PerRank_bricks_fetched"), 0);
      EXPECT_EQ(Mine(distributed.Caster, "PerRank_faulted_tasks"), 0);
      EXPECT_EQ(Mine(distributed.Caster, "PerRank_host_shared_bytes"),
        Total(distributed.Caster, "PerRank_own_brick_bytes") - Mine(distributed.Caster, "PerRank_own_brick_bytes"));
      // A second frame, turned, reads the same window (the buffer is not rebuilt).
      vtkNew<vtkCamera> turned;
      turned->DeepCopy(distributed.Caster->GetLastCamera());
      turned->Azimuth(40);
      const Render serialTurned = RenderWith(head, property, true, [&](vtkPOctreeRayCaster* c) { c->SetCamera(turned); });
      distributed.Caster->SetCamera(turned);
      orctest::ExpectBitIdentical(serialTurned.RGBA, orctest::RenderRGBA(distributed.Caster), "turned");
      EXPECT_EQ(orctest::Statistic(distributed.Caster, "OctreeBuildSeconds"), 0.0);
      // Off, the same render fetches by message.
      const Render byMessage = RenderWith(head, property, false, [&](vtkPOctreeRayCaster* c) {
        c->SetBrickSize(16);
        c->SetCacheFraction(cache);
      });
      orctest::ExpectBitIdentical(serial.RGBA, byMessage.RGBA, "host sharing off");
      EXPECT_GT(Total(byMessage.Caster, "PerRank_bytes_received"), 0);
    }
  }
}

TEST(Distributed, HostSharingAcrossHostsSendsBricksFromTheOwnersWindows)
{
  // One rank to a "host" (ORC_TEST_RANKS_PER_HOST=1): each rank's window holds only its own bricks,
  // each after its brick data header, and every other brick travels by message, sent from the
  // owner's window as it lies there. The image is the serial one, flat and shaded.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  struct OneRankPerHost // set for this test only, however it ends
  {
    OneRankPerHost() { setenv("ORC_TEST_RANKS_PER_HOST", "1", 1); }
    ~OneRankPerHost() { unsetenv("ORC_TEST_RANKS_PER_HOST"); }
  } oneRankPerHost;
  for (bool shade : { false, true })
  {
    SCOPED_TRACE(testing::Message() << "ranks " << NumberOfRanks() << " shade " << shade);
    property->SetShade(shade);
    const Render serial = RenderWith(head, property, true);
    const Render distributed = RenderWith(head, property, false, [](vtkPOctreeRayCaster* c) {
      c->HostSharingOn();
      c->SetBrickSize(16);
      c->SetCacheFraction(0.2);
    });
    orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
    EXPECT_EQ(Mine(distributed.Caster, "PerRank_host_shared_bytes"), 0);
    if (NumberOfRanks() > 1)
    {
      EXPECT_GT(Total(distributed.Caster, "PerRank_bricks_fetched"), 0);
      EXPECT_GT(Total(distributed.Caster, "PerRank_bytes_received"), 0);
      // Every brick's bytes received were sent (with the requests and signals besides).
      EXPECT_GE(Total(distributed.Caster, "PerRank_bytes_sent"), Total(distributed.Caster, "PerRank_bytes_received"));
    }
  }
}

TEST(Distributed, TransparentBricksAreNeverFetched)
{
  // The left half (x < 24) is 0, which the transfer function makes fully transparent.
  const int dims[3] = { 49, 17, 17 };
  vtkSmartPointer<vtkImageData> volume = orctest::MakeVolume(
    dims, [](int i, int j, int k) { return i < 24 ? 0.0 : 50.0 + 40.0 * std::sin(0.4 * (i + j + k)); });
  const Render serial = RenderWith(volume, BlobProperty(), true);
  const Render distributed = RenderWith(volume, BlobProperty(), false, [](vtkPOctreeRayCaster* c) {
    c->SetBrickSize(8); // 6 x 2 x 2 bricks; x bricks 0-2 (cells 0-23, voxels up to 24) ...
    c->SetCacheFraction(1.0);
  });
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  if (NumberOfRanks() > 1)
  {
    // Bricks with x index 0..1 hold only zeros (voxels 0..16): 8 of the 24 bricks are transparent.
    int visibleRemote = 0;
    for (int b = 0; b < 24; ++b)
    {
      visibleRemote += (b % 6 >= 2 && b % NumberOfRanks() != Rank()) ? 1 : 0;
    }
    EXPECT_LE(Mine(distributed.Caster, "PerRank_bricks_fetched"), visibleRemote);
  }
}

TEST(Distributed, BricksBehindWhatStopsEveryRayAreNeverFetched)
{
  // An opaque slab (z >= 24) over translucent data, seen from above along -z in parallel projection:
  // every ray stops at its first sample, in the top layer of bricks. Rays fetch bricks as they reach
  // them, so the three layers below, whose footprints cover every task, never move.
  const int dims[3] = { 33, 33, 33 };
  vtkSmartPointer<vtkImageData> volume =
    orctest::MakeVolume(dims, [](int, int, int k) { return k >= 24 ? 200.0 : 100.0; });
  vtkSmartPointer<vtkVolumeProperty> property = BlobProperty();
  property->GetScalarOpacity()->AddPoint(200, 1.0);
  vtkNew<vtkCamera> above;
  above->SetPosition(16, 16, 200);
  above->SetFocalPoint(16, 16, 16);
  above->SetViewUp(0, 1, 0);
  above->ParallelProjectionOn();
  above->SetParallelScale(20);
  const auto configure = [&](vtkPOctreeRayCaster* c) {
    c->SetCamera(above);
    c->SetBrickSize(8); // 4 x 4 x 4 bricks, the top layer (cells z 24-31) ids 48-63
    c->SetCacheFraction(1.0);
    c->HostSharingOff();
  };
  const Render serial = RenderWith(volume, property, true, configure);
  EXPECT_EQ(orctest::Statistic(serial.Caster, "EarlyTerminations"), orctest::Statistic(serial.Caster, "Rays"));
  const Render distributed = RenderWith(volume, property, false, configure);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  if (NumberOfRanks() > 1)
  {
    int topRemote = 0;
    for (int b = 48; b < 64; ++b)
    {
      topRemote += b % NumberOfRanks() != Rank() ? 1 : 0;
    }
    EXPECT_LE(Mine(distributed.Caster, "PerRank_bricks_fetched"), topRemote);
    EXPECT_GT(Total(distributed.Caster, "PerRank_bricks_fetched"), 0);
  }
}

TEST(Distributed, AWarmFrameFetchesBeforeItMarchesAndParksNoRay)
{
  // A first frame fetches what its rays reach as they park there. The frame after asks first, for
  // each task, for what its rays read the frame before, before the task is marched: no ray parks,
  // although the cache is too small for the volume (without this, 211 of 838 rays parked at 2 ranks),
  // and the image is the same. Round-robin tasks: each rank marches the same tasks in both frames.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  const auto configure = [](vtkPOctreeRayCaster* c) {
    c->HostSharingOff();
    c->SetBrickSize(16);
    c->SetCacheFraction(0.05);
    c->SetSchedule(vtkPOctreeRayCaster::INTERLEAVED); // the same tasks every frame
  };
  const Render serial = RenderWith(head, property, true, configure);
  const Render distributed = RenderWith(head, property, false, configure);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA, "first frame");
  if (NumberOfRanks() > 1)
  {
    EXPECT_GT(Total(distributed.Caster, "PerRank_parked_rays"), 0);
    EXPECT_GT(Total(distributed.Caster, "PerRank_fetch_rounds"), 0);
  }
  distributed.Caster->Modified(); // the same frame again: the bricks stay, the caches too
  orctest::ExpectBitIdentical(serial.RGBA, orctest::RenderRGBA(distributed.Caster), "second frame");
  if (NumberOfRanks() > 1)
  {
    EXPECT_EQ(Mine(distributed.Caster, "PerRank_parked_rays"), 0);
    EXPECT_EQ(Mine(distributed.Caster, "PerRank_fetch_rounds"), 0);
    EXPECT_GT(Total(distributed.Caster, "PerRank_evictions"), 0); // the cache does not hold it all
  }
}

/// A set-up that shows the head small in the bottom-left corner of the 72 x 64 image, where the
/// Hilbert curve starts (with contiguous tasks of equal counts, rank 0 gets all the work), in tasks of
/// 16 pixels under `schedule`.
std::function<void(vtkPOctreeRayCaster*)> HeadInTheCurvesFirstCorner(vtkImageData* head, int schedule)
{
  auto camera = vtkSmartPointer<vtkCamera>::New();
  camera->SetPosition(0, 1, 0);
  camera->SetViewUp(0, 0, 1);
  double bounds[6];
  vtkPOctreeRayCaster::ComputeWorldBounds(head, bounds);
  vtkPOctreeRayCaster::ResetCamera(camera, bounds, 72.0 / 64.0);
  camera->Dolly(0.4); // further away: the head fills a corner only
  double up[3], forward[3], right[3];
  camera->GetViewUp(up);
  camera->GetDirectionOfProjection(forward);
  vtkMath::Cross(forward, up, right);
  const double shift = 0.7 * camera->GetDistance() * std::tan(vtkMath::RadiansFromDegrees(15.0));
  double position[3], focal[3];
  camera->GetPosition(position);
  camera->GetFocalPoint(focal);
  for (int k = 0; k < 3; ++k)
  {
    position[k] += shift * (right[k] + up[k]);
    focal[k] += shift * (right[k] + up[k]);
  }
  camera->SetPosition(position);
  camera->SetFocalPoint(focal);
  return [camera, schedule](vtkPOctreeRayCaster* c) {
    c->SetCamera(camera);
    c->SetSegmentLength(16);
    c->SetSchedule(schedule);
  };
}

TEST(Distributed, IdleRanksStealFromBusyOnes)
{
  if (NumberOfRanks() < 2)
  {
    GTEST_SKIP() << "stealing needs two ranks";
  }
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  const auto setup = HeadInTheCurvesFirstCorner(head, vtkPOctreeRayCaster::STEALING);
  const Render serial = RenderWith(head, orctest::CTBoneProperty(), true, setup);
  const Render distributed = RenderWith(head, orctest::CTBoneProperty(), false, setup);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  if (Rank() == 0)
  {
    EXPECT_GT(Total(distributed.Caster, "PerRank_steals"), 0);
    EXPECT_EQ(Total(distributed.Caster, "PerRank_tasks_stolen"),
      Total(distributed.Caster, "PerRank_tasks_given"));
  }
}

TEST(Distributed, ContiguousSharesFollowTheTaskTimesOfTheRenderBefore)
{
  if (NumberOfRanks() < 2)
  {
    GTEST_SKIP() << "shares need two ranks";
  }
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  const auto setup = HeadInTheCurvesFirstCorner(head, vtkPOctreeRayCaster::CONTIGUOUS); // no stealing: the shares are what they were cut
  const Render serial = RenderWith(head, orctest::CTBoneProperty(), true, setup);
  Render distributed = RenderWith(head, orctest::CTBoneProperty(), false, setup);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  const std::int64_t tasks = static_cast<std::int64_t>(orctest::Statistic(distributed.Caster, "Tasks"));
  const int ranks = NumberOfRanks(), rank = Rank();
  // The first render has no times to follow: equal counts.
  const std::int64_t equal =
    orc::TaskQueue::ContiguousShareBegin(tasks, rank + 1, ranks) - orc::TaskQueue::ContiguousShareBegin(tasks, rank, ranks);
  EXPECT_EQ(Mine(distributed.Caster, "PerRank_tasks_done"), static_cast<double>(equal));
  // The second, the same view again: rank 0's share held all of the head's tasks, which cost far
  // more than those of empty pixels, so its share is cut down to a part of them. (Checked on two
  // ranks, where the other's tasks are all empty; on more, ranks that share a core time each other's
  // waits into their tasks.)
  distributed.Caster->Modified();
  distributed.RGBA = orctest::RenderRGBA(distributed.Caster);
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
  EXPECT_EQ(Total(distributed.Caster, "PerRank_tasks_done"), static_cast<double>(tasks));
  if (rank == 0 && ranks == 2)
  {
    const std::int64_t firstShare = orc::TaskQueue::ContiguousShareBegin(tasks, 1, ranks);
    EXPECT_LT(Mine(distributed.Caster, "PerRank_tasks_done"), 0.75 * static_cast<double>(firstShare));
  }
  // Another image size: its tasks are other tasks, and the shares equal counts again.
  distributed.Caster->SetImageSize(64, 64);
  distributed.RGBA = orctest::RenderRGBA(distributed.Caster);
  const std::int64_t tasks64 = static_cast<std::int64_t>(orctest::Statistic(distributed.Caster, "Tasks"));
  EXPECT_EQ(Mine(distributed.Caster, "PerRank_tasks_done"),
    static_cast<double>(orc::TaskQueue::ContiguousShareBegin(tasks64, rank + 1, ranks) -
      orc::TaskQueue::ContiguousShareBegin(tasks64, rank, ranks)));
}

TEST(Distributed, SecondRenderWithNewViewAndTransferFunctionReusesTheOctree)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkNew<vtkCamera> camera;
  Render distributed = RenderWith(head, property, false);
  camera->DeepCopy(distributed.Caster->GetLastCamera());
  camera->Azimuth(50);
  camera->Elevation(20);
  camera->OrthogonalizeViewUp();
  property->GetScalarOpacity()->AddPoint(300, 0.05);
  distributed.Caster->SetCamera(camera);
  distributed.RGBA = orctest::RenderRGBA(distributed.Caster);
  EXPECT_EQ(orctest::Statistic(distributed.Caster, "OctreeBuildSeconds"), 0.0);
  const Render serial = RenderWith(head, property, true, [&](vtkPOctreeRayCaster* c) { c->SetCamera(camera); });
  orctest::ExpectBitIdentical(serial.RGBA, distributed.RGBA);
}

TEST(Distributed, AProblemOnOneRankStopsEveryRank)
{
  if (NumberOfRanks() < 2)
  {
    GTEST_SKIP() << "needs two ranks";
  }
  const int dims[3] = { 12, 12, 12 };
  vtkSmartPointer<vtkImageData> volume = BlobVolume(dims);
  vtkNew<vtkPOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetController(Ranks());
  caster->SetCacheFraction(1.0); // the whole volume is one brick
  if (Rank() != NumberOfRanks() - 1)
  {
    caster->SetVolumeProperty(BlobProperty()); // the last rank has none
  }
  bool failed = false;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetClientData(&failed);
  observer->SetCallback([](vtkObject*, unsigned long, void* client, void* message) {
    *static_cast<bool*>(client) = true;
    std::cout << "rank " << Rank() << " reported: " << static_cast<const char*>(message) << "\n";
  });
  caster->AddObserver(vtkCommand::ErrorEvent, observer);
  caster->Update(); // must return on every rank, with an error
  EXPECT_TRUE(failed);
  // The ranks are still in step: a good render afterwards works.
  caster->SetVolumeProperty(BlobProperty());
  failed = false;
  caster->Update();
  EXPECT_FALSE(failed);
}

/// On ranks other than 0: print failed assertions only, with the rank.
class FailurePrinter : public testing::EmptyTestEventListener
{
  void OnTestPartResult(const testing::TestPartResult& result) override
  {
    if (result.failed())
    {
      std::cerr << "rank " << Rank() << ": " << result.file_name() << ":" << result.line_number()
                << ": " << result.summary() << "\n";
    }
  }
};

int main(int argc, char** argv)
{
  vtkNew<vtkMPIController> controller;
  controller->Initialize(&argc, &argv);
  vtkMultiProcessController::SetGlobalController(controller);
  testing::InitGoogleTest(&argc, argv);
  if (controller->GetLocalProcessId() != 0)
  {
    // Only rank 0 prints the test log; the others report failures through the exit code.
    testing::TestEventListeners& listeners = testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new FailurePrinter);
  }
  int failed = RUN_ALL_TESTS() != 0 ? 1 : 0, anyFailed = 0;
  controller->AllReduce(&failed, &anyFailed, 1, vtkCommunicator::MAX_OP);
  if (anyFailed && !failed)
  {
    std::cerr << "rank " << controller->GetLocalProcessId() << ": another rank failed\n";
  }
  vtkMultiProcessController::SetGlobalController(nullptr);
  controller->Finalize();
  return anyFailed;
}
