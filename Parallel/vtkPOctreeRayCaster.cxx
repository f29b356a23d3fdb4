// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "vtkPOctreeRayCaster.h"

#include "orcBrickExchange.h"
#include "orcRankLoop.h"
#include "orcSharedBuffer.h"
#include "orcTaskQueue.h"
#include "vtkOctreeRayCasterInternals.h"

#include "vtkCommunicator.h"
#include "vtkDataArray.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkDoubleArray.h"
#include "vtkExtentTranslator.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMPIController.h"
#include "vtkMultiProcessController.h"
#include "vtkObjectFactory.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkPOctreeRayCaster);
vtkCxxSetObjectMacro(vtkPOctreeRayCaster, Controller, vtkMultiProcessController);

namespace
{

/**
 * Put the image together on rank 0 (or on every rank): every pixel was computed by exactly one rank,
 * so each sends the pixels it lit among those it computed, and the gatherers `clear` their `image`
 * (to what an unlit pixel shows) and write them in, bit for bit. A rank's results `rgba` are held by
 * position in the job's order (PixelJob::ResultByPosition), and its lit pixels lie in runs of
 * consecutive positions within its tasks (a task is a stretch of the Hilbert curve): it sends each
 * run as its first position and length, then four values per pixel that `convert` makes from the
 * RGBA (the RGBA itself, or its bytes over the background); every rank has the job's order, which
 * maps positions to pixels. Pixels that stay 0 do not travel, nor does an index per pixel. A rank
 * reads only the pixels it computed, so the RGBA need not be cleared first. Collective; returns the
 * bytes this rank sent.
 */
template <typename V, typename Convert, typename Clear>
double GatherLitPixels(vtkMPIController* ranks, const float* rgba, const orc::PixelJob& job,
  const std::vector<std::int64_t>& marchedTasks, bool toAll, V* image, const Convert& convert,
  const Clear& clear)
{
  std::vector<long long> runs; // pairs: a run's first position and its length
  std::vector<V> values;
  const auto lit = [&](std::size_t k) {
    const float* px = rgba + 4 * k;
    return px[0] != 0.0f || px[1] != 0.0f || px[2] != 0.0f || px[3] != 0.0f;
  };
  for (const std::int64_t task : marchedTasks)
  {
    const std::size_t end = job.TaskEnd(task);
    for (std::size_t k = job.TaskBegin(task); k < end;)
    {
      if (!lit(k))
      {
        ++k;
        continue;
      }
      const std::size_t first = k;
      for (; k < end && lit(k); ++k)
      {
        values.resize(values.size() + 4);
        convert(rgba + 4 * k, &values[values.size() - 4]);
      }
      runs.push_back(static_cast<long long>(first));
      runs.push_back(static_cast<long long>(k - first));
    }
  }
  const int count = ranks->GetNumberOfProcesses();
  const long long mine[2] = { static_cast<long long>(runs.size()), static_cast<long long>(values.size()) };
  std::vector<long long> sizes(2 * static_cast<std::size_t>(count));
  if (toAll)
  {
    ranks->AllGather(mine, sizes.data(), 2);
  }
  else
  {
    ranks->Gather(mine, sizes.data(), 2, 0);
  }
  std::vector<vtkIdType> runLengths(count), runOffsets(count), valueLengths(count), valueOffsets(count);
  vtkIdType totalRuns = 0, totalValues = 0;
  for (int r = 0; r < count; ++r)
  {
    runLengths[r] = static_cast<vtkIdType>(sizes[2 * r]);
    runOffsets[r] = totalRuns;
    totalRuns += runLengths[r];
    valueLengths[r] = static_cast<vtkIdType>(sizes[2 * r + 1]);
    valueOffsets[r] = totalValues;
    totalValues += valueLengths[r];
  }
  const bool gathers = toAll || ranks->GetLocalProcessId() == 0;
  std::vector<long long> allRuns(gathers ? static_cast<std::size_t>(totalRuns) : 0);
  std::vector<V> allValues(gathers ? static_cast<std::size_t>(totalValues) : 0);
  const vtkIdType myRuns = static_cast<vtkIdType>(runs.size()), myValues = static_cast<vtkIdType>(values.size());
  if (toAll)
  {
    ranks->AllGatherV(runs.data(), allRuns.data(), myRuns, runLengths.data(), runOffsets.data());
    ranks->AllGatherV(values.data(), allValues.data(), myValues, valueLengths.data(), valueOffsets.data());
  }
  else
  {
    ranks->GatherV(runs.data(), allRuns.data(), myRuns, runLengths.data(), runOffsets.data(), 0);
    ranks->GatherV(values.data(), allValues.data(), myValues, valueLengths.data(), valueOffsets.data(), 0);
  }
  if (gathers)
  {
    clear(image);
  }
  // The ranks' runs and values come in the same order: each run takes the next values.
  const V* next = allValues.data();
  for (std::size_t r = 0; r + 1 < allRuns.size(); r += 2)
  {
    for (long long k = allRuns[r]; k < allRuns[r] + allRuns[r + 1]; ++k, next += 4)
    {
      std::copy(next, next + 4, image + 4 * static_cast<std::size_t>(job.Order[k]));
    }
  }
  return static_cast<double>(runs.size() * sizeof(long long) + values.size() * sizeof(V));
}

/**
 * Every rank checked its own input; now all agree: same volume size and type everywhere, and no
 * rank failed. The scalar range becomes the range over all ranks.
 */
bool AgreeAcrossRanks(vtkMPIController* ranks, vtkOctreeRayCaster::Setup& setup, std::string& problem)
{
  const double failed = problem.empty() ? 0.0 : 1.0;
  double mine[7] = { failed, double(setup.Dims[0]), double(setup.Dims[1]), double(setup.Dims[2]),
    double(setup.DataType), -setup.Range[0], setup.Range[1] };
  double most[7], least[7];
  ranks->AllReduce(mine, most, 7, vtkCommunicator::MAX_OP);
  ranks->AllReduce(mine, least, 7, vtkCommunicator::MIN_OP);
  if (most[0] > 0.0)
  {
    if (problem.empty())
    {
      problem = "Another rank could not render (see its error); no rank renders.";
    }
    return false;
  }
  for (int k = 1; k < 5; ++k)
  {
    if (most[k] != least[k])
    {
      problem = "The ranks were given different volumes (dimensions or scalar type differ).";
      return false;
    }
  }
  setup.Range[0] = -most[5];
  setup.Range[1] = most[6];
  return true;
}

/// The leaves' largest voxel differences (orc::NodeSteps) from this rank's own bricks of the shared
/// buffer (T is the voxels' type; the argument only names it).
template <typename T>
void AccumulateBrickSlopes(
  orc::NodeSteps& steps, const orc::MinMaxOctree& octree, orc::SharedBuffer& buffer, T*)
{
  for (int b = 0; b < buffer.Layout.GetNumberOfBricks(); ++b)
  {
    if (buffer.Store.IsOwn(b))
    {
      int slot[6]; // stored over its slot; only the voxels inside the volume are read
      buffer.Layout.SlotBox(b, slot);
      const T* voxels = reinterpret_cast<const T*>(buffer.Store.Find(b));
      steps.AccumulateSlopes(voxels, slot, 0, octree.GetLevel(0).Dims[2]);
    }
  }
}

} // namespace

/**
 * A piece of the input let go of once the bricks were built from it (ReleaseBuiltInput): what the
 * frames after need of it, and what it was read from, so that they ask for it again only when the
 * bricks would change.
 */
struct vtkPOctreeRayCaster::ReleasedPiece
{
  bool Valid = false;
  Setup In; // as checked, extruded and agreed on; no scalars
  vtkSmartPointer<vtkImageData> Placement; // the input's extent, origin, spacing and direction; no data
  int WholeExtent[6] = { 0, -1, 0, -1, 0, -1 }; // the input's, as its producer gave it
  vtkMTimeType UpstreamTime = 0;                 // the producer's pipeline MTime then
  int LeafSize = 0;
  std::vector<double> Bricks; // DescribeBricks() then
};

/// What the ranks keep between renders, and this render's statistics.
struct vtkPOctreeRayCaster::RankInternals
{
  ReleasedPiece Released;
  vtkSmartPointer<vtkMultiProcessController> Ranks; // private, split from RanksOf
  vtkMultiProcessController* RanksOf = nullptr;
  vtkMPIController* Current = nullptr; // this render's ranks; null: one process
  orc::SharedBuffer Buffer;
  orc::RankStatistics Mine; // this rank's statistics of this render
  std::vector<std::int64_t> MarchedTasks; // the tasks this rank marched in this render
  // Each task's march time in the last render on several ranks (ns, the same on every rank), which
  // the next one's contiguous shares follow; kept for one image size, pixel order and task length.
  std::vector<std::int64_t> TaskCosts;
  int TaskCostsOf[4] = { 0, 0, -1, 0 }; // width, height, pixel order, segment length
  std::vector<std::int64_t> TaskNanoseconds; // this render's, for this rank's tasks
  // By task, the remote bricks this rank's rays read when it last marched it (orc::RunRankLoop asks
  // for them first); kept for one image size, pixel order and task length, and one set of bricks.
  std::vector<orc::TaskReads> TaskReads;
};

//------------------------------------------------------------------------------
vtkPOctreeRayCaster::vtkPOctreeRayCaster()
  : Controller(nullptr)
  , BrickSize(32)
  , CacheFraction(0.2)
  , HostSharing(true)
  , Schedule(STEALING)
  , GatherToAll(false)
  , Ranks(new RankInternals)
{
  this->SetController(vtkMultiProcessController::GetGlobalController());
}

vtkPOctreeRayCaster::~vtkPOctreeRayCaster()
{
  this->SetController(nullptr);
}

//------------------------------------------------------------------------------
void vtkPOctreeRayCaster::ComputePieceExtent(int rank, int ranks, const int whole[6], int piece[6])
{
  std::copy(whole, whole + 6, piece);
  if (ranks > 1)
  {
    vtkNew<vtkExtentTranslator> translator;
    translator->PieceToExtentThreadSafe(
      rank, ranks, 0, const_cast<int*>(whole), piece, vtkExtentTranslator::BLOCK_MODE, 0);
  }
}

int vtkPOctreeRayCaster::GetNumberOfRanks()
{
  return this->Controller ? this->Controller->GetNumberOfProcesses() : 1;
}

vtkMPIController* vtkPOctreeRayCaster::RankController()
{
  RankInternals& r = *this->Ranks;
  if (this->GetNumberOfRanks() < 2)
  {
    return nullptr;
  }
  if (r.RanksOf != this->Controller)
  {
    // Collective over the given controller: every rank renders, so every rank comes here.
    r.Ranks = vtkSmartPointer<vtkMultiProcessController>::Take(
      this->Controller->PartitionController(0, this->Controller->GetLocalProcessId()));
    r.RanksOf = this->Controller;
    this->Internal->BuiltOctree = OctreeKey();
    r.Released.Valid = false;
  }
  return vtkMPIController::SafeDownCast(r.Ranks);
}

//------------------------------------------------------------------------------
// The seam: with one process each step is vtkOctreeRayCaster's; with several, the shared buffer's.
bool vtkPOctreeRayCaster::PrepareRanks(Frame& frame)
{
  RankInternals& r = *this->Ranks;
  r.Current = this->RankController();
  if (!r.Current && this->GetNumberOfRanks() > 1)
  {
    vtkErrorMacro("Rendering on " << this->GetNumberOfRanks()
                                  << " processes needs a vtkMPIController, not a "
                                  << this->Controller->GetClassName() << ".");
    return false;
  }
  if (!r.Current)
  {
    r.Buffer.Clear();
    return this->Superclass::PrepareRanks(frame);
  }
  frame.SeveralRanks = true;
  r.Mine = orc::RankStatistics();
  return true;
}

bool vtkPOctreeRayCaster::AgreeOnInput(Frame& frame, std::string& problem)
{
  return frame.SeveralRanks ? AgreeAcrossRanks(this->Ranks->Current, frame.In, problem)
                            : this->Superclass::AgreeOnInput(frame, problem);
}

bool vtkPOctreeRayCaster::AnyRankFailed(Frame& frame, bool failedHere)
{
  if (!frame.SeveralRanks)
  {
    return this->Superclass::AnyRankFailed(frame, failedHere);
  }
  int failed = failedHere ? 1 : 0, anyFailed = 0;
  this->Ranks->Current->AllReduce(&failed, &anyFailed, 1, vtkCommunicator::MAX_OP);
  return anyFailed != 0;
}

//------------------------------------------------------------------------------
// Releasing the piece: once the bricks are built, they hold all of the volume that the ranks read.
namespace
{
/// The pipeline MTime of the producer of `caster`'s volume (0 without one).
vtkMTimeType UpstreamTime(vtkAlgorithm* caster)
{
  auto* producer = vtkDemandDrivenPipeline::SafeDownCast(caster->GetInputExecutive(0, 0));
  return producer ? producer->GetPipelineMTime() : 0;
}
} // namespace

int vtkPOctreeRayCaster::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->Superclass::RequestUpdateExtent(request, inputVector, outputVector);
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (this->BricksStandForThePiece(inInfo))
  {
    // The reader then makes no voxels (and, its data released, holds none): the bricks are current.
    const int nothing[6] = { 0, -1, 0, -1, 0, -1 };
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), nothing, 6);
  }
  return 1;
}

bool vtkPOctreeRayCaster::BricksStandForThePiece(vtkInformation* inInfo)
{
  // What a new build would be built from and with is what the kept one was.
  const ReleasedPiece& released = this->Ranks->Released;
  if (!released.Valid || this->GetNumberOfRanks() < 2 || !this->VolumeProperty ||
    !inInfo->Get(vtkDemandDrivenPipeline::RELEASE_DATA()))
  {
    return false;
  }
  int whole[6];
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  return std::equal(whole, whole + 6, released.WholeExtent) &&
    UpstreamTime(this) == released.UpstreamTime && this->LeafSize == released.LeafSize &&
    this->DescribeBricks() == released.Bricks;
}

std::string vtkPOctreeRayCaster::CheckFrameInput(Frame& frame, vtkInformationVector** inputVector)
{
  const ReleasedPiece& released = this->Ranks->Released;
  if (!frame.SeveralRanks || !released.Valid || !frame.Input || frame.Input->GetNumberOfPoints() > 0)
  {
    return this->Superclass::CheckFrameInput(frame, inputVector);
  }
  // The empty extent asked for (RequestUpdateExtent): the bricks stand for the piece. The settings
  // are checked as always; the volume is what it was.
  frame.In = released.In;
  frame.Input = released.Placement;
  std::string problem = this->CheckSettings(frame.In);
  return problem.empty() ? this->CheckPlacementAndStep(frame.Input, frame.In) : problem;
}

void vtkPOctreeRayCaster::ReleaseBuiltInput(Frame& frame)
{
  // Only when the producer lets its data go (its ReleaseDataFlag): the user says nothing else reads it.
  vtkInformation* inInfo = this->GetInputInformation(0, 0);
  if (!frame.SeveralRanks || !frame.In.Voxels || !inInfo->Get(vtkDemandDrivenPipeline::RELEASE_DATA()))
  {
    return;
  }
  ReleasedPiece& released = this->Ranks->Released;
  released.In = frame.In;
  released.In.Scalars = nullptr;
  released.In.Voxels = nullptr;
  released.In.HasInfinities = false; // the bricks hold them clamped
  released.Placement = vtkSmartPointer<vtkImageData>::New();
  released.Placement->CopyStructure(frame.Input);
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), released.WholeExtent);
  released.UpstreamTime = UpstreamTime(this);
  released.LeafSize = this->LeafSize;
  released.Bricks = this->DescribeBricks();
  released.Valid = true;
  // The piece, and the copies made of it (extruded thin axes, clamped infinities).
  this->GetInputDataObject(0, 0)->ReleaseData();
  Internals& in = *this->Internal;
  in.Extruded = nullptr;
  in.ExtrudedFrom = nullptr;
  in.Clamped = nullptr;
  in.ClampedFrom = nullptr;
  // The built volume is now keyed as built from no array: so are the frames that follow.
  in.BuiltOctree.Array = nullptr;
  in.BuiltOctree.ArrayTime = 0;
  frame.In = released.In;
  frame.Input = released.Placement;
}

void vtkPOctreeRayCaster::ChoosePiece(const int whole[6], int piece[6])
{
  // Each rank reads one piece (the extent translator's split); the bricks are built from the pieces.
  const int ranks = this->GetNumberOfRanks();
  ComputePieceExtent(ranks > 1 ? this->Controller->GetLocalProcessId() : 0, ranks, whole, piece);
}

int vtkPOctreeRayCaster::BrickApron()
{
  // 1 when shaded or with gradient opacity (gradients reach past a cell), as the frame decides.
  vtkVolumeProperty* property = this->VolumeProperty;
  const bool composite = this->BlendMode == COMPOSITE_BLEND;
  return composite && (property->GetShade(0) || UsesGradientOpacity(property)) ? 1 : 0;
}

std::vector<double> vtkPOctreeRayCaster::DescribeBricks()
{
  return { static_cast<double>(this->BrickSize), static_cast<double>(this->BrickApron()),
    this->CacheFraction, this->HostSharing ? 1.0 : 0.0 };
}

void vtkPOctreeRayCaster::DescribeVolumeBuild(const Frame& frame, std::vector<double>& key)
{
  if (!frame.SeveralRanks)
  {
    this->Superclass::DescribeVolumeBuild(frame, key);
    return;
  }
  key = this->DescribeBricks();
}

bool vtkPOctreeRayCaster::BuildVolume(Frame& frame, std::string& problem)
{
  if (!frame.SeveralRanks)
  {
    return this->Superclass::BuildVolume(frame, problem);
  }
  // The bricks of the shared buffer, each rank's leaves from its own bricks, combined. Every rank
  // needs its piece for that: one that released it (ReleaseBuiltInput) asks for it again next time.
  ReleasedPiece& released = this->Ranks->Released;
  released.Valid = false;
  if (this->AnyRankFailed(frame, !frame.In.Voxels))
  {
    problem = "The bricks must be built again, but a rank had released its piece of the input (a "
              "setting or the input differs between ranks); render again.";
    return false;
  }
  const Setup& setup = frame.In;
  const int apron = this->BrickApron();
  this->Ranks->TaskReads.clear(); // new bricks: what the tasks read of the old ones says nothing
  bool built = false;
  switch (setup.DataType)
  {
    vtkTemplateMacro(built = orc::BuildSharedBuffer(this->Ranks->Buffer, this->Internal->Octree,
      this->Ranks->Current, static_cast<const VTK_TT*>(setup.Voxels), setup.Piece, setup.Dims, this->LeafSize,
      this->BrickSize, apron, this->CacheFraction, this->HostSharing, problem));
  }
  return built;
}

void vtkPOctreeRayCaster::ComputeLeafSlopes(Frame& frame)
{
  if (!frame.SeveralRanks)
  {
    this->Superclass::ComputeLeafSlopes(frame);
    return;
  }
  Internals& in = *this->Internal;
  switch (frame.In.DataType)
  {
    vtkTemplateMacro(
      AccumulateBrickSlopes(in.Steps, in.Octree, this->Ranks->Buffer, static_cast<VTK_TT*>(nullptr)));
  }
  // Every rank has its own bricks' differences: together, every cell's.
  std::vector<float>& differences = in.Steps.GetDifferences();
  const std::vector<float> mine = differences;
  this->Ranks->Current->AllReduce(
    mine.data(), differences.data(), static_cast<vtkIdType>(mine.size()), vtkCommunicator::MAX_OP);
}

void vtkPOctreeRayCaster::ClassifyVolume(Frame& frame)
{
  if (!frame.SeveralRanks)
  {
    this->Superclass::ClassifyVolume(frame);
    return;
  }
  orc::SharedBuffer& buffer = this->Ranks->Buffer;
  buffer.ClassifyBricks(this->Internal->Table);
  if (!frame.Composite || this->PreIntegration)
  {
    // A projection's value may lie where the opacity is 0, and so may an interval's end.
    buffer.ShowEveryBrick();
  }
}

std::string vtkPOctreeRayCaster::MarchTasks(Frame& frame, bool& aborted)
{
  if (!frame.SeveralRanks)
  {
    return this->Superclass::MarchTasks(frame, aborted);
  }
  // The paper's per-rank loop over the shared buffer (an abort cannot stop one rank alone).
  aborted = false;
  Internals& in = *this->Internal;
  const orc::MinMaxOctree* octree = this->LeafSize > 0 ? &in.Octree : nullptr;
  // Every other frame each rank takes its tasks backwards, so that its cache's most recent bricks
  // are those the frame needs first (orc::TaskDirection). Every rank renders every frame: the
  // count is the same on all.
  const orc::TaskDirection direction =
    this->RankFrames++ % 2 == 0 ? orc::TaskDirection::Forward : orc::TaskDirection::Backward;
  RankInternals& r = *this->Ranks;
  const int costsOf[4] = { this->ImageSize[0], this->ImageSize[1], this->PixelOrder, this->SegmentLength };
  if (!std::equal(costsOf, costsOf + 4, r.TaskCostsOf))
  {
    r.TaskCosts.clear(); // another image's tasks: no costs to follow, no bricks they read
    r.TaskReads.clear();
    std::copy(costsOf, costsOf + 4, r.TaskCostsOf);
  }
  std::string problem;
  switch (frame.In.DataType)
  {
    vtkTemplateMacro(problem = orc::RunRankLoop<VTK_TT>(this, r.Current, r.Buffer, in.Table, octree,
      frame.In.Dims, frame.Settings, frame.Job, frame.Counters,
      static_cast<orc::Schedule>(this->Schedule), direction, r.TaskCosts, r.Mine, r.MarchedTasks,
      r.TaskNanoseconds, r.TaskReads));
  }
  // Every rank comes back from the loop (it ends the same way on all), so all take part here. Each
  // task was marched by one rank: the sum is its time, exactly, on every rank.
  r.TaskCosts.resize(r.TaskNanoseconds.size());
  r.Current->AllReduce(r.TaskNanoseconds.data(), r.TaskCosts.data(),
    static_cast<vtkIdType>(r.TaskNanoseconds.size()), vtkCommunicator::SUM_OP);
  if (!problem.empty())
  {
    r.TaskCosts.clear();
  }
  return problem;
}

//------------------------------------------------------------------------------
bool vtkPOctreeRayCaster::GatherRanks(
  Frame& frame, orc::MarchCounters& total, std::vector<double>& perRank)
{
  // Every pixel was computed by exactly one rank, so each sends only the pixels it lit to the
  // gatherer(s); the statistics of every rank go to rank 0 (and the totals to the gatherers).
  if (!frame.SeveralRanks)
  {
    return this->Superclass::GatherRanks(frame, total, perRank);
  }
  vtkMPIController* ranks = this->Ranks->Current;
  orc::RankStatistics& mine = this->Ranks->Mine;
  vtkFloatArray* rgba = frame.RGBA;
  const bool holdsImage = this->GatherToAll || ranks->GetLocalProcessId() == 0;
  const vtkIdType pixels = rgba->GetNumberOfTuples();
  mine[orc::RankStatistics::ImageBytesSent] = this->FloatOutput
    ? GatherLitPixels(
        ranks, rgba->GetPointer(0), frame.Job, this->Ranks->MarchedTasks, this->GatherToAll,
        rgba->GetPointer(0), [](const float* px, float* out) { std::copy(px, px + 4, out); },
        [pixels](float* image) { std::fill(image, image + 4 * pixels, 0.0f); })
    : GatherLitPixelBytes(frame, holdsImage);
  if (this->FloatOutput && holdsImage)
  {
    frame.Image = this->CompositeOverBackground(rgba); // gathered as floats: composited here
  }
  mine[orc::RankStatistics::Rays] = static_cast<double>(total.Rays);
  mine[orc::RankStatistics::PeakResidentBytes] = orc::PeakResidentBytes();
  mine[orc::RankStatistics::Samples] = static_cast<double>(total.Samples);
  perRank.resize(orc::RankStatistics::Count * static_cast<size_t>(ranks->GetNumberOfProcesses()));
  std::vector<std::int64_t> local = { total.Rays, total.Samples, total.Segments,
    total.TransparentNodesSkipped, total.EarlyTerminations, total.SamplesClassified };
  std::vector<std::int64_t> sum(local.size());
  const vtkIdType n = static_cast<vtkIdType>(local.size());
  if (this->GatherToAll)
  {
    ranks->AllGather(mine.Data(), perRank.data(), orc::RankStatistics::Count);
    ranks->AllReduce(local.data(), sum.data(), n, vtkCommunicator::SUM_OP);
  }
  else
  {
    ranks->Gather(mine.Data(), perRank.data(), orc::RankStatistics::Count, 0);
    ranks->Reduce(local.data(), sum.data(), n, vtkCommunicator::SUM_OP, 0);
  }
  if (holdsImage)
  {
    total.Rays = sum[0];
    total.Samples = sum[1];
    total.Segments = sum[2];
    total.TransparentNodesSkipped = sum[3];
    total.EarlyTerminations = sum[4];
    total.SamplesClassified = sum[5];
  }
  else
  {
    perRank.assign(mine.Data(), mine.Data() + orc::RankStatistics::Count);
  }
  return holdsImage;
}

double vtkPOctreeRayCaster::GatherLitPixelBytes(Frame& frame, bool holdsImage)
{
  // Without float output, the ranks send their lit pixels as bytes over the background (with their
  // index, half the size of floats), and the gatherers start from the background, which the others
  // show.
  vtkFloatArray* rgba = frame.RGBA;
  const vtkIdType pixels = rgba->GetNumberOfTuples();
  unsigned char* bytes = nullptr;
  if (holdsImage)
  {
    frame.Image->SetNumberOfTuples(pixels);
    bytes = frame.Image->GetPointer(0);
  }
  const float transparent[4] = { 0, 0, 0, 0 };
  unsigned char background[4];
  orc::PixelOverBackground(transparent, this->Background, background);
  const double* colour = this->Background;
  return GatherLitPixels(
    this->Ranks->Current, rgba->GetPointer(0), frame.Job, this->Ranks->MarchedTasks,
    this->GatherToAll, bytes,
    [colour](const float* px, unsigned char* out) { orc::PixelOverBackground(px, colour, out); },
    [&background, pixels](unsigned char* image) {
      for (vtkIdType p = 0; p < pixels; ++p)
      {
        std::copy(background, background + 4, image + 4 * p);
      }
    });
}

void vtkPOctreeRayCaster::ReportRankStatistics(
  const Frame& frame, const std::vector<double>& perRank, vtkFieldData* fd)
{
  if (!frame.SeveralRanks)
  {
    this->Superclass::ReportRankStatistics(frame, perRank, fd);
    return;
  }
  const orc::SharedBuffer& buffer = this->Ranks->Buffer;
  orc::AddCount(fd, "Bricks", buffer.Layout.GetNumberOfBricks());
  orc::AddStatistic(fd, "CacheBudgetBytes", static_cast<double>(buffer.Store.GetCacheBudget()));
  // One tuple per rank (only this rank's on the others), named as in orc-render's JSON, and, where
  // every rank's row is here, their total (the peak for peak_* statistics).
  const int rows = static_cast<int>(perRank.size() / orc::RankStatistics::Count);
  for (int k = 0; k < orc::RankStatistics::Count; ++k)
  {
    const std::string name = orc::RankStatistics::Names()[k];
    vtkNew<vtkDoubleArray> a;
    a->SetName(("PerRank_" + name).c_str());
    double sum = 0.0, peak = 0.0;
    for (int r = 0; r < rows; ++r)
    {
      const double v = perRank[r * orc::RankStatistics::Count + k];
      a->InsertNextValue(v);
      sum += v;
      peak = std::max(peak, v);
    }
    fd->AddArray(a);
    if (rows == this->GetNumberOfRanks())
    {
      orc::AddStatistic(fd, ("Total_" + name).c_str(), name.compare(0, 5, "peak_") == 0 ? peak : sum);
    }
  }
}

//------------------------------------------------------------------------------
void vtkPOctreeRayCaster::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Controller: " << this->Controller << "\n";
  os << indent << "BrickSize: " << this->BrickSize << "\n";
  os << indent << "CacheFraction: " << this->CacheFraction << "\n";
  os << indent << "HostSharing: " << this->HostSharing << "\n";
  static const char* const schedules[] = { "Contiguous", "Interleaved", "Stealing",
    "InterleavedStealing" };
  os << indent << "Schedule: " << schedules[this->Schedule] << "\n";
  os << indent << "GatherToAll: " << this->GatherToAll << "\n";
}
