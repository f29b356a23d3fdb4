#include "vtkOctreeRayCaster.h"

#include "orcHilbertCurve.h"
#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"
#include "orcRayMarcher.h"
#include "orcTransferFunctionTable.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimerLog.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <vector>

vtkStandardNewMacro(vtkOctreeRayCaster);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, Camera, vtkCamera);
vtkCxxSetObjectMacro(vtkOctreeRayCaster, VolumeProperty, vtkVolumeProperty);

namespace
{

/// Everything that identifies a built octree: rebuilt only when one of these changes.
struct OctreeKey
{
  vtkDataArray* Array = nullptr;
  vtkMTimeType ArrayTime = 0;
  int Dims[3] = { 0, 0, 0 };
  int LeafSize = -1;
  bool operator==(const OctreeKey& o) const
  {
    return Array == o.Array && ArrayTime == o.ArrayTime && std::equal(Dims, Dims + 3, o.Dims) &&
      LeafSize == o.LeafSize;
  }
};

/// Everything that identifies a tabulated transfer function.
struct TableKey
{
  vtkMTimeType PropertyTime = 0;
  double Range[2] = { 0, 0 };
  double Step = 0;
  int Size = 0;
  bool operator==(const TableKey& o) const
  {
    return PropertyTime == o.PropertyTime && Range[0] == o.Range[0] && Range[1] == o.Range[1] &&
      Step == o.Step && Size == o.Size;
  }
};

/// The leaves of the octree, slabs of leaves in parallel.
template <typename T>
void ComputeOctreeLeaves(orc::MinMaxOctree& octree, const T* voxels)
{
  vtkSMPTools::For(0, octree.GetLevel(0).Dims[2], [&](vtkIdType first, vtkIdType last) {
    octree.ComputeLeaves(voxels, static_cast<int>(first), static_cast<int>(last));
  });
}

/// What every task of a render shares: the rays, the pixel order cut into tasks, the result.
struct MarchJob
{
  const orc::RayCamera* Camera;
  const std::int32_t* Order;
  std::size_t Pixels;
  int Width;
  int SegmentLength;
  float* Result; // 4 floats per pixel
  vtkSMPThreadLocal<orc::MarchCounters>* Counters;

  vtkIdType NumberOfTasks() const
  {
    return static_cast<vtkIdType>((this->Pixels + this->SegmentLength - 1) / this->SegmentLength);
  }
};

/// Render the tasks [first, last): the worker threads' part of RequestData.
template <typename T>
struct MarchTasks
{
  const orc::RayMarcher<T>* Marcher;
  const MarchJob* Job;

  void operator()(vtkIdType first, vtkIdType last) const
  {
    const MarchJob& job = *this->Job;
    orc::MarchCounters& counters = job.Counters->Local();
    for (vtkIdType task = first; task < last; ++task)
    {
      const std::size_t begin = static_cast<std::size_t>(task) * job.SegmentLength;
      const std::size_t end = std::min(job.Pixels, begin + job.SegmentLength);
      for (std::size_t p = begin; p < end; ++p)
      {
        const std::int32_t pixel = job.Order[p];
        const orc::Ray ray = job.Camera->PixelRay(pixel % job.Width, pixel / job.Width);
        this->Marcher->March(ray, job.Result + 4 * static_cast<std::size_t>(pixel), counters);
      }
    }
  }
};

/**
 * March every task. They go to the threads in batches, between which the calling thread reports
 * progress and honours an abort. Returns true if the render was aborted.
 */
template <typename T>
bool MarchAllTasks(vtkAlgorithm* self, const T* voxels, const int dims[3],
  const orc::TransferFunctionTable& table, const orc::MinMaxOctree* octree,
  const orc::MarchSettings& settings, const MarchJob& job)
{
  const orc::RayMarcher<T> marcher(voxels, dims, table, octree, settings);
  const MarchTasks<T> work{ &marcher, &job };
  const vtkIdType tasks = job.NumberOfTasks();
  const vtkIdType batches = std::min<vtkIdType>(tasks, 20);
  for (vtkIdType b = 0; b < batches; ++b)
  {
    vtkSMPTools::For(b * tasks / batches, (b + 1) * tasks / batches, 1, work);
    self->UpdateProgress(static_cast<double>(b + 1) / batches);
    if (self->GetAbortExecute())
    {
      return true;
    }
  }
  return false;
}

/// Latest change to the transfer function: the property or any of its functions.
/// (Only the colour function in use is asked for: asking for the other makes it, and switches to it.)
vtkMTimeType TransferFunctionTime(vtkVolumeProperty* property)
{
  vtkMTimeType t = property->GetMTime();
  t = std::max(t,
    property->GetColorChannels(0) == 1 ? property->GetGrayTransferFunction(0)->GetMTime()
                                       : property->GetRGBTransferFunction(0)->GetMTime());
  return std::max(t, property->GetScalarOpacity(0)->GetMTime());
}

void AddStatistic(vtkFieldData* fd, const char* name, double value)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void AddCount(vtkFieldData* fd, const char* name, std::int64_t value)
{
  vtkNew<vtkTypeInt64Array> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

} // namespace

struct vtkOctreeRayCaster::Internals
{
  orc::MinMaxOctree Octree;
  OctreeKey BuiltOctree;
  orc::TransferFunctionTable Table;
  TableKey BuiltTable;
  bool Classified = false;
  std::vector<std::int32_t> Order;
  int OrderKey[3] = { -1, -1, -1 }; // width, height, pixel order
  vtkNew<vtkCamera> LastCamera;
  double OctreeSeconds = 0, ClassificationSeconds = 0;
};

//------------------------------------------------------------------------------
vtkOctreeRayCaster::vtkOctreeRayCaster()
  : Camera(nullptr)
  , VolumeProperty(nullptr)
  , SampleDistance(0.0)
  , LeafSize(8)
  , EarlyRayTermination(true)
  , EarlyRayTerminationThreshold(1.0 - 1.0 / 512.0)
  , FloatOutput(false)
  , TransferFunctionTableSize(4096)
  , NumberOfThreads(0)
  , SegmentLength(256)
  , PixelOrder(HILBERT)
  , Internal(new Internals)
{
  this->ImageSize[0] = this->ImageSize[1] = 512;
  this->Background[0] = this->Background[1] = this->Background[2] = 0.0;
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

vtkOctreeRayCaster::~vtkOctreeRayCaster()
{
  this->SetCamera(nullptr);
  this->SetVolumeProperty(nullptr);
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
  return t;
}

vtkCamera* vtkOctreeRayCaster::GetLastCamera()
{
  return this->Internal->LastCamera;
}

//------------------------------------------------------------------------------
int vtkOctreeRayCaster::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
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
  // Every pixel may see any voxel: ask for the whole volume, in one piece.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  int whole[6];
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), whole, 6);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  return 1;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCaster::ComputeWorldBounds(vtkImageData* image, double bounds[6])
{
  int extent[6];
  image->GetExtent(extent);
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
  camera->SetParallelScale(radius);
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
  vtkNew<vtkTimerLog> renderTimer;
  renderTimer->StartTimer();
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  Internals& in = *this->Internal;

  // 0. Check what we were given.
  const int width = this->ImageSize[0], height = this->ImageSize[1];
  if (width < 1 || height < 1)
  {
    vtkErrorMacro("ImageSize must be at least 1 x 1, not " << width << " x " << height << ".");
    return 0;
  }
  if (!this->VolumeProperty)
  {
    vtkErrorMacro("No VolumeProperty set: a transfer function is required.");
    return 0;
  }
  int association = -1;
  vtkDataArray* scalars = this->GetInputArrayToProcess(0, inputVector, association);
  int dims[3];
  input->GetDimensions(dims);
  if (!scalars)
  {
    vtkErrorMacro("The input has no scalars to render.");
    return 0;
  }
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    vtkErrorMacro("Array " << (scalars->GetName() ? scalars->GetName() : "(unnamed)")
                           << " is not point data; only point scalars can be rendered.");
    return 0;
  }
  if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
  {
    vtkErrorMacro("The volume must have at least 2 points along each axis, not "
      << dims[0] << " x " << dims[1] << " x " << dims[2] << ".");
    return 0;
  }
  if (scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro("The scalars have " << scalars->GetNumberOfTuples() << " tuples for "
                                      << input->GetNumberOfPoints() << " points.");
    return 0;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The scalars have " << scalars->GetNumberOfComponents()
                                      << " components; only single-component scalars are rendered.");
    return 0;
  }
  double range[2];
  scalars->GetRange(range, 0);
  if (!std::isfinite(range[0]) || !std::isfinite(range[1]))
  {
    vtkErrorMacro("The scalar range [" << range[0] << ", " << range[1] << "] is not finite.");
    return 0;
  }
  if (range[0] > range[1]) // every value NaN
  {
    range[0] = range[1] = 0.0;
  }
  const double unitDistance = this->VolumeProperty->GetScalarOpacityUnitDistance(0);
  if (!(unitDistance > 0.0))
  {
    vtkErrorMacro("ScalarOpacityUnitDistance must be positive, not " << unitDistance << ".");
    return 0;
  }
  const double* spacing = input->GetSpacing();
  const double step = this->SampleDistance > 0.0
    ? this->SampleDistance
    : 0.5 * std::min({ std::fabs(spacing[0]), std::fabs(spacing[1]), std::fabs(spacing[2]) });
  if (!(step > 0.0))
  {
    vtkErrorMacro("The sample distance is 0: the input spacing is degenerate.");
    return 0;
  }
  void* voxels = scalars->GetVoidPointer(0);

  // 1. The min-max octree (section 1.1), once per volume and leaf size.
  OctreeKey octreeKey;
  octreeKey.Array = scalars;
  octreeKey.ArrayTime = scalars->GetMTime();
  std::copy(dims, dims + 3, octreeKey.Dims);
  octreeKey.LeafSize = this->LeafSize;
  if (!(octreeKey == in.BuiltOctree))
  {
    vtkNew<vtkTimerLog> timer;
    timer->StartTimer();
    in.BuiltOctree = OctreeKey();
    if (this->LeafSize > 0)
    {
      in.Octree.Initialize(dims, this->LeafSize);
      const int leafLayers = in.Octree.GetLevel(0).Dims[2];
      switch (scalars->GetDataType())
      {
        vtkTemplateMacro(ComputeOctreeLeaves(in.Octree, static_cast<const VTK_TT*>(voxels)));
        default:
          vtkErrorMacro("Scalars of type " << scalars->GetDataTypeAsString()
                                           << " cannot be rendered.");
          return 0;
      }
      in.Octree.ComputeUpperLevels();
    }
    timer->StopTimer();
    in.OctreeSeconds = timer->GetElapsedTime();
    in.BuiltOctree = octreeKey;
    in.Classified = false;
  }

  // 2. The tabulated transfer function and its summed-area table (section 1.2).
  TableKey tableKey;
  tableKey.PropertyTime = TransferFunctionTime(this->VolumeProperty);
  tableKey.Range[0] = range[0];
  tableKey.Range[1] = range[1] > range[0] ? range[1] : range[0] + 1.0;
  tableKey.Step = step;
  tableKey.Size = this->TransferFunctionTableSize;
  vtkNew<vtkTimerLog> classifyTimer;
  classifyTimer->StartTimer();
  if (!(tableKey == in.BuiltTable))
  {
    const int n = this->TransferFunctionTableSize;
    std::vector<float> rgb(3 * static_cast<size_t>(n)), opacity(n);
    if (this->VolumeProperty->GetColorChannels(0) == 1)
    {
      std::vector<float> gray(n);
      this->VolumeProperty->GetGrayTransferFunction(0)->GetTable(
        tableKey.Range[0], tableKey.Range[1], n, gray.data());
      for (int i = 0; i < n; ++i)
      {
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = gray[i];
      }
    }
    else
    {
      this->VolumeProperty->GetRGBTransferFunction(0)->GetTable(
        tableKey.Range[0], tableKey.Range[1], n, rgb.data());
    }
    this->VolumeProperty->GetScalarOpacity(0)->GetTable(
      tableKey.Range[0], tableKey.Range[1], n, opacity.data());
    in.Table.Build(rgb.data(), opacity.data(), n, tableKey.Range[0], tableKey.Range[1], step,
      unitDistance);
    in.BuiltTable = tableKey;
    in.Classified = false;
  }
  // 3. Every node classified once per transfer function (section 1.3).
  if (!in.Classified && this->LeafSize > 0)
  {
    in.Octree.Classify(in.Table);
  }
  in.Classified = true;
  classifyTimer->StopTimer();
  in.ClassificationSeconds = classifyTimer->GetElapsedTime();

  // 4. The view.
  vtkCamera* camera = in.LastCamera;
  if (this->Camera)
  {
    camera->DeepCopy(this->Camera);
  }
  else
  {
    vtkNew<vtkCamera> fresh;
    camera->DeepCopy(fresh);
    double bounds[6];
    this->ComputeWorldBounds(input, bounds);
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
  // world = origin + D diag(spacing) (ijk), ijk counted from the extent's start.
  double indexToWorld[9], worldOrigin[3];
  const double* direction = input->GetDirectionMatrix()->GetData();
  int extent[6];
  input->GetExtent(extent);
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      indexToWorld[3 * r + c] = direction[3 * r + c] * spacing[c];
    }
  }
  input->TransformIndexToPhysicalPoint(extent[0], extent[2], extent[4], worldOrigin);
  orc::RayCamera rays;
  if (!rays.Configure(view, width, height, worldOrigin, indexToWorld))
  {
    vtkErrorMacro("Degenerate view or volume: check the camera (position, focal point, view up, "
                  "view angle, parallel scale) and the input's spacing and direction.");
    return 0;
  }

  // 5. Pixels along the Hilbert curve (section 2.2), cut into tasks for the worker threads.
  if (in.OrderKey[0] != width || in.OrderKey[1] != height || in.OrderKey[2] != this->PixelOrder)
  {
    in.Order = this->PixelOrder == HILBERT ? orc::HilbertOrder(width, height)
                                           : orc::ScanlineOrder(width, height);
    in.OrderKey[0] = width;
    in.OrderKey[1] = height;
    in.OrderKey[2] = this->PixelOrder;
  }
  const std::size_t pixels = in.Order.size();

  orc::MarchSettings settings;
  settings.Step = step;
  settings.TerminationOpacity = this->EarlyRayTermination ? this->EarlyRayTerminationThreshold : 2.0;
  vtkNew<vtkFloatArray> rgba;
  rgba->SetName("RGBA");
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(pixels));
  vtkSMPThreadLocal<orc::MarchCounters> counters;
  vtkNew<vtkTimerLog> marchTimer;
  marchTimer->StartTimer();
  bool aborted = false;
  MarchJob job{ &rays, in.Order.data(), pixels, width, this->SegmentLength, rgba->GetPointer(0),
    &counters };
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(aborted = MarchAllTasks(this, static_cast<const VTK_TT*>(voxels), dims, in.Table,
                       this->LeafSize > 0 ? &in.Octree : nullptr, settings, job));
  }
  marchTimer->StopTimer();
  if (aborted)
  {
    vtkWarningMacro("Render aborted: the image is incomplete.");
  }

  // 6. The image: colour composited over the background, and the statistics.
  output->SetExtent(0, width - 1, 0, height - 1, 0, 0);
  output->SetOrigin(0, 0, 0);
  output->SetSpacing(1, 1, 1);
  vtkNew<vtkUnsignedCharArray> image;
  image->SetName("Image");
  image->SetNumberOfComponents(4);
  image->SetNumberOfTuples(static_cast<vtkIdType>(pixels));
  const float* result = rgba->GetPointer(0);
  unsigned char* bytes = image->GetPointer(0);
  for (std::size_t p = 0; p < 4 * pixels; p += 4)
  {
    const double transmittance = 1.0 - result[p + 3];
    for (int c = 0; c < 3; ++c)
    {
      const double v = result[p + c] + transmittance * this->Background[c];
      bytes[p + c] = static_cast<unsigned char>(std::lround(255.0 * std::min(1.0, std::max(0.0, v))));
    }
    bytes[p + 3] =
      static_cast<unsigned char>(std::lround(255.0 * std::min(1.0, std::max(0.0, 1.0 - transmittance))));
  }
  output->GetPointData()->SetScalars(image);
  if (this->FloatOutput)
  {
    output->GetPointData()->AddArray(rgba);
  }

  orc::MarchCounters total;
  for (const orc::MarchCounters& c : counters)
  {
    total += c;
  }
  renderTimer->StopTimer();
  vtkFieldData* fd = output->GetFieldData();
  fd->Initialize();
  AddCount(fd, "Rays", total.Rays);
  AddCount(fd, "Samples", total.Samples);
  AddCount(fd, "Segments", total.Segments);
  AddCount(fd, "TransparentNodesSkipped", total.TransparentNodesSkipped);
  AddCount(fd, "EarlyTerminations", total.EarlyTerminations);
  AddCount(fd, "OctreeNodes", this->LeafSize > 0 ? static_cast<std::int64_t>(in.Octree.GetNumberOfNodes()) : 0);
  AddCount(fd, "Tasks", job.NumberOfTasks());
  AddStatistic(fd, "SampleDistance", step);
  AddStatistic(fd, "OctreeBuildSeconds", in.OctreeSeconds);
  AddStatistic(fd, "ClassificationSeconds", in.ClassificationSeconds);
  AddStatistic(fd, "MarchSeconds", marchTimer->GetElapsedTime());
  AddStatistic(fd, "RenderSeconds", renderTimer->GetElapsedTime());
  AddCount(fd, "Threads", vtkSMPTools::GetEstimatedNumberOfThreads());
  in.OctreeSeconds = 0.0; // reported once, by the render that built it
  return aborted ? 0 : 1;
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
  os << indent << "Background: " << this->Background[0] << ", " << this->Background[1] << ", "
     << this->Background[2] << "\n";
  os << indent << "FloatOutput: " << this->FloatOutput << "\n";
  os << indent << "TransferFunctionTableSize: " << this->TransferFunctionTableSize << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "SegmentLength: " << this->SegmentLength << "\n";
  os << indent << "PixelOrder: " << (this->PixelOrder == HILBERT ? "Hilbert" : "Scanline") << "\n";
}
