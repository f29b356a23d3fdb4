// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOctreeRayCaster
 * @brief   render a volume to an RGBA image by octree-classified ray casting
 *
 * vtkOctreeRayCaster takes vtkImageData with point scalars of any numeric type and produces a 2-D
 * vtkImageData of ImageSize[0] x ImageSize[1] pixels: unsigned char RGBA point scalars named
 * "Image" (row 0 at the bottom) and, on request (FloatOutput), a float 4-component array "RGBA" with
 * the raw result of front-to-back compositing (premultiplied colour, opacity 1 - transmittance).
 *
 * It follows the serial part of Yu, Li and Liu, "Parallel volume rendering algorithm for distributed
 * computing environment" (Journal of Software, 1997), sections 1.1-1.3 and 2.2:
 *  1. a min-max octree over the volume with leaves of LeafSize^3 cells, built once per input;
 *  2. a summed-area table over the transfer function that classifies every octree node in O(1) as
 *     transparent, opaque or translucent, rebuilt only when the transfer function changes;
 *  3. rays that skip transparent nodes, split translucent ones, march the segments left, composite
 *     them with "over" and stop early once opaque;
 *  4. the image visited along a Hilbert curve, cut into tasks of SegmentLength pixels that worker
 *     threads (vtkSMPTools) take in turn.
 * It renders in one process, which holds the whole volume; vtkPOctreeRayCaster (module
 * OctreeRayCast::Parallel) renders the same image on several MPI ranks with the paper's distributed
 * shared buffer (sections 2.3-2.5), through the protected steps of the serial/parallel seam below.
 *
 * The conventions are those of a vtkVolume with the same vtkVolumeProperty: the vtkCamera's position,
 * focal point, view up, view angle, parallel projection and parallel scale; the property's
 * vtkColorTransferFunction, scalar opacity vtkPiecewiseFunction and ScalarOpacityUnitDistance u,
 * with opacity corrected for the sample distance Δs as α' = 1 − (1 − α)^(Δs/u); trilinear
 * interpolation; the input's origin, spacing and direction matrix. Pixel (i, j) is sampled through its
 * centre. Without a camera the volume is framed as vtkRenderer::ResetCamera frames it.
 *
 * The image does not depend on the octree, the leaf size, the number of threads or the task order:
 * skipped space is exactly empty under the transfer function, and each pixel is computed whole, by one
 * thread, with the same arithmetic.
 *
 * What the last render did is in the output's field data (one-tuple arrays): Rays, Samples,
 * SamplesClassified (the SIMD classifier's share of the work: the samples it computed, including
 * those behind where a ray stopped in the same batch), Segments, TransparentNodesSkipped, EarlyTerminations, OctreeNodes, OctreeBuildSeconds,
 * ClassificationSeconds, MarchSeconds, RenderSeconds, CpuSeconds (this process's CPU time over the
 * render, all threads), Threads, Ranks (1; vtkPOctreeRayCaster adds the statistics of its ranks).
 *
 * When a progress observer listens, the march goes in 20 parts, and the thread that runs RequestData
 * sends a progress event after each (without one, the march is a single parallel loop). Setting
 * AbortExecute from a progress observer stops the march after the part: the render then succeeds with
 * a warning, and the pixels of the tasks not marched are left transparent.
 *
 * BlendMode chooses compositing (the paper's, default) or a maximum, minimum or average intensity
 * projection, as vtkVolumeMapper names them.
 *
 * With the property's Shade on, samples are lit by a white headlight with its Ambient, Diffuse,
 * Specular and SpecularPower: colour = (Ka + Kd |n.l|) C + Ks |n.l|^P, with n the normal of the
 * trilinear field in world space, from central differences (orcShading.h states the model).
 *
 * With the property's gradient opacity set (and not disabled), a sample's opacity is multiplied by
 * that function of |grad s|, the shading's gradient in scalar units per world unit, as VTK's mappers
 * apply it to the step-corrected scalar opacity. The octree then keeps each node's range of
 * gradient magnitude, and classifies nodes with the paper's two-dimensional summed-area table over
 * (scalar, gradient magnitude) (orcTransferFunctionTable.h): a node whose gradients cannot have
 * opacity is skipped, whatever its scalars. (With several ranks nodes are classified by their scalars
 * alone: the same image, with less skipped.)
 *
 * An optional second input (SetGeometryConnection) is opaque geometry, ray traced with the volume as
 * the paper's caster traces its simple geometry: vtkPolyData in world space, triangulated, put once
 * in an Embree BVH (orcSceneGeometry.h). Each ray composites the volume up to its first hit, then the
 * lit surface behind: pixel = C + (1 - A) |n.l| C_surface, opaque. Surfaces have VTK's surface
 * defaults under the same headlight (ambient 0, diffuse 1, both sides lit), the point normals where
 * the data has them (else each triangle's own), and the colours of the active point scalars, else of
 * the active cell scalars, where these are unsigned char with 3 or 4 components (white otherwise;
 * the fourth is ignored: surfaces are opaque). Vertices and lines are not drawn.
 *
 * @warning Only the first component of the scalars is rendered, with a single (non-independent)
 * transfer function; clipping planes, cropping and the camera's window centre are not applied
 * (nor its clipping range unless ClipToCameraRange). Rays start at the camera position (t >= 0).
 *
 * @warning A volume one voxel thick along an axis (a single slice) renders as the slab one spacing
 * thick around it: its voxels extruded half a spacing to each side.
 *
 * @warning Non-finite scalars render, by one rule: NaN voxels are empty (a sample whose trilinear
 * stencil touches one contributes nothing), and +inf and -inf voxels take the largest and smallest
 * finite value (the ends of the transfer function's range, which is the finite range). Input with
 * infinities is copied once so clamped (float and double scalars only can hold them); the octree's
 * ranges and the image stay finite.
 *
 * @sa vtkPOctreeRayCaster vtkOctreeRayCastVolumeMapper vtkFixedPointVolumeRayCastMapper
 * vtkGPUVolumeRayCastMapper vtkVolumeProperty vtkCamera
 */
#ifndef vtkOctreeRayCaster_h
#define vtkOctreeRayCaster_h

#include "OctreeRayCastFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"
#include "vtkSmartPointer.h" // for vtkSmartPointer

#include <memory> // for std::unique_ptr
#include <string> // for std::string
#include <vector> // for std::vector

class vtkAlgorithmOutput;
class vtkCamera;
class vtkDataObject;
class vtkFieldData;
class vtkFloatArray;
class vtkMatrix4x4;
class vtkImageData;
class vtkUnsignedCharArray;
class vtkVolumeProperty;
namespace orc
{
class RayCamera;
class SceneGeometry;
struct MarchCounters;
struct ShadingModel;
}

class OCTREERAYCASTFILTERS_EXPORT vtkOctreeRayCaster : public vtkImageAlgorithm
{
public:
  static vtkOctreeRayCaster* New();
  vtkTypeMacro(vtkOctreeRayCaster, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// How a ray's samples make its pixel: vtkVolumeMapper's blend modes, with its values.
  enum BlendModes
  {
    COMPOSITE_BLEND = 0,         ///< "over", front to back (default)
    MAXIMUM_INTENSITY_BLEND = 1, ///< the transfer function at the ray's largest sample value
    MINIMUM_INTENSITY_BLEND = 2, ///< at its smallest
    AVERAGE_INTENSITY_BLEND = 3  ///< at its average (samples weighted by their intervals)
  };

  /// Pixel orders of the image, for the comparison the paper makes.
  enum PixelOrders
  {
    HILBERT = 0,
    SCANLINE = 1
  };

  ///@{
  /**
   * Size of the output image in pixels. Default 512 x 512.
   */
  vtkSetVector2Macro(ImageSize, int);
  vtkGetVector2Macro(ImageSize, int);
  ///@}

  ///@{
  /**
   * The view, with vtkCamera's meaning. If none is set, the volume is framed as
   * vtkRenderer::ResetCamera would frame it from a default camera.
   */
  virtual void SetCamera(vtkCamera*);
  vtkGetObjectMacro(Camera, vtkCamera);
  ///@}

  ///@{
  /**
   * The transfer function: colour, scalar opacity and ScalarOpacityUnitDistance of the property's
   * first component. Required.
   */
  virtual void SetVolumeProperty(vtkVolumeProperty*);
  vtkGetObjectMacro(VolumeProperty, vtkVolumeProperty);
  ///@}

  ///@{
  /**
   * The transfer function as numbers, for ParaView's properties and scripts: these edit the
   * VolumeProperty's colour and scalar opacity functions (a property is made if none is set).
   */
  void AddRGBPoint(double x, double r, double g, double b);
  void RemoveAllRGBPoints();
  void AddScalarOpacityPoint(double x, double alpha);
  void RemoveAllScalarOpacityPoints();
  void SetScalarOpacityUnitDistance(double u);
  double GetScalarOpacityUnitDistance();
  ///@}

  ///@{
  /**
   * Gradient opacity as numbers, for ParaView's properties and scripts: points (|grad s|, factor) of
   * the VolumeProperty's gradient opacity function, |grad s| in scalar units per world unit. Adding
   * the first point sets a function (so that gradient opacity applies); removing them all unsets
   * it, and opacity no longer depends on the gradient.
   */
  void AddGradientOpacityPoint(double magnitude, double factor);
  void RemoveAllGradientOpacityPoints();
  ///@}

  ///@{
  /**
   * Lighting as numbers, for ParaView's properties and scripts: these edit the VolumeProperty's
   * Shade, Ambient, Diffuse, Specular and SpecularPower (a property is made if none is set). With
   * Shade on, samples are lit by a white headlight: colour = (Ka + Kd |n.l|) C + Ks |n.l|^P, n the
   * normal of the trilinear field in world space (orcShading.h).
   */
  void SetShade(int shade);
  int GetShade();
  void SetAmbient(double ka);
  void SetDiffuse(double kd);
  void SetSpecular(double ks);
  void SetSpecularPower(double p);
  ///@}

  ///@{
  /**
   * The view as numbers, for ParaView's properties and scripts: these edit the Camera (one is made
   * if none is set). With AutoCamera on, the volume is framed as vtkRenderer::ResetCamera frames it,
   * from the camera's direction, whatever the camera's position. Default off.
   */
  void SetCameraPosition(double x, double y, double z);
  void SetCameraFocalPoint(double x, double y, double z);
  void SetCameraViewUp(double x, double y, double z);
  void SetCameraViewAngle(double degrees);
  void SetCameraParallelProjection(int parallel);
  void SetCameraParallelScale(double scale);
  void SetCameraClippingRange(double nearDistance, double farDistance); // see ClipToCameraRange
  vtkSetMacro(AutoCamera, bool);
  vtkGetMacro(AutoCamera, bool);
  vtkBooleanMacro(AutoCamera, bool);
  ///@}

  ///@{
  /**
   * Honour the camera's clipping range: rays begin at its near plane and end at its far plane, as
   * OpenGL clips a scene. Off by default (rays run from the eye, through all of the volume), since a
   * camera set up only to frame a volume seldom has a meaningful range; vtkOctreeRayCastVolumeMapper
   * turns it on, so that the volume is clipped as the renderer's geometry is.
   */
  vtkSetMacro(ClipToCameraRange, bool);
  vtkGetMacro(ClipToCameraRange, bool);
  vtkBooleanMacro(ClipToCameraRange, bool);
  ///@}

  ///@{
  /**
   * Distance between samples along a ray, in world units. 0 (the default) takes half the smallest
   * voxel spacing.
   */
  vtkSetClampMacro(SampleDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SampleDistance, double);
  ///@}

  ///@{
  /**
   * Edge of an octree leaf in cells (the paper's K); 0 turns the octree off. Default 8, the paper's
   * best.
   */
  vtkSetClampMacro(LeafSize, int, 0, VTK_INT_MAX);
  vtkGetMacro(LeafSize, int);
  ///@}

  ///@{
  /**
   * Early ray termination: a ray stops once its opacity reaches the threshold. Default on, at
   * 1 - 1/512, where what is left of a ray can change a pixel by less than half a level of 255.
   */
  vtkSetMacro(EarlyRayTermination, bool);
  vtkGetMacro(EarlyRayTermination, bool);
  vtkBooleanMacro(EarlyRayTermination, bool);
  vtkSetClampMacro(EarlyRayTerminationThreshold, double, 0.0, 1.0);
  vtkGetMacro(EarlyRayTerminationThreshold, double);
  ///@}

  ///@{
  /**
   * Preintegrated classification (Engel, Kraus and Ertl 2001), for the composite blend mode: each
   * interval of one step between two points of a ray is integrated whole, from the scalars at its two
   * ends, instead of sampled at its middle, so that a coarse step keeps features of the transfer
   * function that lie between its samples (orc::TransferFunctionTable::Preintegrate). The image
   * converges to the same continuous integral as point sampling, and faster. Default off.
   * @warning Intervals are integrated one at a time, not in SIMD lanes. With shading or gradient
   * opacity, an interval is lit and weighted at its middle; the octree then classifies nodes by their
   * scalars only. On several ranks (vtkPOctreeRayCaster) every brick with a value is visible.
   */
  vtkSetMacro(PreIntegration, bool);
  vtkGetMacro(PreIntegration, bool);
  vtkBooleanMacro(PreIntegration, bool);
  ///@}

  ///@{
  /**
   * Render to an error bound instead of at one step: when positive, the largest error E wanted in
   * any channel of the premultiplied RGBA result (0-1 scale), which then replaces SampleDistance for
   * the composite blend mode. Each leaf of the octree is marched at its own step, from 1/16 to 8
   * voxels in steps of sqrt(2), chosen from the leaf's value range, the field's largest voxel
   * differences in it and the transfer function's variation over that range (orc::NodeSteps:
   * long steps through smooth or transparent parts, short ones at edges, longer behind what has
   * absorbed light), and each run of leaves of one step is marched as a segment of its own
   * (orc::NodeStepMarcher). The early termination counts against E: its opacity is lowered to
   * 1 - E/16 where it is above. Default 0: off.
   * @warning The bound is an estimate, not a proof; orc::NodeSteps says how it is derived and where
   * it can fail, and the README what it measured on real data (it held on the CT head and chest, but
   * a uniform step chosen with a reference to just meet the same bound was faster). It needs the
   * octree (LeafSize > 0) and does not combine with PreIntegration (each an error);
   * the intensity projections use SampleDistance.
   */
  vtkSetClampMacro(MaximumError, double, 0.0, 1.0);
  vtkGetMacro(MaximumError, double);
  ///@}

  ///@{
  /**
   * Colour behind the volume, composited into the unsigned char image (not into "RGBA").
   * Default black.
   */
  vtkSetVector3Macro(Background, double);
  vtkGetVector3Macro(Background, double);
  ///@}

  ///@{
  /**
   * Also output the float array "RGBA" of raw compositing results. Default off.
   */
  vtkSetMacro(FloatOutput, bool);
  vtkGetMacro(FloatOutput, bool);
  vtkBooleanMacro(FloatOutput, bool);
  ///@}

  ///@{
  /**
   * Entries of the tabulated transfer function over the scalar range. Default 4096.
   */
  vtkSetClampMacro(TransferFunctionTableSize, int, 2, 1 << 24);
  vtkGetMacro(TransferFunctionTableSize, int);
  ///@}

  ///@{
  /**
   * Worker threads of this filter's renders (a vtkSMPTools::LocalScope); 0 (the default) uses
   * vtkSMPTools' own setting.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 4096);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * Pixels per task: the length of the pieces the pixel order is cut into. Default 256.
   */
  vtkSetClampMacro(SegmentLength, int, 1, VTK_INT_MAX);
  vtkGetMacro(SegmentLength, int);
  ///@}

  ///@{
  /**
   * How a ray's samples make its pixel, as vtkVolumeMapper's blend modes (values included): compositing
   * (default), or the maximum, minimum or average intensity projection. A projection reads the
   * transfer function once, at the ray's value, with its opacity as given (uncorrected for the
   * step), and is not lit. The octree skips, for the maximum (minimum), nodes whose maximum
   * (minimum) cannot raise (lower) the ray's value, and stops a ray holding the volume's extreme;
   * the average takes every sample.
   */
  vtkSetClampMacro(BlendMode, int, COMPOSITE_BLEND, AVERAGE_INTENSITY_BLEND);
  vtkGetMacro(BlendMode, int);
  void SetBlendModeToComposite() { this->SetBlendMode(COMPOSITE_BLEND); }
  void SetBlendModeToMaximumIntensity() { this->SetBlendMode(MAXIMUM_INTENSITY_BLEND); }
  void SetBlendModeToMinimumIntensity() { this->SetBlendMode(MINIMUM_INTENSITY_BLEND); }
  void SetBlendModeToAverageIntensity() { this->SetBlendMode(AVERAGE_INTENSITY_BLEND); }
  ///@}

  ///@{
  /**
   * Order in which pixels are visited: HILBERT (default) or SCANLINE.
   */
  vtkSetClampMacro(PixelOrder, int, HILBERT, SCANLINE);
  vtkGetMacro(PixelOrder, int);
  void SetPixelOrderToHilbert() { this->SetPixelOrder(HILBERT); }
  void SetPixelOrderToScanline() { this->SetPixelOrder(SCANLINE); }
  ///@}

  /**
   * Frame the bounds (xmin, xmax, ymin, ymax, zmin, zmax) for an image of the given aspect
   * (width / height) as vtkRenderer::ResetCamera does: focal point at the centre, the bounding
   * sphere filling the view along the camera's current view-plane normal.
   */
  static void ResetCamera(vtkCamera* camera, const double bounds[6], double aspect);

  /**
   * World bounds of an image: the box around its eight corners, direction matrix included.
   */
  static void ComputeWorldBounds(vtkImageData* image, double bounds[6]);
  static void ComputeWorldBounds(vtkImageData* image, const int extent[6], double bounds[6]);

  ///@{
  /**
   * Where each pixel's ray stops, as at an opaque surface drawn there: one float per pixel (row 0 at
   * the bottom), a world distance along the ray (from the eye, or from the image plane for a parallel
   * projection); +inf where it does not. vtkOctreeRayCastVolumeMapper sets it from the z-buffer.
   * Default none.
   */
  virtual void SetRayEnds(vtkFloatArray*);
  vtkGetObjectMacro(RayEnds, vtkFloatArray);
  ///@}

  ///@{
  /**
   * Where the volume sits in the world: a 4x4 affine matrix applied to the input's physical
   * coordinates, as vtkProp3D::GetMatrix places a vtkVolume (rotations, translations and any
   * scales, uniform or not, shears included). The camera, distances (sample distance, unit
   * distance, RayEnds) and the light are in the world; the gradient's normal follows the matrix's
   * inverse transpose. Null (the default): the identity.
   */
  virtual void SetVolumeMatrix(vtkMatrix4x4*);
  vtkGetObjectMacro(VolumeMatrix, vtkMatrix4x4);
  ///@}

  ///@{
  /**
   * The opaque geometry rendered with the volume: vtkPolyData on input port 1 (optional), whole on
   * every rank. Its polygons and strips are triangulated; its Embree scene is rebuilt only when the
   * data changes.
   */
  void SetGeometryConnection(vtkAlgorithmOutput* geometry);
  void SetGeometryData(vtkDataObject* geometry);
  ///@}

  /// The camera the last render used (the set one, or the framed default).
  vtkCamera* GetLastCamera();

  /// How many processes render together: 1 here; vtkPOctreeRayCaster's ranks.
  virtual int GetNumberOfRanks() { return 1; }

  vtkMTimeType GetMTime() override;

protected:
  vtkOctreeRayCaster();
  ~vtkOctreeRayCaster() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int ImageSize[2];
  vtkCamera* Camera;
  vtkVolumeProperty* VolumeProperty;
  double SampleDistance;
  int LeafSize;
  bool EarlyRayTermination;
  double EarlyRayTerminationThreshold;
  bool PreIntegration;
  double MaximumError;
  double Background[3];
  bool FloatOutput;
  int TransferFunctionTableSize;
  int NumberOfThreads;
  int SegmentLength;
  int PixelOrder;
  int BlendMode;
  bool AutoCamera;
  bool ClipToCameraRange;
  vtkMatrix4x4* VolumeMatrix;
  vtkFloatArray* RayEnds;

public:
  // Opaque to users (vtkOctreeRayCasterInternals.h); named here so that helper templates and the
  // parallel subclass can take them.
  struct OctreeKey; // what a built octree was built from
  struct TableKey;  // what a tabulated transfer function was tabulated from
  struct Internals; // what persists between renders: octree, tables, pixel order
  struct Setup;     // the checked input and settings of one render
  struct Frame;     // what one render builds and hands from stage to stage

protected:
  ///@{
  /**
   * The serial/parallel seam: the steps of a render that depend on how many processes render
   * together. Here one process renders all of the volume; vtkPOctreeRayCaster (OctreeRayCast::Parallel)
   * overrides them for several ranks and the paper's distributed shared buffer, as vtkPProbeFilter
   * extends vtkProbeFilter.
   */
  /// Set up the processes for this render (frame.SeveralRanks); false, with an error, to stop.
  virtual bool PrepareRanks(Frame& frame);
  /// Once this process checked its input (`problem`, or empty): agree on one volume and one range,
  /// or stop every process; false with the problem.
  virtual bool AgreeOnInput(Frame& frame, std::string& problem);
  /// Whether any process failed, given whether this one did: every process gets the same answer.
  virtual bool AnyRankFailed(Frame& frame, bool failedHere);
  /// Check the frame's input and settings (CheckInput); the problem found, or an empty string.
  virtual std::string CheckFrameInput(Frame& frame, vtkInformationVector** inputVector);
  /// The extent this process asks its input for (an inclusive extent within `whole`): all of it here.
  virtual void ChoosePiece(const int whole[6], int piece[6]);
  /// What the volume's build depends on besides the array, its dimensions, piece and leaf size.
  virtual void DescribeVolumeBuild(const Frame& frame, std::vector<double>& key);
  /// Build what the march reads of the volume: here the min-max octree over all of it.
  virtual bool BuildVolume(Frame& frame, std::string& problem);
  /// With MaximumError: the octree leaves' slopes (orc::NodeSteps) from the voxels held here.
  virtual void ComputeLeafSlopes(Frame& frame);
  /// Once the volume is built: let go of the input's voxels if the march no longer reads them.
  /// Here it reads them: nothing is released.
  virtual void ReleaseBuiltInput(Frame& frame);
  /// Classify what the build made besides the octree (once the octree is classified).
  virtual void ClassifyVolume(Frame& frame);
  /// March every task of the frame's job (this process's share); the problem, or empty.
  virtual std::string MarchTasks(Frame& frame, bool& aborted);
  /// Put the image and the statistics together; true where the output holds the image.
  virtual bool GatherRanks(Frame& frame, orc::MarchCounters& total, std::vector<double>& perRank);
  /// Add what only several processes report to the output's field data.
  virtual void ReportRankStatistics(const Frame& frame, const std::vector<double>& perRank, vtkFieldData* fd);
  ///@}

  std::unique_ptr<Internals> Internal;

private:
  vtkOctreeRayCaster(const vtkOctreeRayCaster&) = delete;
  void operator=(const vtkOctreeRayCaster&) = delete;

  vtkCamera* EditableCamera();
  vtkVolumeProperty* EditableProperty();

  /// The render itself, in the thread scope RequestData sets up: the stages below, in order.
  int Render(vtkInformationVector** inputVector, vtkInformationVector* outputVector);
  /// Check the input and settings, and agree across the ranks; false (with an error) to stop.
  bool CheckAndAgree(vtkInformationVector** inputVector, Frame& frame);
  /**
   * A volume one voxel thick along an axis renders as a slab one spacing thick: the slice's voxels
   * extruded half a spacing to each side (a copy with two voxels along each such axis, made once per
   * input), so that every sample across the slab has the slice's value.
   */
  void ExtrudeThinAxes(Frame& frame);
  /// The octree, or on several ranks the shared buffer of bricks, when the volume changed.
  bool PrepareVolume(Frame& frame);
  /// Whether the octree's nodes bound their gradient magnitude (gradient opacity, one process).
  bool NodesBoundGradients(const Frame& frame) const;
  /// The transfer function's tables, and the nodes' and bricks' states, when it changed.
  void PrepareClassification(Frame& frame);
  /// The view, the pixel order and its tasks, the march's settings, the geometry, the outputs.
  bool SetUpFrame(vtkInformationVector** inputVector, Frame& frame);
  /// With MaximumError: each leaf's step (orc::NodeSteps), when the classification, error or matrix changed.
  void ChooseNodeSteps(Frame& frame);
  /// The part of SetUpFrame that makes the pixel job and its outputs.
  void SetUpJob(Frame& frame, const orc::SceneGeometry* geometry);
  /// March every task (this rank's share, on several); false (with an error) if a rank failed.
  bool MarchFrame(Frame& frame);
  /// Gather the image and the statistics (several ranks), and fill the output: the three below.
  void GatherAndReport(Frame& frame, vtkImageData* output);
  void FillImage(Frame& frame, bool holdsImage, vtkImageData* output);
  void ReportStatistics(const Frame& frame, const orc::MarchCounters& total,
    const std::vector<double>& perRank, vtkFieldData* fieldData);
  /// Check the input and settings; the problem found, or an empty string. The four steps below.
  std::string CheckInput(vtkImageData* input, vtkInformationVector** inputVector, Setup& setup);
  /// The array to render (point scalars, one component), and the extents of volume and piece.
  std::string FindScalars(vtkImageData* input, vtkInformationVector** inputVector, Setup& setup);
  /// The finite scalar range (infinities noted), which the table must be able to span.
  static std::string CheckRange(Setup& setup);
  /// Point the setup at a copy of its scalars with +inf and -inf set to the range's ends.
  void ClampInfinities(Setup& setup);
  void TabulateTransferFunction(const double range[2], double step, double unitDistance);
  bool SetUpRays(vtkImageData* input, const int wholeExtent[6], orc::RayCamera& rays);
  /// The input's index-to-world map (linear part) and world origin, VolumeMatrix included.
  void ComputeIndexToWorld(
    vtkImageData* input, const int wholeExtent[6], double indexToWorld[9], double worldOrigin[3]);
  /// The geometry of input port 1 in its Embree scene (built when it changed): an empty problem
  /// and null if there is none.
  const orc::SceneGeometry* SetUpGeometry(vtkInformationVector** inputVector, std::string& problem);
  /// The property's lighting, under a headlight of the view.
  void SetUpShading(const orc::RayCamera& rays, orc::ShadingModel& shading);

protected:
  vtkSmartPointer<vtkUnsignedCharArray> CompositeOverBackground(vtkFloatArray* rgba);
  /// The image size, the ray ends, the property and its unit distance.
  std::string CheckSettings(Setup& setup);
  /// Origin, spacing and direction (CheckGeometry), and the sample distance (with no scalars, as
  /// for a released piece, the type and voxels are left as they are).
  std::string CheckPlacementAndStep(vtkImageData* input, Setup& setup);
  /// Whether the property's gradient opacity applies (it has one, and it is not disabled).
  static bool UsesGradientOpacity(vtkVolumeProperty* property);
};

#endif
