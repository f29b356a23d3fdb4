// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The smallest application of the installed module: render a .vti volume to a PNG.
//   render-app IN.vti OUT.png
#include <vtkColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOctreeRayCaster.h>
#include <vtkPNGWriter.h>
#include <vtkPiecewiseFunction.h>
#include <vtkVolumeProperty.h>
#include <vtkXMLImageDataReader.h>

#include <iostream>

int main(int argc, char* argv[])
{
  if (argc != 3)
  {
    std::cerr << "usage: " << argv[0] << " IN.vti OUT.png\n";
    return 2;
  }
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(argv[1]);
  reader->Update();
  double range[2];
  reader->GetOutput()->GetScalarRange(range);

  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(range[0], 0.0, 0.0, 0.0);
  color->AddRGBPoint(range[1], 1.0, 0.9, 0.8);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(range[0] + 0.3 * (range[1] - range[0]), 0.0);
  opacity->AddPoint(range[1], 0.5);
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(color);
  property->SetScalarOpacity(opacity);

  vtkNew<vtkOctreeRayCaster> caster;
  caster->SetInputConnection(reader->GetOutputPort());
  caster->SetVolumeProperty(property);
  caster->SetImageSize(256, 256);
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(caster->GetOutputPort());
  writer->SetFileName(argv[2]);
  writer->Write();
  const bool ok = writer->GetErrorCode() == 0 && caster->GetOutput()->GetNumberOfPoints() > 0;
  std::cout << (ok ? "wrote " : "failed to write ") << argv[2] << "\n";
  return ok ? 0 : 1;
}
