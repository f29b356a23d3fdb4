/**
 * @brief   the VTK reader for a volume file or folder, chosen by its name (orc-render and orc-view)
 */
#ifndef orcVolumeReader_h
#define orcVolumeReader_h

#include "vtkSmartPointer.h"

#include <string>

class vtkAlgorithm;

namespace orc
{

/// A reader for a .vti, .mha/.mhd, .nii/.nii.gz or legacy .vtk file, or a DICOM folder; null with a
/// message in `error` if the path does not exist or its format is unknown.
vtkSmartPointer<vtkAlgorithm> MakeVolumeReader(const std::string& path, std::string& error);

} // namespace orc

#endif
