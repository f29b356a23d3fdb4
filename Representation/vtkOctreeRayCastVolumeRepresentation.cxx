// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOctreeRayCastVolumeRepresentation.h"

#include "vtkOctreeRayCastVolumeMapper.h"
#include "vtkPOctreeRayCaster.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkPVView.h"
#include "vtkTrivialProducer.h"

vtkStandardNewMacro(vtkOctreeRayCastVolumeRepresentation);

//------------------------------------------------------------------------------
namespace
{
/// The mapper's progress through a frame, passed on as the representation's own progress: ParaView
/// reports the progress of the algorithms its session made (the caster inside the mapper is not one).
void OnMapperProgress(vtkObject*, unsigned long, void* clientData, void* callData)
{
  auto* representation = static_cast<vtkOctreeRayCastVolumeRepresentation*>(clientData);
  representation->UpdateProgress(callData ? *static_cast<double*>(callData) : 0.0);
}
} // namespace

vtkOctreeRayCastVolumeRepresentation::vtkOctreeRayCastVolumeRepresentation()
{
  auto mapper = vtkSmartPointer<vtkOctreeRayCastVolumeMapper>::New();
  mapper->SetCaster(vtkSmartPointer<vtkPOctreeRayCaster>::New()); // pvbatch and pvserver ranks
  vtkNew<vtkCallbackCommand> progress;
  progress->SetCallback(OnMapperProgress);
  progress->SetClientData(this);
  mapper->AddObserver(vtkCommand::VolumeMapperRenderProgressEvent, progress);
  this->VolumeMapper = mapper;
  // What ParaView's progress bar says while a frame renders (its session forwards the progress of
  // the representation, registered as the algorithm of its proxy, at most every 0.1 s in the GUI).
  this->SetProgressText("Octree Ray Cast Volume");
}

vtkOctreeRayCastVolumeRepresentation::~vtkOctreeRayCastVolumeRepresentation() = default;

vtkOctreeRayCastVolumeMapper* vtkOctreeRayCastVolumeRepresentation::GetOctreeRayCastMapper()
{
  return vtkOctreeRayCastVolumeMapper::SafeDownCast(this->VolumeMapper);
}

vtkPOctreeRayCaster* vtkOctreeRayCastVolumeRepresentation::GetRankCaster()
{
  return vtkPOctreeRayCaster::SafeDownCast(this->GetOctreeRayCastMapper()->GetCaster());
}

//------------------------------------------------------------------------------
int vtkOctreeRayCastVolumeRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* request, vtkInformation* inInfo, vtkInformation* outInfo)
{
  if (!this->Superclass::ProcessViewRequest(request, inInfo, outInfo))
  {
    return 0;
  }
  if (request == vtkPVView::REQUEST_RENDER() && this->Cache)
  {
    // The view hands the mapper this rank's piece as if it were all there is; the caster needs to
    // know the whole extent to put the ranks' pieces together.
    this->Piece->SetOutput(this->Cache);
    this->Piece->SetWholeExtent(this->WholeExtent);
    this->VolumeMapper->SetInputConnection(this->Piece->GetOutputPort());
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeRepresentation::SetLeafSize(int size)
{
  this->GetOctreeRayCastMapper()->GetCaster()->SetLeafSize(size);
}

void vtkOctreeRayCastVolumeRepresentation::SetSampleDistance(double distance)
{
  this->GetOctreeRayCastMapper()->SetSampleDistance(distance);
}

void vtkOctreeRayCastVolumeRepresentation::SetEarlyRayTermination(bool on)
{
  this->GetOctreeRayCastMapper()->GetCaster()->SetEarlyRayTermination(on);
}

void vtkOctreeRayCastVolumeRepresentation::SetPreIntegration(bool on)
{
  this->GetOctreeRayCastMapper()->GetCaster()->SetPreIntegration(on);
}

void vtkOctreeRayCastVolumeRepresentation::SetMaximumError(double error)
{
  this->GetOctreeRayCastMapper()->GetCaster()->SetMaximumError(error);
}

void vtkOctreeRayCastVolumeRepresentation::SetSchedule(int schedule)
{
  this->GetRankCaster()->SetSchedule(schedule);
}

void vtkOctreeRayCastVolumeRepresentation::SetBrickSize(int size)
{
  this->GetRankCaster()->SetBrickSize(size);
}

void vtkOctreeRayCastVolumeRepresentation::SetCacheFraction(double fraction)
{
  this->GetRankCaster()->SetCacheFraction(fraction);
}

void vtkOctreeRayCastVolumeRepresentation::SetHostSharing(bool on)
{
  this->GetRankCaster()->SetHostSharing(on);
}

//------------------------------------------------------------------------------
namespace
{
double LastFrameValue(vtkOctreeRayCastVolumeMapper* mapper, const char* name)
{
  vtkImageData* image = mapper->GetCaster()->GetOutput();
  vtkDataArray* value = image ? image->GetFieldData()->GetArray(name) : nullptr;
  return value && value->GetNumberOfTuples() > 0 ? value->GetTuple1(0) : 0.0;
}
} // namespace

double vtkOctreeRayCastVolumeRepresentation::GetRenderedSamples()
{
  return LastFrameValue(this->GetOctreeRayCastMapper(), "Samples");
}

int vtkOctreeRayCastVolumeRepresentation::GetRenderedRanks()
{
  return static_cast<int>(LastFrameValue(this->GetOctreeRayCastMapper(), "Ranks"));
}

//------------------------------------------------------------------------------
void vtkOctreeRayCastVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mapper:\n";
  this->VolumeMapper->PrintSelf(os, indent.GetNextIndent());
}
