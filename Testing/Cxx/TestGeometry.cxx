// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Opaque geometry ray traced with the volume (input port 1, Embree): closed forms on constant
// volumes, the surfaces' colours and normals, and the same image whatever the octree, threads and
// pixel order, on the real CT head.
#include "orcTestHelpers.h"

#include "vtkAlgorithmOutput.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCubeSource.h"
#include "vtkPlaneSource.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSphereSource.h"
#include "vtkUnsignedCharArray.h"

#include <cmath>
#include <cstring>
#include <tuple>

namespace
{

// The constant scene: a 40-cell cube of value 5, seen along -z by a parallel view 50 units wide.
constexpr int Side = 96;
constexpr double Extent = 40.0, Centre = 20.0, ViewHalf = 25.0, EyeZ = 100.0;
const double VolumeColor[3] = { 0.2, 0.4, 0.9 };
constexpr double Alpha = 0.3, UnitDistance = 10.0;

vtkSmartPointer<vtkImageData> ConstantCube()
{
  const int dims[3] = { 41, 41, 41 };
  return orctest::MakeVolume(dims, [](int, int, int) { return 5.0; });
}

vtkSmartPointer<vtkCamera> TopView()
{
  auto camera = vtkSmartPointer<vtkCamera>::New();
  camera->ParallelProjectionOn();
  camera->SetParallelScale(ViewHalf);
  camera->SetPosition(Centre, Centre, EyeZ);
  camera->SetFocalPoint(Centre, Centre, Centre);
  camera->SetViewUp(0, 1, 0);
  return camera;
}

/// World (x, y) of pixel (i, j)'s ray in TopView.
void PixelCentre(int i, int j, double& x, double& y)
{
  x = Centre + (2.0 * (i + 0.5) / Side - 1.0) * ViewHalf;
  y = Centre + (2.0 * (j + 0.5) / Side - 1.0) * ViewHalf;
}

bool InsideCube(double x, double y)
{
  return x > 0.0 && x < Extent && y > 0.0 && y < Extent;
}

/// Transmittance of `d` world units of the constant volume: (1 - alpha)^(d / u).
double Transmittance(double d)
{
  return std::pow(1.0 - Alpha, d / UnitDistance);
}

vtkSmartPointer<vtkOctreeRayCaster> ConstantScene(vtkAlgorithmOutput* geometry)
{
  auto caster = vtkSmartPointer<vtkOctreeRayCaster>::New();
  caster->SetInputData(ConstantCube());
  caster->SetVolumeProperty(orctest::ConstantProperty(VolumeColor, Alpha, UnitDistance));
  caster->SetCamera(TopView());
  caster->SetImageSize(Side, Side);
  caster->SetSampleDistance(0.5);
  caster->EarlyRayTerminationOff();
  caster->SetGeometryConnection(geometry);
  return caster;
}

/// A plane below the cube (z = -5) wider than the view, in two halves: red for x < 20, green beyond.
vtkSmartPointer<vtkPolyData> TwoColourFloor()
{
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(-20, -20, -5);
  plane->SetPoint1(60, -20, -5);
  plane->SetPoint2(-20, 60, -5);
  plane->SetResolution(2, 1);
  plane->Update();
  auto floor = vtkSmartPointer<vtkPolyData>::New();
  floor->DeepCopy(plane->GetOutput());
  floor->GetPointData()->SetNormals(nullptr); // each triangle's own normal
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(3);
  colors->InsertNextTuple3(255, 0, 0);
  colors->InsertNextTuple3(0, 255, 0);
  floor->GetCellData()->SetScalars(colors);
  return floor;
}

struct Expected
{
  double Color[3];
  double Opacity;
};

void ExpectPixel(const std::vector<float>& rgba, int i, int j, const Expected& e, double tolerance)
{
  const float* p = &rgba[4 * (static_cast<size_t>(j) * Side + i)];
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(p[c], e.Color[c], tolerance) << "pixel " << i << ", " << j << " channel " << c;
  }
  EXPECT_NEAR(p[3], e.Opacity, tolerance) << "pixel " << i << ", " << j;
}

} // namespace

TEST(Geometry, SphereInsideAConstantVolumeMatchesTheClosedForm)
{
  // A white sphere of radius 10 at the cube's centre: where a ray meets it, the pixel is the volume
  // over the d = 40 - z_hit units before it, then the sphere lit by the headlight (0, 0, 1):
  // (1 - T) c_volume + T n_z, T = (1 - alpha)^(d / u), opaque. Elsewhere, the whole chord of 40.
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(Centre, Centre, Centre);
  sphere->SetRadius(10.0);
  sphere->SetThetaResolution(256);
  sphere->SetPhiResolution(256);
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(sphere->GetOutputPort());
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  ASSERT_EQ(rgba.size(), 4u * Side * Side);
  EXPECT_EQ(orctest::Statistic(caster, "GeometryTriangles"), sphere->GetOutput()->GetNumberOfCells());
  double worst = 0.0, sum = 0.0;
  int counted = 0, onSphere = 0;
  for (int j = 0; j < Side; ++j)
  {
    for (int i = 0; i < Side; ++i)
    {
      double x, y;
      PixelCentre(i, j, x, y);
      const double rho = std::hypot(x - Centre, y - Centre) / 10.0;
      if (std::abs(rho - 1.0) < 0.03)
      {
        continue; // the silhouette: where the mesh's polygon and the sphere's circle differ
      }
      Expected e{ { 0, 0, 0 }, 0 };
      if (rho < 1.0)
      {
        const double nz = std::sqrt(1.0 - rho * rho);
        const double t = Transmittance(Extent - (Centre + 10.0 * nz));
        for (int c = 0; c < 3; ++c)
        {
          e.Color[c] = (1.0 - t) * VolumeColor[c] + t * nz;
        }
        e.Opacity = 1.0;
        ++onSphere;
      }
      else if (InsideCube(x, y))
      {
        const double t = Transmittance(Extent);
        for (int c = 0; c < 3; ++c)
        {
          e.Color[c] = (1.0 - t) * VolumeColor[c];
        }
        e.Opacity = 1.0 - t;
      }
      const float* p = &rgba[4 * (static_cast<size_t>(j) * Side + i)];
      for (int c = 0; c < 4; ++c)
      {
        const double error = std::abs(p[c] - (c < 3 ? e.Color[c] : e.Opacity));
        worst = std::max(worst, error);
        sum += error;
        ++counted;
      }
    }
  }
  EXPECT_GT(onSphere, 1000);
  EXPECT_LT(sum / counted, 2e-5);
  EXPECT_LT(worst, 1e-3);
}

TEST(Geometry, RaysThatLeaveTheVolumeGoOnToTheGeometryInItsCellColours)
{
  // Beyond the cube's footprint a pixel is the floor's own colour (its normal faces the light);
  // through the cube, the volume's 40 units over it.
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(nullptr);
  caster->SetGeometryData(TwoColourFloor()); // two quads, triangulated by the caster
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  EXPECT_EQ(orctest::Statistic(caster, "GeometryTriangles"), 4.0);
  const double t = Transmittance(Extent);
  const int outside[2][2] = { { 2, 48 }, { 93, 48 } };   // left (red) and right (green) of the cube
  const int through[2][2] = { { 30, 48 }, { 70, 48 } }; // over red, over green
  for (int side = 0; side < 2; ++side)
  {
    const double floorColor[3] = { side == 0 ? 1.0 : 0.0, side == 0 ? 0.0 : 1.0, 0.0 };
    ExpectPixel(rgba, outside[side][0], outside[side][1],
      { { floorColor[0], floorColor[1], floorColor[2] }, 1.0 }, 1e-6);
    Expected e{ { 0, 0, 0 }, 1.0 };
    for (int c = 0; c < 3; ++c)
    {
      e.Color[c] = (1.0 - t) * VolumeColor[c] + t * floorColor[c];
    }
    ExpectPixel(rgba, through[side][0], through[side][1], e, 2e-4);
  }
}

TEST(Geometry, PointColoursAndNormalsAreInterpolatedAcrossTriangles)
{
  // One quad in front of the cube (z = 50) whose corner colours are red 0 on the left and 1 on the
  // right: linear in x, so every triangulation interpolates it exactly. Its point normals lean
  // by 60 degrees: |n.l| = 1/2 everywhere, not the flat normal's 1.
  vtkNew<vtkPolyData> quad;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(-10, -10, 50);
  points->InsertNextPoint(50, -10, 50);
  points->InsertNextPoint(50, 50, 50);
  points->InsertNextPoint(-10, 50, 50);
  quad->SetPoints(points);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[4] = { 0, 1, 2, 3 };
  polys->InsertNextCell(4, ids);
  quad->SetPolys(polys);
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(4); // RGBA: the alpha is ignored (surfaces are opaque)
  for (double x : { 0.0, 255.0, 255.0, 0.0 })
  {
    colors->InsertNextTuple4(x, 255, 0, 7);
  }
  quad->GetPointData()->SetScalars(colors);
  vtkNew<vtkFloatArray> normals;
  normals->SetNumberOfComponents(3);
  for (int p = 0; p < 4; ++p)
  {
    normals->InsertNextTuple3(std::sqrt(0.75), 0.0, 0.5);
  }
  quad->GetPointData()->SetNormals(normals);
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(nullptr);
  caster->SetGeometryData(quad);
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  for (int i : { 5, 30, 48, 77, 90 })
  {
    double x, y;
    PixelCentre(i, 40, x, y);
    const double red = (x + 10.0) / 60.0;
    // The quad is in front of the volume: the pixel is the quad alone.
    ExpectPixel(rgba, i, 40, { { 0.5 * red, 0.5, 0.0 }, 1.0 }, 1e-5);
  }
}

TEST(Geometry, RayEndsInFrontOfASurfaceHideIt)
{
  // A surface farther than the pixel's ray end is not seen: only the volume up to the end counts.
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(nullptr);
  caster->SetGeometryData(TwoColourFloor());
  vtkNew<vtkFloatArray> ends;
  ends->SetNumberOfTuples(Side * Side);
  ends->FillValue(EyeZ - 30.0); // 10 units into the cube (its top is at z = 40)
  caster->SetRayEnds(ends);
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  const double t = Transmittance(10.0);
  ExpectPixel(rgba, 30, 48,
    { { (1 - t) * VolumeColor[0], (1 - t) * VolumeColor[1], (1 - t) * VolumeColor[2] }, 1 - t },
    2e-4);
  ExpectPixel(rgba, 2, 48, { { 0, 0, 0 }, 0 }, 0.0); // the floor beyond the end is hidden
}

TEST(Geometry, NonFiniteTrianglesAreLeftOutAndAnEmptyMeshDrawsNothing)
{
  vtkSmartPointer<vtkPolyData> floor = TwoColourFloor();
  floor->GetPoints()->SetPoint(0, std::nan(""), 0, 0); // the first quad's corner: its triangles go
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(nullptr);
  caster->SetGeometryData(floor);
  const std::vector<float> rgba = orctest::RenderRGBA(caster);
  ASSERT_FALSE(rgba.empty());
  EXPECT_LT(orctest::Statistic(caster, "GeometryTriangles"), 4.0);
  ExpectPixel(rgba, 93, 48, { { 0, 1, 0 }, 1 }, 1e-6); // the other quad is still there

  vtkNew<vtkPolyData> empty;
  vtkSmartPointer<vtkOctreeRayCaster> plain = ConstantScene(nullptr);
  caster->SetGeometryData(empty);
  const std::vector<float> withEmpty = orctest::RenderRGBA(caster);
  const std::vector<float> without = orctest::RenderRGBA(plain);
  ASSERT_EQ(withEmpty.size(), without.size());
  EXPECT_EQ(0, std::memcmp(withEmpty.data(), without.data(), without.size() * sizeof(float)));
}

TEST(Geometry, TheSceneIsRebuiltOnlyWhenTheGeometryChanges)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(Centre, Centre, Centre);
  sphere->SetRadius(10.0);
  vtkSmartPointer<vtkOctreeRayCaster> caster = ConstantScene(sphere->GetOutputPort());
  const std::vector<float> first = orctest::RenderRGBA(caster);
  EXPECT_GT(orctest::Statistic(caster, "GeometryBuildSeconds"), 0.0);
  caster->GetCamera()->Zoom(1.01); // a new view re-marches, with the same scene
  caster->Update();
  EXPECT_EQ(orctest::Statistic(caster, "GeometryBuildSeconds"), 0.0);
  sphere->SetRadius(12.0);
  const std::vector<float> bigger = orctest::RenderRGBA(caster);
  EXPECT_GT(orctest::Statistic(caster, "GeometryBuildSeconds"), 0.0);
  EXPECT_NE(0, std::memcmp(first.data(), bigger.data(), first.size() * sizeof(float)));
}

TEST(Geometry, CTHeadWithASlabIsTheSameWhateverTheOctreeThreadsAndPixelOrder)
{
  // The real head, shaded, cut by an opaque slab through its middle: pixels whose rays miss the slab
  // are those of the head alone, bit for bit, and the slab hides the head's back half.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  double bounds[6];
  vtkOctreeRayCaster::ComputeWorldBounds(head, bounds);
  const double midY = 0.5 * (bounds[2] + bounds[3]);
  vtkNew<vtkCubeSource> slab;
  slab->SetBounds(bounds[0] + 40, bounds[1] - 40, midY - 3, midY + 3, bounds[4] - 20, bounds[5] + 20);
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn();
  vtkNew<vtkCamera> camera; // from the front (+y), turned and raised a little, framing the head
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(0, 1, 0);
  camera->SetViewUp(0, 0, 1);
  vtkOctreeRayCaster::ResetCamera(camera, bounds, 1.0);
  camera->Azimuth(30);
  camera->Elevation(15);
  camera->OrthogonalizeViewUp();
  const auto render = [&](bool withSlab, int leaf, int threads, int order) {
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(head);
    caster->SetVolumeProperty(bone);
    caster->SetCamera(camera);
    caster->SetImageSize(128, 128);
    caster->EarlyRayTerminationOff();
    caster->SetLeafSize(leaf);
    caster->SetNumberOfThreads(threads);
    caster->SetPixelOrder(order);
    if (withSlab)
    {
      caster->SetGeometryConnection(slab->GetOutputPort());
    }
    return orctest::RenderRGBA(caster);
  };
  const std::vector<float> reference = render(true, 8, 2, vtkOctreeRayCaster::HILBERT);
  for (const auto& variant : { std::make_tuple(0, 2, 0), std::make_tuple(8, 1, 0),
         std::make_tuple(4, 2, 1) })
  {
    const std::vector<float> other =
      render(true, std::get<0>(variant), std::get<1>(variant), std::get<2>(variant));
    ASSERT_EQ(other.size(), reference.size());
    EXPECT_EQ(0, std::memcmp(other.data(), reference.data(), other.size() * sizeof(float)))
      << "leaf " << std::get<0>(variant) << ", threads " << std::get<1>(variant);
  }
  const std::vector<float> alone = render(false, 8, 2, vtkOctreeRayCaster::HILBERT);
  int onSlab = 0, same = 0, missing = 0;
  for (size_t p = 0; 4 * p < alone.size(); ++p)
  {
    const bool slabSeen = reference[4 * p + 3] == 1.0f && alone[4 * p + 3] < 1.0f;
    onSlab += slabSeen ? 1 : 0;
    const bool identical = std::memcmp(&alone[4 * p], &reference[4 * p], 4 * sizeof(float)) == 0;
    same += identical ? 1 : 0;
    missing += !identical && !slabSeen && reference[4 * p + 3] < 1.0f ? 1 : 0;
  }
  EXPECT_GT(onSlab, 600) << "the slab must show";
  EXPECT_GT(same, 1000) << "rays that miss the slab are the head's alone";
  EXPECT_EQ(missing, 0) << "a changed pixel that the slab does not make opaque";
}
