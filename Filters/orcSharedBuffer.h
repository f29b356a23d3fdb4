/**
 * @brief   building the distributed shared buffer, collectively (the paper's section 2.4)
 *
 * Each rank keeps its round-robin share of the bricks (copied out of its input), ranges every brick
 * and every octree leaf from the bricks it owns, and the ranges are combined over the ranks by min
 * and max reductions: classification is global, and no voxel moves.
 */
#ifndef orcSharedBuffer_h
#define orcSharedBuffer_h

#include "orcBrickStore.h"
#include "orcMinMaxOctree.h"
#include "orcTransferFunctionTable.h"

#include "vtkCommunicator.h"
#include "vtkMPIController.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace orc
{

/// One rank's part of the shared buffer, and what every rank knows of every brick.
struct SharedBuffer
{
  BrickLayout Layout;
  BrickStore Store;
  std::vector<double> BrickMin, BrickMax; // every brick's range, combined over the ranks
  std::vector<NodeState> BrickStates;     // under the current transfer function

  void Clear()
  {
    this->BrickMin.clear();
    this->BrickMax.clear();
    this->BrickStates.clear();
  }

  void ClassifyBricks(const TransferFunctionTable& table)
  {
    this->BrickStates.resize(this->BrickMin.size());
    for (size_t b = 0; b < this->BrickMin.size(); ++b)
    {
      this->BrickStates[b] = this->BrickMin[b] > this->BrickMax[b]
        ? NodeState::Transparent
        : table.Classify(this->BrickMin[b], this->BrickMax[b]);
    }
  }
};

/// Collective: every rank of `ranks` calls it with its copy of the volume. False with a problem
/// (the same on every rank) if the cache cannot hold one brick.
template <typename T>
bool BuildSharedBuffer(SharedBuffer& in, MinMaxOctree& octree, vtkMPIController* ranks,
  const T* voxels, const int dims[3], int leafSize, int brickSize, double cacheFraction,
  std::string& problem)
{
  const int rank = ranks->GetLocalProcessId(), count = ranks->GetNumberOfProcesses();
  in.Layout.Initialize(dims, brickSize);
  const int bricks = in.Layout.GetNumberOfBricks();
  const double volumeBytes = static_cast<double>(dims[0]) * dims[1] * dims[2] * sizeof(T);
  in.Store.Initialize(in.Layout, rank, count, sizeof(T),
    static_cast<std::size_t>(std::floor(cacheFraction * volumeBytes)));
  if (in.Store.GetCacheBudget() < in.Store.GetLargestBrickBytes())
  {
    std::ostringstream message;
    message << "CacheFraction " << cacheFraction << " gives a cache of " << in.Store.GetCacheBudget()
            << " bytes, smaller than one brick (" << in.Store.GetLargestBrickBytes()
            << " bytes): raise CacheFraction or lower BrickSize.";
    problem = message.str();
    return false;
  }
  if (leafSize > 0)
  {
    octree.Initialize(dims, leafSize);
    octree.ResetLeaves(0, octree.GetLevel(0).Dims[2]);
  }
  std::vector<double> lo(bricks, std::numeric_limits<double>::infinity()),
    hi(bricks, -std::numeric_limits<double>::infinity());
  const std::size_t nx = dims[0], nxy = nx * dims[1];
  for (int b = rank; b < bricks; b += count)
  {
    int box[6];
    in.Layout.VoxelBox(b, box);
    std::vector<char> bytes(in.Store.BrickBytes(b));
    T* out = reinterpret_cast<T*>(bytes.data());
    for (int z = box[4]; z <= box[5]; ++z)
      for (int y = box[2]; y <= box[3]; ++y)
        for (int x = box[0]; x <= box[1]; ++x)
        {
          const T v = voxels[z * nxy + y * nx + x];
          *out++ = v;
          const double d = static_cast<double>(v);
          lo[b] = d < lo[b] ? d : lo[b]; // NaN left out, as in the octree
          hi[b] = d > hi[b] ? d : hi[b];
        }
    if (leafSize > 0)
    {
      octree.AccumulateLeaves(reinterpret_cast<const T*>(bytes.data()), box, 0,
        octree.GetLevel(0).Dims[2]);
    }
    in.Store.StoreOwn(b, std::move(bytes));
  }
  in.BrickMin.resize(bricks);
  in.BrickMax.resize(bricks);
  ranks->AllReduce(lo.data(), in.BrickMin.data(), bricks, vtkCommunicator::MIN_OP);
  ranks->AllReduce(hi.data(), in.BrickMax.data(), bricks, vtkCommunicator::MAX_OP);
  if (leafSize > 0)
  {
    std::vector<double> mine = octree.GetLeafMinima();
    ranks->AllReduce(
      mine.data(), octree.GetLeafMinima().data(), mine.size(), vtkCommunicator::MIN_OP);
    mine = octree.GetLeafMaxima();
    ranks->AllReduce(
      mine.data(), octree.GetLeafMaxima().data(), mine.size(), vtkCommunicator::MAX_OP);
    octree.ComputeUpperLevels();
  }
  return true;
}

} // namespace orc

#endif
