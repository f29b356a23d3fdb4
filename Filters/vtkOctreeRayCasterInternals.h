// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   what vtkOctreeRayCaster keeps between renders and hands between the stages of one
 *
 * Not installed: shared by vtkOctreeRayCaster.cxx and its parallel subclass (vtkPOctreeRayCaster,
 * in OctreeRayCast::Parallel), which override the stages' serial/parallel seam.
 */
#ifndef vtkOctreeRayCasterInternals_h
#define vtkOctreeRayCasterInternals_h

#include "vtkOctreeRayCaster.h"

#include "orcMinMaxOctree.h"
#include "orcNodeSteps.h"
#include "orcRayCamera.h"
#include "orcRayMarcher.h"
#include "orcSceneGeometry.h"
#include "orcPixelEntryBounds.h"
#include "orcTransferFunctionTable.h"

#include "vtkCamera.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSmartPointer.h"
#include "vtkTimerLog.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

class vtkDataArray;
class vtkPolyData;

namespace orc
{

/// A statistic of the render in the output's field data: a one-tuple double array.
inline void AddStatistic(vtkFieldData* fd, const char* name, double value)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

/// A count of the render in the output's field data: a one-tuple 64-bit integer array.
inline void AddCount(vtkFieldData* fd, const char* name, std::int64_t value)
{
  vtkNew<vtkTypeInt64Array> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

} // namespace orc

/// Everything that identifies a built octree: rebuilt only when one of these changes.
struct vtkOctreeRayCaster::OctreeKey
{
  vtkDataArray* Array = nullptr;
  vtkMTimeType ArrayTime = 0;
  int Dims[3] = { 0, 0, 0 };
  int LeafSize = -1;
  bool GradientBounds = false; // nodes bound their gradient magnitude (gradient opacity, one rank)
  int Piece[6] = { 0, 0, 0, 0, 0, 0 };
  std::vector<double> Distribution; // what else the build depends on (DescribeVolumeBuild)
  bool operator==(const OctreeKey& o) const
  {
    return Array == o.Array && ArrayTime == o.ArrayTime && std::equal(Dims, Dims + 3, o.Dims) &&
      LeafSize == o.LeafSize && GradientBounds == o.GradientBounds && std::equal(Piece, Piece + 6, o.Piece) &&
      Distribution == o.Distribution;
  }
};

/// Everything that identifies a tabulated transfer function.
struct vtkOctreeRayCaster::TableKey
{
  vtkMTimeType PropertyTime = 0;
  double Range[2] = { 0, 0 };
  double Step = 0;
  int Size = 0;
  int BlendMode = 0; // composite classifies nodes and bricks by opacity; projections see all
  bool PreIntegration = false; // nodes by scalars only, and every brick seen on ranks
  double GradientTop = 0; // the gradient opacity table's largest magnitude; 0: no gradient opacity
  double GradientStretch[2] = { 0, 0 }; // what node bounds are taken to the world by (ibid.)
  bool operator==(const TableKey& o) const
  {
    return PropertyTime == o.PropertyTime && Range[0] == o.Range[0] && Range[1] == o.Range[1] &&
      Step == o.Step && Size == o.Size && BlendMode == o.BlendMode &&
      PreIntegration == o.PreIntegration && GradientTop == o.GradientTop &&
      GradientStretch[0] == o.GradientStretch[0] && GradientStretch[1] == o.GradientStretch[1];
  }
};

struct vtkOctreeRayCaster::Internals
{
  orc::MinMaxOctree Octree;
  OctreeKey BuiltOctree;
  orc::TransferFunctionTable Table;
  orc::GradientOpacityTable GradientTable; // with gradient opacity only
  double GradientStretch[2] = { 1.0, 1.0 }; // least and largest, of index-space gradients into the world
  TableKey BuiltTable;
  bool Classified = false;
  std::vector<float> TableColours, TableOpacities; // what Table was built from (for NodeSteps)

  // Rendering to an error bound (MaximumError): the leaves' slopes, once per octree, and their
  // steps, once per classification, error and volume matrix.
  orc::NodeSteps Steps;
  bool SlopesComputed = false;
  bool StepsChosen = false;
  double StepsKey[10] = { 0, 0, 0, 0, 0, 0, 0, 0, 0, 0 }; // the error and the index-to-world matrix
  std::vector<std::int32_t> Order;
  int OrderKey[3] = { -1, -1, -1 }; // width, height, pixel order
  vtkNew<vtkCamera> LastCamera;
  double OctreeSeconds = 0, ClassificationSeconds = 0;

  // The geometry of input port 1 in its Embree scene, and what it was built from.
  std::unique_ptr<orc::SceneGeometry> Geometry;
  vtkPolyData* GeometryFrom = nullptr;
  vtkMTimeType GeometryTime = 0;
  double GeometrySeconds = 0;

  // A volume one voxel thick along some axis, extruded to two voxels there (ExtrudeThinAxes).
  vtkSmartPointer<vtkImageData> Extruded;
  vtkDataArray* ExtrudedFrom = nullptr;
  vtkMTimeType ExtrudedTime = 0;

  // Scalars with infinities, clamped to the finite range's ends (made only for such input).
  vtkSmartPointer<vtkDataArray> Clamped;
  vtkDataArray* ClampedFrom = nullptr;
  vtkMTimeType ClampedTime = 0;
  double ClampedRange[2] = { 0, 0 };
};

/// What CheckInput() found: the checked input and settings of one render.
struct vtkOctreeRayCaster::Setup
{
  vtkDataArray* Scalars = nullptr;
  void* Voxels = nullptr;   // the piece's voxels
  int DataType = 0;
  int WholeExtent[6] = { 0, -1, 0, -1, 0, -1 };
  int Piece[6] = { 0, -1, 0, -1, 0, -1 }; // the input's extent, counted from the whole extent's start
  int Dims[3] = { 0, 0, 0 }; // of the whole volume
  double Range[2] = { 0, 0 }; // finite: infinities are left out
  bool HasInfinities = false; // this rank's scalars hold +inf or -inf
  double Step = 0, UnitDistance = 0;
};

/// What one render builds and hands from stage to stage (Render() names the stages).
struct vtkOctreeRayCaster::Frame
{
  vtkImageData* Input = nullptr;
  bool SeveralRanks = false;    // the ranks of vtkPOctreeRayCaster render together
  Setup In;
  bool Composite = true;        // BlendMode composites (else an intensity projection)
  bool GradientOpacity = false; // the property's gradient opacity applies
  bool ErrorBounded = false;    // each leaf at its own step, for MaximumError (composite)
  orc::RayCamera Rays;
  orc::MarchSettings Settings;
  orc::PixelJob Job{ nullptr, nullptr, 0, 0, 1, nullptr };
  orc::PixelEntryBounds EntryBounds; // where each pixel's ray may first see something (Job's)
  vtkNew<vtkFloatArray> RGBA;                  // raw results (several ranks, or FloatOutput)
  vtkSmartPointer<vtkUnsignedCharArray> Image;   // over the background
  vtkSMPThreadLocal<orc::MarchCounters> Counters;
  vtkNew<vtkTimerLog> RenderTimer, MarchTimer;
  double CpuStart = 0;
};

#endif
