// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The filter reports progress as it marches, and stops when asked to abort.
#include "orcTestHelpers.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"

#include <gtest/gtest.h>

namespace
{

vtkSmartPointer<vtkOctreeRayCaster> MakeCaster()
{
  const int dims[3] = { 24, 24, 24 };
  std::mt19937 rng(3);
  auto caster = vtkSmartPointer<vtkOctreeRayCaster>::New();
  caster->SetInputData(orctest::MakeVolume(dims, [](int i, int j, int k) { return double(i * j + k); }));
  caster->SetVolumeProperty(orctest::RandomProperty(rng, 0, 550));
  caster->SetImageSize(128, 96);
  caster->SetSegmentLength(64);
  return caster;
}

} // namespace

TEST(Progress, RisesToOneInSteps)
{
  vtkSmartPointer<vtkOctreeRayCaster> caster = MakeCaster();
  std::vector<double> progress;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetClientData(&progress);
  observer->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
    static_cast<std::vector<double>*>(client)->push_back(*static_cast<double*>(call));
  });
  caster->AddObserver(vtkCommand::ProgressEvent, observer);
  caster->Update();
  ASSERT_GE(progress.size(), 10u);
  for (size_t k = 1; k < progress.size(); ++k)
  {
    EXPECT_GE(progress[k], progress[k - 1]);
  }
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
}

TEST(Progress, AbortStopsTheRender)
{
  vtkSmartPointer<vtkOctreeRayCaster> caster = MakeCaster();
  vtkNew<vtkCallbackCommand> abort;
  abort->SetCallback([](vtkObject* caller, unsigned long, void*, void* call) {
    if (*static_cast<double*>(call) >= 0.2 && *static_cast<double*>(call) < 1.0)
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
    }
  });
  caster->AddObserver(vtkCommand::ProgressEvent, abort);
  int warnings = 0;
  vtkNew<vtkCallbackCommand> warned;
  warned->SetClientData(&warnings);
  warned->SetCallback([](vtkObject*, unsigned long, void* client, void*) { ++*static_cast<int*>(client); });
  caster->AddObserver(vtkCommand::WarningEvent, warned);
  int errors = 0; // an abort is not a failure: no "returned failure for request" from the executive
  vtkNew<vtkCallbackCommand> failed;
  failed->SetClientData(&errors);
  failed->SetCallback([](vtkObject*, unsigned long, void* client, void*) { ++*static_cast<int*>(client); });
  caster->AddObserver(vtkCommand::ErrorEvent, failed);
  caster->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, failed);
  caster->Update();
  EXPECT_EQ(warnings, 1); // "Render aborted: the image is incomplete."
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(caster->GetOutput()->GetNumberOfPoints(), 128 * 96); // the partial image
  // A later render without the abort completes.
  caster->RemoveObserver(abort);
  caster->SetAbortExecute(0);
  caster->Modified();
  std::vector<float> image = orctest::RenderRGBA(caster);
  EXPECT_EQ(image.size(), 4u * 128 * 96);
  EXPECT_EQ(warnings, 1);
}
