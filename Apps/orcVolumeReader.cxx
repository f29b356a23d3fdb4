#include "orcVolumeReader.h"

#include "vtkAlgorithm.h"
#include "vtkDICOMImageReader.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkStructuredPointsReader.h"
#include "vtkXMLImageDataReader.h"
#include "vtksys/SystemTools.hxx"

namespace orc
{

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
  error = "unknown input format (expected .vti, .mha, .mhd, .nii, .nii.gz, .vtk or a DICOM folder): " + path;
  return nullptr;
}

} // namespace orc
