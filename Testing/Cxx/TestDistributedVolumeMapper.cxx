// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// vtkOctreeRayCastVolumeMapper in an MPI program (run under mpiexec, inside xvfb-run): every rank
// reads only its piece of the CT head and renders the same view collectively; rank 0's window shows
// the serial filter's image, and the other ranks' windows stay empty. Exit 0 only if every rank agrees.
#include "orcTestHelpers.h"
#include "vtkOctreeRayCastVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkInformation.h"
#include "vtkMPIController.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLImageDataReader.h"

#include <cstdlib>
#include <iostream>
#include <vector>

namespace
{

constexpr int Width = 160, Height = 128;

std::vector<int> WindowRGB(vtkRenderWindow* window)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkDataArray* a = grab->GetOutput()->GetPointData()->GetScalars();
  std::vector<int> rgb(static_cast<std::size_t>(a->GetNumberOfValues()));
  for (vtkIdType k = 0; k < a->GetNumberOfValues(); ++k)
  {
    rgb[k] = static_cast<int>(a->GetComponent(k / 3, k % 3));
  }
  return rgb;
}

/// The serial filter's image of the same view (one process, the whole volume): RGB, row 0 at the bottom.
std::vector<int> SerialImage(vtkVolumeProperty* property, vtkCamera* camera)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetController(nullptr);
  caster->SetInputData(head);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetClipToCameraRange(true);
  caster->SetImageSize(Width, Height);
  caster->Update();
  auto* image = vtkUnsignedCharArray::SafeDownCast(caster->GetOutput()->GetPointData()->GetArray("Image"));
  std::vector<int> rgb;
  for (vtkIdType p = 0; p < image->GetNumberOfTuples(); ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      rgb.push_back(image->GetValue(4 * p + c));
    }
  }
  return rgb;
}

/// Render and check this rank's part; the problems found ("" if none).
std::string RenderAndCheck(vtkMPIController* controller)
{
  const int rank = controller->GetLocalProcessId(), ranks = controller->GetNumberOfProcesses();
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((orctest::DataDirectory() + "/cthead.vti").c_str());
  vtkSmartPointer<vtkVolumeProperty> property = orctest::CTBoneProperty();
  vtkNew<vtkOctreeRayCastVolumeMapper> mapper;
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
  reader->UpdateInformation();
  renderer->ResetCamera(); // from the whole volume's bounds (the mapper's), the same on every rank
  renderer->GetActiveCamera()->Azimuth(25);
  renderer->GetActiveCamera()->Elevation(10);
  renderer->ResetCameraClippingRange();
  window->Render();
  const std::vector<int> shot = WindowRGB(window);

  std::string problems;
  int whole[6], piece[6];
  reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  reader->GetOutput()->GetExtent(piece);
  if (std::equal(whole, whole + 6, piece))
  {
    problems += " this rank read the whole volume, not its piece;";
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
