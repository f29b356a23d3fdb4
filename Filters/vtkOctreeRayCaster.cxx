// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOctreeRayCaster.h"

#include "orcHilbertCurve.h"
#include "orcMarchTasks.h"
#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"
#include "orcNodeSteps.h"
#include "orcRayMarcher.h"
#include "orcSceneGeometry.h"
#include "orcTransferFunctionTable.h"
#include "orcProcessResources.h"
#include "vtkOctreeRayCasterInternals.h"

#include "vtkAlgorithmOutput.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimerLog.h"
#include "vtkTriangleFilter.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkOctreeRayCaster);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, Camera, vtkCamera);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, VolumeProperty, vtkVolumeProperty);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, RayEnds, vtkFloatArray);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, VolumeMatrix, vtkMatrix4x4);

namespace
{

/**
 * The leaves of the octree and the occupancy blocks below them, slabs in parallel; with
 * `gradientBounds` (gradient opacity is on), their bounds of the gradient magnitude too.
 */
template <typename T>
void ComputeOctreeLeaves(orc::MinMaxOctree& octree, const T* voxels, bool gradientBounds)
{
  octree.InitializeOccupancy();
  if (gradientBounds)
  {
    octree.PrepareGradientBounds();
  }
  vtkSMPTools::For(0, octree.GetOccupancy().Dims[2], [&](vtkIdType first, vtkIdType last) {
    octree.ComputeOccupancy(voxels, static_cast<int>(first), static_cast<int>(last));
    if (gradientBounds)
    {
      octree.ComputeGradientBounds(voxels, true, static_cast<int>(first), static_cast<int>(last));
    }
  });
  // Leaves of whole blocks are ranged (and bounded) from the blocks: one pass over the voxels, not two.
  const bool fromBlocks = octree.GetLeafSize() % orc::MinMaxOctree::BlockSize == 0;
  vtkSMPTools::For(0, octree.GetLevel(0).Dims[2], [&](vtkIdType first, vtkIdType last) {
    if (fromBlocks)
    {
      octree.ComputeLeavesFromOccupancy(static_cast<int>(first), static_cast<int>(last));
      return;
    }
    octree.ComputeLeaves(voxels, static_cast<int>(first), static_cast<int>(last));
    if (gradientBounds)
    {
      octree.ComputeGradientBounds(voxels, false, static_cast<int>(first), static_cast<int>(last));
    }
  });
}

/// The leaves' largest voxel differences (orc::NodeSteps), slabs of leaves in parallel.
template <typename T>
void ComputeSlopesOfLeaves(orc::NodeSteps& steps, const orc::MinMaxOctree& octree, const T* voxels)
{
  vtkSMPTools::For(0, octree.GetLevel(0).Dims[2], [&](vtkIdType first, vtkIdType last) {
    steps.ComputeSlopes(voxels, static_cast<int>(first), static_cast<int>(last));
  });
}

/// Latest change to the transfer function: the property or any of its functions.
/// (Only the colour function in use is asked for: asking for the other makes it, and switches to it.)
vtkMTimeType TransferFunctionTime(vtkVolumeProperty* property)
{
  vtkMTimeType t = property->GetMTime();
  t = std::max(t,
    property->GetColorChannels(0) == 1 ? property->GetGrayTransferFunction(0)->GetMTime()
                                       : property->GetRGBTransferFunction(0)->GetMTime());
  if (property->HasGradientOpacity(0))
  {
    t = std::max(t, property->GetStoredGradientOpacity(0)->GetMTime());
  }
  return std::max(t, property->GetScalarOpacity(0)->GetMTime());
}

/**
 * The least and the largest factor by which M^-T (M = index-to-world) stretches an index-space
 * gradient into the world: 1 / (M's largest singular value) and 1 / (its smallest). 1 and 1 for a
 * singular M (which SetUpRays refuses).
 */
void GradientStretch(const double indexToWorld[9], double stretch[2])
{
  double a[3][3], u[3][3], w[3], vt[3][3];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      a[r][c] = indexToWorld[3 * r + c];
    }
  }
  vtkMath::SingularValueDecomposition3x3(a, u, w, vt);
  const double smallest = std::min({ std::abs(w[0]), std::abs(w[1]), std::abs(w[2]) });
  const double largest = std::max({ std::abs(w[0]), std::abs(w[1]), std::abs(w[2]) });
  const bool regular = smallest > 0.0 && std::isfinite(1.0 / smallest) && std::isfinite(largest);
  stretch[0] = regular ? 1.0 / largest : 1.0;
  stretch[1] = regular ? 1.0 / smallest : 1.0;
}

} // namespace

namespace
{

/// True when the array to process is chosen by a name that is empty (nothing chosen yet).
bool NamesNoArray(vtkInformation* chosen)
{
  if (!chosen || !chosen->Has(vtkDataObject::FIELD_NAME()))
  {
    return false;
  }
  const char* name = chosen->Get(vtkDataObject::FIELD_NAME());
  return !name || !*name;
}

/// Why the input's placement in the world cannot be rendered, or "": spacing, origin and direction
/// must be finite, the spacing non-zero and the direction matrix invertible.
std::string CheckGeometry(vtkImageData* input)
{
  const double* spacing = input->GetSpacing();
  const double* origin = input->GetOrigin();
  std::ostringstream problem;
  for (int k = 0; k < 3; ++k)
  {
    if (!std::isfinite(spacing[k]) || spacing[k] == 0.0)
    {
      problem << "The input's spacing (" << spacing[0] << ", " << spacing[1] << ", " << spacing[2]
              << ") must be finite and non-zero.";
      return problem.str();
    }
    if (!std::isfinite(origin[k]))
    {
      problem << "The input's origin (" << origin[0] << ", " << origin[1] << ", " << origin[2]
              << ") is not finite.";
      return problem.str();
    }
  }
  vtkMatrix3x3* direction = input->GetDirectionMatrix();
  const double determinant = direction->Determinant();
  // Direction matrices are rotations or reflections (|det| = 1); far from that, no axes are left.
  if (!std::isfinite(determinant) || std::fabs(determinant) < 1e-6)
  {
    problem << "The input's direction matrix is singular (determinant " << determinant
            << "): its three axes must be independent.";
    return problem.str();
  }
  return std::string();
}

/// The serial octree: leaves in parallel over z, from the whole volume.
template <typename T>
bool BuildOctree(vtkOctreeRayCaster::Internals& in, const T* voxels, const int dims[3], int leafSize,
  bool gradientBounds)
{
  if (leafSize > 0)
  {
    in.Octree.Initialize(dims, leafSize);
    ComputeOctreeLeaves(in.Octree, voxels, gradientBounds);
    in.Octree.ComputeUpperLevels();
  }
  return true;
}

} // namespace

//------------------------------------------------------------------------------
vtkOctreeRayCaster::vtkOctreeRayCaster()
  : Camera(nullptr)
  , VolumeProperty(nullptr)
  , SampleDistance(0.0)
  , LeafSize(8)
  , EarlyRayTermination(true)
  , EarlyRayTerminationThreshold(1.0 - 1.0 / 512.0)
  , PreIntegration(false)
  , MaximumError(0.0)
  , FloatOutput(false)
  , TransferFunctionTableSize(4096)
  , NumberOfThreads(0)
  , SegmentLength(256)
  , PixelOrder(HILBERT)
  , BlendMode(COMPOSITE_BLEND)
  , AutoCamera(false)
  , ClipToCameraRange(false)
  , VolumeMatrix(nullptr)
  , RayEnds(nullptr)
  , Internal(new Internals)
{
  this->SetNumberOfInputPorts(2);
  this->ImageSize[0] = this->ImageSize[1] = 512;
  this->Background[0] = this->Background[1] = this->Background[2] = 0.0;
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

vtkOctreeRayCaster::~vtkOctreeRayCaster()
{
  this->SetCamera(nullptr);
  this->SetVolumeProperty(nullptr);
  this->SetRayEnds(nullptr);
  this->SetVolumeMatrix(nullptr);
}

//------------------------------------------------------------------------------
vtkMTimeType vtkOctreeRayCaster::GetMTime()
{
  // A changed camera or transfer function must re-execute the filter.
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->Camera)
  {
    t = std::max(t, this->Camera->GetMTime());
  }
  if (this->VolumeProperty)
  {
    t = std::max(t, TransferFunctionTime(this->VolumeProperty));
  }
  if (this->RayEnds)
  {
    t = std::max(t, this->RayEnds->GetMTime());
  }
  if (this->VolumeMatrix)
  {
    t = std::max(t, this->VolumeMatrix->GetMTime());
  }
  return t;
}

vtkCamera* vtkOctreeRayCaster::GetLastCamera()
{
  return this->Internal->LastCamera;
}

//------------------------------------------------------------------------------
vtkCamera* vtkOctreeRayCaster::EditableCamera()
{
  if (!this->Camera)
  {
    vtkNew<vtkCamera> camera;
    this->SetCamera(camera);
  }
  return this->Camera;
}

vtkVolumeProperty* vtkOctreeRayCaster::EditableProperty()
{
  if (!this->VolumeProperty)
  {
    vtkNew<vtkVolumeProperty> property;
    property->SetInterpolationTypeToLinear();
    this->SetVolumeProperty(property);
  }
  return this->VolumeProperty;
}

void vtkOctreeRayCaster::AddRGBPoint(double x, double r, double g, double b)
{
  this->EditableProperty()->GetRGBTransferFunction(0)->AddRGBPoint(x, r, g, b);
}

void vtkOctreeRayCaster::RemoveAllRGBPoints()
{
  this->EditableProperty()->GetRGBTransferFunction(0)->RemoveAllPoints();
}

void vtkOctreeRayCaster::AddScalarOpacityPoint(double x, double alpha)
{
  this->EditableProperty()->GetScalarOpacity(0)->AddPoint(x, alpha);
}

void vtkOctreeRayCaster::RemoveAllScalarOpacityPoints()
{
  this->EditableProperty()->GetScalarOpacity(0)->RemoveAllPoints();
}

void vtkOctreeRayCaster::SetScalarOpacityUnitDistance(double u)
{
  this->EditableProperty()->SetScalarOpacityUnitDistance(u);
}

double vtkOctreeRayCaster::GetScalarOpacityUnitDistance()
{
  return this->EditableProperty()->GetScalarOpacityUnitDistance();
}

void vtkOctreeRayCaster::AddGradientOpacityPoint(double magnitude, double factor)
{
  vtkVolumeProperty* property = this->EditableProperty();
  if (!property->HasGradientOpacity(0))
  {
    vtkNew<vtkPiecewiseFunction> function;
    property->SetGradientOpacity(0, function);
  }
  property->GetGradientOpacity(0)->AddPoint(magnitude, factor);
}

void vtkOctreeRayCaster::RemoveAllGradientOpacityPoints()
{
  this->EditableProperty()->SetGradientOpacity(0, nullptr);
}

void vtkOctreeRayCaster::SetShade(int shade)
{
  this->EditableProperty()->SetShade(shade);
}

int vtkOctreeRayCaster::GetShade()
{
  return this->EditableProperty()->GetShade();
}

void vtkOctreeRayCaster::SetAmbient(double ka)
{
  this->EditableProperty()->SetAmbient(ka);
}

void vtkOctreeRayCaster::SetDiffuse(double kd)
{
  this->EditableProperty()->SetDiffuse(kd);
}

void vtkOctreeRayCaster::SetSpecular(double ks)
{
  this->EditableProperty()->SetSpecular(ks);
}

void vtkOctreeRayCaster::SetSpecularPower(double p)
{
  this->EditableProperty()->SetSpecularPower(p);
}

void vtkOctreeRayCaster::SetCameraPosition(double x, double y, double z)
{
  this->EditableCamera()->SetPosition(x, y, z);
}

void vtkOctreeRayCaster::SetCameraFocalPoint(double x, double y, double z)
{
  this->EditableCamera()->SetFocalPoint(x, y, z);
}

void vtkOctreeRayCaster::SetCameraViewUp(double x, double y, double z)
{
  this->EditableCamera()->SetViewUp(x, y, z);
}

void vtkOctreeRayCaster::SetCameraViewAngle(double degrees)
{
  this->EditableCamera()->SetViewAngle(degrees);
}

void vtkOctreeRayCaster::SetCameraParallelProjection(int parallel)
{
  this->EditableCamera()->SetParallelProjection(parallel);
}

void vtkOctreeRayCaster::SetCameraParallelScale(double scale)
{
  this->EditableCamera()->SetParallelScale(scale);
}

void vtkOctreeRayCaster::SetCameraClippingRange(double nearDistance, double farDistance)
{
  this->EditableCamera()->SetClippingRange(nearDistance, farDistance);
}

//------------------------------------------------------------------------------
int vtkOctreeRayCaster::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
    return 1;
  }
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

void vtkOctreeRayCaster::SetGeometryConnection(vtkAlgorithmOutput* geometry)
{
  this->SetInputConnection(1, geometry);
}

void vtkOctreeRayCaster::SetGeometryData(vtkDataObject* geometry)
{
  this->SetInputData(1, geometry);
}

int vtkOctreeRayCaster::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int extent[6] = { 0, this->ImageSize[0] - 1, 0, this->ImageSize[1] - 1, 0, 0 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  const double origin[3] = { 0, 0, 0 }, spacing[3] = { 1, 1, 1 };
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_UNSIGNED_CHAR, 4);
  return 1;
}

int vtkOctreeRayCaster::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // One process needs the whole volume; several ranks each their piece (ChoosePiece).
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  int whole[6], piece[6];
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  this->ChoosePiece(whole, piece);
  // Asking for an extent of our own: piece 0 of 1, or a structured source would split it again.
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), piece, 6);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  // Every ray may meet any of the geometry: each rank takes all of it.
  if (vtkInformation* geometryInfo = inputVector[1]->GetInformationObject(0))
  {
    geometryInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    geometryInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
    geometryInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCaster::ComputeWorldBounds(vtkImageData* image, double bounds[6])
{
  int extent[6];
  image->GetExtent(extent);
  ComputeWorldBounds(image, extent, bounds);
}

void vtkOctreeRayCaster::ComputeWorldBounds(
  vtkImageData* image, const int extent[6], double bounds[6])
{
  for (int k = 0; k < 3; ++k)
  {
    bounds[2 * k] = VTK_DOUBLE_MAX;
    bounds[2 * k + 1] = -VTK_DOUBLE_MAX;
  }
  for (int corner = 0; corner < 8; ++corner)
  {
    double xyz[3];
    image->TransformIndexToPhysicalPoint(
      extent[corner & 1], extent[2 + ((corner >> 1) & 1)], extent[4 + ((corner >> 2) & 1)], xyz);
    for (int k = 0; k < 3; ++k)
    {
      bounds[2 * k] = std::min(bounds[2 * k], xyz[k]);
      bounds[2 * k + 1] = std::max(bounds[2 * k + 1], xyz[k]);
    }
  }
}

void vtkOctreeRayCaster::ResetCamera(vtkCamera* camera, const double bounds[6], double aspect)
{
  double center[3], extent2 = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    center[k] = 0.5 * (bounds[2 * k] + bounds[2 * k + 1]);
    const double w = bounds[2 * k + 1] - bounds[2 * k];
    extent2 += w * w;
  }
  const double radius = extent2 == 0.0 ? 0.5 : 0.5 * std::sqrt(extent2);
  double angle = vtkMath::RadiansFromDegrees(camera->GetViewAngle());
  if (aspect >= 1.0)
  {
    if (camera->GetUseHorizontalViewAngle())
    {
      angle = 2.0 * std::atan(std::tan(0.5 * angle) / aspect);
    }
  }
  else if (!camera->GetUseHorizontalViewAngle())
  {
    angle = 2.0 * std::atan(std::tan(0.5 * angle) * aspect);
  }
  const double distance = radius / std::sin(0.5 * angle);
  double normal[3], up[3];
  camera->GetViewPlaneNormal(normal);
  camera->GetViewUp(up);
  if (std::fabs(vtkMath::Dot(up, normal)) > 0.999)
  {
    camera->SetViewUp(-up[2], up[0], up[1]);
  }
  camera->SetFocalPoint(center);
  camera->SetPosition(center[0] + distance * normal[0], center[1] + distance * normal[1],
    center[2] + distance * normal[2]);
  // As vtkRenderer: a tall image gets the sphere's width, not its height.
  camera->SetParallelScale(aspect >= 1.0 ? radius : radius / aspect);
}

bool vtkOctreeRayCaster::UsesGradientOpacity(vtkVolumeProperty* property)
{
  return property->HasGradientOpacity(0) && !property->GetDisableGradientOpacity(0);
}

//------------------------------------------------------------------------------
int vtkOctreeRayCaster::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (this->NumberOfThreads <= 0)
  {
    return this->Render(inputVector, outputVector);
  }
  int result = 0;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ this->NumberOfThreads },
    [&]() { result = this->Render(inputVector, outputVector); });
  return result;
}

int vtkOctreeRayCaster::Render(vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  Frame frame;
  frame.RenderTimer->StartTimer();
  frame.CpuStart = orc::ProcessCpuSeconds();
  frame.Input = vtkImageData::GetData(inputVector[0]);
  // Each stage reports its own error; with several ranks, every rank stops at the same stage.
  if (!this->CheckAndAgree(inputVector, frame) || !this->PrepareVolume(frame))
  {
    return 0;
  }
  this->PrepareClassification(frame);
  if (!this->SetUpFrame(inputVector, frame) || !this->MarchFrame(frame))
  {
    return 0;
  }
  this->GatherAndReport(frame, vtkImageData::GetData(outputVector));
  return 1; // an aborted render is not a failure: the output is its partial image (warned)
}

bool vtkOctreeRayCaster::CheckAndAgree(vtkInformationVector** inputVector, Frame& frame)
{
  // The ranks, and what we were given. Every rank checks, then all agree, so that a problem on one
  // rank stops them all instead of leaving the others waiting.
  if (!this->PrepareRanks(frame))
  {
    return false;
  }
  std::string problem = this->CheckFrameInput(frame, inputVector);
  if (problem.empty())
  {
    this->ExtrudeThinAxes(frame); // before the ranks agree on the dimensions: the extruded ones
  }
  if (!this->AgreeOnInput(frame, problem) || !problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }
  if (frame.In.HasInfinities)
  {
    this->ClampInfinities(frame.In); // after the ranks agreed on the range: its ends are everyone's
  }
  frame.Composite = this->BlendMode == COMPOSITE_BLEND;
  frame.GradientOpacity = frame.Composite && UsesGradientOpacity(this->VolumeProperty);
  frame.ErrorBounded = frame.Composite && this->MaximumError > 0.0; // CheckInput checked the rest
  return true;
}

void vtkOctreeRayCaster::ExtrudeThinAxes(Frame& frame)
{
  Setup& setup = frame.In;
  bool thin[3], any = false;
  for (int a = 0; a < 3; ++a)
  {
    thin[a] = setup.Dims[a] == 1;
    any = any || thin[a];
  }
  if (!any)
  {
    return;
  }
  Internals& in = *this->Internal;
  vtkImageData* input = frame.Input;
  if (!in.Extruded || in.ExtrudedFrom != setup.Scalars ||
    in.ExtrudedTime != std::max(setup.Scalars->GetMTime(), input->GetMTime()))
  {
    // Two voxels, half a spacing before and after the slice, along each thin axis: the same
    // direction and spacing, the origin moved back by half a spacing along those axes.
    int extent[6];
    input->GetExtent(extent);
    double origin[3];
    input->GetOrigin(origin);
    const double* spacing = input->GetSpacing();
    const double* direction = input->GetDirectionMatrix()->GetData();
    for (int a = 0; a < 3; ++a)
    {
      if (thin[a])
      {
        extent[2 * a + 1] = extent[2 * a] + 1;
        for (int r = 0; r < 3; ++r)
        {
          origin[r] -= 0.5 * spacing[a] * direction[3 * r + a];
        }
      }
    }
    auto extruded = vtkSmartPointer<vtkImageData>::New();
    extruded->SetExtent(extent);
    extruded->SetOrigin(origin);
    extruded->SetSpacing(input->GetSpacing());
    extruded->SetDirectionMatrix(input->GetDirectionMatrix());
    vtkSmartPointer<vtkDataArray> voxels;
    voxels.TakeReference(setup.Scalars->NewInstance());
    voxels->SetName(setup.Scalars->GetName());
    voxels->SetNumberOfComponents(1);
    voxels->SetNumberOfTuples(extruded->GetNumberOfPoints());
    int before[3], after[3];
    for (int a = 0; a < 3; ++a)
    {
      before[a] = setup.Piece[2 * a + 1] - setup.Piece[2 * a] + 1;
      after[a] = thin[a] ? 2 : before[a];
    }
    vtkIdType to = 0;
    for (int k = 0; k < after[2]; ++k)
    {
      for (int j = 0; j < after[1]; ++j)
      {
        for (int i = 0; i < after[0]; ++i, ++to)
        {
          const int from[3] = { thin[0] ? 0 : i, thin[1] ? 0 : j, thin[2] ? 0 : k };
          voxels->SetTuple(to, from[0] + before[0] * (from[1] + before[1] * from[2]), setup.Scalars);
        }
      }
    }
    extruded->GetPointData()->SetScalars(voxels);
    in.Extruded = extruded;
    in.ExtrudedFrom = setup.Scalars;
    in.ExtrudedTime = std::max(setup.Scalars->GetMTime(), input->GetMTime());
  }
  frame.Input = in.Extruded;
  setup.Scalars = in.Extruded->GetPointData()->GetScalars();
  setup.Voxels = setup.Scalars->GetVoidPointer(0);
  for (int a = 0; a < 3; ++a)
  {
    if (thin[a])
    {
      setup.Dims[a] = 2;
      setup.WholeExtent[2 * a + 1] = setup.WholeExtent[2 * a] + 1;
      setup.Piece[2 * a + 1] = setup.Piece[2 * a] + 1;
    }
  }
}

bool vtkOctreeRayCaster::PrepareVolume(Frame& frame)
{
  // The min-max octree (section 1.1), once per volume and leaf size (BuildVolume: on several
  // ranks, with the bricks of the shared buffer).
  Internals& in = *this->Internal;
  const Setup& setup = frame.In;
  const int* dims = setup.Dims;
  std::string problem;
  OctreeKey octreeKey;
  octreeKey.Array = setup.Scalars; // null where a released piece's bricks stand for it
  octreeKey.ArrayTime = setup.Scalars ? setup.Scalars->GetMTime() : 0;
  std::copy(dims, dims + 3, octreeKey.Dims);
  octreeKey.LeafSize = this->LeafSize;
  octreeKey.GradientBounds = this->NodesBoundGradients(frame);
  std::copy(setup.Piece, setup.Piece + 6, octreeKey.Piece);
  this->DescribeVolumeBuild(frame, octreeKey.Distribution);
  // A build is collective on several ranks: all build if any must.
  if (this->AnyRankFailed(frame, !(octreeKey == in.BuiltOctree)))
  {
    vtkNew<vtkTimerLog> timer;
    timer->StartTimer();
    in.BuiltOctree = OctreeKey();
    if (!this->BuildVolume(frame, problem))
    {
      vtkErrorMacro(<< problem);
      return false;
    }
    timer->StopTimer();
    in.OctreeSeconds = timer->GetElapsedTime();
    in.BuiltOctree = octreeKey;
    in.Classified = false;
    in.SlopesComputed = false;
  }
  if (frame.ErrorBounded && !in.SlopesComputed)
  {
    vtkNew<vtkTimerLog> timer;
    timer->StartTimer();
    in.Steps.InitializeSlopes(in.Octree);
    this->ComputeLeafSlopes(frame);
    timer->StopTimer();
    in.OctreeSeconds += timer->GetElapsedTime();
    in.SlopesComputed = true;
    in.StepsChosen = false;
  }
  this->ReleaseBuiltInput(frame);
  return true;
}

void vtkOctreeRayCaster::PrepareClassification(Frame& frame)
{
  // The tabulated transfer function and its summed-area table (section 1.2), then every node and
  // brick classified once per transfer function (section 1.3).
  Internals& in = *this->Internal;
  const Setup& setup = frame.In;
  const bool composite = frame.Composite, gradientOpacity = frame.GradientOpacity;
  vtkNew<vtkTimerLog> classifyTimer;
  classifyTimer->StartTimer();
  TableKey tableKey;
  tableKey.PropertyTime = TransferFunctionTime(this->VolumeProperty);
  tableKey.Range[0] = setup.Range[0];
  tableKey.Range[1] = setup.Range[1] > setup.Range[0] ? setup.Range[1] : setup.Range[0] + 1.0;
  tableKey.Step = setup.Step;
  tableKey.Size = this->TransferFunctionTableSize;
  tableKey.BlendMode = this->BlendMode;
  const bool preintegrated = composite && this->PreIntegration;
  tableKey.PreIntegration = preintegrated;
  double stretch[2] = { 1.0, 1.0 };
  if (gradientOpacity)
  {
    double indexToWorld[9], worldOrigin[3];
    this->ComputeIndexToWorld(frame.Input, setup.WholeExtent, indexToWorld, worldOrigin);
    GradientStretch(indexToWorld, stretch);
    // No voxel's central difference is longer than sqrt(3) times the range in index space: a
    // bound every rank knows without reading the others' voxels, so every rank has the same table.
    tableKey.GradientTop = std::sqrt(3.0) * (tableKey.Range[1] - tableKey.Range[0]) * stretch[1];
    std::copy(stretch, stretch + 2, tableKey.GradientStretch);
  }
  if (!composite)
  {
    tableKey.Step = setup.UnitDistance; // a projection reads the opacity as given, uncorrected
  }
  if (!(tableKey == in.BuiltTable))
  {
    this->TabulateTransferFunction(tableKey.Range, tableKey.Step, setup.UnitDistance);
    if (gradientOpacity)
    {
      std::vector<float> factor(this->TransferFunctionTableSize);
      this->VolumeProperty->GetGradientOpacity(0)->GetTable(
        0.0, tableKey.GradientTop, this->TransferFunctionTableSize, factor.data());
      in.GradientTable.Build(factor.data(), this->TransferFunctionTableSize, tableKey.GradientTop);
      std::copy(stretch, stretch + 2, in.GradientStretch);
    }
    in.BuiltTable = tableKey;
    in.Classified = false;
  }
  if (!in.Classified)
  {
    if (this->LeafSize > 0)
    {
      // Preintegration's skipping holds for nodes transparent by their scalars (an interval's ends
      // in such nodes integrate to 0), not for nodes that only the gradient makes transparent.
      const bool byGradient = gradientOpacity && !preintegrated;
      in.Octree.Classify(in.Table, byGradient ? &in.GradientTable : nullptr, in.GradientStretch);
    }
    this->ClassifyVolume(frame);
    in.Classified = true;
    in.StepsChosen = false;
  }
  if (frame.ErrorBounded)
  {
    this->ChooseNodeSteps(frame);
  }
  classifyTimer->StopTimer();
  in.ClassificationSeconds = classifyTimer->GetElapsedTime();

}

bool vtkOctreeRayCaster::SetUpFrame(vtkInformationVector** inputVector, Frame& frame)
{
  // The view, the pixels along the Hilbert curve (section 2.2) cut into tasks, the march's settings
  // and the geometry, and where the results go.
  Internals& in = *this->Internal;
  const int width = this->ImageSize[0], height = this->ImageSize[1];
  if (!this->SetUpRays(frame.Input, frame.In.WholeExtent, frame.Rays))
  {
    vtkErrorMacro("Degenerate view or volume: check the camera (position, focal point, view up, "
                  "view angle, parallel scale) and the input's spacing and direction.");
    return false;
  }
  if (in.OrderKey[0] != width || in.OrderKey[1] != height || in.OrderKey[2] != this->PixelOrder)
  {
    in.Order = this->PixelOrder == HILBERT ? orc::HilbertOrder(width, height)
                                           : orc::ScanlineOrder(width, height);
    in.OrderKey[0] = width;
    in.OrderKey[1] = height;
    in.OrderKey[2] = this->PixelOrder;
  }

  orc::MarchSettings& settings = frame.Settings;
  settings.Step = frame.In.Step;
  settings.TerminationOpacity = this->EarlyRayTermination ? this->EarlyRayTerminationThreshold : 2.0;
  this->SetUpShading(frame.Rays, settings.Shading);
  settings.Shading.On = settings.Shading.On && frame.Composite; // projections are not lit
  settings.Blend = static_cast<orc::BlendMode>(this->BlendMode);
  settings.GradientOpacity = frame.GradientOpacity ? &in.GradientTable : nullptr;
  settings.Preintegrated = this->PreIntegration && frame.Composite;
  if (frame.ErrorBounded)
  {
    settings.ErrorBound = &in.Steps;
    // What the early termination leaves out (at most 1 - its opacity per channel) counts against E.
    settings.TerminationOpacity = std::min(settings.TerminationOpacity, 1.0 - this->MaximumError / 16.0);
  }

  std::string problem;
  const orc::SceneGeometry* geometry = this->SetUpGeometry(inputVector, problem);
  if (this->GetNumberOfInputConnections(1) > 0 && this->AnyRankFailed(frame, !problem.empty()) &&
    problem.empty()) // every rank has the geometry, or none
  {
    problem = "Another rank could not set up the geometry (see its error).";
  }
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }

  this->SetUpJob(frame, geometry);
  return true;
}

void vtkOctreeRayCaster::SetUpJob(Frame& frame, const orc::SceneGeometry* geometry)
{
  // The image's share of the march: rays, tasks, where each pixel's ray ends and what lies behind
  // it, the pixels that may see the volume, and where the results go.
  const Internals& in = *this->Internal;
  const int width = this->ImageSize[0];
  const std::size_t pixels = in.Order.size();
  orc::PixelJob& job = frame.Job;
  job = orc::PixelJob{ &frame.Rays, in.Order.data(), pixels, width, this->SegmentLength, nullptr };
  if (this->RayEnds)
  {
    job.RayEnds = this->RayEnds->GetPointer(0);
  }
  job.SetBackground(this->Background);
  job.Geometry = geometry;
  frame.Rays.GetTowardsCamera(job.TowardsLight);
  const int* dims = frame.In.Dims;
  const double volumeLo[3] = { 0.0, 0.0, 0.0 },
               volumeHi[3] = { dims[0] - 1.0, dims[1] - 1.0, dims[2] - 1.0 };
  int footprint[4]; // else the job's default: every pixel may see the volume
  if (!geometry && frame.Rays.BoxFootprint(volumeLo, volumeHi, footprint))
  {
    std::copy(footprint, footprint + 4, job.Footprint);
  }
  if (!geometry && frame.Composite && this->LeafSize > 0)
  {
    frame.EntryBounds.Prepare(frame.Rays, in.Octree, width, this->ImageSize[1], frame.SeveralRanks);
    job.EntryBounds = &frame.EntryBounds;
  }
  // One rank writes every pixel, straight to bytes (and floats, if asked for). Several ranks write
  // floats, each only the pixels of its tasks, and send those (vtkPOctreeRayCaster::GatherRanks).
  frame.RGBA->SetName("RGBA");
  frame.RGBA->SetNumberOfComponents(4);
  frame.Image = vtkSmartPointer<vtkUnsignedCharArray>::New();
  frame.Image->SetName("Image");
  frame.Image->SetNumberOfComponents(4);
  if (frame.SeveralRanks || this->FloatOutput)
  {
    frame.RGBA->SetNumberOfTuples(static_cast<vtkIdType>(pixels));
    job.Result = frame.RGBA->GetPointer(0);
    job.ResultByPosition = frame.SeveralRanks; // each task's pixels together, to be sent
  }
  if (!frame.SeveralRanks)
  {
    frame.Image->SetNumberOfTuples(static_cast<vtkIdType>(pixels));
    job.Image = frame.Image->GetPointer(0);
  }
}

bool vtkOctreeRayCaster::MarchFrame(Frame& frame)
{
  // March: on this process's threads (MarchTasks: on several ranks, the paper's per-rank loop).
  bool aborted = false;
  frame.MarchTimer->StartTimer();
  std::string problem = this->MarchTasks(frame, aborted);
  frame.MarchTimer->StopTimer();
  // What follows may be collective: every rank stops if one failed.
  if (this->AnyRankFailed(frame, !problem.empty()) && problem.empty())
  {
    problem = "Another rank failed while rendering (see its error).";
  }
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }
  if (aborted)
  {
    vtkWarningMacro("Render aborted: the image is incomplete.");
  }
  this->UpdateProgress(1.0);
  return true;
}

void vtkOctreeRayCaster::GatherAndReport(Frame& frame, vtkImageData* output)
{
  orc::MarchCounters total;
  for (const orc::MarchCounters& c : frame.Counters)
  {
    total += c;
  }
  std::vector<double> perRank;
  const bool holdsImage = this->GatherRanks(frame, total, perRank);
  this->FillImage(frame, holdsImage, output);
  frame.RenderTimer->StopTimer();
  this->ReportStatistics(frame, total, perRank, output->GetFieldData());
  Internals& in = *this->Internal;
  in.OctreeSeconds = 0.0; // reported once, by the render that built them
  in.GeometrySeconds = 0.0;
}

void vtkOctreeRayCaster::FillImage(Frame& frame, bool holdsImage, vtkImageData* output)
{
  // The image (on the ranks that hold it): colour composited over the background.
  const int width = this->ImageSize[0], height = this->ImageSize[1];
  output->SetExtent(0, width - 1, 0, height - 1, 0, 0);
  output->SetOrigin(0, 0, 0);
  output->SetSpacing(1, 1, 1);
  if (!holdsImage)
  {
    output->SetExtent(0, -1, 0, -1, 0, -1);
  }
  else
  {
    output->GetPointData()->SetScalars(frame.Image);
    if (this->FloatOutput)
    {
      output->GetPointData()->AddArray(frame.RGBA);
    }
  }
}

void vtkOctreeRayCaster::ReportStatistics(const Frame& frame, const orc::MarchCounters& total,
  const std::vector<double>& perRank, vtkFieldData* fd)
{
  Internals& in = *this->Internal;
  const orc::MinMaxOctree* octree = this->LeafSize > 0 ? &in.Octree : nullptr;
  const orc::SceneGeometry* geometry = frame.Job.Geometry;
  fd->Initialize();
  orc::AddCount(fd, "Rays", total.Rays);
  orc::AddCount(fd, "Samples", total.Samples);
  orc::AddCount(fd, "SamplesClassified", total.SamplesClassified);
  orc::AddCount(fd, "Segments", total.Segments);
  orc::AddCount(fd, "TransparentNodesSkipped", total.TransparentNodesSkipped);
  orc::AddCount(fd, "EarlyTerminations", total.EarlyTerminations);
  orc::AddCount(fd, "OctreeNodes", octree ? static_cast<std::int64_t>(in.Octree.GetNumberOfNodes()) : 0);
  orc::AddCount(fd, "Tasks", frame.Job.NumberOfTasks());
  orc::AddStatistic(fd, "SampleDistance", frame.In.Step);
  if (frame.ErrorBounded)
  {
    orc::AddStatistic(fd, "MaximumError", this->MaximumError);
    vtkNew<vtkTypeInt64Array> levels; // leaves that are not transparent, by step: 1/16 voxel up
    levels->SetName("NodeStepLeaves");
    for (int level = 0; level < orc::NodeSteps::Levels; ++level)
    {
      levels->InsertNextValue(in.Steps.GetLevelCounts()[level]);
    }
    fd->AddArray(levels);
  }
  orc::AddStatistic(fd, "OctreeBuildSeconds", in.OctreeSeconds);
  if (geometry)
  {
    orc::AddCount(fd, "GeometryTriangles", static_cast<std::int64_t>(geometry->GetNumberOfTriangles()));
    orc::AddStatistic(fd, "GeometryBuildSeconds", in.GeometrySeconds);
  }
  orc::AddStatistic(fd, "ClassificationSeconds", in.ClassificationSeconds);
  orc::AddStatistic(fd, "MarchSeconds", frame.MarchTimer->GetElapsedTime());
  orc::AddStatistic(fd, "RenderSeconds", frame.RenderTimer->GetElapsedTime());
  orc::AddStatistic(fd, "CpuSeconds", orc::ProcessCpuSeconds() - frame.CpuStart);
  orc::AddCount(fd, "Threads", vtkSMPTools::GetEstimatedNumberOfThreads());
  orc::AddCount(fd, "Ranks", this->GetNumberOfRanks());
  this->ReportRankStatistics(frame, perRank, fd);
}

//------------------------------------------------------------------------------
std::string vtkOctreeRayCaster::CheckInput(
  vtkImageData* input, vtkInformationVector** inputVector, Setup& setup)
{
  std::string problem = this->CheckSettings(setup);
  if (problem.empty())
  {
    problem = this->FindScalars(input, inputVector, setup);
  }
  if (problem.empty())
  {
    problem = CheckRange(setup);
  }
  if (problem.empty())
  {
    problem = this->CheckPlacementAndStep(input, setup);
  }
  return problem;
}

std::string vtkOctreeRayCaster::CheckSettings(Setup& setup)
{
  std::ostringstream problem;
  const int width = this->ImageSize[0], height = this->ImageSize[1];
  if (width < 1 || height < 1)
  {
    problem << "ImageSize must be at least 1 x 1, not " << width << " x " << height << ".";
    return problem.str();
  }
  if (this->RayEnds &&
    (this->RayEnds->GetNumberOfComponents() != 1 ||
      this->RayEnds->GetNumberOfTuples() != static_cast<vtkIdType>(width) * height))
  {
    problem << "RayEnds must hold one value per pixel (" << width << " x " << height << "), not "
            << this->RayEnds->GetNumberOfTuples() << " x " << this->RayEnds->GetNumberOfComponents() << ".";
    return problem.str();
  }
  if (!this->VolumeProperty)
  {
    return "No VolumeProperty set: a transfer function is required.";
  }
  if (this->MaximumError > 0.0 && this->BlendMode == COMPOSITE_BLEND)
  {
    if (this->LeafSize <= 0)
    {
      return "MaximumError needs the octree (LeafSize > 0): its leaves carry the steps.";
    }
    if (this->PreIntegration)
    {
      return "MaximumError and PreIntegration do not combine: turn one off.";
    }
  }
  setup.UnitDistance = this->VolumeProperty->GetScalarOpacityUnitDistance(0);
  if (!(setup.UnitDistance > 0.0))
  {
    problem << "ScalarOpacityUnitDistance must be positive, not " << setup.UnitDistance << ".";
    return problem.str();
  }
  return std::string();
}

std::string vtkOctreeRayCaster::FindScalars(
  vtkImageData* input, vtkInformationVector** inputVector, Setup& setup)
{
  std::ostringstream problem;
  int association = -1;
  vtkDataArray* scalars = this->GetInputArrayToProcess(0, inputVector, association);
  if (!scalars && input && NamesNoArray(this->GetInputArrayInformation(0)))
  {
    // No array chosen (ParaView's selection is empty until the reader has run): the active scalars.
    scalars = input->GetPointData()->GetScalars();
    association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  }
  inputVector[0]->GetInformationObject(0)->Get(
    vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), setup.WholeExtent);
  int extent[6];
  input->GetExtent(extent);
  for (int k = 0; k < 3; ++k)
  {
    setup.Dims[k] = setup.WholeExtent[2 * k + 1] - setup.WholeExtent[2 * k] + 1;
    setup.Piece[2 * k] = extent[2 * k] - setup.WholeExtent[2 * k];
    setup.Piece[2 * k + 1] = extent[2 * k + 1] - setup.WholeExtent[2 * k];
  }
  const int* dims = setup.Dims;
  if (!scalars)
  {
    return "The input has no scalars to render.";
  }
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    problem << "Array " << (scalars->GetName() ? scalars->GetName() : "(unnamed)")
            << " is not point data; only point scalars can be rendered.";
    return problem.str();
  }
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
  {
    problem << "The volume has no points (" << dims[0] << " x " << dims[1] << " x " << dims[2]
            << ").";
    return problem.str();
  }
  const bool whole = std::equal(extent, extent + 6, setup.WholeExtent);
  if (!whole && this->GetNumberOfRanks() < 2)
  {
    return "The input holds only part of its whole extent; one rank renders whole volumes only.";
  }
  if (scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    problem << "The scalars have " << scalars->GetNumberOfTuples() << " tuples for "
            << input->GetNumberOfPoints() << " points.";
    return problem.str();
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    problem << "The scalars have " << scalars->GetNumberOfComponents()
            << " components; only single-component scalars are rendered.";
    return problem.str();
  }
  setup.Scalars = scalars;
  return std::string();
}

std::string vtkOctreeRayCaster::CheckRange(Setup& setup)
{
  std::ostringstream problem;
  vtkDataArray* scalars = setup.Scalars;
  scalars->GetRange(setup.Range, 0);
  setup.HasInfinities = !std::isfinite(setup.Range[0]) || !std::isfinite(setup.Range[1]);
  if (setup.HasInfinities)
  {
    scalars->GetFiniteRange(setup.Range, 0); // infinities clamp to its ends (ClampInfinities)
  }
  if (!std::isfinite(setup.Range[1] - setup.Range[0]))
  {
    // Doubles near their limits: the table's scale, entries per scalar unit, would be 0.
    problem << "The scalar range [" << setup.Range[0] << ", " << setup.Range[1]
            << "] is too wide to tabulate: its width overflows a double. Rescale the scalars.";
    return problem.str();
  }
  if (!(setup.Range[0] <= setup.Range[1])) // every value NaN (or infinite)
  {
    setup.Range[0] = setup.Range[1] = 0.0;
  }
  return std::string();
}

std::string vtkOctreeRayCaster::CheckPlacementAndStep(vtkImageData* input, Setup& setup)
{
  const std::string geometry = CheckGeometry(input);
  if (!geometry.empty())
  {
    return geometry;
  }
  const double* spacing = input->GetSpacing();
  setup.Step = this->SampleDistance > 0.0
    ? this->SampleDistance
    : 0.5 * std::min({ std::fabs(spacing[0]), std::fabs(spacing[1]), std::fabs(spacing[2]) });
  if (!(setup.Step > 0.0))
  {
    return "The sample distance is 0: the input spacing is degenerate.";
  }
  // A sample's place on its ray is a float (orc::SampleU, k + 1/2), exact for fewer than 2^24
  // samples; the longest chord is the whole volume's diagonal (a rotation keeps its length). With a
  // maximum error, the finest step is a 16th of the smallest spacing (orc::NodeSteps).
  double diagonal = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    const double side = std::max(setup.Dims[a] - 1, 1) * spacing[a]; // a slab one voxel thick: 1
    diagonal += side * side;
  }
  diagonal = std::sqrt(diagonal);
  const double finest = this->MaximumError > 0.0
    ? std::min(setup.Step,
        std::min({ std::fabs(spacing[0]), std::fabs(spacing[1]), std::fabs(spacing[2]) }) / 16.0)
    : setup.Step;
  constexpr double MostSamplesPerRay = 1 << 24;
  if (!(diagonal / finest < MostSamplesPerRay))
  {
    std::ostringstream message;
    message << "The sample distance " << finest << " is too small for this volume: a ray across its "
            << "diagonal of " << diagonal << " would take more than 2^24 samples.";
    return message.str();
  }
  if (setup.Scalars) // else a released piece: its type is kept, its voxels are in the bricks
  {
    setup.Voxels = setup.Scalars->GetVoidPointer(0);
    setup.DataType = setup.Scalars->GetDataType();
  }
  return std::string();
}

//------------------------------------------------------------------------------
namespace
{
template <typename T>
void CopyClamped(const T* from, T* to, vtkIdType count, T lo, T hi)
{
  vtkSMPTools::For(0, count, [&](vtkIdType first, vtkIdType last) {
    for (vtkIdType i = first; i < last; ++i)
    {
      const T v = from[i];
      to[i] = std::isinf(v) ? (v > 0 ? hi : lo) : v; // NaN stays NaN: empty
    }
  });
}
} // namespace

void vtkOctreeRayCaster::ClampInfinities(Setup& setup)
{
  Internals& in = *this->Internal;
  vtkDataArray* source = setup.Scalars;
  const bool fresh = in.Clamped && in.ClampedFrom == source && in.ClampedTime == source->GetMTime() &&
    in.ClampedRange[0] == setup.Range[0] && in.ClampedRange[1] == setup.Range[1];
  if (!fresh)
  {
    in.Clamped = vtkSmartPointer<vtkDataArray>::Take(source->NewInstance());
    in.Clamped->SetNumberOfComponents(1);
    in.Clamped->SetNumberOfTuples(source->GetNumberOfTuples());
    in.Clamped->SetName(source->GetName());
    const vtkIdType count = source->GetNumberOfTuples();
    if (source->GetDataType() == VTK_FLOAT)
    {
      CopyClamped(static_cast<const float*>(source->GetVoidPointer(0)),
        static_cast<float*>(in.Clamped->GetVoidPointer(0)), count, static_cast<float>(setup.Range[0]),
        static_cast<float>(setup.Range[1]));
    }
    else // only floating-point scalars hold infinities: double
    {
      CopyClamped(static_cast<const double*>(source->GetVoidPointer(0)),
        static_cast<double*>(in.Clamped->GetVoidPointer(0)), count, setup.Range[0], setup.Range[1]);
    }
    in.ClampedFrom = source;
    in.ClampedTime = source->GetMTime();
    in.ClampedRange[0] = setup.Range[0];
    in.ClampedRange[1] = setup.Range[1];
  }
  setup.Scalars = in.Clamped;
  setup.Voxels = in.Clamped->GetVoidPointer(0);
}

//------------------------------------------------------------------------------
void vtkOctreeRayCaster::TabulateTransferFunction(
  const double range[2], double step, double unitDistance)
{
  const int n = this->TransferFunctionTableSize;
  std::vector<float> rgb(3 * static_cast<size_t>(n)), opacity(n);
  if (this->VolumeProperty->GetColorChannels(0) == 1)
  {
    std::vector<float> gray(n);
    this->VolumeProperty->GetGrayTransferFunction(0)->GetTable(
      range[0], range[1], n, gray.data());
    for (int i = 0; i < n; ++i)
    {
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = gray[i];
    }
  }
  else
  {
    this->VolumeProperty->GetRGBTransferFunction(0)->GetTable(range[0], range[1], n, rgb.data());
  }
  this->VolumeProperty->GetScalarOpacity(0)->GetTable(range[0], range[1], n, opacity.data());
  this->Internal->Table.Build(rgb.data(), opacity.data(), n, range[0], range[1], step, unitDistance);
  this->Internal->TableColours = std::move(rgb);
  this->Internal->TableOpacities = std::move(opacity);
}

//------------------------------------------------------------------------------
void vtkOctreeRayCaster::ChooseNodeSteps(Frame& frame)
{
  // Each leaf's step for MaximumError (orc::NodeSteps), once per classification, error and matrix.
  Internals& in = *this->Internal;
  const Setup& setup = frame.In;
  double key[10], worldOrigin[3];
  key[0] = this->MaximumError;
  this->ComputeIndexToWorld(frame.Input, setup.WholeExtent, key + 1, worldOrigin);
  if (in.StepsChosen && std::equal(key, key + 10, in.StepsKey))
  {
    return;
  }
  const double* spacing = frame.Input->GetSpacing();
  const double voxel =
    std::min({ std::fabs(spacing[0]), std::fabs(spacing[1]), std::fabs(spacing[2]) });
  double worldToIndex[9];
  vtkMatrix3x3::Invert(key + 1, worldToIndex); // CheckPlacementAndStep refused singular ones
  in.Steps.Choose(in.Octree, in.Table, worldToIndex, this->MaximumError, voxel / 16.0,
    in.BuiltTable.Range, in.TableColours.data(), in.TableOpacities.data(), setup.UnitDistance);
  std::copy(key, key + 10, in.StepsKey);
  in.StepsChosen = true;
}

//------------------------------------------------------------------------------
bool vtkOctreeRayCaster::SetUpRays(vtkImageData* input, const int wholeExtent[6], orc::RayCamera& rays)
{
  const int width = this->ImageSize[0], height = this->ImageSize[1];
  vtkCamera* camera = this->Internal->LastCamera;
  if (this->Camera)
  {
    camera->DeepCopy(this->Camera);
  }
  else
  {
    vtkNew<vtkCamera> fresh;
    camera->DeepCopy(fresh);
  }
  if (!this->Camera || this->AutoCamera)
  {
    double bounds[6];
    this->ComputeWorldBounds(input, wholeExtent, bounds);
    this->ResetCamera(camera, bounds, static_cast<double>(width) / height);
  }
  orc::RayCamera::View view;
  camera->GetPosition(view.Position);
  camera->GetFocalPoint(view.FocalPoint);
  camera->GetViewUp(view.ViewUp);
  view.ViewAngle = camera->GetViewAngle();
  view.HorizontalViewAngle = camera->GetUseHorizontalViewAngle() != 0;
  view.ParallelProjection = camera->GetParallelProjection() != 0;
  view.ParallelScale = camera->GetParallelScale();
  view.ClipToRange = this->ClipToCameraRange;
  camera->GetClippingRange(view.ClippingRange);
  double indexToWorld[9], worldOrigin[3];
  this->ComputeIndexToWorld(input, wholeExtent, indexToWorld, worldOrigin);
  return rays.Configure(view, width, height, worldOrigin, indexToWorld);
}

void vtkOctreeRayCaster::ComputeIndexToWorld(
  vtkImageData* input, const int wholeExtent[6], double indexToWorld[9], double worldOrigin[3])
{
  // world = origin + D diag(spacing) (ijk), ijk counted from the extent's start.
  const double* spacing = input->GetSpacing();
  const double* direction = input->GetDirectionMatrix()->GetData();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      indexToWorld[3 * r + c] = direction[3 * r + c] * spacing[c];
    }
  }
  input->TransformIndexToPhysicalPoint(wholeExtent[0], wholeExtent[2], wholeExtent[4], worldOrigin);
  if (this->VolumeMatrix)
  {
    // world = M (origin + D S ijk): origin' = M origin, index-to-world' = M3 D S.
    const double origin[4] = { worldOrigin[0], worldOrigin[1], worldOrigin[2], 1.0 };
    double placed[4];
    this->VolumeMatrix->MultiplyPoint(origin, placed);
    double composed[9] = {};
    for (int r = 0; r < 3; ++r)
    {
      worldOrigin[r] = placed[r] / placed[3];
      for (int c = 0; c < 3; ++c)
      {
        for (int k = 0; k < 3; ++k)
        {
          composed[3 * r + c] += this->VolumeMatrix->GetElement(r, k) * indexToWorld[3 * k + c];
        }
      }
    }
    std::copy(composed, composed + 9, indexToWorld);
  }
}

//------------------------------------------------------------------------------
namespace
{

/// A colour array VTK would draw as colours: unsigned char with RGB or RGBA per tuple.
vtkUnsignedCharArray* ColorArray(vtkDataArray* scalars)
{
  auto* colors = vtkUnsignedCharArray::SafeDownCast(scalars);
  return colors && (colors->GetNumberOfComponents() == 3 || colors->GetNumberOfComponents() == 4)
    ? colors
    : nullptr;
}

/// The triangles of polygonal data as orc::SceneGeometry takes them; false if there are too many
/// points for 32-bit ids.
bool MeshOf(vtkPolyData* data, orc::SurfaceMesh& mesh)
{
  vtkNew<vtkTriangleFilter> triangulate;
  triangulate->PassVertsOff();
  triangulate->PassLinesOff();
  triangulate->SetInputData(data);
  triangulate->Update();
  vtkPolyData* triangles = triangulate->GetOutput();
  const vtkIdType points = triangles->GetNumberOfPoints();
  if (points >= static_cast<vtkIdType>(std::numeric_limits<std::uint32_t>::max()))
  {
    return false;
  }
  mesh.Points.resize(3 * static_cast<std::size_t>(points));
  for (vtkIdType p = 0; p < points; ++p)
  {
    triangles->GetPoint(p, &mesh.Points[3 * static_cast<std::size_t>(p)]);
  }
  vtkCellArray* polys = triangles->GetPolys();
  mesh.Triangles.reserve(3 * static_cast<std::size_t>(polys->GetNumberOfCells()));
  vtkIdType n;
  const vtkIdType* ids;
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);)
  {
    for (vtkIdType c = 0; n == 3 && c < 3; ++c)
    {
      mesh.Triangles.push_back(static_cast<std::uint32_t>(ids[c]));
    }
  }
  if (vtkDataArray* normals = triangles->GetPointData()->GetNormals())
  {
    mesh.PointNormals.resize(3 * static_cast<std::size_t>(points));
    for (vtkIdType p = 0; p < points; ++p)
    {
      for (int k = 0; k < 3; ++k)
      {
        mesh.PointNormals[3 * p + k] = static_cast<float>(normals->GetComponent(p, k));
      }
    }
  }
  vtkUnsignedCharArray* colors = ColorArray(triangles->GetPointData()->GetScalars());
  mesh.ColorsPerPoint = colors != nullptr;
  if (!colors)
  {
    colors = ColorArray(triangles->GetCellData()->GetScalars());
  }
  if (colors)
  {
    const vtkIdType tuples = colors->GetNumberOfTuples();
    mesh.Colors.resize(3 * static_cast<std::size_t>(tuples));
    for (vtkIdType t = 0; t < tuples; ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        mesh.Colors[3 * t + k] = static_cast<float>(colors->GetTypedComponent(t, k) / 255.0);
      }
    }
  }
  return true;
}

} // namespace

const orc::SceneGeometry* vtkOctreeRayCaster::SetUpGeometry(
  vtkInformationVector** inputVector, std::string& problem)
{
  Internals& in = *this->Internal;
  vtkPolyData* data = vtkPolyData::GetData(inputVector[1]);
  if (!data)
  {
    in.Geometry.reset();
    in.GeometryFrom = nullptr;
    return nullptr;
  }
  if (in.Geometry && in.GeometryFrom == data && in.GeometryTime == data->GetMTime())
  {
    return in.Geometry.get();
  }
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  in.Geometry.reset();
  in.GeometryFrom = nullptr;
  orc::SurfaceMesh mesh;
  if (!MeshOf(data, mesh))
  {
    problem = "The geometry has too many points (at most 2^32 - 1).";
    return nullptr;
  }
  in.Geometry = orc::SceneGeometry::Build(std::move(mesh), problem);
  if (!in.Geometry)
  {
    problem = "The geometry cannot be rendered: " + problem + ".";
    return nullptr;
  }
  timer->StopTimer();
  in.GeometrySeconds = timer->GetElapsedTime();
  in.GeometryFrom = data;
  in.GeometryTime = data->GetMTime();
  return in.Geometry.get();
}

void vtkOctreeRayCaster::SetUpShading(const orc::RayCamera& rays, orc::ShadingModel& shading)
{
  vtkVolumeProperty* property = this->VolumeProperty;
  shading.On = property->GetShade(0) != 0;
  shading.Ambient = property->GetAmbient(0);
  shading.Diffuse = property->GetDiffuse(0);
  shading.Specular = property->GetSpecular(0);
  shading.SpecularPower = property->GetSpecularPower(0);
  double worldToIndex[9], towardsCamera[3];
  rays.GetWorldToIndex(worldToIndex);
  rays.GetTowardsCamera(towardsCamera);
  shading.SetFrame(worldToIndex, towardsCamera);
}

//------------------------------------------------------------------------------
vtkSmartPointer<vtkUnsignedCharArray> vtkOctreeRayCaster::CompositeOverBackground(vtkFloatArray* rgba)
{
  const vtkIdType pixels = rgba->GetNumberOfTuples();
  auto image = vtkSmartPointer<vtkUnsignedCharArray>::New();
  image->SetName("Image");
  image->SetNumberOfComponents(4);
  image->SetNumberOfTuples(pixels);
  const float* result = rgba->GetPointer(0);
  unsigned char* bytes = image->GetPointer(0);
  vtkSMPTools::For(0, pixels, [&](vtkIdType first, vtkIdType last) {
    for (vtkIdType p = first; p < last; ++p)
    {
      orc::PixelOverBackground(result + 4 * p, this->Background, bytes + 4 * p);
    }
  });
  return image;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCaster::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ImageSize: " << this->ImageSize[0] << " x " << this->ImageSize[1] << "\n";
  os << indent << "Camera: " << this->Camera << "\n";
  os << indent << "VolumeProperty: " << this->VolumeProperty << "\n";
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "LeafSize: " << this->LeafSize << "\n";
  os << indent << "EarlyRayTermination: " << this->EarlyRayTermination << "\n";
  os << indent << "EarlyRayTerminationThreshold: " << this->EarlyRayTerminationThreshold << "\n";
  os << indent << "PreIntegration: " << this->PreIntegration << "\n";
  os << indent << "MaximumError: " << this->MaximumError << "\n";
  os << indent << "Background: " << this->Background[0] << ", " << this->Background[1] << ", "
     << this->Background[2] << "\n";
  os << indent << "FloatOutput: " << this->FloatOutput << "\n";
  os << indent << "TransferFunctionTableSize: " << this->TransferFunctionTableSize << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "SegmentLength: " << this->SegmentLength << "\n";
  os << indent << "PixelOrder: " << (this->PixelOrder == HILBERT ? "Hilbert" : "Scanline") << "\n";
  static const char* const blends[] = { "Composite", "MaximumIntensity", "MinimumIntensity",
    "AverageIntensity" };
  os << indent << "BlendMode: " << blends[this->BlendMode] << "\n";
  os << indent << "AutoCamera: " << this->AutoCamera << "\n";
  os << indent << "ClipToCameraRange: " << this->ClipToCameraRange << "\n";
  os << indent << "VolumeMatrix: " << this->VolumeMatrix << "\n";
}

bool vtkOctreeRayCaster::NodesBoundGradients(const Frame& frame) const
{
  // Several ranks' octree classifies by scalars alone (conservative: the factor is at most 1).
  return frame.GradientOpacity && !frame.SeveralRanks && this->LeafSize > 0;
}

//------------------------------------------------------------------------------
// The serial/parallel seam, for one process: it holds the whole volume and renders every pixel.
bool vtkOctreeRayCaster::PrepareRanks(Frame& frame)
{
  frame.SeveralRanks = false;
  return true;
}

bool vtkOctreeRayCaster::AgreeOnInput(Frame&, std::string& problem)
{
  return problem.empty();
}

bool vtkOctreeRayCaster::AnyRankFailed(Frame&, bool failedHere)
{
  return failedHere;
}

std::string vtkOctreeRayCaster::CheckFrameInput(Frame& frame, vtkInformationVector** inputVector)
{
  return this->CheckInput(frame.Input, inputVector, frame.In);
}

void vtkOctreeRayCaster::ReleaseBuiltInput(Frame&) {}

void vtkOctreeRayCaster::ChoosePiece(const int whole[6], int piece[6])
{
  std::copy(whole, whole + 6, piece);
}

void vtkOctreeRayCaster::DescribeVolumeBuild(const Frame&, std::vector<double>& key)
{
  key.clear();
}

bool vtkOctreeRayCaster::BuildVolume(Frame& frame, std::string&)
{
  Internals& in = *this->Internal;
  const Setup& setup = frame.In;
  bool built = false;
  switch (setup.DataType)
  {
    vtkTemplateMacro(built = BuildOctree(in, static_cast<const VTK_TT*>(setup.Voxels), setup.Dims,
      this->LeafSize, this->NodesBoundGradients(frame)));
  }
  return built;
}

void vtkOctreeRayCaster::ComputeLeafSlopes(Frame& frame)
{
  Internals& in = *this->Internal;
  switch (frame.In.DataType)
  {
    vtkTemplateMacro(
      ComputeSlopesOfLeaves(in.Steps, in.Octree, static_cast<const VTK_TT*>(frame.In.Voxels)));
  }
}

void vtkOctreeRayCaster::ClassifyVolume(Frame&) {}

std::string vtkOctreeRayCaster::MarchTasks(Frame& frame, bool& aborted)
{
  Internals& in = *this->Internal;
  const Setup& setup = frame.In;
  const orc::MinMaxOctree* octree = this->LeafSize > 0 ? &in.Octree : nullptr;
  switch (setup.DataType)
  {
    vtkTemplateMacro(aborted = orc::MarchTasks(this, static_cast<const VTK_TT*>(setup.Voxels), setup.Dims,
      in.Table, octree, frame.Settings, frame.Job, frame.Counters));
  }
  return std::string();
}

bool vtkOctreeRayCaster::GatherRanks(Frame&, orc::MarchCounters&, std::vector<double>& perRank)
{
  perRank.clear();
  return true;
}

void vtkOctreeRayCaster::ReportRankStatistics(const Frame&, const std::vector<double>&, vtkFieldData*) {}
