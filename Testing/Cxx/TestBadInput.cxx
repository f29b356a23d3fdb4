// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Bad input gets a clear error through VTK's error mechanism: no crash, no hang, no silent image.
#include "orcTestHelpers.h"

#include "vtkCallbackCommand.h"
#include "vtkCellData.h"
#include "vtkExecutive.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"

#include <gtest/gtest.h>

#include <functional>
#include <limits>

namespace
{

using orctest::RenderError;

vtkSmartPointer<vtkVolumeProperty> SimpleProperty()
{
  std::mt19937 rng(1);
  return orctest::RandomProperty(rng, 0, 10);
}

vtkSmartPointer<vtkImageData> SmallVolume()
{
  const int dims[3] = { 5, 6, 7 };
  return orctest::MakeVolume(dims, [](int i, int j, int k) { return double(i + j + k); });
}

} // namespace

TEST(BadInput, MissingVolumeProperty)
{
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(SmallVolume());
  EXPECT_NE(RenderError(caster).find("VolumeProperty"), std::string::npos);
}

TEST(BadInput, EmptyVolume)
{
  // (A flat volume, one voxel thick, is not bad input: it renders as a slab; see HardCases.)
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetVolumeProperty(SimpleProperty());
  vtkNew<vtkImageData> empty;
  caster->SetInputData(empty);
  EXPECT_FALSE(RenderError(caster).empty());
}

TEST(BadInput, CellScalarsAndMultiComponentScalars)
{
  vtkSmartPointer<vtkImageData> volume = SmallVolume();
  vtkNew<vtkDoubleArray> cells;
  cells->SetName("cells");
  cells->SetNumberOfTuples(volume->GetNumberOfCells());
  cells->Fill(1.0);
  volume->GetCellData()->AddArray(cells);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(SimpleProperty());
  caster->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, "cells");
  EXPECT_NE(RenderError(caster).find("not point data"), std::string::npos);

  vtkSmartPointer<vtkImageData> vectors = SmallVolume();
  vtkNew<vtkDoubleArray> v;
  v->SetName("v");
  v->SetNumberOfComponents(3);
  v->SetNumberOfTuples(vectors->GetNumberOfPoints());
  v->Fill(0.0);
  vectors->GetPointData()->SetScalars(v);
  vtkNew<vtkOctreeRayCaster> caster3;
  caster3->SetInputData(vectors);
  caster3->SetVolumeProperty(SimpleProperty());
  EXPECT_NE(RenderError(caster3).find("components"), std::string::npos);
}

TEST(BadInput, InfinitiesTakeTheFiniteRangesEndsNaNIsEmpty)
{
  // +inf and -inf voxels render as the largest and smallest finite value: the same image, bit for
  // bit, as the volume with them so replaced, with the octree on and off, in float and double.
  const double inf = std::numeric_limits<double>::infinity();
  for (int type : { VTK_DOUBLE, VTK_FLOAT })
  {
    vtkSmartPointer<vtkImageData> infinite = SmallVolume(), replaced = SmallVolume();
    for (vtkImageData* v : { infinite.Get(), replaced.Get() })
    {
      vtkSmartPointer<vtkDataArray> typed = vtkSmartPointer<vtkDataArray>::Take(
        vtkDataArray::CreateDataArray(type));
      typed->DeepCopy(v->GetPointData()->GetScalars());
      v->GetPointData()->SetScalars(typed);
    }
    double finite[2];
    replaced->GetPointData()->GetScalars()->GetRange(finite);
    const vtkIdType plus[] = { 7, 61, 130 }, minus[] = { 0, 95 };
    for (vtkIdType i : plus)
    {
      infinite->GetPointData()->GetScalars()->SetTuple1(i, inf);
    }
    for (vtkIdType i : minus)
    {
      infinite->GetPointData()->GetScalars()->SetTuple1(i, -inf);
    }
    // The finite range without those voxels, and the volume with them at its ends.
    vtkDataArray* values = infinite->GetPointData()->GetScalars();
    values->Modified(); // SetTuple1 does not: the cached range would still be the old one
    double lo = inf, hi = -inf;
    for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i)
    {
      const double v = values->GetTuple1(i);
      if (std::isfinite(v))
      {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    for (vtkIdType i : plus)
    {
      replaced->GetPointData()->GetScalars()->SetTuple1(i, hi);
    }
    for (vtkIdType i : minus)
    {
      replaced->GetPointData()->GetScalars()->SetTuple1(i, lo);
    }
    replaced->GetPointData()->GetScalars()->Modified();
    std::vector<float> images[3];
    int n = 0;
    for (int leaf : { 4, 0 })
    {
      for (vtkImageData* v : { infinite.Get(), replaced.Get() })
      {
        if (leaf == 0 && v == replaced.Get())
        {
          continue;
        }
        vtkNew<vtkOctreeRayCaster> caster;
        caster->SetInputData(v);
        caster->SetVolumeProperty(SimpleProperty());
        caster->SetImageSize(24, 24);
        caster->SetLeafSize(leaf);
        caster->FloatOutputOn();
        EXPECT_EQ(RenderError(caster), "");
        images[n++] = orctest::RenderRGBA(caster);
      }
    }
    ASSERT_EQ(images[0].size(), 24u * 24u * 4u);
    EXPECT_EQ(images[0], images[1]) << "infinities are not the range's ends";
    EXPECT_EQ(images[0], images[2]) << "the octree changed the image";
    for (float v : images[0])
    {
      ASSERT_TRUE(std::isfinite(v));
    }
    double opacity = 0;
    for (std::size_t k = 3; k < images[0].size(); k += 4)
    {
      opacity += images[0][k];
    }
    EXPECT_GT(opacity, 0.0) << "nothing rendered";
    // The input itself is left as it was.
    EXPECT_TRUE(std::isinf(infinite->GetPointData()->GetScalars()->GetTuple1(7)));
  }

  // NaN voxels: a clean image, no error, the same with and without the octree.
  vtkSmartPointer<vtkImageData> holes = SmallVolume();
  for (vtkIdType i = 0; i < holes->GetNumberOfPoints(); i += 3)
    holes->GetPointData()->GetScalars()->SetTuple1(i, std::numeric_limits<double>::quiet_NaN());
  vtkNew<vtkOctreeRayCaster> a, b;
  for (vtkOctreeRayCaster* c : { a.Get(), b.Get() })
  {
    c->SetInputData(holes);
    c->SetVolumeProperty(SimpleProperty());
    c->SetImageSize(24, 24);
    c->FloatOutputOn();
  }
  b->SetLeafSize(0);
  EXPECT_EQ(RenderError(a), "");
  EXPECT_EQ(RenderError(b), "");
  const std::vector<float> ia = orctest::RenderRGBA(a), ib = orctest::RenderRGBA(b);
  ASSERT_EQ(ia.size(), ib.size());
  for (size_t k = 0; k < ia.size(); ++k)
  {
    ASSERT_TRUE(std::isfinite(ia[k]));
    ASSERT_EQ(ia[k], ib[k]);
  }
}

TEST(BadInput, DegenerateCameraAndUnitDistance)
{
  vtkNew<vtkCamera> camera;
  camera->SetPosition(1, 2, 3);
  camera->SetFocalPoint(1, 2, 3);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(SmallVolume());
  caster->SetVolumeProperty(SimpleProperty());
  caster->SetCamera(camera);
  EXPECT_NE(RenderError(caster).find("Degenerate view"), std::string::npos);

  vtkNew<vtkOctreeRayCaster> second;
  vtkSmartPointer<vtkVolumeProperty> property = SimpleProperty();
  property->SetScalarOpacityUnitDistance(0.0);
  second->SetInputData(SmallVolume());
  second->SetVolumeProperty(property);
  EXPECT_NE(RenderError(second).find("ScalarOpacityUnitDistance"), std::string::npos);
}

TEST(BadInput, ASampleDistanceThatWouldTakeMoreThan2To24SamplesARay)
{
  // The volume's diagonal is sqrt(4^2 + 5^2 + 6^2) = 8.77 world units (unit spacing).
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(SmallVolume());
  caster->SetVolumeProperty(SimpleProperty());
  caster->SetSampleDistance(1e-7); // 8.8e7 samples across the diagonal
  EXPECT_NE(RenderError(caster).find("too small for this volume"), std::string::npos);
  vtkNew<vtkOctreeRayCaster> allowed;
  allowed->SetInputData(SmallVolume());
  allowed->SetVolumeProperty(SimpleProperty());
  allowed->SetSampleDistance(0.25);
  EXPECT_TRUE(RenderError(allowed).empty());
}

TEST(BadInput, NonFiniteOrSingularPlacementInTheWorld)
{
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case
  {
    std::function<void(vtkImageData*)> Change;
    const char* Message;
  };
  const Case cases[] = {
    { [&](vtkImageData* v) { v->SetSpacing(1, nan, 1); }, "spacing" },
    { [&](vtkImageData* v) { v->SetSpacing(inf, 1, 1); }, "spacing" },
    { [&](vtkImageData* v) { v->SetSpacing(1, 1, 0); }, "spacing" },
    { [&](vtkImageData* v) { v->SetOrigin(0, -inf, 0); }, "origin" },
    { [&](vtkImageData* v) { v->SetOrigin(nan, 0, 0); }, "origin" },
    { [&](vtkImageData* v) { v->SetDirectionMatrix(1, 0, 0, 1, 0, 0, 0, 0, 1); }, "singular" },
    { [&](vtkImageData* v) { v->SetDirectionMatrix(1, 0, 0, 0, nan, 0, 0, 0, 1); }, "singular" },
  };
  for (const Case& c : cases)
  {
    vtkSmartPointer<vtkImageData> volume = SmallVolume();
    c.Change(volume);
    vtkNew<vtkOctreeRayCaster> caster;
    caster->SetInputData(volume);
    caster->SetVolumeProperty(SimpleProperty());
    EXPECT_NE(RenderError(caster).find(c.Message), std::string::npos) << c.Message;
  }
  // A reflection (det -1) and a rotation are placements, not faults.
  vtkSmartPointer<vtkImageData> mirrored = SmallVolume();
  mirrored->SetDirectionMatrix(-1, 0, 0, 0, 0, 1, 0, 1, 0);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(mirrored);
  caster->SetVolumeProperty(SimpleProperty());
  EXPECT_EQ(RenderError(caster), "");
}

TEST(BadInput, NoArrayChosenRendersTheActiveScalars)
{
  // ParaView's array selection is an empty name until the reader has run.
  vtkNew<vtkOctreeRayCaster> byName, active;
  for (vtkOctreeRayCaster* c : { byName.Get(), active.Get() })
  {
    c->SetInputData(SmallVolume());
    c->SetVolumeProperty(SimpleProperty());
    c->SetImageSize(16, 16);
    c->FloatOutputOn();
  }
  byName->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "");
  EXPECT_EQ(RenderError(byName), "");
  EXPECT_EQ(orctest::RenderRGBA(byName), orctest::RenderRGBA(active));
  // A name that is given and missing is still an error.
  byName->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "missing");
  EXPECT_NE(RenderError(byName).find("no scalars"), std::string::npos);
}

TEST(BadInput, ARangeWiderThanADoubleIsAnErrorNotAFlatImage)
{
  // Values near the limits of double: the range's width overflows, and a table over it would map
  // every sample to its first entry. A clear error instead of a silently wrong image.
  const int dims[3] = { 5, 6, 7 };
  vtkSmartPointer<vtkImageData> extreme = orctest::MakeVolume(dims, [](int i, int, int) {
    return i % 2 ? 1.5e308 : -1.5e308;
  }, VTK_DOUBLE);
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(extreme);
  caster->SetVolumeProperty(SimpleProperty());
  EXPECT_NE(RenderError(caster).find("too wide"), std::string::npos);
  // Near the limits but with a width that fits: rendered.
  vtkSmartPointer<vtkImageData> large = orctest::MakeVolume(dims, [](int i, int, int) {
    return i % 2 ? 8e307 : -8e307;
  }, VTK_DOUBLE);
  caster->SetInputData(large);
  caster->SetImageSize(16, 16);
  EXPECT_EQ(RenderError(caster), "");
}
