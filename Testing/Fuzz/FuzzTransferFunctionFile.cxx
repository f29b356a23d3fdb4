// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the transfer-function JSON parser of orc-render and orc-view (ParaView's
// colour-map format), and the gradient opacity parser on the same text. Whatever the text, it is
// refused with a message, or it gives a property whose colours, opacities and gradient factors are
// finite and within [0, 1] all over the range.
#include "orcTransferFunctionPresets.h"

#include "vtkColorTransferFunction.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace
{

void Require(bool condition)
{
  if (!condition)
  {
    std::abort();
  }
}

/// The property's tables over [-1e4, 1e4] hold finite values in [0, 1].
void RequireSaneTables(vtkVolumeProperty* property)
{
  double rgb[3 * 64];
  double alpha[64];
  property->GetRGBTransferFunction(0)->GetTable(-1e4, 1e4, 64, rgb);
  property->GetScalarOpacity(0)->GetTable(-1e4, 1e4, 64, alpha);
  for (double v : rgb)
  {
    Require(std::isfinite(v) && v >= 0.0 && v <= 1.0);
  }
  for (double v : alpha)
  {
    Require(std::isfinite(v) && v >= 0.0 && v <= 1.0);
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  vtkObject::GlobalWarningDisplayOff(); // VTK's own warnings are not findings
  const std::string text(reinterpret_cast<const char*>(data), size);
  vtkNew<vtkVolumeProperty> property;
  std::string error;
  if (orc::ParseTransferFunction(text, "fuzz input", property, error))
  {
    Require(error.empty());
    RequireSaneTables(property);
  }
  else
  {
    Require(!error.empty());
  }
  // The same text as a gradient opacity file: refused, or factors finite and in [0, 1].
  vtkNew<vtkVolumeProperty> gradient;
  error.clear();
  if (orc::ParseGradientOpacity(text, "fuzz input", gradient, error))
  {
    Require(error.empty() && gradient->HasGradientOpacity(0));
    double factor[64];
    gradient->GetGradientOpacity(0)->GetTable(0.0, 1e4, 64, factor);
    for (double v : factor)
    {
      Require(std::isfinite(v) && v >= 0.0 && v <= 1.0);
    }
  }
  else
  {
    Require(!error.empty());
  }
  return 0;
}
