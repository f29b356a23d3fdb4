// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTransferFunctionPresets.h"

#include "vtkColorTransferFunction.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkSmartPointer.h"
#include "vtkVolumeProperty.h"
#include "vtk_jsoncpp.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

namespace orc
{
namespace
{

struct Preset
{
  const char* Name;
  bool Relative;              // x in [0, 1] of the data range instead of scalar values
  std::vector<double> Colors;  // x, r, g, b
  std::vector<double> Opacity; // x, alpha
};

const std::vector<Preset>& Presets()
{
  static const std::vector<Preset> presets = {
    // Bone of a CT scan in Hounsfield units (after 3D Slicer's "CT-Bone").
    { "ct-bone", false,
      { -3024, 0, 0, 0, -16.4458, 0.729412, 0.254902, 0.301961, 641.385, 0.905882, 0.815686,
        0.552941, 3071, 1, 1, 1 },
      { -3024, 0, -16.4458, 0, 641.385, 0.715686, 3071, 0.705882 } },
    // Faint skin over bone, in Hounsfield units.
    { "ct-skin-bone", false,
      { -1024, 0, 0, 0, -500, 0.55, 0.25, 0.15, -100, 0.88, 0.66, 0.55, 150, 0.9, 0.7, 0.6, 300,
        0.95, 0.9, 0.8, 3071, 1, 1, 1 },
      { -1024, 0, -600, 0, -400, 0.04, -100, 0.04, 100, 0.0, 250, 0.0, 600, 0.6, 3071, 0.8 } },
    // Grey-white MRI head, relative to the data range.
    { "mri", true,
      { 0, 0, 0, 0, 0.2, 0.55, 0.35, 0.3, 0.5, 0.9, 0.8, 0.7, 1, 1, 1, 1 },
      { 0, 0, 0.15, 0, 0.35, 0.08, 0.6, 0.25, 1, 0.6 } },
    // A plain ramp over the data range.
    { "ramp", true, { 0, 0, 0, 0, 1, 1, 1, 1 }, { 0, 0, 1, 0.5 } },
  };
  return presets;
}

/**
 * True if `list` is a non-empty array of groups of four finite numbers: a position, then three values
 * in [0, 1] (colour channels, or opacity, midpoint and sharpness). Else false with `error`.
 */
bool CheckPoints(const Json::Value& list, const std::string& what, const char* layout, std::string& error)
{
  if (!list.isArray() || list.size() < 4 || list.size() % 4 != 0)
  {
    error = what + " must be a list of " + layout + " groups";
    return false;
  }
  for (Json::ArrayIndex i = 0; i < list.size(); ++i)
  {
    const Json::Value& v = list[i];
    if (!v.isNumeric() || !std::isfinite(v.asDouble()))
    {
      error = what + " holds a value that is not a finite number";
      return false;
    }
    const double value = v.asDouble();
    if (i % 4 != 0 && !(value >= 0.0 && value <= 1.0))
    {
      error = what + " holds " + std::to_string(value) + " where " + layout + " needs a value in [0, 1]";
      return false;
    }
  }
  return true;
}

} // namespace

std::vector<std::string> PresetNames()
{
  std::vector<std::string> names;
  for (const Preset& p : Presets())
  {
    names.emplace_back(p.Name);
  }
  return names;
}

bool LoadPreset(
  const std::string& name, const double range[2], vtkVolumeProperty* property, std::string& error)
{
  if (!std::isfinite(range[0]) || !std::isfinite(range[1]) || range[0] > range[1])
  {
    error = "a preset needs a finite scalar range, not [" + std::to_string(range[0]) + ", " +
      std::to_string(range[1]) + "]";
    return false;
  }
  for (const Preset& p : Presets())
  {
    if (name != p.Name)
    {
      continue;
    }
    const double scale = p.Relative ? range[1] - range[0] : 1.0;
    const double shift = p.Relative ? range[0] : 0.0;
    vtkNew<vtkColorTransferFunction> color;
    for (size_t i = 0; i + 3 < p.Colors.size(); i += 4)
    {
      color->AddRGBPoint(shift + scale * p.Colors[i], p.Colors[i + 1], p.Colors[i + 2], p.Colors[i + 3]);
    }
    vtkNew<vtkPiecewiseFunction> opacity;
    for (size_t i = 0; i + 1 < p.Opacity.size(); i += 2)
    {
      opacity->AddPoint(shift + scale * p.Opacity[i], p.Opacity[i + 1]);
    }
    property->SetColor(color);
    property->SetScalarOpacity(opacity);
    return true;
  }
  error = "unknown preset '" + name + "'";
  return false;
}

namespace
{

/// The text of a file; false with a message naming it as `what`.
bool ReadText(const std::string& path, const std::string& what, std::string& text, std::string& error)
{
  std::ifstream file(path, std::ios::binary);
  if (!file)
  {
    error = "cannot open " + what + " file '" + path + "'";
    return false;
  }
  std::ostringstream contents;
  contents << file.rdbuf();
  text = contents.str();
  return true;
}

/// The preset object of a ParaView JSON text: the object itself, or the first of a list.
bool ParsePreset(const std::string& text, const std::string& where, Json::Value& root, std::string& error)
{
  Json::CharReaderBuilder builder;
  std::string parseErrors;
  const std::unique_ptr<Json::CharReader> reader(builder.newCharReader());
  if (!reader->parse(text.data(), text.data() + text.size(), &root, &parseErrors))
  {
    std::replace(parseErrors.begin(), parseErrors.end(), '\n', ' '); // one line
    parseErrors.erase(parseErrors.find_last_not_of(' ') + 1);
    error = where + " is not valid JSON: " + parseErrors;
    return false;
  }
  if (root.isArray())
  {
    if (root.empty())
    {
      error = where + " holds an empty list of presets";
      return false;
    }
    root = Json::Value(root[0]);
  }
  if (!root.isObject())
  {
    error = where + " is not a ParaView colour-map preset (expected an object)";
    return false;
  }
  return true;
}

/// A piecewise function from checked "Points" (x, y, midpoint, sharpness, ...).
vtkSmartPointer<vtkPiecewiseFunction> PiecewiseOf(const Json::Value& points)
{
  auto function = vtkSmartPointer<vtkPiecewiseFunction>::New();
  for (Json::ArrayIndex i = 0; i < points.size(); i += 4)
  {
    function->AddPoint(
      points[i].asDouble(), points[i + 1].asDouble(), points[i + 2].asDouble(), points[i + 3].asDouble());
  }
  return function;
}

} // namespace

bool LoadTransferFunctionFile(
  const std::string& path, vtkVolumeProperty* property, std::string& error)
{
  std::string text;
  return ReadText(path, "transfer function", text, error) &&
    ParseTransferFunction(text, path, property, error);
}

bool LoadGradientOpacityFile(const std::string& path, vtkVolumeProperty* property, std::string& error)
{
  std::string text;
  return ReadText(path, "gradient opacity", text, error) &&
    ParseGradientOpacity(text, path, property, error);
}

bool ParseGradientOpacity(const std::string& text, const std::string& origin,
  vtkVolumeProperty* property, std::string& error)
{
  const std::string where = "'" + origin + "'";
  Json::Value root;
  if (!ParsePreset(text, where, root, error))
  {
    return false;
  }
  const Json::Value& points = root["Points"];
  if (!CheckPoints(points, where + ": Points (gradient opacity)", "|gradient|, factor, midpoint, sharpness", error))
  {
    return false;
  }
  property->SetGradientOpacity(PiecewiseOf(points));
  property->DisableGradientOpacityOff();
  return true;
}

bool ParseTransferFunction(const std::string& text, const std::string& origin,
  vtkVolumeProperty* property, std::string& error)
{
  const std::string where = "'" + origin + "'";
  Json::Value root;
  if (!ParsePreset(text, where, root, error))
  {
    return false;
  }
  const Json::Value& rgb = root["RGBPoints"];
  const Json::Value& points = root["Points"];
  if (!CheckPoints(rgb, where + ": RGBPoints", "x, r, g, b", error) ||
    !CheckPoints(points, where + ": Points (opacity)", "x, alpha, midpoint, sharpness", error))
  {
    return false;
  }
  const Json::Value& space = root["ColorSpace"];
  const std::string spaceName = space.isNull() ? "RGB" : space.isString() ? space.asString() : "";
  vtkNew<vtkColorTransferFunction> color;
  if (spaceName == "HSV")
  {
    color->SetColorSpaceToHSV();
  }
  else if (spaceName == "Lab" || spaceName == "CIELAB")
  {
    color->SetColorSpaceToLab();
  }
  else if (spaceName == "Diverging")
  {
    color->SetColorSpaceToDiverging();
  }
  else if (spaceName != "RGB")
  {
    error = where + ": ColorSpace must be RGB, HSV, Lab or Diverging";
    return false;
  }
  for (Json::ArrayIndex i = 0; i < rgb.size(); i += 4)
  {
    color->AddRGBPoint(rgb[i].asDouble(), rgb[i + 1].asDouble(), rgb[i + 2].asDouble(), rgb[i + 3].asDouble());
  }
  property->SetColor(color);
  property->SetScalarOpacity(PiecewiseOf(points));
  return true;
}

} // namespace orc
