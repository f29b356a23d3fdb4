// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTransferFunctionPresets.h"

#include "vtkColorTransferFunction.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"
#include "vtk_jsoncpp.h"

#include <fstream>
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

bool LoadTransferFunctionFile(
  const std::string& path, vtkVolumeProperty* property, std::string& error)
{
  std::ifstream file(path);
  if (!file)
  {
    error = "cannot open transfer function file '" + path + "'";
    return false;
  }
  Json::Value root;
  Json::CharReaderBuilder builder;
  std::string parseErrors;
  if (!Json::parseFromStream(builder, file, &root, &parseErrors))
  {
    error = "'" + path + "' is not valid JSON: " + parseErrors;
    return false;
  }
  if (root.isArray())
  {
    if (root.empty())
    {
      error = "'" + path + "' holds an empty list of presets";
      return false;
    }
    root = root[0];
  }
  if (!root.isObject())
  {
    error = "'" + path + "' is not a ParaView colour-map preset (expected an object)";
    return false;
  }
  const Json::Value& rgb = root["RGBPoints"];
  const Json::Value& points = root["Points"];
  if (!rgb.isArray() || rgb.size() < 4 || rgb.size() % 4 != 0)
  {
    error = "'" + path + "': RGBPoints must be a list of x, r, g, b quadruples";
    return false;
  }
  if (!points.isArray() || points.size() < 4 || points.size() % 4 != 0)
  {
    error = "'" + path + "': Points (opacity) must be a list of x, alpha, midpoint, sharpness";
    return false;
  }
  for (const Json::Value& v : rgb)
  {
    if (!v.isNumeric())
    {
      error = "'" + path + "': RGBPoints holds a value that is not a number";
      return false;
    }
  }
  for (const Json::Value& v : points)
  {
    if (!v.isNumeric())
    {
      error = "'" + path + "': Points holds a value that is not a number";
      return false;
    }
  }
  vtkNew<vtkColorTransferFunction> color;
  const std::string space = root.get("ColorSpace", "RGB").asString();
  if (space == "HSV")
  {
    color->SetColorSpaceToHSV();
  }
  else if (space == "Lab" || space == "CIELAB")
  {
    color->SetColorSpaceToLab();
  }
  else if (space == "Diverging")
  {
    color->SetColorSpaceToDiverging();
  }
  else if (space != "RGB")
  {
    error = "'" + path + "': unknown ColorSpace '" + space + "'";
    return false;
  }
  for (Json::ArrayIndex i = 0; i < rgb.size(); i += 4)
  {
    color->AddRGBPoint(rgb[i].asDouble(), rgb[i + 1].asDouble(), rgb[i + 2].asDouble(), rgb[i + 3].asDouble());
  }
  vtkNew<vtkPiecewiseFunction> opacity;
  for (Json::ArrayIndex i = 0; i < points.size(); i += 4)
  {
    opacity->AddPoint(
      points[i].asDouble(), points[i + 1].asDouble(), points[i + 2].asDouble(), points[i + 3].asDouble());
  }
  property->SetColor(color);
  property->SetScalarOpacity(opacity);
  return true;
}

} // namespace orc
