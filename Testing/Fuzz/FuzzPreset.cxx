// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the preset loader of orc-render and orc-view. The input is a scalar range (two
// doubles, any bits: NaN, infinities, reversed) and a preset name; the loader refuses it with a
// message, or gives finite colours and opacities within [0, 1].
#include "orcTransferFunctionPresets.h"

#include "vtkColorTransferFunction.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  vtkObject::GlobalWarningDisplayOff();
  if (size < 2 * sizeof(double))
  {
    return 0;
  }
  double range[2];
  std::memcpy(range, data, sizeof(range));
  const std::string name(reinterpret_cast<const char*>(data) + sizeof(range), size - sizeof(range));
  vtkNew<vtkVolumeProperty> property;
  std::string error;
  if (!orc::LoadPreset(name, range, property, error))
  {
    if (error.empty())
    {
      std::abort();
    }
    return 0;
  }
  double rgb[3 * 32], alpha[32];
  property->GetRGBTransferFunction(0)->GetTable(range[0], range[1], 32, rgb);
  property->GetScalarOpacity(0)->GetTable(range[0], range[1], 32, alpha);
  for (double v : rgb)
  {
    if (!(std::isfinite(v) && v >= 0.0 && v <= 1.0))
      std::abort();
  }
  for (double v : alpha)
  {
    if (!(std::isfinite(v) && v >= 0.0 && v <= 1.0))
      std::abort();
  }
  return 0;
}
