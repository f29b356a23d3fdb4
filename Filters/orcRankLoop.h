/**
 * @brief   one rank's render loop over the distributed shared buffer (the paper's section 2.5)
 *
 * Take a task from the queue (or steal one); find which bricks its rays will read; fetch those that
 * are neither this rank's own nor in its cache, all together; march the task's pixels on the worker
 * threads; repeat. When no rank has work left, finish. Meanwhile the other ranks' brick and steal
 * requests are served whenever this rank waits, and between tasks.
 *
 * The bricks a task needs are found by a dry run of its rays: the same octree walk and the same
 * sample positions as the real march, which records the brick of each sample instead of reading it.
 * Early termination can only take fewer samples, so the set is complete. A brick whose whole range is
 * transparent under the transfer function is neither recorded nor read: its samples are empty.
 *
 * If a task's remote bricks cannot all fit in the cache at once, the task is marched on this thread
 * alone, and each missing brick is fetched when a sample first needs it (the paper's page-fault-like
 * miss), evicting the least recently used one: this is the regime in which a small cache thrashes.
 */
#ifndef orcRankLoop_h
#define orcRankLoop_h

#include "orcBrickExchange.h"
#include "orcBrickStore.h"
#include "orcRayMarcher.h"
#include "orcTaskQueue.h"

#include <atomic>
#include <functional>
#include <vector>

namespace orc
{

/// The voxels as bricks: a rank's own bricks and its cache. Used as a RayMarcher source.
template <typename T>
class BrickedVolume
{
public:
  BrickedVolume(const BrickLayout& layout, const std::vector<const char*>& table,
    const std::vector<NodeState>& brickStates, const std::function<const char*(int)>* fault)
    : Layout(layout)
    , Table(table)
    , States(brickStates)
    , Fault(fault)
  {
    const int n = layout.GetNumberOfBricks();
    this->Boxes.resize(6 * static_cast<std::size_t>(n));
    for (int b = 0; b < n; ++b)
    {
      layout.VoxelBox(b, &this->Boxes[6 * b]);
    }
  }

  bool Stencil(const int cell[3], const T*& corner, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    const int brick = this->Layout.BrickOfCell(cell);
    if (this->States[brick] == NodeState::Transparent)
    {
      return false; // every sample in it reads opacity 0: leave it unread
    }
    const char* voxels = this->Table[brick];
    if (!voxels)
    {
      voxels = this->Fault ? (*this->Fault)(brick) : nullptr;
      if (!voxels)
      {
        this->Missing = true;
        return false;
      }
    }
    const int* box = &this->Boxes[6 * brick];
    row = box[1] - box[0] + 1;
    slice = row * (box[3] - box[2] + 1);
    corner = reinterpret_cast<const T*>(voxels) + (cell[0] - box[0]) + (cell[1] - box[2]) * row +
      (cell[2] - box[4]) * slice;
    return true;
  }

  /// True if a sample found its brick absent (a bug in the prefetch; reported, never silent).
  bool HadMissingBrick() const { return this->Missing; }

private:
  const BrickLayout& Layout;
  const std::vector<const char*>& Table;
  const std::vector<NodeState>& States;
  const std::function<const char*(int)>* Fault;
  std::vector<int> Boxes;
  mutable std::atomic<bool> Missing{ false };
};

/// A RayMarcher source that reads nothing: it marks the brick of every sample.
template <typename T>
class BrickRecorder
{
public:
  BrickRecorder(const BrickLayout& layout, const std::vector<NodeState>& brickStates,
    std::vector<std::uint8_t>& marks)
    : Layout(layout)
    , States(brickStates)
    , Marks(marks)
  {
  }
  bool Stencil(const int cell[3], const T*&, std::ptrdiff_t&, std::ptrdiff_t&) const
  {
    const int brick = this->Layout.BrickOfCell(cell);
    if (this->States[brick] != NodeState::Transparent)
    {
      this->Marks[brick] = 1;
    }
    return false;
  }

private:
  const BrickLayout& Layout;
  const std::vector<NodeState>& States;
  std::vector<std::uint8_t>& Marks;
};

} // namespace orc

#endif
