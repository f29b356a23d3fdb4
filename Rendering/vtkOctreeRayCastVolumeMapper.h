// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOctreeRayCastVolumeMapper
 * @brief   a volume mapper that renders with vtkOctreeRayCaster: octree-classified parallel ray casting
 *
 * vtkOctreeRayCastVolumeMapper puts the caster of Yu, Li and Liu (vtkOctreeRayCaster) behind
 * vtkVolumeMapper, so that a VTK program changes one line to use it:
 * `volume->SetMapper(vtkOctreeRayCastVolumeMapper::New())`. On each render it takes
 *  - the view from the renderer: its active camera, and the image size and origin of the renderer's
 *    tile (vtkRenderer::GetTiledSizeAndOrigin);
 *  - the volume's matrix (vtkProp3D::GetMatrix), any affine one (non-uniform scales and shears
 *    too): the caster folds it into the volume's index-to-world map;
 *  - the vtkVolume's property (transfer function, unit distance, shading), and this mapper's blend
 *    mode, sample distance and octree settings;
 *  - the scalars chosen as for any vtkVolumeMapper (SelectScalarArray with a point-field scalar mode,
 *    as ParaView's representations do), or else the input's active point scalars;
 *  - the depth of what is drawn already: the z-buffer is read before casting, as
 *    vtkFixedPointVolumeRayCastMapper does, and each ray ends at the opaque surface drawn there, so
 *    that geometry in front hides the volume and the volume beside it is unchanged.
 *
 * It casts the rays (the caster keeps its octree and tables between renders, so a new camera only
 * re-marches), and draws the premultiplied RGBA into the window pixel for pixel with
 * vtkOpenGLRenderWindow::DrawPixels and blending (1, 1 - alpha): the window shows exactly the
 * caster's image. Progress events of the caster are passed on as VolumeMapperRenderProgressEvent,
 * and a render that the window asks to abort (vtkRenderWindow::CheckAbortStatus) stops the march.
 *
 * Given a vtkPOctreeRayCaster (SetCaster) whose controller has several processes, every process
 * renders collectively, as the filter does, and the image is drawn on process 0.
 *
 * In ParaView it is the mapper of the representation "Octree Ray Cast Volume"
 * (vtkOctreeRayCastVolumeRepresentation), which hands it each rank's piece with the whole extent.
 *
 * Rays begin at the camera's near clipping plane and end at its far plane (or at the depth drawn).
 *
 * Interactive frames (AutoAdjustSampleDistances, as vtkFixedPointVolumeRayCastMapper's): when the
 * renderer gives the volume less than a second (the window's desired update rate while the mouse
 * turns it), the image is cast with one ray per ImageSampleDistance x ImageSampleDistance pixels,
 * the distance chosen from the last frame's time to fit the time allotted, and drawn scaled to the
 * tile; a still render (the interactor's still update rate) casts one ray per pixel.
 *
 * @warning With several processes the image sample distance stays at ImageSampleDistance (the
 * processes' timings would disagree).
 *
 * @sa vtkOctreeRayCastVolumeRepresentation vtkOctreeRayCaster vtkPOctreeRayCaster vtkVolumeMapper vtkFixedPointVolumeRayCastMapper vtkGPUVolumeRayCastMapper
 */
#ifndef vtkOctreeRayCastVolumeMapper_h
#define vtkOctreeRayCastVolumeMapper_h

#include "OctreeRayCastRenderingModule.h" // for export macro
#include "vtkNew.h"                       // for vtkNew
#include "vtkSmartPointer.h"               // for vtkSmartPointer
#include "vtkVolumeMapper.h"

class vtkCamera;
class vtkFloatArray;
class vtkMatrix4x4;
class vtkOctreeRayCaster;

class OCTREERAYCASTRENDERING_EXPORT vtkOctreeRayCastVolumeMapper : public vtkVolumeMapper
{
public:
  static vtkOctreeRayCastVolumeMapper* New();
  vtkTypeMacro(vtkOctreeRayCastVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Distance between samples along a ray, world units; 0 (default) for half the smallest spacing.
   */
  vtkSetClampMacro(SampleDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SampleDistance, double);
  ///@}

  ///@{
  /**
   * Pixels per ray along each image axis: 1 casts a ray per pixel, 2 one per 2 x 2 pixels. With
   * AutoAdjustSampleDistances on (the default) it is chosen per frame, between the minimum (1) and
   * the maximum (10), to meet the render time allotted; off, ImageSampleDistance (1) is used.
   */
  vtkSetClampMacro(ImageSampleDistance, double, 1.0, 100.0);
  vtkGetMacro(ImageSampleDistance, double);
  vtkSetClampMacro(MinimumImageSampleDistance, double, 1.0, 100.0);
  vtkGetMacro(MinimumImageSampleDistance, double);
  vtkSetClampMacro(MaximumImageSampleDistance, double, 1.0, 100.0);
  vtkGetMacro(MaximumImageSampleDistance, double);
  vtkSetMacro(AutoAdjustSampleDistances, bool);
  vtkGetMacro(AutoAdjustSampleDistances, bool);
  vtkBooleanMacro(AutoAdjustSampleDistances, bool);
  ///@}

  /// The image sample distance of the last frame (1 for a still render).
  vtkGetMacro(LastImageSampleDistance, double);

  ///@{
  /**
   * The caster itself, for the settings this mapper does not repeat (leaf size, early termination,
   * threads; on several ranks the controller, bricks, schedule, ...). Its input, property, camera,
   * image size, blend mode, sample distance and ray ends are set by the mapper on every render.
   * Default: a vtkOctreeRayCaster (one process); set a vtkPOctreeRayCaster to render on ranks.
   */
  vtkOctreeRayCaster* GetCaster();
  void SetCaster(vtkOctreeRayCaster* caster);
  ///@}

  /// Cast the rays of the renderer's view and draw the image into its window.
  void Render(vtkRenderer* renderer, vtkVolume* volume) override;

  /// True while a render is in progress and its window asks to abort it (read by the caster's progress).
  bool WindowAsksToAbort();

  /**
   * The bounds of the whole volume (its whole extent), on every process, also where the input is
   * one process's piece: IceT and the renderer's clipping range must see the whole.
   */
  double* GetBounds() VTK_SIZEHINT(6) override;
  using vtkAbstractVolumeMapper::GetBounds;

  /// Nothing to release: the image is drawn from memory each frame.
  void ReleaseGraphicsResources(vtkWindow*) override {}

protected:
  vtkOctreeRayCastVolumeMapper();
  ~vtkOctreeRayCastVolumeMapper() override;

  double SampleDistance;
  double ImageSampleDistance = 1.0;
  double MinimumImageSampleDistance = 1.0;
  double MaximumImageSampleDistance = 10.0;
  bool AutoAdjustSampleDistances = true;
  double LastImageSampleDistance = 1.0;
  double LastRenderSeconds = 0.0; // the last frame's cast, at LastImageSampleDistance

private:
  vtkOctreeRayCastVolumeMapper(const vtkOctreeRayCastVolumeMapper&) = delete;
  void operator=(const vtkOctreeRayCastVolumeMapper&) = delete;

  /// The renderer's camera for the caster, and the volume's matrix.
  void SetUpCamera(vtkRenderer* renderer, vtkVolume* volume);
  /// Pixels per ray for this frame: to fit the time the renderer allots the volume, or 1 when still.
  double ChooseImageSampleDistance(vtkVolume* volume, bool severalProcesses) const;
  /// Each ray's end (rays of an image of `rays` pixels over the tile), from the depth of what the
  /// window holds there (+inf where nothing is).
  void CaptureRayEnds(vtkRenderer* renderer, const int size[2], const int origin[2], const int rays[2]);
  /// Tell the caster which array to render: the one selected on this mapper, or the active scalars.
  void SelectCasterScalars();
  /// Draw the caster's premultiplied RGBA (`rays` pixels) over the renderer's tile, scaled to it.
  void DrawImage(vtkRenderer* renderer, const int size[2], const int origin[2], const int rays[2]);

  vtkSmartPointer<vtkOctreeRayCaster> Caster;
  unsigned long ProgressObserver = 0; // on the caster
  vtkNew<vtkCamera> LocalCamera;      // the renderer's, copied: the caster must not edit the scene's
  vtkNew<vtkMatrix4x4> VolumeMatrix;  // the volume's, copied each frame
  vtkNew<vtkFloatArray> RayEnds;
  vtkRenderer* ProgressRenderer = nullptr; // the renderer of the render in progress
};

#endif
