// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc-view: look at a volume in a window you can turn and zoom, rendered by
// vtkOctreeRayCastVolumeMapper. The window, the interaction and the reading are VTK's; this file only
// puts them together and maps a few keys:
//   n  next transfer-function preset        s  shading on or off
//   b  next blend mode (composite, maximum, minimum, average)
// With --screenshot FILE.png it renders once off screen, writes the picture and exits (for scripts
// and tests).

#include "orcTransferFunctionPresets.h"
#include "orcVolumeReader.h"
#include "vtkOctreeRayCastVolumeMapper.h"
#include "vtkOctreeRayCaster.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace
{

const char* Usage = R"(usage: orc-view INPUT [options]

Look at a volume rendered by octree-classified ray casting (vtkOctreeRayCastVolumeMapper), in a
window: drag to turn, right-drag or wheel to zoom, middle-drag to pan; keys n (next preset),
s (shading), b (blend mode), q (quit). INPUT is what orc-render reads.

  --preset NAME        ct-bone, ct-skin-bone, mri, ramp (default: ct-bone for data in Hounsfield
                       units, else mri)
  --size W H           window size in pixels (800 600)
  --shade              start with shading on
  --blend MODE         composite (default), maximum, minimum, average
  --screenshot FILE    render once off screen, write FILE (PNG) and exit
  --help               this text
)";

const char* const BlendNames[] = { "composite", "maximum", "minimum", "average" };

int Fail(const std::string& message)
{
  std::cerr << "orc-view: " << message << "\n";
  return 1;
}

/// What the keys change, and what they need to change it.
struct Viewer
{
  vtkVolumeProperty* Property;
  vtkOctreeRayCastVolumeMapper* Mapper;
  vtkRenderWindow* Window;
  double Range[2];
  std::vector<std::string> Presets;
  std::size_t Preset = 0;

  void Say() const
  {
    std::cout << "preset " << this->Presets[this->Preset] << ", shading "
              << (this->Property->GetShade() ? "on" : "off") << ", blend "
              << BlendNames[this->Mapper->GetBlendMode()] << std::endl;
  }
};

void OnKey(vtkObject* caller, unsigned long, void* clientData, void*)
{
  auto* viewer = static_cast<Viewer*>(clientData);
  const std::string key = static_cast<vtkRenderWindowInteractor*>(caller)->GetKeySym();
  std::string error;
  if (key == "n")
  {
    viewer->Preset = (viewer->Preset + 1) % viewer->Presets.size();
    orc::LoadPreset(viewer->Presets[viewer->Preset], viewer->Range, viewer->Property, error);
  }
  else if (key == "s")
  {
    viewer->Property->SetShade(!viewer->Property->GetShade());
  }
  else if (key == "b")
  {
    viewer->Mapper->SetBlendMode((viewer->Mapper->GetBlendMode() + 1) % 4);
  }
  else
  {
    return;
  }
  viewer->Say();
  viewer->Window->Render();
}

/// What the command line asks for.
struct ViewOptions
{
  std::string Input, Screenshot, Preset, Blend = "composite";
  int Size[2] = { 800, 600 };
  bool Shade = false;
  int BlendMode = vtkVolumeMapper::COMPOSITE_BLEND;
};

/// Give up with `code` as the exit code: false.
bool Stop(int& exitCode, int code)
{
  exitCode = code;
  return false;
}

/// Parse the command line: true to go on; else false, with the exit code (0 after --help).
bool ParseViewOptions(int argc, char* argv[], ViewOptions& o, int& exitCode)
{
  exitCode = 0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (a == "--help")
    {
      std::cout << Usage;
      return false;
    }
    else if (a == "--preset" && hasValue)
      o.Preset = argv[++i];
    else if (a == "--blend" && hasValue)
      o.Blend = argv[++i];
    else if (a == "--screenshot" && hasValue)
      o.Screenshot = argv[++i];
    else if (a == "--shade")
      o.Shade = true;
    else if (a == "--size" && i + 2 < argc)
    {
      o.Size[0] = std::atoi(argv[++i]);
      o.Size[1] = std::atoi(argv[++i]);
      if (o.Size[0] < 1 || o.Size[1] < 1)
        return Stop(exitCode, Fail("--size takes two positive integers"));
    }
    else if (a.compare(0, 2, "--") == 0)
      return Stop(exitCode, Fail("unknown option or missing value: " + a + " (see --help)"));
    else if (o.Input.empty())
      o.Input = a;
    else
      return Stop(exitCode, Fail("one INPUT only (see --help)"));
  }
  if (o.Input.empty())
  {
    return Stop(exitCode, Fail("expected INPUT (see --help)"));
  }
  o.BlendMode = -1;
  for (int m = 0; m < 4; ++m)
  {
    o.BlendMode = o.Blend == BlendNames[m] ? m : o.BlendMode;
  }
  if (o.BlendMode < 0)
  {
    return Stop(exitCode, Fail("--blend must be composite, maximum, minimum or average"));
  }
  return true;
}

/// The volume's reader, run, and its transfer function (the preset asked for, or the one its range
/// suggests) in `property`; the viewer learns the range and the presets. False with `error`.
bool LoadVolume(const ViewOptions& o, Viewer& viewer, vtkSmartPointer<vtkAlgorithm>& reader,
  vtkVolumeProperty* property, std::string& error)
{
  reader = orc::MakeVolumeReader(o.Input, error);
  if (!reader)
  {
    return false;
  }
  reader->Update();
  vtkImageData* image = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
  if (!image || !image->GetPointData()->GetScalars())
  {
    error = "could not read a volume with scalars from " + o.Input;
    return false;
  }
  image->GetPointData()->GetScalars()->GetRange(viewer.Range);
  viewer.Presets = orc::PresetNames();
  const std::string preset = o.Preset.empty() ? (viewer.Range[0] < -500 ? "ct-bone" : "mri") : o.Preset;
  if (!orc::LoadPreset(preset, viewer.Range, property, error))
  {
    return false;
  }
  for (std::size_t p = 0; p < viewer.Presets.size(); ++p)
  {
    viewer.Preset = viewer.Presets[p] == preset ? p : viewer.Preset;
  }
  property->SetShade(o.Shade ? 1 : 0);
  return true;
}

/// Render the window once off screen and write it as a PNG.
int SaveScreenshot(vtkRenderWindow* window, const ViewOptions& o)
{
  window->SetOffScreenRendering(1);
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(grab->GetOutputPort());
  writer->SetFileName(o.Screenshot.c_str());
  writer->Write();
  if (writer->GetErrorCode())
  {
    return Fail("could not write " + o.Screenshot);
  }
  std::cout << "wrote " << o.Screenshot << " (" << o.Size[0] << "x" << o.Size[1] << ")\n";
  return 0;
}

/// Turn the volume with the mouse (trackball), and change it with the viewer's keys, until the
/// window closes.
int Interact(vtkRenderWindow* window, Viewer& viewer)
{
  vtkNew<vtkRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  interactor->SetInteractorStyle(style);
  interactor->SetRenderWindow(window);
  vtkNew<vtkCallbackCommand> keys;
  keys->SetCallback(OnKey);
  keys->SetClientData(&viewer);
  interactor->AddObserver(vtkCommand::KeyPressEvent, keys);
  viewer.Say();
  window->Render();
  interactor->Start();
  return 0;
}

} // namespace

int main(int argc, char* argv[])
{
  ViewOptions o;
  int exitCode = 0;
  if (!ParseViewOptions(argc, argv, o, exitCode))
  {
    return exitCode;
  }
  Viewer viewer;
  vtkSmartPointer<vtkAlgorithm> reader;
  vtkNew<vtkVolumeProperty> property;
  std::string error;
  if (!LoadVolume(o, viewer, reader, property, error))
  {
    return Fail(error);
  }

  // The scene: the volume, framed from +y with +z up, as orc-render frames it.
  vtkNew<vtkOctreeRayCastVolumeMapper> mapper;
  mapper->SetInputConnection(reader->GetOutputPort());
  mapper->SetBlendMode(o.BlendMode);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(0, 0, 0);
  renderer->AddVolume(volume);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetPosition(0, 1, 0);
  camera->SetFocalPoint(0, 0, 0);
  camera->SetViewUp(0, 0, 1);
  renderer->ResetCamera();
  vtkNew<vtkRenderWindow> window;
  window->SetSize(o.Size[0], o.Size[1]);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  window->SetWindowName("orc-view");
  viewer.Property = property;
  viewer.Mapper = mapper;
  viewer.Window = window;
  return o.Screenshot.empty() ? Interact(window, viewer) : SaveScreenshot(window, o);
}
