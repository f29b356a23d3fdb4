// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the C++ tests: volumes, transfer functions, rendering to float RGBA.
#ifndef orcTestHelpers_h
#define orcTestHelpers_h

#include "orcRayCamera.h"
#include "vtkOctreeRayCaster.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkVolumeProperty.h"

#include <gtest/gtest.h>
#include "vtkXMLImageDataReader.h"

#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace orctest
{

/// Folder of the real volumes made by Data/fetch_data.py.
inline std::string DataDirectory()
{
  const char* env = std::getenv("OCTREERAYCAST_DATA_DIR");
  return env ? env : ORC_DEFAULT_DATA_DIR;
}

/// A real volume by name (cthead, ctchest, headsq, mrihead); null if it has not been fetched.
inline vtkSmartPointer<vtkImageData> ReadDataset(const std::string& name)
{
  const std::string path = DataDirectory() + "/" + name + ".vti";
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
  {
    return nullptr;
  }
  std::fclose(f);
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkSmartPointer<vtkImageData> image = reader->GetOutput();
  return image;
}

/// A volume of dims[0] x dims[1] x dims[2] float points with values f(i, j, k).
inline vtkSmartPointer<vtkImageData> MakeVolume(
  const int dims[3], const std::function<double(int, int, int)>& f, int type = VTK_FLOAT)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(dims[0], dims[1], dims[2]);
  image->AllocateScalars(type, 1);
  vtkDataArray* s = image->GetPointData()->GetScalars();
  s->SetName("scalars");
  vtkIdType id = 0;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
        s->SetTuple1(id++, f(i, j, k));
  return image;
}

/// A random piecewise-linear transfer function over [lo, hi], with stretches of zero opacity.
inline vtkSmartPointer<vtkVolumeProperty> RandomProperty(std::mt19937& rng, double lo, double hi)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vtkNew<vtkColorTransferFunction> color;
  vtkNew<vtkPiecewiseFunction> opacity;
  const int points = 2 + static_cast<int>(u(rng) * 6);
  for (int p = 0; p < points; ++p)
  {
    const double x = lo + (hi - lo) * p / (points - 1);
    color->AddRGBPoint(x, u(rng), u(rng), u(rng));
    opacity->AddPoint(x, u(rng) < 0.5 ? 0.0 : 0.3 * u(rng));
  }
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->SetInterpolationTypeToLinear();
  return property;
}

/// One colour and one opacity for every scalar (points at 0 and 10, clamped beyond): the transfer
/// function of the closed-form tests, whose volumes are constant.
inline vtkSmartPointer<vtkVolumeProperty> ConstantProperty(
  const double rgb[3], double alpha, double unitDistance)
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, rgb[0], rgb[1], rgb[2]);
  color->AddRGBPoint(10.0, rgb[0], rgb[1], rgb[2]);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, alpha);
  opacity->AddPoint(10.0, alpha);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  property->SetScalarOpacityUnitDistance(unitDistance);
  return property;
}

/// The ct-bone transfer function (after 3D Slicer's "CT-Bone"), on Hounsfield units.
inline vtkSmartPointer<vtkVolumeProperty> CTBoneProperty()
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(-3024, 0, 0, 0);
  color->AddRGBPoint(-16.4458, 0.729412, 0.254902, 0.301961);
  color->AddRGBPoint(641.385, 0.905882, 0.815686, 0.552941);
  color->AddRGBPoint(3071, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(-3024, 0);
  opacity->AddPoint(-16.4458, 0);
  opacity->AddPoint(641.385, 0.715686);
  opacity->AddPoint(3071, 0.705882);
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  return property;
}

/// Render and return the float RGBA result (4 floats per pixel, row 0 at the bottom).
inline std::vector<float> RenderRGBA(vtkOctreeRayCaster* caster)
{
  caster->FloatOutputOn();
  caster->Update();
  vtkFloatArray* a =
    vtkFloatArray::SafeDownCast(caster->GetOutput()->GetPointData()->GetArray("RGBA"));
  if (!a)
  {
    return {};
  }
  return std::vector<float>(a->GetPointer(0), a->GetPointer(0) + 4 * a->GetNumberOfTuples());
}

/// The caster's float RGBA of a scene, with early termination off (what the references compute).
inline std::vector<float> RenderScene(vtkImageData* volume, vtkVolumeProperty* property,
  vtkCamera* camera, int w, int h, double step, int tableSize = 4096)
{
  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputData(volume);
  caster->SetVolumeProperty(property);
  caster->SetCamera(camera);
  caster->SetImageSize(w, h);
  caster->SetSampleDistance(step);
  caster->SetTransferFunctionTableSize(tableSize);
  caster->EarlyRayTerminationOff();
  return RenderRGBA(caster);
}

/// A camera that frames the volume's world box (as the caster's default does), then turned.
inline vtkSmartPointer<vtkCamera> FramingCamera(
  vtkImageData* volume, double azimuth, double elevation, double aspect)
{
  auto camera = vtkSmartPointer<vtkCamera>::New();
  double bounds[6];
  vtkOctreeRayCaster::ComputeWorldBounds(volume, bounds);
  vtkOctreeRayCaster::ResetCamera(camera, bounds, aspect);
  camera->Azimuth(azimuth);
  camera->Elevation(elevation);
  camera->OrthogonalizeViewUp();
  return camera;
}

/// Expect two float images to be the same bit for bit (and not empty); `what` names the comparison.
inline void ExpectBitIdentical(const std::vector<float>& a, const std::vector<float>& b, const char* what = "")
{
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_FALSE(a.empty()) << what;
  size_t differing = 0;
  for (size_t k = 0; k < a.size(); ++k)
  {
    differing += std::memcmp(&a[k], &b[k], sizeof(float)) != 0 ? 1 : 0;
  }
  EXPECT_EQ(differing, 0u) << what << ": " << differing << " of " << a.size() << " values differ";
}

/// A vtkCamera's view as orc::RayCamera takes it (as the caster's SetUpRays reads it).
inline orc::RayCamera::View ViewOf(vtkCamera* camera)
{
  orc::RayCamera::View view;
  camera->GetPosition(view.Position);
  camera->GetFocalPoint(view.FocalPoint);
  camera->GetViewUp(view.ViewUp);
  view.ViewAngle = camera->GetViewAngle();
  view.HorizontalViewAngle = camera->GetUseHorizontalViewAngle() != 0;
  view.ParallelProjection = camera->GetParallelProjection() != 0;
  view.ParallelScale = camera->GetParallelScale();
  return view;
}

/// How many pixels of a float RGBA image have an opacity above `opacity`.
inline int PixelsWithOpacityAbove(const std::vector<float>& rgba, float opacity)
{
  int count = 0;
  for (size_t k = 3; k < rgba.size(); k += 4)
  {
    count += rgba[k] > opacity ? 1 : 0;
  }
  return count;
}

/// Renders with an error observer; returns the first error message ("" if none).
inline std::string RenderError(vtkOctreeRayCaster* caster)
{
  std::string message;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetClientData(&message);
  observer->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
    auto* m = static_cast<std::string*>(client);
    if (m->empty())
      *m = static_cast<const char*>(call);
  });
  const unsigned long onCaster = caster->AddObserver(vtkCommand::ErrorEvent, observer);
  const unsigned long onExecutive = caster->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
  caster->Update();
  // The message lives here only: a later render must not write to it (AddressSanitizer caught one).
  caster->RemoveObserver(onCaster);
  caster->GetExecutive()->RemoveObserver(onExecutive);
  return message;
}

/// A statistic of the last render; a missing one fails the test (and is NaN, so no comparison holds).
inline double Statistic(vtkOctreeRayCaster* caster, const char* name)
{
  vtkDataArray* a = caster->GetOutput()->GetFieldData()->GetArray(name);
  if (!a)
  {
    ADD_FAILURE() << "the render reported no statistic " << name;
    return std::numeric_limits<double>::quiet_NaN();
  }
  return a->GetTuple1(0);
}

} // namespace orctest

#endif
