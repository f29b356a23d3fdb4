// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// A C++ VTK application that renders a volume on every rank of an MPI job with vtkPOctreeRayCaster:
//
//   mpirun -np 4 orc-distributed-example IN.vti OUT.png
//
// Each rank reads the volume, keeps its round-robin share of bricks and renders its Hilbert-curve
// tasks, fetching remote bricks into its cache and stealing work when idle; rank 0 writes the image.
#include "vtkPOctreeRayCaster.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkImageExtractComponents.h"
#include "vtkMPIController.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLImageDataReader.h"

#include <iostream>

int main(int argc, char* argv[])
{
  vtkNew<vtkMPIController> controller;
  controller->Initialize(&argc, &argv);
  vtkMultiProcessController::SetGlobalController(controller);
  const int rank = controller->GetLocalProcessId();
  int status = 0;
  if (argc != 3)
  {
    if (rank == 0)
    {
      std::cerr << "usage: mpirun -np N " << argv[0] << " IN.vti OUT.png\n";
    }
    status = 2;
  }
  else
  {
    vtkNew<vtkXMLImageDataReader> reader; // each rank reads the piece the caster asks for
    reader->SetFileName(argv[1]);
    reader->ReleaseDataFlagOn(); // and lets it go once its bricks are built: only they are read

    vtkNew<vtkColorTransferFunction> color;
    color->AddRGBPoint(-1024, 0.0, 0.0, 0.0);
    color->AddRGBPoint(200, 0.85, 0.55, 0.4);
    color->AddRGBPoint(1200, 1.0, 0.97, 0.9);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(-1024, 0.0);
    opacity->AddPoint(150, 0.0);
    opacity->AddPoint(700, 0.6);
    opacity->AddPoint(3000, 0.8);
    vtkNew<vtkVolumeProperty> property;
    property->SetColor(color);
    property->SetScalarOpacity(opacity);
    property->SetInterpolationTypeToLinear();

    vtkNew<vtkPOctreeRayCaster> caster; // uses the global controller: all ranks
    caster->SetInputConnection(reader->GetOutputPort());
    caster->SetVolumeProperty(property);
    caster->SetImageSize(384, 384);
    caster->SetCacheFraction(0.1);
    caster->Update();

    if (rank == 0)
    {
      vtkNew<vtkImageExtractComponents> rgb;
      rgb->SetInputConnection(caster->GetOutputPort());
      rgb->SetComponents(0, 1, 2);
      vtkNew<vtkPNGWriter> writer;
      writer->SetInputConnection(rgb->GetOutputPort());
      writer->SetFileName(argv[2]);
      writer->Write();
      vtkFieldData* stats = caster->GetOutput()->GetFieldData();
      vtkDataArray* fetched = stats->GetArray("PerRank_bricks_fetched");
      std::cout << "wrote " << argv[2] << " on " << controller->GetNumberOfProcesses()
                << " rank(s), " << stats->GetArray("Samples")->GetTuple1(0) << " samples";
      for (vtkIdType r = 0; fetched && r < fetched->GetNumberOfTuples(); ++r)
      {
        std::cout << (r ? ", " : "; bricks fetched per rank: ") << fetched->GetTuple1(r);
      }
      std::cout << "\n";
      status = writer->GetErrorCode() != 0 || caster->GetOutput()->GetNumberOfPoints() == 0;
    }
  }
  vtkMultiProcessController::SetGlobalController(nullptr);
  controller->Finalize();
  return status;
}
