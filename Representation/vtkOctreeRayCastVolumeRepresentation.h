// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOctreeRayCastVolumeRepresentation
 * @brief   ParaView's volume representation of image data, rendered by the octree ray caster
 *
 * The representation "Octree Ray Cast Volume" of a render view: ParaView's own volume
 * representation (vtkImageVolumeRepresentation), whose mapper is vtkOctreeRayCastVolumeMapper. So
 * the Color Map Editor (colour and opacity transfer functions), ScalarOpacityUnitDistance, shading
 * and the transforms drive it as they drive the stock Volume representation, and the mouse turns
 * it. Its own properties are the caster's: leaf size, sample distance, early ray termination,
 * schedule, brick size and cache fraction.
 *
 * Each rank renders its own piece of the data (no redistribution), and the caster puts the pieces
 * together as bricks of its distributed shared buffer: every rank takes part in every frame, and the
 * image, on rank 0, is composited by IceT over the other ranks' (empty) images in order.
 *
 * The mapper's progress through a frame is the representation's ProgressEvent.
 *
 * @warning Opaque geometry on other ranks than rank 0 is blended by rank order, not by depth.
 *
 * @sa vtkOctreeRayCastVolumeMapper vtkOctreeRayCaster vtkPOctreeRayCaster vtkImageVolumeRepresentation
 */
#ifndef vtkOctreeRayCastVolumeRepresentation_h
#define vtkOctreeRayCastVolumeRepresentation_h

#include "OctreeRayCastRepresentationModule.h" // for export macro
#include "vtkImageVolumeRepresentation.h"
#include "vtkNew.h" // for vtkNew

class vtkOctreeRayCastVolumeMapper;
class vtkPOctreeRayCaster;
class vtkTrivialProducer;

class OCTREERAYCASTREPRESENTATION_EXPORT vtkOctreeRayCastVolumeRepresentation
  : public vtkImageVolumeRepresentation
{
public:
  static vtkOctreeRayCastVolumeRepresentation* New();
  vtkTypeMacro(vtkOctreeRayCastVolumeRepresentation, vtkImageVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  int ProcessViewRequest(vtkInformationRequestKey* request, vtkInformation* inInfo,
    vtkInformation* outInfo) override;

  ///@{
  /// The caster's settings (vtkOctreeRayCaster and, for the ranks', vtkPOctreeRayCaster document each).
  void SetLeafSize(int size);
  void SetSampleDistance(double distance);
  void SetEarlyRayTermination(bool on);
  void SetPreIntegration(bool on);
  void SetMaximumError(double error);
  void SetSchedule(int schedule);
  void SetBrickSize(int size);
  void SetCacheFraction(double fraction);
  void SetHostSharing(bool on);
  ///@}

  /// The mapper that renders, and its caster (a vtkPOctreeRayCaster: pvbatch and pvserver have ranks).
  vtkOctreeRayCastVolumeMapper* GetOctreeRayCastMapper();
  vtkPOctreeRayCaster* GetRankCaster();

  ///@{
  /// What the last frame did (its field data "Samples" and "Ranks"; 0 before the first frame).
  double GetRenderedSamples();
  int GetRenderedRanks();
  ///@}

protected:
  vtkOctreeRayCastVolumeRepresentation();
  ~vtkOctreeRayCastVolumeRepresentation() override;

private:
  vtkOctreeRayCastVolumeRepresentation(const vtkOctreeRayCastVolumeRepresentation&) = delete;
  void operator=(const vtkOctreeRayCastVolumeRepresentation&) = delete;

  // This rank's piece, with the whole extent in its information: the caster needs both.
  vtkNew<vtkTrivialProducer> Piece;
};

#endif
