// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// vtkOctreeRayCastVolumeMapper in a render window (run under xvfb-run): the window shows the filter's
// image exactly, opaque geometry in front hides the volume and leaves the rest unchanged, the
// volume's matrix is honoured, and a new camera re-marches without rebuilding the octree.
#include "orcTestHelpers.h"
#include "orcWindowHelpers.h"
#include "vtkOctreeRayCastVolumeMapper.h"

#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkCubeSource.h"
#include "vtkMatrix4x4.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkWindowToImageFilter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace
{

constexpr int Width = 200, Height = 160;

struct Scene
{
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkOctreeRayCastVolumeMapper> Mapper;

  Scene(vtkImageData* data, vtkVolumeProperty* property)
  {
    this->Window->SetOffScreenRendering(1);
    this->Window->SetSize(Width, Height);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(0, 0, 0);
    this->Mapper->SetInputData(data);
    this->Volume->SetMapper(this->Mapper);
    this->Volume->SetProperty(property);
    this->Renderer->AddVolume(this->Volume);
  }

  /// The window's RGB after a render, row 0 at the bottom.
  std::vector<int> Shot()
  {
    this->Window->Render();
    return orctest::WindowRGB(this->Window);
  }
};

/// The filter's image of the same view: RGB over black, row 0 at the bottom.
std::vector<int> FilterImage(
  vtkImageData* data, vtkVolumeProperty* property, vtkCamera* camera, bool clip = false)
{
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetClipToCameraRange(clip);
  caster->SetInputData(data);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(Width, Height);
  return orctest::CasterRGB(caster);
}

int LargestDifference(const std::vector<int>& a, const std::vector<int>& b)
{
  EXPECT_EQ(a.size(), b.size());
  int worst = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
  {
    worst = std::max(worst, std::abs(a[k] - b[k]));
  }
  return worst;
}

vtkSmartPointer<vtkImageData> Head()
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  EXPECT_TRUE(head) << "run Data/fetch_data.py first";
  return head;
}

} // namespace

TEST(VolumeMapper, TheWindowShowsTheFiltersImage)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Renderer->ResetCamera();
  scene.Renderer->GetActiveCamera()->Azimuth(30);
  scene.Renderer->GetActiveCamera()->Elevation(15);
  scene.Renderer->ResetCameraClippingRange();
  const std::vector<int> shot = scene.Shot();
  const std::vector<int> expected = FilterImage(head, property, scene.Renderer->GetActiveCamera());
  const int worst = LargestDifference(shot, expected);
  std::cout << "window against the filter: largest difference " << worst << " levels\n";
  EXPECT_LE(worst, 2);
  double sum = 0;
  for (int v : shot)
  {
    sum += v;
  }
  EXPECT_GT(sum / shot.size(), 10.0) << "the window shows nothing";

  // A new camera re-marches: the octree is kept (its build time is the first render's).
  const double built = orctest::Statistic(scene.Mapper->GetCaster(), "OctreeBuildSeconds");
  scene.Renderer->GetActiveCamera()->Azimuth(40);
  scene.Shot();
  EXPECT_EQ(orctest::Statistic(scene.Mapper->GetCaster(), "OctreeBuildSeconds"), built);
}

TEST(VolumeMapper, TheCamerasClippingPlanesCutTheVolume)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Renderer->ResetCamera();
  vtkCamera* camera = scene.Renderer->GetActiveCamera();
  camera->Elevation(-90); // from below: the near plane through the middle opens the skull
  camera->OrthogonalizeViewUp();
  const std::vector<int> whole = scene.Shot(); // the clipping range reset to hold all of the head
  const double middle = camera->GetDistance();
  camera->SetClippingRange(middle - 10.0, middle + 60.0);
  const std::vector<int> cut = scene.Shot();
  const int worst = LargestDifference(cut, FilterImage(head, property, camera, true));
  std::cout << "clipped window against the clipped filter: largest difference " << worst << " levels\n";
  EXPECT_LE(worst, 2);
  EXPECT_GT(LargestDifference(cut, whole), 50) << "the clipping planes changed nothing";
}

TEST(VolumeMapper, InteractiveFramesCastFewerRaysAndAStillFrameAllOfThem)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Renderer->ResetCamera();
  scene.Renderer->GetActiveCamera()->Azimuth(20);
  scene.Renderer->ResetCameraClippingRange();
  const std::vector<int> still = scene.Shot(); // the window's default update rate: still
  EXPECT_EQ(scene.Mapper->GetLastImageSampleDistance(), 1.0);

  // As while the mouse turns it: 1 ms for the frame, far less than a full image takes.
  scene.Window->SetDesiredUpdateRate(1000.0);
  const std::vector<int> moving = scene.Shot();
  const double distance = scene.Mapper->GetLastImageSampleDistance();
  const int* rays = scene.Mapper->GetCaster()->GetImageSize();
  std::cout << "interactive frame: image sample distance " << distance << ", " << rays[0] << " x "
            << rays[1] << " rays for " << Width << " x " << Height << " pixels\n";
  EXPECT_GT(distance, 1.5);
  EXPECT_LT(rays[0] * rays[1], Width * Height / 2);
  double off = 0;
  for (std::size_t k = 0; k < still.size(); ++k)
  {
    off += std::abs(still[k] - moving[k]);
  }
  off /= still.size();
  std::cout << "interactive frame against the still one: mean difference " << off << " levels\n";
  EXPECT_GT(off, 0.0);   // coarser,
  EXPECT_LT(off, 20.0);  // but the same picture, scaled to the window

  // Still again: a ray per pixel, the filter's image.
  scene.Window->SetDesiredUpdateRate(0.0001);
  const std::vector<int> again = scene.Shot();
  EXPECT_EQ(scene.Mapper->GetLastImageSampleDistance(), 1.0);
  EXPECT_LE(LargestDifference(again, FilterImage(head, property, scene.Renderer->GetActiveCamera())), 2);
}

TEST(VolumeMapper, OpaqueGeometryInFrontHidesTheVolumeAndNothingElse)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Renderer->ResetCamera();
  vtkCamera* camera = scene.Renderer->GetActiveCamera();
  const std::vector<int> volumeOnly = scene.Shot();

  // A small cube between the camera and the volume's centre, off to one side.
  double bounds[6];
  head->GetBounds(bounds);
  const double* eye = camera->GetPosition();
  const double centre[3] = { (bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2,
    (bounds[4] + bounds[5]) / 2 };
  vtkNew<vtkCubeSource> cube;
  cube->SetCenter(0.35 * centre[0] + 0.65 * eye[0] + 5, 0.35 * centre[1] + 0.65 * eye[1],
    0.35 * centre[2] + 0.65 * eye[2]);
  cube->SetXLength(30);
  cube->SetYLength(30);
  cube->SetZLength(30);
  vtkNew<vtkPolyDataMapper> cubeMapper;
  cubeMapper->SetInputConnection(cube->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(cubeMapper);
  actor->GetProperty()->SetColor(0.1, 0.9, 0.2);
  actor->GetProperty()->LightingOff();
  scene.Renderer->AddActor(actor);
  scene.Renderer->ResetCameraClippingRange();
  const std::vector<int> both = scene.Shot();
  scene.Volume->VisibilityOff();
  const std::vector<int> cubeOnly = scene.Shot();

  int covered = 0, hiddenVolume = 0, worstCovered = 0, worstBeside = 0;
  for (std::size_t p = 0; p < both.size() / 3; ++p)
  {
    const bool isCube = cubeOnly[3 * p + 1] > 100;
    for (int c = 0; c < 3; ++c)
    {
      const int d = std::abs(both[3 * p + c] - (isCube ? cubeOnly : volumeOnly)[3 * p + c]);
      (isCube ? worstCovered : worstBeside) = std::max(isCube ? worstCovered : worstBeside, d);
    }
    covered += isCube ? 1 : 0;
    hiddenVolume += isCube && volumeOnly[3 * p] + volumeOnly[3 * p + 1] + volumeOnly[3 * p + 2] > 30 ? 1 : 0;
  }
  std::cout << "cube covers " << covered << " pixels, " << hiddenVolume << " of them over the volume; "
            << "largest difference: under the cube " << worstCovered << ", beside it " << worstBeside << "\n";
  EXPECT_GT(hiddenVolume, 100) << "the cube should stand in front of the volume";
  EXPECT_LE(worstCovered, 2) << "the volume shows through an opaque cube in front of it";
  EXPECT_LE(worstBeside, 2) << "the cube changed the volume beside it";
}

TEST(VolumeMapper, TheVolumesMatrixIsHonoured)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene still(head, property);
  still.Renderer->ResetCamera();
  const std::vector<int> reference = still.Shot();

  // Moved and turned, with the camera moved and turned alike: the same picture.
  Scene moved(head, property);
  moved.Volume->SetOrigin(120, 120, 80);
  moved.Volume->RotateZ(35);
  moved.Volume->SetPosition(40, -25, 10);
  vtkMatrix4x4* m = moved.Volume->GetMatrix();
  vtkCamera* from = still.Renderer->GetActiveCamera();
  vtkCamera* to = moved.Renderer->GetActiveCamera();
  double p[4] = { from->GetPosition()[0], from->GetPosition()[1], from->GetPosition()[2], 1 };
  double f[4] = { from->GetFocalPoint()[0], from->GetFocalPoint()[1], from->GetFocalPoint()[2], 1 };
  double u[4] = { from->GetViewUp()[0], from->GetViewUp()[1], from->GetViewUp()[2], 0 };
  double q[4];
  m->MultiplyPoint(p, q);
  to->SetPosition(q[0], q[1], q[2]);
  m->MultiplyPoint(f, q);
  to->SetFocalPoint(q[0], q[1], q[2]);
  m->MultiplyPoint(u, q);
  to->SetViewUp(q[0], q[1], q[2]);
  to->SetViewAngle(from->GetViewAngle());
  moved.Renderer->ResetCameraClippingRange();
  const int worst = LargestDifference(moved.Shot(), reference);
  std::cout << "moved and turned volume: largest difference " << worst << " levels\n";
  EXPECT_LE(worst, 2);
}

TEST(VolumeMapper, ANonUniformlyScaledVolumeIsTheVolumeWithScaledSpacing)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Volume->SetScale(1.0, 1.6, 0.7); // stretched, squashed, turned and moved
  scene.Volume->RotateZ(30);
  scene.Volume->SetPosition(10, -5, 3);
  scene.Renderer->ResetCamera();
  scene.Renderer->GetActiveCamera()->Elevation(20);
  scene.Renderer->GetActiveCamera()->OrthogonalizeViewUp();
  scene.Renderer->ResetCameraClippingRange();
  const std::vector<int> shot = scene.Shot();

  // The same placement as data: world = R S x + p, so spacing S s, direction R, origin R S o + p.
  vtkMatrix4x4* m = scene.Volume->GetMatrix();
  vtkNew<vtkImageData> placed;
  placed->ShallowCopy(head);
  const double scale[3] = { 1.0, 1.6, 0.7 };
  double spacing[3], direction[9];
  for (int c = 0; c < 3; ++c)
  {
    spacing[c] = head->GetSpacing()[c] * scale[c];
    for (int r = 0; r < 3; ++r)
    {
      direction[3 * r + c] = m->GetElement(r, c) / scale[c];
    }
  }
  placed->SetSpacing(spacing);
  placed->SetDirectionMatrix(direction);
  const double o[4] = { head->GetOrigin()[0], head->GetOrigin()[1], head->GetOrigin()[2], 1 };
  double origin[4];
  m->MultiplyPoint(o, origin);
  placed->SetOrigin(origin);
  const int worst = LargestDifference(shot, FilterImage(placed, property, scene.Renderer->GetActiveCamera()));
  std::cout << "non-uniformly scaled volume against the volume with scaled spacing: largest difference "
            << worst << " levels\n";
  EXPECT_LE(worst, 2);
}

TEST(VolumeMapper, ReportsProgressAndStopsWhenTheWindowAsksToAbort)
{
  vtkSmartPointer<vtkImageData> head = Head();
  ASSERT_TRUE(head);
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  Scene scene(head, property);
  scene.Renderer->ResetCamera();
  int reports = 0;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetClientData(&reports);
  progress->SetCallback([](vtkObject*, unsigned long, void* client, void*) { ++*static_cast<int*>(client); });
  scene.Mapper->AddObserver(vtkCommand::VolumeMapperRenderProgressEvent, progress);
  const std::vector<int> whole = scene.Shot();
  EXPECT_GT(reports, 5) << "the mapper passed on too few progress reports";

  // The window asks to abort once the march has begun (at its first progress report, as an event
  // loop would set AbortRender when the user moves on; set earlier, the whole frame would stop before
  // the volume): the march stops early.
  struct Asking
  {
    vtkRenderWindow* Window;
  } asking{ scene.Window };
  vtkNew<vtkCallbackCommand> ask;
  ask->SetClientData(&asking);
  ask->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
    static_cast<Asking*>(client)->Window->SetAbortRender(1);
  });
  const unsigned long startTag = scene.Mapper->AddObserver(vtkCommand::VolumeMapperRenderProgressEvent, ask);
  scene.Mapper->GetCaster()->GlobalWarningDisplayOff(); // the caster warns of the partial image
  const double wholeRays = orctest::Statistic(scene.Mapper->GetCaster(), "Rays");
  scene.Window->Render();
  scene.Mapper->RemoveObserver(startTag);
  const double partialRays = orctest::Statistic(scene.Mapper->GetCaster(), "Rays");
  std::cout << "aborted frame: " << partialRays << " rays of the whole frame's " << wholeRays << "\n";
  EXPECT_LT(partialRays, 0.5 * wholeRays) << "the abort did not stop the march";
  EXPECT_EQ(LargestDifference(scene.Shot(), whole), 0);
}
