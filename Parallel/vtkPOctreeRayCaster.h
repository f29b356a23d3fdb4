// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkPOctreeRayCaster
 * @brief   vtkOctreeRayCaster on several MPI ranks, over the paper's distributed shared buffer
 *
 * vtkPOctreeRayCaster renders what vtkOctreeRayCaster renders, bit for bit, with the ranks of a
 * vtkMPIController together, as sections 2.2-2.5 of Yu, Li and Liu ("Parallel volume rendering
 * algorithm for distributed computing environment", Journal of Software, 1997) describe:
 *  1. each rank reads one piece of the volume (the extent translator's block split, ComputePieceExtent);
 *  2. the volume is cut into bricks of BrickSize^3 cells owned round-robin by the ranks, built from
 *     the pieces, and the min-max octree is combined from every rank's bricks;
 *  3. the image's Hilbert-curve tasks go to the ranks by Schedule (by default one run of the curve
 *     per rank, then stolen by idle ranks; the paper's round-robin, then stolen, with
 *     INTERLEAVED_STEALING), taken backwards every other frame; after a first frame the runs are cut
 *     where they hold equal parts of the tasks' march times in the frame before, not equal counts;
 *     a rank fetches the remote bricks its rays reach by message into an LRU cache of
 *     CacheFraction of the volume (a ray that reaches a brick not held parks there and goes on,
 *     exactly, once it has come: so bricks behind what stops the rays never move; what a task's rays
 *     read in the frame before is asked for first, and for the next task while one is marched), and
 *     answers the others' requests while it works;
 *  4. every pixel is computed by one rank, and the lit pixels are gathered to rank 0 (or to all).
 * With HostSharing, the ranks of one host keep their bricks in one MPI shared-memory window and fetch
 * only bricks owned on other hosts.
 *
 * Releasing the piece: when the input's producer has its ReleaseDataFlag on (orc-render sets it on
 * its reader under several ranks), each rank lets its piece go as soon as its bricks are built,
 * before the march, so that it never holds the piece beside the cache. In the frames that follow it
 * asks the input for an empty extent (the reader then reads nothing) for as long as the bricks would
 * be built the same: the same pipeline MTime upstream, whole extent, LeafSize, BrickSize, apron
 * (shading or gradient opacity), CacheFraction and HostSharing. A change to any of them reads the
 * piece again and rebuilds the bricks.
 *
 * With one process (no controller, or one of a single process) it is vtkOctreeRayCaster.
 *
 * The output's field data adds, with several ranks, Bricks, CacheBudgetBytes, PerRank_<statistic>
 * (one tuple per rank: tasks_done, steals, bricks_fetched, bytes_received, cache_hits, cache_misses,
 * busy_seconds, idle_seconds, peak_brick_bytes, cpu_seconds split into cpu_planning_seconds,
 * cpu_march_seconds, cpu_serving_seconds and cpu_waiting_seconds, peak_resident_bytes, ...) and
 * Total_<statistic> where every rank's row is there.
 *
 * @warning Every rank must execute the filter, with the same input, camera and settings: a render is
 * collective. A problem on one rank (bad input, a failed render) stops every rank with an error.
 *
 * @warning With the producer's ReleaseDataFlag on, its output holds no voxels after a render on
 * several ranks (as VTK's release of data means): another consumer of it makes it read them again.
 *
 * @sa vtkOctreeRayCaster vtkMPIController vtkExtentTranslator
 */
#ifndef vtkPOctreeRayCaster_h
#define vtkPOctreeRayCaster_h

#include "OctreeRayCastParallelModule.h" // for export macro
#include "vtkOctreeRayCaster.h"

#include <memory> // for std::unique_ptr

class vtkMPIController;
class vtkMultiProcessController;

class OCTREERAYCASTPARALLEL_EXPORT vtkPOctreeRayCaster : public vtkOctreeRayCaster
{
public:
  static vtkPOctreeRayCaster* New();
  vtkTypeMacro(vtkPOctreeRayCaster, vtkOctreeRayCaster);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// How tasks go to ranks (the paper's section 2.3).
  enum Schedules
  {
    CONTIGUOUS = 0,          ///< static: one equal run of the curve per rank
    INTERLEAVED = 1,         ///< static: task t to rank t mod N (round-robin)
    STEALING = 2,            ///< contiguous, then idle ranks steal from busy ones (default)
    INTERLEAVED_STEALING = 3 ///< round-robin, then stealing: the paper's best
  };

  ///@{
  /**
   * The ranks to render with. Default: vtkMultiProcessController::GetGlobalController(). With more
   * than one process it must be a vtkMPIController; the filter splits a private controller from it
   * (collectively, on its first render) and never uses the given one for point-to-point messages.
   */
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);
  ///@}

  ///@{
  /**
   * Edge of a brick in cells, for the distributed shared buffer (one more voxel of apron is stored).
   * Default 32.
   */
  vtkSetClampMacro(BrickSize, int, 1, VTK_INT_MAX);
  vtkGetMacro(BrickSize, int);
  ///@}

  ///@{
  /**
   * Size of each rank's cache of remote bricks, as a fraction of the volume's bytes. Default 0.2,
   * the paper's setting. It must hold at least the largest brick.
   */
  vtkSetClampMacro(CacheFraction, double, 0.0, 1.0);
  vtkGetMacro(CacheFraction, double);
  ///@}

  ///@{
  /**
   * Host sharing (default on): the ranks on one host (node) keep their bricks in one MPI
   * shared-memory window, so that each brick is held once per host and none travels between ranks
   * of one host; only bricks owned on other hosts are fetched into the cache. Off, every rank holds
   * only its own bricks and fetches all others by message, as in the paper. The image is the same
   * either way. It must be the same on every rank (if any rank has it off, no rank shares).
   */
  vtkSetMacro(HostSharing, bool);
  vtkGetMacro(HostSharing, bool);
  vtkBooleanMacro(HostSharing, bool);
  ///@}

  ///@{
  /**
   * How image tasks go to ranks: CONTIGUOUS, INTERLEAVED, STEALING (default) or INTERLEAVED_STEALING.
   * STEALING gives each rank one run of the Hilbert curve, so that its rays stay behind one part of
   * the image and read the same bricks frame after frame (its cache holds them), and idle ranks
   * steal. The runs of CONTIGUOUS and STEALING hold equal counts of tasks in a first frame and, in
   * the frames after it (the same image size, PixelOrder and SegmentLength), equal parts of the time
   * the previous frame's tasks took to march, the same on every rank (orc::TaskQueue), so that the
   * ranks finish together with little to steal. The paper's INTERLEAVED_STEALING spreads each rank's tasks over the whole image, which
   * balances before any stealing but makes every rank read most of the volume (docs/benchmarks).
   */
  vtkSetClampMacro(Schedule, int, CONTIGUOUS, INTERLEAVED_STEALING);
  vtkGetMacro(Schedule, int);
  ///@}

  ///@{
  /**
   * With several ranks the image and the statistics of all ranks are gathered to rank 0; the other
   * ranks output an empty image and their own statistics, unless GatherToAll is on. Default off.
   */
  vtkSetMacro(GatherToAll, bool);
  vtkGetMacro(GatherToAll, bool);
  vtkBooleanMacro(GatherToAll, bool);
  ///@}

  /**
   * The piece of `whole` (an inclusive extent) that rank `rank` of `ranks` asks its input for: the
   * extent translator's block split. A program that reads the input itself before rendering (as
   * orc-render does, for the scalar range) asks for this extent, so that the render reuses it.
   */
  static void ComputePieceExtent(int rank, int ranks, const int whole[6], int piece[6]);

  /// The controller's processes (1 without one).
  int GetNumberOfRanks() override;


protected:
  vtkPOctreeRayCaster();
  ~vtkPOctreeRayCaster() override;

  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool PrepareRanks(Frame& frame) override;
  bool AgreeOnInput(Frame& frame, std::string& problem) override;
  bool AnyRankFailed(Frame& frame, bool failedHere) override;
  std::string CheckFrameInput(Frame& frame, vtkInformationVector** inputVector) override;
  void ChoosePiece(const int whole[6], int piece[6]) override;
  void DescribeVolumeBuild(const Frame& frame, std::vector<double>& key) override;
  bool BuildVolume(Frame& frame, std::string& problem) override;
  void ReleaseBuiltInput(Frame& frame) override;
  void ComputeLeafSlopes(Frame& frame) override;
  void ClassifyVolume(Frame& frame) override;
  std::string MarchTasks(Frame& frame, bool& aborted) override;
  bool GatherRanks(Frame& frame, orc::MarchCounters& total, std::vector<double>& perRank) override;
  void ReportRankStatistics(
    const Frame& frame, const std::vector<double>& perRank, vtkFieldData* fd) override;

  vtkMultiProcessController* Controller;
  int BrickSize;
  double CacheFraction;
  bool HostSharing;
  int Schedule;
  bool GatherToAll;

private:
  long long RankFrames = 0; // frames marched on several ranks: their parity is the tasks' direction

  vtkPOctreeRayCaster(const vtkPOctreeRayCaster&) = delete;
  void operator=(const vtkPOctreeRayCaster&) = delete;

  /// The private controller of the ranks (split collectively once), or null for one process.
  vtkMPIController* RankController();
  /// The bricks' apron (1 with shading or gradient opacity) and what else their build depends on.
  int BrickApron();
  std::vector<double> DescribeBricks();
  /// Whether the bricks were built from a piece since released, and would be built the same now:
  /// then the input is asked for no voxels.
  bool BricksStandForThePiece(vtkInformation* inputInformation);
  /// Without FloatOutput: the lit pixels as bytes over the background; the bytes this rank sent.
  double GatherLitPixelBytes(Frame& frame, bool holdsImage);

  struct ReleasedPiece; // what is kept of a piece released after the bricks were built from it
  struct RankInternals; // the private controller, the shared buffer, this render's rank statistics
  std::unique_ptr<RankInternals> Ranks;
};

#endif
