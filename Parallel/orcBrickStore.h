// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::BrickStore
 * @brief   the paper's distributed shared buffer, one rank's part: its own bricks and an LRU cache
 *
 * Section 2.4. The volume is cut into bricks of B x B x B cells; brick (a, b, c) holds the voxels
 * [aB, (a + 1)B] along x (and so on), clipped to the volume: one voxel of apron beyond its cells, so
 * the eight corners of any cell, and so every trilinear sample, lie in one brick. With shading, an
 * apron of A = 1 more voxel on each side, [aB - A, (a + 1)B + A], holds every voxel of a sample's
 * gradient (central differences reach one voxel past the cell) in the sample's brick too (a first
 * brick along an axis, whose apron the volume's face clips, holds A more voxels on its far side
 * instead). Every brick is stored with the same strides (BrickLayout::GetSlotDims). Bricks are owned
 * round-robin (brick id modulo the number of ranks). A rank's memory is split as in the paper into a
 * local data area (its own bricks) and a cache of remote bricks, replaced least recently used, whose
 * size in bytes is a budget that is never exceeded.
 *
 * The store is used by one thread (the one that talks to the other ranks); the marcher's threads read
 * bricks through Table(), a snapshot of brick pointers that stays valid until the next Insert().
 */
#ifndef orcBrickStore_h
#define orcBrickStore_h

#include "OctreeRayCastParallelModule.h" // for export macro
#include "orcExchangeMessage.h"               // for the brick data header kept before own bricks

#include <cstddef>
#include <cstdint>
#include <list>
#include <unordered_map>
#include <vector>

namespace orc
{

/// Geometry of the bricks of a volume.
class OCTREERAYCASTPARALLEL_EXPORT BrickLayout
{
public:
  /// `apron`: voxels a brick holds beyond its cells' corners on each side (1 for shading's gradients).
  void Initialize(const int pointDims[3], int brickSize, int apron = 0);
  int GetBrickSize() const { return this->BrickSize; }
  int GetApron() const { return this->Apron; }
  const int* GetBrickDims() const { return this->BrickDims; } // bricks along each axis
  int GetNumberOfBricks() const { return this->BrickDims[0] * this->BrickDims[1] * this->BrickDims[2]; }
  /**
   * Every brick is stored with the same row and slice strides, those of a slot of S = B + 1 + 2 A
   * voxels along each axis from the brick's first voxel (fewer on an axis along which the whole
   * volume has fewer), x fastest: a cell's place in its brick then needs no table of strides (the
   * march over bricks finds each lane's brick from its cell alone). A brick clipped by the volume's
   * far faces is stored up to its last voxel (SlotVoxels), the rows it does not fill padded with
   * zeros (never read for a sample).
   */
  const int* GetSlotDims() const { return this->SlotDims; }
  std::size_t GetSlotVoxels() const
  {
    return static_cast<std::size_t>(this->SlotDims[0]) * this->SlotDims[1] * this->SlotDims[2];
  }
  /// The elements a brick is stored in: from its first voxel to its last, with the slot's strides.
  std::size_t SlotVoxels(int brick) const;
  /// The voxel bounds of a brick's slot, x0, x1, y0, y1, z0, z1 (inclusive; they may pass the
  /// volume's far faces): how the brick is stored.
  void SlotBox(int brick, int box[6]) const;
  /// Inclusive voxel bounds x0, x1, y0, y1, z0, z1 of a brick (apron included): its slot clipped to
  /// the volume. (At the volume's near faces, where a brick's apron is clipped, the slot holds A more
  /// voxels of apron on the far side instead.)
  void VoxelBox(int brick, int box[6]) const;
  std::size_t VoxelCount(int brick) const;
private:
  int PointDims[3] = { 0, 0, 0 };
  int BrickSize = 0;
  int Apron = 0;
  int BrickDims[3] = { 0, 0, 0 };
  int SlotDims[3] = { 0, 0, 0 };
};

class OCTREERAYCASTPARALLEL_EXPORT BrickStore
{
public:
  void Initialize(const BrickLayout& layout, int rank, int ranks, std::size_t elementSize,
    std::size_t cacheBudget);

  int GetNumberOfBricks() const { return this->Layout.GetNumberOfBricks(); }
  int GetNumberOfRanks() const { return this->Ranks; }
  int Owner(int brick) const { return brick % this->Ranks; }
  bool IsOwn(int brick) const { return this->Owner(brick) == this->Rank; }
  /// A brick's bytes as it is stored and sent (BrickLayout::SlotVoxels).
  std::size_t BrickBytes(int brick) const { return this->Layout.SlotVoxels(brick) * this->ElementSize; }

  /**
   * Keep one of this rank's own bricks as its brick data message: WriteBrickDataHeader, then its
   * voxels, x fastest (EncodeBrickData writes one). It is kept whole, so that OwnMessage() can send it
   * as it is stored.
   */
  void StoreOwn(int brick, std::vector<char>&& message);
  /**
   * Hold a brick that lies in the host's shared window (orc::HostWindow): this rank's own, or one
   * of a rank on the same host. It is held as an own brick is, for as long as the window lives. An
   * own brick's voxels there follow its header (WriteBrickDataHeader), as in StoreOwn.
   */
  void ShareOnHost(int brick, const char* voxels);
  /**
   * One of this rank's own bricks as its brick data message, where it is stored (its header, then
   * its voxels: BrickDataHeaderBytes + BrickBytes(brick) bytes), valid as long as the brick is held;
   * null if the brick is not this rank's own or not held.
   */
  const char* OwnMessage(int brick) const;
  /// Whether a brick is held without messages: this rank's own, or shared on its host.
  bool IsLocal(int brick) const { return this->IsOwn(brick) || this->OnHost[brick]; }
  /// Bytes of the bricks of other ranks that this rank reads from its host's window.
  std::size_t GetHostSharedBytes() const { return this->HostSharedBytes; }

  /// A brick's voxels if this rank holds it (own or cached), else null. Marks a cached brick used.
  const char* Find(int brick);

  /**
   * Put a fetched remote brick into the cache, evicting the least recently used bricks that are not
   * pinned until it fits. Returns false (and keeps nothing) if it cannot fit within the budget. The
   * brick's voxels are `bytes` from `offset` on (the message they came in, kept as it is: no copy);
   * the budget counts the voxels.
   */
  bool Insert(int brick, std::vector<char>&& bytes, std::size_t offset,
    const std::vector<std::uint8_t>* pinned = nullptr);
  bool Insert(int brick, std::vector<char>&& voxels, const std::vector<std::uint8_t>* pinned = nullptr)
  {
    return this->Insert(brick, std::move(voxels), 0, pinned);
  }

  /// Pointers to every brick held, by brick id (null where absent).
  const std::vector<const char*>& Table() const { return this->Pointers; }

  std::size_t GetCacheBudget() const { return this->Budget; }
  std::size_t GetCacheBytes() const { return this->CacheBytes; }
  std::size_t GetPeakCacheBytes() const { return this->PeakCacheBytes; }
  std::size_t GetOwnBytes() const { return this->OwnBytes; }
  std::size_t GetLargestBrickBytes() const;
  std::int64_t GetEvictions() const { return this->Evictions; }
  /// Forget the cache's peak (for per-render statistics); the cached bricks stay.
  void ResetPeak() { this->PeakCacheBytes = this->CacheBytes; this->Evictions = 0; }

private:
  BrickLayout Layout;
  int Rank = 0, Ranks = 1;
  std::size_t ElementSize = 1;
  std::size_t Budget = 0, CacheBytes = 0, PeakCacheBytes = 0, OwnBytes = 0, HostSharedBytes = 0;
  std::vector<std::uint8_t> OnHost; // by brick: in the host's window
  std::int64_t Evictions = 0;
  std::unordered_map<int, std::vector<char>> Own; // own bricks as their messages (StoreOwn)
  struct Entry
  {
    std::vector<char> Bytes; // the voxels from Offset on
    std::size_t Offset = 0;
    std::list<int>::iterator Use;
  };
  std::unordered_map<int, Entry> Cache;
  std::list<int> Recency; // front: most recently used
  std::vector<const char*> Pointers;
};

} // namespace orc

#endif
