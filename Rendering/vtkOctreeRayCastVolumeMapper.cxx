// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOctreeRayCastVolumeMapper.h"

#include "vtkOctreeRayCaster.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkFloatArray.h"
#include "vtkCellData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLState.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtk_glew.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

vtkStandardNewMacro(vtkOctreeRayCastVolumeMapper);

namespace
{

/// Apply a 4x4 matrix to a point (w = 1) or a direction (w = 0); points are divided by their w.
void Transform(vtkMatrix4x4* m, const double in[3], double w, double out[3])
{
  const double v[4] = { in[0], in[1], in[2], w };
  double r[4];
  m->MultiplyPoint(v, r);
  const double scale = w != 0.0 && r[3] != 0.0 ? 1.0 / r[3] : 1.0;
  for (int k = 0; k < 3; ++k)
  {
    out[k] = r[k] * scale;
  }
}

double Length(const double v[3])
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/// The caster's progress, passed on; and the window's wish to abort, passed back.
void OnCasterProgress(vtkObject* caller, unsigned long, void* clientData, void* callData)
{
  auto* mapper = static_cast<vtkOctreeRayCastVolumeMapper*>(clientData);
  auto* caster = static_cast<vtkOctreeRayCaster*>(caller);
  double progress = callData ? *static_cast<double*>(callData) : 0.0;
  mapper->InvokeEvent(vtkCommand::VolumeMapperRenderProgressEvent, &progress);
  if (mapper->WindowAsksToAbort())
  {
    caster->SetAbortExecute(1);
  }
}

} // namespace

//------------------------------------------------------------------------------
vtkOctreeRayCastVolumeMapper::vtkOctreeRayCastVolumeMapper()
  : SampleDistance(0.0)
{
  this->RayEnds->SetNumberOfComponents(1);
  this->RayEnds->SetName("RayEnds");
  this->SetCaster(vtkSmartPointer<vtkOctreeRayCaster>::New());
}

vtkOctreeRayCastVolumeMapper::~vtkOctreeRayCastVolumeMapper() = default;

vtkOctreeRayCaster* vtkOctreeRayCastVolumeMapper::GetCaster()
{
  return this->Caster;
}

void vtkOctreeRayCastVolumeMapper::SetCaster(vtkOctreeRayCaster* caster)
{
  if (!caster || caster == this->Caster)
  {
    return;
  }
  if (this->Caster)
  {
    this->Caster->RemoveObserver(this->ProgressObserver);
  }
  this->Caster = caster;
  this->Caster->SetAutoCamera(false);
  this->Caster->SetClipToCameraRange(true); // the volume is clipped as the renderer's geometry is
  this->Caster->SetCamera(this->LocalCamera);
  vtkNew<vtkCallbackCommand> progress;
  progress->SetCallback(OnCasterProgress);
  progress->SetClientData(this);
  this->ProgressObserver = this->Caster->AddObserver(vtkCommand::ProgressEvent, progress);
  this->Modified();
}

bool vtkOctreeRayCastVolumeMapper::WindowAsksToAbort()
{
  vtkRenderWindow* window = this->ProgressRenderer ? this->ProgressRenderer->GetRenderWindow() : nullptr;
  return window && window->CheckAbortStatus() != 0;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::Render(vtkRenderer* renderer, vtkVolume* volume)
{
  // Information only: the caster updates the input itself, to its own piece on each process (an
  // update here would read the whole extent first).
  if (this->GetInputAlgorithm())
  {
    this->GetInputAlgorithm()->UpdateInformation();
  }
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!input || !volume->GetProperty())
  {
    vtkErrorMacro("Nothing to render: the mapper needs image data as input and the volume a property.");
    return;
  }
  if (renderer->GetSelector())
  {
    return; // a selection pass: the volume draws nothing to select
  }
  int size[2], origin[2];
  renderer->GetTiledSizeAndOrigin(&size[0], &size[1], &origin[0], &origin[1]);
  if (size[0] < 1 || size[1] < 1)
  {
    return;
  }

  // 1. The caster's input, property, view and settings; the image one ray per ImageSampleDistance
  //    pixels along each axis.
  const bool severalProcesses = this->Caster->GetNumberOfRanks() > 1;
  const double distance = this->ChooseImageSampleDistance(volume, severalProcesses);
  const int rays[2] = { std::max(1, static_cast<int>(std::lround(size[0] / distance))),
    std::max(1, static_cast<int>(std::lround(size[1] / distance))) };
  if (this->GetInputAlgorithm())
  {
    this->Caster->SetInputConnection(this->GetInputConnection(0, 0)); // keeps the whole extent
  }
  else
  {
    this->Caster->SetInputData(input);
  }
  this->SelectCasterScalars();
  this->Caster->SetVolumeProperty(volume->GetProperty());
  this->Caster->SetImageSize(rays[0], rays[1]);
  this->Caster->SetBlendMode(std::min(this->BlendMode, static_cast<int>(vtkOctreeRayCaster::AVERAGE_INTENSITY_BLEND)));
  this->Caster->SetSampleDistance(this->SampleDistance);
  this->SetUpCamera(renderer, volume);

  // 2. Where each ray ends: at what is drawn already.
  this->CaptureRayEnds(renderer, size, origin, rays);
  this->Caster->SetRayEnds(this->RayEnds);

  // 3. Cast (collectively, with several processes), then draw on the process that holds the image.
  this->ProgressRenderer = renderer;
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  this->Caster->Modified(); // every process takes part in every frame
  this->Caster->Update();
  timer->StopTimer();
  this->ProgressRenderer = nullptr;
  this->LastRenderSeconds = timer->GetElapsedTime();
  this->LastImageSampleDistance = distance;
  this->TimeToDraw = this->LastRenderSeconds;
  // The ranks that do not hold the image (all but rank 0) output an empty one.
  if (this->Caster->GetOutput()->GetNumberOfPoints() > 0)
  {
    this->DrawImage(renderer, size, origin, rays);
  }
}

//------------------------------------------------------------------------------
double vtkOctreeRayCastVolumeMapper::ChooseImageSampleDistance(vtkVolume* volume, bool severalProcesses) const
{
  const double allotted = volume->GetAllocatedRenderTime();
  if (!this->AutoAdjustSampleDistances || severalProcesses)
  {
    return this->ImageSampleDistance;
  }
  if (!(allotted < 1.0) || !(this->LastRenderSeconds > 0.0))
  {
    return this->MinimumImageSampleDistance; // a still render (or the first): full quality
  }
  // A frame's time goes as its number of rays, the square of 1 / distance.
  const double distance =
    this->LastImageSampleDistance * std::sqrt(this->LastRenderSeconds / std::max(allotted, 1e-6));
  return std::max(this->MinimumImageSampleDistance, std::min(this->MaximumImageSampleDistance, distance));
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::SelectCasterScalars()
{
  const bool pointField = this->ScalarMode == VTK_SCALAR_MODE_USE_POINT_FIELD_DATA;
  const bool cellField = this->ScalarMode == VTK_SCALAR_MODE_USE_CELL_FIELD_DATA;
  const int association =
    cellField ? vtkDataObject::FIELD_ASSOCIATION_CELLS : vtkDataObject::FIELD_ASSOCIATION_POINTS;
  if ((pointField || cellField) && this->ArrayAccessMode == VTK_GET_ARRAY_BY_NAME && this->ArrayName &&
    this->ArrayName[0])
  {
    this->Caster->SetInputArrayToProcess(0, 0, 0, association, this->ArrayName);
  }
  else if ((pointField || cellField) && this->ArrayAccessMode == VTK_GET_ARRAY_BY_ID)
  {
    if (this->GetInputAlgorithm())
    {
      this->GetInputAlgorithm()->Update(); // the id names an array of the data, not of its information
    }
    vtkDataSet* input = this->GetInput();
    vtkDataSetAttributes* data = cellField
      ? static_cast<vtkDataSetAttributes*>(input->GetCellData())
      : static_cast<vtkDataSetAttributes*>(input->GetPointData());
    vtkAbstractArray* array = data->GetAbstractArray(this->ArrayId);
    this->Caster->SetInputArrayToProcess(
      0, 0, 0, association, array && array->GetName() ? array->GetName() : "");
  }
  else
  {
    // The default mode, or a field mode with no array chosen yet: the active point scalars.
    this->Caster->SetInputArrayToProcess(
      0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
  }
}

//------------------------------------------------------------------------------
double* vtkOctreeRayCastVolumeMapper::GetBounds()
{
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInput());
  vtkInformation* info = this->GetInputAlgorithm() ? this->GetInputInformation() : nullptr;
  if (!input || !info || !info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return this->Superclass::GetBounds();
  }
  int whole[6];
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  if (whole[1] < whole[0] || whole[3] < whole[2] || whole[5] < whole[4])
  {
    return this->Superclass::GetBounds();
  }
  // The geometry as the pipeline's information gives it (the data object holds it only once it has
  // executed, and the renderer asks for bounds before the first render).
  vtkNew<vtkImageData> geometry;
  geometry->CopyStructure(input);
  if (info->Has(vtkDataObject::ORIGIN()))
  {
    geometry->SetOrigin(info->Get(vtkDataObject::ORIGIN()));
  }
  if (info->Has(vtkDataObject::SPACING()))
  {
    geometry->SetSpacing(info->Get(vtkDataObject::SPACING()));
  }
  if (info->Has(vtkDataObject::DIRECTION()))
  {
    geometry->SetDirectionMatrix(info->Get(vtkDataObject::DIRECTION()));
  }
  vtkOctreeRayCaster::ComputeWorldBounds(geometry, whole, this->Bounds);
  return this->Bounds;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::SetUpCamera(vtkRenderer* renderer, vtkVolume* volume)
{
  // The renderer's camera as it is, and the volume placed in the world by its matrix: the caster
  // folds the matrix into the volume's index-to-world map, so any affine matrix is exact.
  this->LocalCamera->DeepCopy(renderer->GetActiveCamera());
  this->VolumeMatrix->DeepCopy(volume->GetMatrix());
  this->Caster->SetVolumeMatrix(this->VolumeMatrix);
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::CaptureRayEnds(
  vtkRenderer* renderer, const int size[2], const int origin[2], const int rays[2])
{
  const vtkIdType pixels = static_cast<vtkIdType>(size[0]) * size[1];
  this->RayEnds->SetNumberOfTuples(static_cast<vtkIdType>(rays[0]) * rays[1]);
  float* ends = this->RayEnds->GetPointer(0);
  std::vector<float> depth(static_cast<std::size_t>(pixels), 1.0f);
  renderer->GetRenderWindow()->GetZbufferData(
    origin[0], origin[1], origin[0] + size[0] - 1, origin[1] + size[1] - 1, depth.data());

  // Normalized device coordinates to the world, where the caster's rays are.
  vtkCamera* camera = renderer->GetActiveCamera();
  vtkNew<vtkMatrix4x4> ndcToWorld;
  ndcToWorld->DeepCopy(camera->GetCompositeProjectionTransformMatrix(
    static_cast<double>(size[0]) / size[1], -1.0, 1.0));
  ndcToWorld->Invert();
  const double* eye = camera->GetPosition();
  double forward[3];
  camera->GetDirectionOfProjection(forward);
  const bool parallel = camera->GetParallelProjection() != 0;
  for (int j = 0; j < rays[1]; ++j)
  {
    for (int i = 0; i < rays[0]; ++i)
    {
      // The ray's centre on the image, and the depth of the window's pixel under it.
      const double x = (i + 0.5) / rays[0], y = (j + 0.5) / rays[1];
      const int pi = std::min(size[0] - 1, static_cast<int>(x * size[0]));
      const int pj = std::min(size[1] - 1, static_cast<int>(y * size[1]));
      const float z = depth[static_cast<std::size_t>(pj) * size[0] + pi];
      float& end = ends[static_cast<vtkIdType>(j) * rays[0] + i];
      if (!(z < 1.0f))
      {
        end = std::numeric_limits<float>::infinity(); // nothing drawn: the far plane
        continue;
      }
      // That point at the drawn depth, in the world; its distance along the ray.
      const double ndc[3] = { 2.0 * x - 1.0, 2.0 * y - 1.0, 2.0 * z - 1.0 };
      double point[3];
      Transform(ndcToWorld, ndc, 1.0, point);
      const double d[3] = { point[0] - eye[0], point[1] - eye[1], point[2] - eye[2] };
      end = static_cast<float>(
        parallel ? d[0] * forward[0] + d[1] * forward[1] + d[2] * forward[2] : Length(d));
    }
  }
  this->RayEnds->Modified();
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::DrawImage(
  vtkRenderer* renderer, const int size[2], const int origin[2], const int rays[2])
{
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(renderer->GetRenderWindow());
  vtkImageData* output = this->Caster->GetOutput();
  auto* image = output ? vtkUnsignedCharArray::SafeDownCast(output->GetPointData()->GetArray("Image"))
                       : nullptr;
  if (!window || !image || image->GetNumberOfTuples() != static_cast<vtkIdType>(rays[0]) * rays[1])
  {
    vtkErrorMacro("The render produced no image to draw (see the caster's error), or the window is "
                  "not an OpenGL one.");
    return;
  }
  // Over a black background, the caster's bytes are premultiplied colour and opacity: blend them
  // over the window as (1, 1 - alpha), pixel for pixel.
  vtkOpenGLState* state = window->GetState();
  vtkOpenGLState::ScopedglBlendFuncSeparate blendFunction(state);
  vtkOpenGLState::ScopedglEnableDisable blend(state, GL_BLEND);
  state->vtkglEnable(GL_BLEND);
  state->vtkglBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  window->DrawPixels(origin[0], origin[1], origin[0] + size[0] - 1, origin[1] + size[1] - 1, 0, 0,
    rays[0] - 1, rays[1] - 1, rays[0], rays[1], 4, VTK_UNSIGNED_CHAR, image->GetPointer(0));
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent << "MinimumImageSampleDistance: " << this->MinimumImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "AutoAdjustSampleDistances: " << this->AutoAdjustSampleDistances << "\n";
  os << indent << "LastImageSampleDistance: " << this->LastImageSampleDistance << "\n";
  os << indent << "Caster:\n";
  this->Caster->PrintSelf(os, indent.GetNextIndent());
}
