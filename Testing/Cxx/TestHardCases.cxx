// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Hard cases of ray geometry, sizes and scales, each against the closed form of a constant volume
// (orcReferenceRenderer.h: rays from vtkCamera's projection matrix, chords from vtkImageData's own
// index maps; no code shared with the caster): opacity 1 - (1 - alpha)^(chord / unit distance).
#include "orcReferenceRenderer.h"
#include "orcTestHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace
{

struct Scene
{
  vtkSmartPointer<vtkImageData> Volume;
  vtkSmartPointer<vtkCamera> Camera;
  int Width = 31, Height = 23;
  double Alpha = 0.3, Unit = 2.0, Step = 0.0; // Step 0: the caster's default
};

vtkSmartPointer<vtkImageData> ConstantVolume(int nx, int ny, int nz, double spacing, double origin)
{
  const int dims[3] = { nx, ny, nz };
  vtkSmartPointer<vtkImageData> volume = orctest::MakeVolume(dims, [](int, int, int) { return 5.0; });
  volume->SetSpacing(spacing, spacing, spacing);
  volume->SetOrigin(origin, -origin, 0.5 * origin);
  return volume;
}

struct Outcome
{
  double MaxError = 0; // of 255
  int Hits = 0;        // rays that meet the volume
};

/// The caster's float RGBA of the constant scene.
std::vector<float> RenderConstant(const Scene& s)
{
  const double white[3] = { 1, 1, 1 };
  vtkSmartPointer<vtkVolumeProperty> property = orctest::ConstantProperty(white, s.Alpha, s.Unit);
  return orctest::RenderScene(s.Volume, property, s.Camera, s.Width, s.Height, s.Step);
}

/// Render the constant scene and compare every pixel with the closed form, whose chords are those
/// through `box` (the volume's own box unless given).
Outcome RenderAgainstClosedForm(const Scene& s, vtkImageData* box = nullptr)
{
  box = box ? box : s.Volume.Get();
  const std::vector<float> image = RenderConstant(s);
  Outcome o;
  EXPECT_EQ(image.size(), 4u * s.Width * s.Height);
  if (image.size() != 4u * s.Width * s.Height)
  {
    return o;
  }
  std::vector<double> exact(image.size(), 0.0);
  for (int j = 0; j < s.Height; ++j)
  {
    for (int i = 0; i < s.Width; ++i)
    {
      const orctest::WorldRay ray = orctest::CameraRay(s.Camera, i, j, s.Width, s.Height);
      double t0, t1, origin[3], direction[3];
      if (!orctest::Chord(box, ray, t0, t1, origin, direction))
      {
        continue;
      }
      ++o.Hits;
      const double a = 1.0 - std::pow(1.0 - s.Alpha, (t1 - t0) / s.Unit);
      double* px = &exact[4 * (static_cast<std::size_t>(j) * s.Width + i)];
      px[0] = px[1] = px[2] = px[3] = a;
    }
  }
  o.MaxError = orctest::Compare(image, exact).Max;
  return o;
}

/// A constant 40 x 30 x 20 volume seen obliquely: chords of tens of voxels, for faint opacities.
Scene LongChordScene()
{
  Scene s;
  s.Volume = ConstantVolume(40, 30, 20, 1.0, 0.0);
  s.Camera = orctest::FramingCamera(s.Volume, 30, 15, double(s.Width) / s.Height);
  return s;
}

/**
 * The largest relative error of the opacity over the rays whose chord is at least a voxel long,
 * against the closed form in expm1/log1p form (exact for faint volumes, where levels would hide a
 * drift); `hits` counts those rays.
 */
double LargestRelativeOpacityError(const Scene& s, int& hits)
{
  const std::vector<float> image = RenderConstant(s);
  double worst = 0;
  hits = 0;
  for (int j = 0; j < s.Height; ++j)
  {
    for (int i = 0; i < s.Width; ++i)
    {
      const orctest::WorldRay ray = orctest::CameraRay(s.Camera, i, j, s.Width, s.Height);
      double t0, t1, o[3], d[3];
      if (!orctest::Chord(s.Volume, ray, t0, t1, o, d) || t1 - t0 < 1.0)
      {
        continue;
      }
      ++hits;
      const double exact = -std::expm1((t1 - t0) / s.Unit * std::log1p(-s.Alpha));
      const double got = image[4 * (static_cast<std::size_t>(j) * s.Width + i) + 3];
      worst = std::max(worst, std::fabs(got - exact) / exact);
    }
  }
  return worst;
}

} // namespace

TEST(HardCases, ImagesOfOnePixelAndOfOneRowOrColumn)
{
  for (const int* size : { (const int[]){ 1, 1 }, (const int[]){ 1, 4096 }, (const int[]){ 4096, 1 } })
  {
    SCOPED_TRACE(testing::Message() << size[0] << " x " << size[1]);
    Scene s;
    s.Volume = ConstantVolume(12, 9, 7, 1.0, 0.0);
    s.Width = size[0];
    s.Height = size[1];
    s.Camera = orctest::FramingCamera(s.Volume, 20, 10, 1.0); // framed square: the one row or column crosses it
    s.Camera->SetUseHorizontalViewAngle(s.Width > s.Height); // the view angle along the long side
    const Outcome o = RenderAgainstClosedForm(s);
    std::cout << size[0] << " x " << size[1] << ": " << o.Hits << " rays meet the volume, max error "
              << o.MaxError << " / 255\n";
    EXPECT_GT(o.Hits, 0);
    EXPECT_LE(o.MaxError, 0.01);
  }
}

TEST(HardCases, CameraInsideTheVolumeAndVolumeBehindTheCamera)
{
  Scene s;
  s.Volume = ConstantVolume(20, 18, 16, 1.0, 0.0);
  s.Camera = vtkSmartPointer<vtkCamera>::New();
  s.Camera->SetPosition(8.3, 7.1, 6.2); // inside
  s.Camera->SetFocalPoint(30, 12, 9);
  s.Camera->SetViewAngle(70);
  Outcome o = RenderAgainstClosedForm(s);
  EXPECT_EQ(o.Hits, s.Width * s.Height); // every ray starts inside
  EXPECT_LE(o.MaxError, 0.01);
  s.Camera->SetPosition(40, 9, 8); // outside, looking away from the volume
  s.Camera->SetFocalPoint(60, 9, 8);
  o = RenderAgainstClosedForm(s);
  EXPECT_EQ(o.Hits, 0);
  EXPECT_LE(o.MaxError, 0.0); // nothing drawn: exactly empty
}

TEST(HardCases, RaysAlongVoxelFacesAndParallelToAnAxis)
{
  // A parallel view straight down x with the image's pixel centres on the inner voxel planes y = j
  // and z = k: every ray runs along the faces of voxels (and of octree nodes and bricks), parallel to
  // an axis. (Rays on the box's own faces are the next test's, with pixel centres exact in binary;
  // here they would fall on a face or beside it by the last bit of their position.)
  Scene s;
  s.Volume = ConstantVolume(9, 11, 7, 1.0, 0.0);
  s.Width = 9;  // pixel centres at y = 1 .. 9
  s.Height = 5; // and z = 1 .. 5
  s.Camera = vtkSmartPointer<vtkCamera>::New();
  s.Camera->ParallelProjectionOn();
  s.Camera->SetPosition(-20, 5, 3);
  s.Camera->SetFocalPoint(0, 5, 3);
  s.Camera->SetViewUp(0, 0, 1);
  s.Camera->SetParallelScale(2.5); // half height 2.5: centres at z = 3 +- 2
  for (double step : { 0.5, 1.0, 0.37 })
  {
    s.Step = step;
    const Outcome o = RenderAgainstClosedForm(s);
    SCOPED_TRACE(testing::Message() << "step " << step);
    EXPECT_EQ(o.Hits, s.Width * s.Height);
    EXPECT_LE(o.MaxError, 0.01);
  }
}

TEST(HardCases, RaysOnTheBoxsFacesAndEdgesAreInside)
{
  // The box is closed: a ray that runs exactly on one of its faces, or along an edge, sees the
  // voxels there. A parallel view down x whose pixel centres are exact in binary (8 x 8 pixels,
  // half height 8: centres at y, z = 0, 2, ..., 14) puts the outer rays on the faces y = 0, y = 14,
  // z = 0 and z = 14 of a 9 x 15 x 15 volume, and the corner rays on its edges, in the caster as
  // in the closed form.
  Scene s;
  s.Volume = ConstantVolume(9, 15, 15, 1.0, 0.0);
  s.Width = 8;
  s.Height = 8;
  s.Camera = vtkSmartPointer<vtkCamera>::New();
  s.Camera->ParallelProjectionOn();
  s.Camera->SetPosition(-20, 7, 7);
  s.Camera->SetFocalPoint(0, 7, 7);
  s.Camera->SetViewUp(0, 0, 1);
  s.Camera->SetParallelScale(8.0);
  for (double step : { 0.5, 0.37 })
  {
    s.Step = step;
    const Outcome o = RenderAgainstClosedForm(s);
    SCOPED_TRACE(testing::Message() << "step " << step);
    EXPECT_EQ(o.Hits, s.Width * s.Height) << "the closed form sees every ray inside";
    EXPECT_LE(o.MaxError, 0.01) << "and so does the caster, on the faces and edges too";
  }
}

TEST(HardCases, TinyHugeAndFarAwayVolumes)
{
  // Spacing of 1e-6 and 1e6 world units (the unit distance scaled alike) against the closed form;
  // then the same scenes moved far from the origin (by 1e7 voxels' widths, camera moved alike) give
  // the same image: the closed form does not move, and the reference's own rays, from a projection
  // matrix with entries of 1e13, would not stay exact enough to judge.
  for (double spacing : { 1e-6, 1.0, 1e6 })
  {
    SCOPED_TRACE(testing::Message() << "spacing " << spacing);
    Scene s;
    s.Volume = ConstantVolume(10, 8, 6, spacing, 0.0);
    s.Unit = 2.0 * spacing;
    s.Camera = orctest::FramingCamera(s.Volume, 35, 20, double(s.Width) / s.Height);
    const Outcome o = RenderAgainstClosedForm(s);
    std::cout << "spacing " << spacing << ": max error " << o.MaxError << " / 255\n";
    EXPECT_GT(o.Hits, s.Width * s.Height / 4);
    EXPECT_LE(o.MaxError, 0.01);

    const std::vector<float> here = RenderConstant(s);
    const double offset = 1e7 * spacing;
    Scene far = s;
    far.Volume = ConstantVolume(10, 8, 6, spacing, offset);
    far.Camera = vtkSmartPointer<vtkCamera>::New();
    far.Camera->DeepCopy(s.Camera);
    const double shift[3] = { offset, -offset, 0.5 * offset }; // as ConstantVolume places it
    double p[3], f[3];
    s.Camera->GetPosition(p);
    s.Camera->GetFocalPoint(f);
    far.Camera->SetPosition(p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]);
    far.Camera->SetFocalPoint(f[0] + shift[0], f[1] + shift[1], f[2] + shift[2]);
    const orctest::ImageError moved = orctest::Compare(RenderConstant(far), here);
    std::cout << "spacing " << spacing << ", moved by 1e7 voxels: max difference " << moved.Max << " / 255\n";
    EXPECT_LE(moved.Max, 1.0);
  }
}

TEST(HardCases, TheSmallestVolume)
{
  Scene s;
  s.Volume = ConstantVolume(2, 2, 2, 1.0, 0.0);
  s.Alpha = 0.8;
  s.Unit = 0.5;
  for (double azimuth : { 0.0, 33.0 })
  {
    s.Camera = orctest::FramingCamera(s.Volume, azimuth, 21, double(s.Width) / s.Height);
    const Outcome o = RenderAgainstClosedForm(s);
    EXPECT_GT(o.Hits, 0);
    EXPECT_LE(o.MaxError, 0.01);
  }
}

TEST(HardCases, VolumesOneVoxelThickAreSlabsOneSpacingThick)
{
  // A volume one voxel thick along an axis is the slab one spacing thick around its voxels (and one
  // voxel is a cube of one spacing): against the closed form of that box, seen face on and turned.
  const double spacing = 1.5;
  const int shapes[3][3] = { { 9, 7, 1 }, { 9, 1, 7 }, { 1, 1, 1 } };
  for (const auto& shape : shapes)
  {
    SCOPED_TRACE(testing::Message() << shape[0] << " x " << shape[1] << " x " << shape[2]);
    Scene s;
    s.Volume = ConstantVolume(shape[0], shape[1], shape[2], spacing, 0.0);
    s.Alpha = 0.6;
    s.Unit = 1.0;
    const int thick[3] = { std::max(shape[0], 2), std::max(shape[1], 2), std::max(shape[2], 2) };
    vtkSmartPointer<vtkImageData> slab = ConstantVolume(thick[0], thick[1], thick[2], spacing, 0.0);
    slab->SetOrigin(shape[0] == 1 ? -0.5 * spacing : 0.0, shape[1] == 1 ? -0.5 * spacing : 0.0,
      shape[2] == 1 ? -0.5 * spacing : 0.0);
    for (double azimuth : { 0.0, 35.0 })
    {
      s.Camera = orctest::FramingCamera(slab, azimuth, 25, double(s.Width) / s.Height);
      const Outcome o = RenderAgainstClosedForm(s, slab);
      EXPECT_GT(o.Hits, 10);
      EXPECT_LE(o.MaxError, 0.01);
    }
  }
}

TEST(HardCases, ASingleSliceOfTheCTHeadIsItsSlab)
{
  // One slice of the real CT head renders as the two-voxel volume with that slice on both sides,
  // half a slice spacing before and after it: bit for bit, with the octree on or off.
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first";
  const int* d = head->GetDimensions();
  const double* spacing = head->GetSpacing();
  const int k = d[2] / 2;
  vtkDataArray* voxels = head->GetPointData()->GetScalars();
  const int sliceDims[3] = { d[0], d[1], 1 }, slabDims[3] = { d[0], d[1], 2 };
  const auto at = [&](int i, int j, int) { return voxels->GetTuple1(i + d[0] * (j + d[1] * k)); };
  vtkSmartPointer<vtkImageData> slice = orctest::MakeVolume(sliceDims, at, VTK_SHORT);
  vtkSmartPointer<vtkImageData> slab = orctest::MakeVolume(slabDims, at, VTK_SHORT);
  slice->SetSpacing(spacing);
  slab->SetSpacing(spacing);
  slice->SetOrigin(0, 0, k * spacing[2]);
  slab->SetOrigin(0, 0, (k - 0.5) * spacing[2]);
  vtkSmartPointer<vtkVolumeProperty> bone = orctest::CTBoneProperty();
  bone->ShadeOn();
  vtkSmartPointer<vtkCamera> camera = orctest::FramingCamera(slab, 20, 40, 1.0);
  const auto render = [&](vtkImageData* volume, int leaf) {
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(volume);
    caster->SetVolumeProperty(bone);
    caster->SetCamera(camera);
    caster->SetImageSize(96, 96);
    caster->SetLeafSize(leaf);
    return orctest::RenderRGBA(caster);
  };
  const std::vector<float> expected = render(slab, 8);
  for (int leaf : { 8, 0 })
  {
    const std::vector<float> image = render(slice, leaf);
    ASSERT_EQ(image.size(), expected.size());
    EXPECT_EQ(0, std::memcmp(image.data(), expected.data(), image.size() * sizeof(float))) << "leaf " << leaf;
  }
  EXPECT_GT(orctest::PixelsWithOpacityAbove(expected, 0.05f), 500) << "the slice's bone must show";
}

TEST(HardCases, OpacitiesNearZeroAndOne)
{
  // Opacity 1e-6 and 1e-9 everywhere: thousands of samples' worth of accumulation must not drift
  // (relative error of the opacity). The opacity correction is in expm1/log1p form, and the
  // transmittance is accumulated as a product, whose factors 1 - a' are rounded to 2^-53: a relative
  // error of about 1e-16 / a' per ray, 2e-7 at a' = 5e-10. Opacity 1 everywhere: every ray that
  // meets the volume is opaque.
  Scene s = LongChordScene();
  s.Unit = 1.0;
  for (const double alpha : { 1e-6, 1e-9 })
  {
    s.Alpha = alpha;
    s.Step = alpha > 1e-7 ? 0.01 : 0.5; // thousands of samples per ray; then a' = 5e-10
    int hits = 0;
    const double worst = LargestRelativeOpacityError(s, hits);
    std::cout << "opacity " << alpha << " at step " << s.Step << ": largest relative error of the opacity "
              << worst << "\n";
    EXPECT_GT(hits, s.Width * s.Height / 4);
    EXPECT_LT(worst, alpha > 1e-7 ? 1e-5 : 1e-6); // seen: 8.8e-8 at 1e-6
  }

  s.Alpha = 1.0;
  s.Step = 0.5;
  const Outcome opaque = RenderAgainstClosedForm(s);
  EXPECT_GT(opaque.Hits, 0);
  EXPECT_LE(opaque.MaxError, 0.01);
}

TEST(HardCases, VerySmallAndVeryLargeUnitDistances)
{
  // Opacity 0.3 per unit distance of 1e-6 (every sample is opaque: a' = 1 - 0.7^(5e5) = 1) and of
  // 1e6 (a' = 1.8e-7 per sample, a faint volume), against the closed form.
  Scene s = LongChordScene();
  s.Alpha = 0.3;
  s.Step = 0.5;
  s.Unit = 1e-6;
  const Outcome opaque = RenderAgainstClosedForm(s);
  EXPECT_GT(opaque.Hits, s.Width * s.Height / 4);
  EXPECT_LE(opaque.MaxError, 0.01);
  s.Unit = 1e6;
  int hits = 0;
  const double worst = LargestRelativeOpacityError(s, hits);
  std::cout << "unit distance 1e6: largest relative error of the opacity " << worst << "\n";
  EXPECT_GT(hits, s.Width * s.Height / 4);
  EXPECT_LT(worst, 1e-6);
}

TEST(HardCases, RaysGrazingAnEdgeAndACorner)
{
  // Parallel views whose middle ray passes exactly through an edge of the box (along (1, -1, 0),
  // through the z edge at x = y = 0) or exactly through a corner (along (1, -1, 1), through the
  // origin), touching the box at that edge or point only; its neighbours cut off slivers of the box,
  // down to nothing. Every ray against the closed form.
  const double edge[3] = { 0, 0, 3.3 }, corner[3] = { 0, 0, 0 };
  const double alongEdge[3] = { 1, -1, 0 }, alongCorner[3] = { 1, -1, 1 };
  for (const bool atCorner : { false, true })
  {
    SCOPED_TRACE(atCorner ? "corner" : "edge");
    Scene s;
    s.Volume = ConstantVolume(12, 9, 7, 1.0, 0.0);
    s.Alpha = 0.9;
    s.Unit = 0.2; // a sliver's opacity shows
    s.Width = 41;
    s.Height = 21; // odd: the middle pixel's centre is the focal point
    const double* focal = atCorner ? corner : edge;
    const double* d = atCorner ? alongCorner : alongEdge;
    s.Camera = vtkSmartPointer<vtkCamera>::New();
    s.Camera->ParallelProjectionOn();
    s.Camera->SetFocalPoint(focal[0], focal[1], focal[2]);
    s.Camera->SetPosition(focal[0] - 30 * d[0], focal[1] - 30 * d[1], focal[2] - 30 * d[2]);
    s.Camera->SetViewUp(0, 0, 1);
    s.Camera->OrthogonalizeViewUp();
    s.Camera->SetParallelScale(0.05); // pixels 5e-3 apart: the slivers are thin
    s.Camera->SetClippingRange(1, 100);
    s.Step = 0.01;
    const Outcome o = RenderAgainstClosedForm(s);
    std::cout << (atCorner ? "corner" : "edge") << ": " << o.Hits << " rays meet the box, max error "
              << o.MaxError << " / 255\n";
    EXPECT_GT(o.Hits, 0);
    EXPECT_LT(o.Hits, s.Width * s.Height);
    EXPECT_LE(o.MaxError, 0.05);
  }
}

namespace
{
template <typename T>
void FillWith(vtkDataArray* scalars, bool highest)
{
  T* values = static_cast<T*>(scalars->GetVoidPointer(0));
  const T v = highest ? std::numeric_limits<T>::max() : std::numeric_limits<T>::lowest();
  std::fill(values, values + scalars->GetNumberOfTuples(), v);
}
} // namespace

TEST(HardCases, EveryScalarTypeAtItsLimits)
{
  // A constant volume at the largest and at the lowest value of each VTK scalar type (64-bit
  // integers, signed 8-bit, doubles near 1.8e308 included), with a transfer function that gives
  // every value the same opacity: the closed form, whatever the value's size.
  for (int type : { VTK_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_UNSIGNED_SHORT,
         VTK_INT, VTK_UNSIGNED_INT, VTK_LONG, VTK_UNSIGNED_LONG, VTK_LONG_LONG,
         VTK_UNSIGNED_LONG_LONG, VTK_FLOAT, VTK_DOUBLE })
  {
    for (bool highest : { true, false })
    {
      SCOPED_TRACE(testing::Message() << vtkImageScalarTypeNameMacro(type) << (highest ? " max" : " lowest"));
      Scene s;
      s.Volume = ConstantVolume(9, 8, 7, 1.0, 0.0);
      vtkSmartPointer<vtkDataArray> typed = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(type));
      typed->SetNumberOfTuples(s.Volume->GetNumberOfPoints());
      switch (type)
      {
        vtkTemplateMacro(FillWith<VTK_TT>(typed, highest));
      }
      s.Volume->GetPointData()->SetScalars(typed);
      s.Camera = orctest::FramingCamera(s.Volume, 25, 15, double(s.Width) / s.Height);
      const Outcome o = RenderAgainstClosedForm(s);
      EXPECT_GT(o.Hits, 0);
      EXPECT_LE(o.MaxError, 0.01);
    }
  }
}
