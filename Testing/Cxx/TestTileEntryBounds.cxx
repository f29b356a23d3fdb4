// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Per tile of the image, where its rays may first see anything (orc::TileEntryBounds): a lower bound
// of where every pixel's ray enters every leaf that is not transparent, by a slab test of the ray
// against the leaf's box; +infinity only where no ray of the tile meets one. On the real CT head,
// from outside, from inside and in a parallel projection.
#include "orcTestHelpers.h"

#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"
#include "orcTileEntryBounds.h"
#include "orcTransferFunctionTable.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace
{

/// The CT head's octree (leaves of 8), classified for bone: opacity from 300 on.
void BoneOctree(vtkImageData* head, orc::MinMaxOctree& tree)
{
  int dims[3];
  head->GetDimensions(dims);
  const short* voxels = static_cast<const short*>(head->GetPointData()->GetScalars()->GetVoidPointer(0));
  tree.Initialize(dims, 8);
  tree.ComputeLeaves(voxels, 0, tree.GetLevel(0).Dims[2]);
  tree.ComputeUpperLevels();
  const int n = 256;
  std::vector<float> rgb(3 * n, 1.0f), alpha(n, 0.0f);
  for (int i = 0; i < n; ++i)
  {
    alpha[i] = -1024.0 + i * (4095.0 / (n - 1)) >= 300.0 ? 0.8f : 0.0f;
  }
  orc::TransferFunctionTable table;
  table.Build(rgb.data(), alpha.data(), n, -1024.0, 3071.0, 1.0, 1.0);
  tree.Classify(table);
}

/// Where the ray enters the closed box [lo, hi] at or after t = 0; +infinity if it misses it.
double EntryIntoBox(const orc::Ray& ray, const double lo[3], const double hi[3])
{
  double t0 = 0.0, t1 = HUGE_VAL;
  for (int k = 0; k < 3; ++k)
  {
    if (ray.Direction[k] == 0.0)
    {
      if (ray.Origin[k] < lo[k] || ray.Origin[k] > hi[k])
      {
        return HUGE_VAL;
      }
      continue;
    }
    double ta = (lo[k] - ray.Origin[k]) / ray.Direction[k], tb = (hi[k] - ray.Origin[k]) / ray.Direction[k];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : HUGE_VAL;
}

struct Tally
{
  int Hit = 0;    // pixels whose ray meets a leaf that is not transparent
  int Missed = 0; // the others
  int Culled = 0; // those of them whose tile's bound is +infinity
};

/// Check every pixel's ray against every leaf that is not transparent.
Tally CheckBounds(const orc::RayCamera& camera, const orc::MinMaxOctree& tree, int w, int h)
{
  orc::TileEntryBounds bounds;
  bounds.Compute(camera, tree, w, h);
  EXPECT_EQ(bounds.GetLevel(), 0) << "the head's bone leaves are few enough to project each";
  const orc::MinMaxOctree::Level& leaves = tree.GetLevel(0);
  Tally tally;
  for (int j = 0; j < h; ++j)
  {
    for (int i = 0; i < w; ++i)
    {
      const orc::Ray ray = camera.PixelRay(i, j);
      double first = HUGE_VAL;
      for (int c = 0; c < leaves.Dims[2]; ++c)
        for (int b = 0; b < leaves.Dims[1]; ++b)
          for (int a = 0; a < leaves.Dims[0]; ++a)
          {
            if (leaves.State[leaves.Index(a, b, c)] == orc::NodeState::Transparent)
            {
              continue;
            }
            const int node[3] = { a, b, c };
            double lo[3], hi[3];
            for (int k = 0; k < 3; ++k)
            {
              int x0, x1;
              tree.NodeBounds(0, node[k], k, x0, x1);
              lo[k] = x0;
              hi[k] = x1;
            }
            first = std::min(first, EntryIntoBox(ray, lo, hi));
          }
      const double bound = bounds.At(i, j);
      EXPECT_LE(bound, first) << "pixel " << i << "," << j;
      tally.Hit += first < HUGE_VAL ? 1 : 0;
      tally.Missed += first == HUGE_VAL ? 1 : 0;
      tally.Culled += first == HUGE_VAL && bound == HUGE_VAL ? 1 : 0;
    }
  }
  return tally;
}


} // namespace

TEST(TileEntryBounds, LieBeforeEveryLeafThatIsNotTransparentFromAnyView)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  orc::MinMaxOctree tree;
  BoneOctree(head, tree);
  const double origin[3] = { 0, 0, 0 };
  double spacing[3];
  head->GetSpacing(spacing);
  const double indexToWorld[9] = { spacing[0], 0, 0, 0, spacing[1], 0, 0, 0, spacing[2] };
  const int w = 96, h = 80;

  vtkSmartPointer<vtkCamera> outside = orctest::FramingCamera(head, 30, 15, double(w) / h);
  vtkSmartPointer<vtkCamera> parallel = orctest::FramingCamera(head, -60, 5, double(w) / h);
  parallel->ParallelProjectionOn();
  parallel->SetParallelScale(90.0);
  vtkNew<vtkCamera> inside; // in the middle of the skull, looking at its side
  inside->SetPosition(122, 122, 80);
  inside->SetFocalPoint(300, 140, 90);
  inside->SetViewUp(0, 0, 1);
  inside->SetViewAngle(60);
  for (vtkCamera* view : { outside.Get(), parallel.Get(), inside.Get() })
  {
    SCOPED_TRACE(testing::Message() << "camera at " << view->GetPosition()[0] << ","
                                    << view->GetPosition()[1] << "," << view->GetPosition()[2]);
    orc::RayCamera camera;
    ASSERT_TRUE(camera.Configure(orctest::ViewOf(view), w, h, origin, indexToWorld));
    const Tally tally = CheckBounds(camera, tree, w, h);
    std::cout << "rays meeting bone leaves " << tally.Hit << ", missing them " << tally.Missed
              << ", of which culled " << tally.Culled << "\n";
    EXPECT_GT(tally.Hit, w * h / 10) << "the view sees the skull";
    if (view != inside.Get())
    {
      EXPECT_GT(tally.Missed, w * h / 20);
      EXPECT_GE(tally.Culled, tally.Missed / 2) << "most pixels that see nothing get no ray";
    }
  }
}
