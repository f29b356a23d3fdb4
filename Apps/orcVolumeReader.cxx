// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcVolumeReader.h"

#include "vtkAlgorithm.h"
#include "vtkNew.h"
#include "vtkDICOMImageReader.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkStructuredPointsReader.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLPImageDataReader.h"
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
  const std::string lower = vtksys::SystemTools::LowerCase(path);
  auto endsWith = [&](const std::string& suffix) {
    return lower.size() >= suffix.size() &&
      lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (endsWith(".vti"))
  {
    auto reader = vtkSmartPointer<vtkXMLImageDataReader>::New();
    reader->SetFileName(path.c_str());
    return reader;
  }
  if (endsWith(".pvti"))
  {
    auto reader = vtkSmartPointer<vtkXMLPImageDataReader>::New();
    reader->SetFileName(path.c_str());
    return reader;
  }
  if (endsWith(".mha") || endsWith(".mhd"))
  {
    auto reader = vtkSmartPointer<vtkMetaImageReader>::New();
    reader->SetFileName(path.c_str());
    return reader;
  }
  if (endsWith(".nii") || endsWith(".nii.gz"))
  {
    auto reader = vtkSmartPointer<vtkNIFTIImageReader>::New();
    reader->SetFileName(path.c_str());
    return reader;
  }
  if (endsWith(".vtk"))
  {
    auto reader = vtkSmartPointer<vtkStructuredPointsReader>::New();
    reader->SetFileName(path.c_str());
    return reader;
  }
  error = "unknown input format (expected .vti, .pvti, .mha, .mhd, .nii, .nii.gz, .vtk or a DICOM folder): " + path;
  return nullptr;
}

} // namespace orc
