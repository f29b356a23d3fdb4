// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// vtkOctreeRayCastVolumeMapper in an MPI program (run under mpiexec, inside xvfb-run): every rank
// reads only its piece of the CT head and renders the same view collectively; rank 0's window shows
// the serial filter's image, and the other ranks' windows stay empty. Exit 0 only if every rank agrees.
#include "orcTestHelpers.h"
#include "orcWindowHelpers.h"
#include "vtkOctreeRayCastVolumeMapper.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkInformation.h"
#include "vtkMPIController.h"
#include "vtkPOctreeRayCaster.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLImageDataReader.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <vector>

namespace
{

constexpr int Width = 160, Height = 128;

/// The serial filter's image of the same view (one process, the whole volume): RGB, row 0 at the bottom.
std::vector<int> SerialImage(vtkVolumeProperty* property, vtkCamera* camera)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  vtkNew<vtkOctreeRayCaster> caster; // one process: no controller
  caster->SetInputData(head);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetClipToCameraRange(true);
  caster->SetImageSize(Width, Height);
  return orctest::CasterRGB(caster);
}

/// Render and check this rank's part; the problems found ("" if none).
std::string RenderAndCheck(vtkMPIController* controller)
{
  const int rank = controller->GetLocalProcessId(), ranks = controller->GetNumberOfProcesses();
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((orctest::DataDirectory() + "/cthead.vti").c_str());
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkNew<vtkOctreeRayCastVolumeMapper> mapper;
  mapper->SetCaster(vtkSmartPointer<vtkPOctreeRayCaster>::New()); // on the global controller's ranks
  mapper->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(0, 0, 0);
  renderer->AddVolume(volume);
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(Width, Height);
  window->AddRenderer(renderer);
  int reads = 0;
  vtkNew<vtkCallbackCommand> countReads;
  countReads->SetClientData(&reads);
  countReads->SetCallback([](vtkObject*, unsigned long, void* n, void*) { ++*static_cast<int*>(n); });
  reader->AddObserver(vtkCommand::EndEvent, countReads);
  reader->UpdateInformation();
  std::string problems;
  // Before anything is read, the mapper's bounds are the whole volume's, from the information.
  double whole[6], bounds[6];
  vtkOctreeRayCaster::ComputeWorldBounds(orctest::ReadDataset("cthead"), whole);
  mapper->GetBounds(bounds);
  for (int k = 0; k < 6; ++k)
  {
    if (std::abs(bounds[k] - whole[k]) > 1e-9 * (1.0 + std::abs(whole[k])))
    {
      problems += " the mapper's bounds are not the whole volume's;";
      break;
    }
  }
  renderer->ResetCamera(); // from the whole volume's bounds (the mapper's), the same on every rank
  renderer->GetActiveCamera()->Azimuth(25);
  renderer->GetActiveCamera()->Elevation(10);
  renderer->ResetCameraClippingRange();
  window->Render();
  const std::vector<int> shot = orctest::WindowRGB(window);

  int wholeExtent[6], piece[6];
  reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), wholeExtent);
  reader->GetOutput()->GetExtent(piece);
  if (std::equal(wholeExtent, wholeExtent + 6, piece))
  {
    problems += " this rank read the whole volume, not its piece;";
  }
  if (reads != 1)
  {
    problems += " the reader ran " + std::to_string(reads) + " times for one frame, not once (its piece);";
  }
  if (rank == 0)
  {
    const double ranked = orctest::Statistic(mapper->GetCaster(), "Ranks");
    if (ranked != ranks)
    {
      problems += " the render ran on " + std::to_string(ranked) + " ranks;";
    }
    const std::vector<int> serial = SerialImage(property, renderer->GetActiveCamera());
    int worst = 0;
    double sum = 0;
    for (std::size_t k = 0; k < shot.size() && k < serial.size(); ++k)
    {
      worst = std::max(worst, std::abs(shot[k] - serial[k]));
      sum += shot[k];
    }
    std::cout << ranks << " ranks: rank 0's window against the serial filter: largest difference " << worst
              << " levels\n";
    if (shot.size() != serial.size() || worst > 2 || sum / shot.size() < 10.0)
    {
      problems += " rank 0's window is not the serial image;";
    }
  }
  else
  {
    for (int v : shot)
    {
      if (v != 0)
      {
        problems += " a rank other than 0 drew into its window;";
        break;
      }
    }
  }
  return problems;
}

} // namespace

int main(int argc, char** argv)
{
  vtkNew<vtkMPIController> controller;
  controller->Initialize(&argc, &argv);
  vtkMultiProcessController::SetGlobalController(controller);
  const std::string problems = RenderAndCheck(controller);
  if (!problems.empty())
  {
    std::cerr << "rank " << controller->GetLocalProcessId() << ":" << problems << "\n";
  }
  int failed = problems.empty() ? 0 : 1, anyFailed = 0;
  controller->AllReduce(&failed, &anyFailed, 1, vtkCommunicator::MAX_OP);
  vtkMultiProcessController::SetGlobalController(nullptr);
  controller->Finalize();
  return anyFailed;
}
