// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   the VTK reader for a volume file or folder, or for a geometry file, chosen by its name
 *          (orc-render and orc-view)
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

/// A reader of polygonal data for a .vtp, .stl, .obj, .ply or legacy .vtk file; null with a message
/// in `error` if the file does not exist or its format is unknown.
vtkSmartPointer<vtkAlgorithm> MakeGeometryReader(const std::string& path, std::string& error);

} // namespace orc

#endif
