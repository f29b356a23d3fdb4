// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   transfer functions for orc-render: ParaView colour-map JSON files and named presets
 *
 * A file is read in the format ParaView saves colour maps in (a list of presets, the first used, or a
 * single object): "RGBPoints" = [x, r, g, b, ...], the opacity "Points" = [x, alpha, midpoint,
 * sharpness, ...], and optionally "ColorSpace" (RGB, HSV, Lab, Diverging). A gradient opacity file is
 * the same format with only "Points" = [|gradient|, factor, midpoint, sharpness, ...].
 */
#ifndef orcTransferFunctionPresets_h
#define orcTransferFunctionPresets_h

#include <string>
#include <vector>

class vtkVolumeProperty;

namespace orc
{

/// Names accepted by LoadPreset().
std::vector<std::string> PresetNames();

/// Fill the property's colour and opacity from a named preset; `range` is the data's scalar range,
/// which relative presets scale to. False with a message in `error` for an unknown name or a range
/// that is not finite and ordered.
bool LoadPreset(const std::string& name, const double range[2], vtkVolumeProperty* property,
  std::string& error);

/// Fill the property from a ParaView colour-map JSON file. False with a message in `error`.
bool LoadTransferFunctionFile(
  const std::string& path, vtkVolumeProperty* property, std::string& error);

/**
 * Fill the property from the text of a ParaView colour-map JSON file; `origin` names it in messages.
 * Every value must be a finite number; colours, opacities, midpoints and sharpnesses lie in [0, 1].
 * False with a message in `error` (and the property unchanged) for anything else.
 */
bool ParseTransferFunction(const std::string& text, const std::string& origin,
  vtkVolumeProperty* property, std::string& error);

/// Set the property's gradient opacity from a ParaView piecewise-function JSON file: its "Points"
/// = [|gradient|, factor, midpoint, sharpness, ...]. False with a message in `error`.
bool LoadGradientOpacityFile(const std::string& path, vtkVolumeProperty* property, std::string& error);

/// The same from the file's text; `origin` names it in messages. The property is unchanged on error.
bool ParseGradientOpacity(const std::string& text, const std::string& origin,
  vtkVolumeProperty* property, std::string& error);

} // namespace orc

#endif
