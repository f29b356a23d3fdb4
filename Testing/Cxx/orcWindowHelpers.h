// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the volume mapper's tests: what a render window shows, and the filter's image of
// the same view, both as RGB levels with row 0 at the bottom.
#ifndef orcWindowHelpers_h
#define orcWindowHelpers_h

#include "vtkOctreeRayCaster.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindowToImageFilter.h"

#include <vector>

namespace orctest
{

/// The window's RGB (its back buffer, after a render).
inline std::vector<int> WindowRGB(vtkRenderWindow* window)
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

/// The caster's image (its "Image" array) as RGB over black, after an Update.
inline std::vector<int> CasterRGB(vtkOctreeRayCaster* caster)
{
  caster->Update();
  auto* image =
    vtkUnsignedCharArray::SafeDownCast(caster->GetOutput()->GetPointData()->GetArray("Image"));
  std::vector<int> rgb;
  for (vtkIdType p = 0; image && p < image->GetNumberOfTuples(); ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      rgb.push_back(image->GetValue(4 * p + c));
    }
  }
  return rgb;
}

} // namespace orctest

#endif
