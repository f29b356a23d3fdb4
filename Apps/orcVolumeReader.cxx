// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcVolumeReader.h"

#include "vtkAlgorithm.h"
#include "vtkNew.h"
#include "vtkDICOMImageReader.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkOBJReader.h"
#include "vtkPLYReader.h"
#include "vtkPolyDataReader.h"
#include "vtkSTLReader.h"
#include "vtkStructuredPointsReader.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLPImageDataReader.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkDirectory.h"
#include "vtksys/SystemTools.hxx"

namespace orc
{
namespace
{

/// True if some file in `folder` is one the DICOM reader can read.
bool HoldsDICOMFile(const std::string& folder, vtkDICOMImageReader* reader)
{
  vtkNew<vtkDirectory> directory;
  if (!directory->Open(folder.c_str()))
  {
    return false;
  }
  for (vtkIdType i = 0; i < directory->GetNumberOfFiles(); ++i)
  {
    const std::string file = folder + "/" + directory->GetFile(i);
    if (!vtksys::SystemTools::FileIsDirectory(file) && reader->CanReadFile(file.c_str()))
    {
      return true;
    }
  }
  return false;
}

bool EndsWith(const std::string& path, const std::string& suffix)
{
  const std::string lower = vtksys::SystemTools::LowerCase(path);
  return lower.size() >= suffix.size() &&
    lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A reader of type R for the file.
template <typename R>
vtkSmartPointer<vtkAlgorithm> ReaderOf(const std::string& path)
{
  auto reader = vtkSmartPointer<R>::New();
  reader->SetFileName(path.c_str());
  return reader;
}

} // namespace

vtkSmartPointer<vtkAlgorithm> MakeVolumeReader(const std::string& path, std::string& error)
{
  if (!vtksys::SystemTools::FileExists(path))
  {
    error = "no such file or folder: " + path;
    return nullptr;
  }
  if (vtksys::SystemTools::FileIsDirectory(path))
  {
    auto reader = vtkSmartPointer<vtkDICOMImageReader>::New();
    if (!HoldsDICOMFile(path, reader))
    {
      error = "no DICOM files in folder " + path;
      return nullptr;
    }
    reader->SetDirectoryName(path.c_str());
    return reader;
  }
  const auto endsWith = [&](const char* suffix) { return EndsWith(path, suffix); };
  if (endsWith(".vti"))
  {
    return ReaderOf<vtkXMLImageDataReader>(path);
  }
  if (endsWith(".pvti"))
  {
    return ReaderOf<vtkXMLPImageDataReader>(path);
  }
  if (endsWith(".mha") || endsWith(".mhd"))
  {
    return ReaderOf<vtkMetaImageReader>(path);
  }
  if (endsWith(".nii") || endsWith(".nii.gz"))
  {
    return ReaderOf<vtkNIFTIImageReader>(path);
  }
  if (endsWith(".vtk"))
  {
    return ReaderOf<vtkStructuredPointsReader>(path);
  }
  error = "unknown input format (expected .vti, .pvti, .mha, .mhd, .nii, .nii.gz, .vtk or a DICOM folder): " + path;
  return nullptr;
}

vtkSmartPointer<vtkAlgorithm> MakeGeometryReader(const std::string& path, std::string& error)
{
  if (!vtksys::SystemTools::FileExists(path, true))
  {
    error = "no such geometry file: " + path;
    return nullptr;
  }
  const auto endsWith = [&](const char* suffix) { return EndsWith(path, suffix); };
  if (endsWith(".vtp"))
  {
    return ReaderOf<vtkXMLPolyDataReader>(path);
  }
  if (endsWith(".stl"))
  {
    return ReaderOf<vtkSTLReader>(path);
  }
  if (endsWith(".obj"))
  {
    return ReaderOf<vtkOBJReader>(path);
  }
  if (endsWith(".ply"))
  {
    return ReaderOf<vtkPLYReader>(path);
  }
  if (endsWith(".vtk"))
  {
    return ReaderOf<vtkPolyDataReader>(path);
  }
  error = "unknown geometry format (expected .vtp, .stl, .obj, .ply or .vtk): " + path;
  return nullptr;
}

} // namespace orc
