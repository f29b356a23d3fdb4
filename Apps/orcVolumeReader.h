// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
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

/// A reader for a .vti or .pvti, .mha/.mhd, .nii/.nii.gz or legacy .vtk file, or a DICOM folder; null with a
/// message in `error` if the path does not exist, its format is unknown or a folder holds no DICOM file.
vtkSmartPointer<vtkAlgorithm> MakeVolumeReader(const std::string& path, std::string& error);

} // namespace orc

#endif
