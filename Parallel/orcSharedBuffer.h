// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   building the distributed shared buffer, collectively (the paper's section 2.4)
 *
 * Each rank holds one piece of the input (its pipeline read only that) and keeps its round-robin
 * share of the bricks: the parts of them its piece holds are copied, the rest come in one message
 * from each rank whose piece overlaps them. Each rank ranges its bricks and the octree leaves they
 * hold, and the ranges are combined over the ranks by min and max reductions: classification is
 * global without moving any more voxels.
 */
#ifndef orcSharedBuffer_h
#define orcSharedBuffer_h

#include "orcBrickStore.h"
#include "orcExchangeMessage.h"
#include "orcHostWindow.h"
#include "orcMinMaxOctree.h"
#include "orcTransferFunctionTable.h"

#include "vtkCommunicator.h"
#include "vtkMPICommunicator.h"
#include "vtkMPIController.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace orc
{

/// One rank's part of the shared buffer, and what every rank knows of every brick.
struct SharedBuffer
{
  BrickLayout Layout;
  std::unique_ptr<HostWindow> Host;     // with host sharing: the bricks of this host's ranks
  std::vector<std::size_t> HostOffsets; // ibid.: each brick's place in its owner's part
  BrickStore Store;
  std::vector<double> BrickMin, BrickMax; // every brick's range, combined over the ranks
  std::vector<NodeState> BrickStates;     // under the current transfer function

  void Clear()
  {
    this->BrickMin.clear();
    this->BrickMax.clear();
    this->BrickStates.clear();
  }

  /// Every brick with a value visible, whatever its opacity (what the intensity projections read).
  void ShowEveryBrick()
  {
    for (size_t b = 0; b < this->BrickStates.size(); ++b)
    {
      this->BrickStates[b] =
        this->BrickMin[b] > this->BrickMax[b] ? NodeState::Transparent : NodeState::Translucent;
    }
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

namespace detail
{

inline bool Contains(const int outer[6], const int inner[6])
{
  return outer[0] <= inner[0] && inner[1] <= outer[1] && outer[2] <= inner[2] && inner[3] <= outer[3] &&
    outer[4] <= inner[4] && inner[5] <= outer[5];
}

inline bool Intersect(const int a[6], const int b[6], int out[6])
{
  for (int k = 0; k < 3; ++k)
  {
    out[2 * k] = std::max(a[2 * k], b[2 * k]);
    out[2 * k + 1] = std::min(a[2 * k + 1], b[2 * k + 1]);
    if (out[2 * k] > out[2 * k + 1])
    {
      return false;
    }
  }
  return true;
}

/// Copy the voxels of `box` from a block stored over `from` into a block stored over `to`.
template <typename T>
void CopyBox(const T* source, const int from[6], T* target, const int to[6], const int box[6])
{
  const std::size_t fx = from[1] - from[0] + 1, fxy = fx * (from[3] - from[2] + 1);
  const std::size_t tx = to[1] - to[0] + 1, txy = tx * (to[3] - to[2] + 1);
  for (int z = box[4]; z <= box[5]; ++z)
    for (int y = box[2]; y <= box[3]; ++y)
    {
      const T* in = source + (z - from[4]) * fxy + (y - from[2]) * fx + (box[0] - from[0]);
      T* out = target + (z - to[4]) * txy + (y - to[2]) * tx + (box[0] - to[0]);
      std::copy(in, in + (box[1] - box[0] + 1), out);
    }
}

/**
 * With host sharing: every brick's place in its owner's part of the host's window (an owner's bricks
 * one after another, in id order, each after its brick data header: sent from there as it is), and
 * this rank's part of it, allocated collectively. False, with a problem, on every rank if any rank's
 * host could not allocate.
 */
inline bool ShareOnHost(SharedBuffer& in, vtkMPIController* ranks, std::string& problem)
{
  const int bricks = in.Layout.GetNumberOfBricks();
  std::vector<std::size_t> next(static_cast<std::size_t>(ranks->GetNumberOfProcesses()), 0);
  in.HostOffsets.resize(bricks);
  for (int b = 0; b < bricks; ++b)
  {
    std::size_t& end = next[in.Store.Owner(b)];
    in.HostOffsets[b] = end + BrickDataHeaderBytes; // 8 bytes: the voxels' alignment is kept
    end = in.HostOffsets[b] + in.Store.BrickBytes(b);
  }
  in.Host.reset(new HostWindow);
  int ok = in.Host->Create(ranks, next[ranks->GetLocalProcessId()], problem) ? 1 : 0, allOk = 0;
  ranks->AllReduce(&ok, &allOk, 1, vtkCommunicator::MIN_OP);
  if (!allOk)
  {
    in.Host.reset();
    if (problem.empty())
    {
      problem = "Another rank could not share its host's memory (see its error).";
    }
    return false;
  }
  return true;
}

/// With host sharing, once this rank wrote its part: after every rank of the host has, hold every
/// brick owned on the host from the window.
inline void HoldHostBricks(SharedBuffer& in)
{
  in.Host->Expose();
  for (int b = 0; b < in.Layout.GetNumberOfBricks(); ++b)
  {
    if (const char* part = in.Host->PartOf(in.Store.Owner(b)))
    {
      in.Store.ShareOnHost(b, part + in.HostOffsets[b]);
    }
  }
}

/**
 * Whether the pieces (inclusive voxel bounds, `count` of them, empty ones allowed) cover every voxel
 * of a volume of `dims`: the union of boxes, cut at every piece's faces into cells that each piece
 * holds whole or not at all. Every rank has every piece, so every rank finds the same answer.
 */
inline bool PiecesCoverVolume(const std::vector<int>& pieces, int count, const int dims[3])
{
  std::vector<int> cuts[3]; // per axis, the first voxel of each cell, and dims[a] at the end
  for (int a = 0; a < 3; ++a)
  {
    cuts[a] = { 0, dims[a] };
    for (int r = 0; r < count; ++r)
    {
      const int* p = &pieces[6 * static_cast<std::size_t>(r)];
      if (p[2 * a] <= p[2 * a + 1])
      {
        cuts[a].push_back(std::min(std::max(p[2 * a], 0), dims[a]));
        cuts[a].push_back(std::min(std::max(p[2 * a + 1] + 1, 0), dims[a]));
      }
    }
    std::sort(cuts[a].begin(), cuts[a].end());
    cuts[a].erase(std::unique(cuts[a].begin(), cuts[a].end()), cuts[a].end());
  }
  for (std::size_t k = 0; k + 1 < cuts[2].size(); ++k)
    for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j)
      for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i)
      {
        const int cell[6] = { cuts[0][i], cuts[0][i + 1] - 1, cuts[1][j], cuts[1][j + 1] - 1, cuts[2][k],
          cuts[2][k + 1] - 1 };
        bool held = false;
        for (int r = 0; r < count && !held; ++r)
        {
          held = Contains(&pieces[6 * static_cast<std::size_t>(r)], cell);
        }
        if (!held)
        {
          return false;
        }
      }
  return true;
}

/// At most about this many bytes of brick parts go in one message of the exchange (a part that is
/// larger goes alone): a rank then holds little more than its piece and its bricks while they are built.
constexpr std::size_t PiecePartsMessageBytes = std::size_t(1) << 20;

/**
 * The next parts of the bricks owned by rank `owner` that this rank's piece holds and the owner's
 * piece lacks, in one message, starting at brick `next` (which it then moves past them): for each
 * part, its brick, its box and its voxels. The message's last byte says whether more follow (1) or
 * not (0).
 */
template <typename T>
std::vector<char> PiecePartsFor(const SharedBuffer& in, int owner, const T* voxels, const int piece[6],
  const int ownerPiece[6], int& next)
{
  std::vector<char> message;
  const int bricks = in.Layout.GetNumberOfBricks();
  for (; next < bricks && message.size() < PiecePartsMessageBytes; next += in.Store.GetNumberOfRanks())
  {
    int box[6], part[6];
    in.Layout.VoxelBox(next, box);
    if (Contains(ownerPiece, box) || !Intersect(piece, box, part))
    {
      continue;
    }
    const std::int32_t header[7] = { next, part[0], part[1], part[2], part[3], part[4], part[5] };
    const char* h = reinterpret_cast<const char*>(header);
    message.insert(message.end(), h, h + sizeof(header));
    const std::size_t at = message.size();
    const std::size_t n =
      static_cast<std::size_t>(part[1] - part[0] + 1) * (part[3] - part[2] + 1) * (part[5] - part[4] + 1);
    message.resize(at + n * sizeof(T));
    std::vector<T> block(n);
    CopyBox(voxels, piece, block.data(), part, part);
    std::memcpy(message.data() + at, block.data(), n * sizeof(T));
  }
  message.push_back(next < bricks ? 1 : 0);
  return message;
}

/// Copy the parts a PiecePartsFor message holds into this rank's own bricks (`own`, by brick id);
/// whether more messages follow.
template <typename T>
bool StorePieceParts(const SharedBuffer& in, const std::vector<char>& message, const std::vector<T*>& own)
{
  for (std::size_t at = 0; at + 7 * sizeof(std::int32_t) <= message.size() - 1;)
  {
    std::int32_t header[7];
    std::memcpy(header, message.data() + at, sizeof(header));
    at += sizeof(header);
    const int b = header[0];
    const int* part = header + 1;
    int slot[6];
    in.Layout.SlotBox(b, slot);
    const std::size_t n =
      static_cast<std::size_t>(part[1] - part[0] + 1) * (part[3] - part[2] + 1) * (part[5] - part[4] + 1);
    std::vector<T> block(n);
    std::memcpy(block.data(), message.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    CopyBox(block.data(), part, own[b], slot, part);
  }
  return message.back() != 0;
}

/**
 * Collective: fill this rank's own bricks (`own`) with the voxels of the other ranks' pieces that its
 * own piece lacks. The ranks trade in count - 1 rounds around a ring (round s: send to rank + s,
 * receive from rank - s), each round in messages of about PiecePartsMessageBytes, so that a rank
 * holds one such message out and one in at a time, not all it sends or receives at once.
 */
template <typename T>
void ExchangePieceParts(const SharedBuffer& in, vtkMPIController* ranks, const T* voxels,
  const std::vector<int>& pieces, const std::vector<T*>& own)
{
  const int rank = ranks->GetLocalProcessId(), count = ranks->GetNumberOfProcesses();
  const auto pieceOf = [&](int r) { return &pieces[6 * static_cast<std::size_t>(r)]; };
  vtkMPICommunicator* comm = vtkMPICommunicator::SafeDownCast(ranks->GetCommunicator());
  const int tag = 101;
  for (int s = 1; s < count; ++s)
  {
    const int to = (rank + s) % count, from = (rank - s + count) % count;
    int next = to; // the first brick `to` owns
    bool sending = true, receiving = true;
    while (sending || receiving)
    {
      // Every message sent is received by the peer's own loop, which runs until the last one.
      std::vector<char> out;
      vtkMPICommunicator::Request send;
      if (sending)
      {
        out = PiecePartsFor(in, to, voxels, pieceOf(rank), pieceOf(to), next);
        sending = out.back() != 0;
        ranks->NoBlockSend(out.data(), static_cast<int>(out.size()), to, tag, send);
      }
      if (receiving)
      {
        int flag = 0, source = -1, size = 0;
        while (!flag)
        {
          comm->Iprobe(from, tag, &flag, &source, static_cast<const char*>(nullptr), &size);
        }
        std::vector<char> message(static_cast<std::size_t>(size));
        ranks->Receive(message.data(), size, from, tag);
        receiving = StorePieceParts(in, message, own);
      }
      if (!out.empty())
      {
        send.Wait();
      }
    }
  }
}

/// Combine `values` over the ranks by `operation`, in place, a slice at a time (no second copy).
template <typename V>
void AllReduceInSlices(vtkMPIController* ranks, std::vector<V>& values, int operation)
{
  constexpr std::size_t Slice = 1 << 16;
  std::vector<V> mine;
  for (std::size_t at = 0; at < values.size(); at += Slice)
  {
    const std::size_t n = std::min(Slice, values.size() - at);
    mine.assign(values.begin() + at, values.begin() + at + n);
    ranks->AllReduce(mine.data(), values.data() + at, static_cast<vtkIdType>(n), operation);
  }
}

} // namespace detail

/**
 * Collective: every rank of `ranks` calls it with the piece of the volume it holds (`piece`: inclusive
 * voxel bounds in the volume's index space, from 0; `voxels` stored over it, x fastest). Each rank
 * ends with its own bricks: from its piece, and for the parts its piece lacks, from the ranks whose
 * pieces hold them (ExchangePieceParts). False with a problem, the same on every rank, if the cache
 * cannot hold one brick or the pieces do not cover the volume.
 *
 * With `hostSharing`, the own bricks are built in this rank's part of its host's shared window
 * (orc::HostWindow: an owner's bricks one after another, in id order) instead of the store's own
 * memory, and every brick owned by a rank of the same host is held from there: only bricks owned on
 * other hosts are ever fetched.
 *
 * Besides the piece and the bricks, a rank holds at most two messages of the exchange and a slice
 * of the octree's reductions at a time.
 */
namespace detail
{
/**
 * The store's layout and cache for this rank, and the checks every rank makes alike (the cache holds
 * a brick; the pieces cover the volume; host sharing on every rank or none): false with a problem,
 * the same on every rank. `pieces` gets every rank's piece.
 */
template <typename T>
bool PrepareStore(SharedBuffer& in, vtkMPIController* ranks, const int piece[6], const int dims[3],
  int brickSize, int apron, double cacheFraction, bool hostSharing, std::vector<int>& pieces,
  std::string& problem)
{
  const int rank = ranks->GetLocalProcessId(), count = ranks->GetNumberOfProcesses();
  in.Host.reset(); // collective: every rank of the host frees the previous window together
  in.Layout.Initialize(dims, brickSize, apron);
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
  pieces.resize(6 * static_cast<std::size_t>(count));
  ranks->AllGather(piece, pieces.data(), 6);
  if (!PiecesCoverVolume(pieces, count, dims))
  {
    problem = "The ranks' pieces of the input do not cover the whole volume.";
    return false;
  }
  int share = hostSharing ? 1 : 0, everyRankShares = 0; // one setting everywhere, or none would wait
  ranks->AllReduce(&share, &everyRankShares, 1, vtkCommunicator::MIN_OP);
  return !everyRankShares || ShareOnHost(in, ranks, problem);
}

/**
 * This rank's own bricks, where they will stay (the host's window, or the arrays in `ownArrays`
 * that the store takes later), each after its brick data header, so that a request is answered from
 * there: first what this rank's piece holds, then the rest from the other ranks. `own[b]` is brick
 * b's voxels (null for bricks of other ranks).
 */
template <typename T>
void BuildOwnBricks(SharedBuffer& in, vtkMPIController* ranks, const T* voxels, const int piece[6],
  const std::vector<int>& pieces, std::vector<std::vector<char>>& ownArrays, std::vector<T*>& own)
{
  const int rank = ranks->GetLocalProcessId(), count = ranks->GetNumberOfProcesses();
  const int bricks = in.Layout.GetNumberOfBricks();
  ownArrays.assign(in.Host ? 0 : bricks, {});
  own.assign(bricks, nullptr);
  for (int b = rank; b < bricks; b += count)
  {
    char* message;
    if (in.Host)
    {
      message = in.Host->Mine() + in.HostOffsets[b] - BrickDataHeaderBytes;
    }
    else
    {
      // new[]'s alignment and the 8-byte header suit any voxel type.
      ownArrays[b].resize(BrickDataHeaderBytes + in.Store.BrickBytes(b));
      message = ownArrays[b].data();
    }
    WriteBrickDataHeader(b, message);
    own[b] = reinterpret_cast<T*>(message + BrickDataHeaderBytes);
    std::fill(own[b], own[b] + in.Layout.SlotVoxels(b), T(0)); // the rows' padding, where clipped
    int slot[6], box[6], part[6];
    in.Layout.SlotBox(b, slot);
    in.Layout.VoxelBox(b, box);
    if (Intersect(piece, box, part))
    {
      CopyBox(voxels, piece, own[b], slot, part);
    }
  }
  ExchangePieceParts(in, ranks, voxels, pieces, own);
}

/**
 * The value ranges of this rank's own bricks (`lo`, `hi`; NaN left out, as in the octree) and of the
 * octree's leaves and blocks they hold; then each own brick goes to the store (or stays in the
 * host's window). Leaves of whole blocks are ranged later from the combined blocks
 * (`leavesFromBlocks`), as vtkOctreeRayCaster's are on one process: the same (rounded) ranges, so
 * the same states and steps.
 */
template <typename T>
void RangeOwnBricks(SharedBuffer& in, MinMaxOctree& octree, vtkMPIController* ranks, const int dims[3],
  int leafSize, bool leavesFromBlocks, std::vector<std::vector<char>>& ownArrays, const std::vector<T*>& own,
  std::vector<double>& lo, std::vector<double>& hi)
{
  const int rank = ranks->GetLocalProcessId(), count = ranks->GetNumberOfProcesses();
  const int bricks = in.Layout.GetNumberOfBricks();
  lo.assign(bricks, std::numeric_limits<double>::infinity());
  hi.assign(bricks, -std::numeric_limits<double>::infinity());
  if (leafSize > 0)
  {
    octree.Initialize(dims, leafSize);
    octree.ResetLeaves(0, octree.GetLevel(0).Dims[2]);
    octree.InitializeOccupancy();
  }
  for (int b = rank; b < bricks; b += count)
  {
    int slot[6], box[6];
    in.Layout.SlotBox(b, slot);
    in.Layout.VoxelBox(b, box);
    const std::size_t row = static_cast<std::size_t>(in.Layout.GetSlotDims()[0]);
    const std::size_t slice = row * in.Layout.GetSlotDims()[1];
    for (int z = box[4]; z <= box[5]; ++z)
      for (int y = box[2]; y <= box[3]; ++y)
      {
        const T* v = own[b] + (z - slot[4]) * slice + (y - slot[2]) * row;
        for (const T* end = v + (box[1] - box[0] + 1); v != end; ++v)
        {
          const double d = static_cast<double>(*v);
          lo[b] = d < lo[b] ? d : lo[b];
          hi[b] = d > hi[b] ? d : hi[b];
        }
      }
    if (leafSize > 0)
    {
      // Stored over the slot: the octree reads only the voxels inside the volume.
      if (!leavesFromBlocks)
      {
        octree.AccumulateLeaves(own[b], slot, 0, octree.GetLevel(0).Dims[2]);
      }
      octree.AccumulateOccupancy(own[b], slot, 0, octree.GetOccupancy().Dims[2]);
    }
    if (!in.Host)
    {
      in.Store.StoreOwn(b, std::move(ownArrays[b]));
    }
  }
  if (in.Host)
  {
    HoldHostBricks(in);
  }
}

/// Combine the ranks' ranges: every brick's, and the octree's blocks and leaves, then its upper
/// levels (the same on every rank).
inline void CombineRanges(SharedBuffer& in, MinMaxOctree& octree, vtkMPIController* ranks, int leafSize,
  bool leavesFromBlocks, const std::vector<double>& lo, const std::vector<double>& hi)
{
  const int bricks = in.Layout.GetNumberOfBricks();
  in.BrickMin.resize(bricks);
  in.BrickMax.resize(bricks);
  ranks->AllReduce(lo.data(), in.BrickMin.data(), bricks, vtkCommunicator::MIN_OP);
  ranks->AllReduce(hi.data(), in.BrickMax.data(), bricks, vtkCommunicator::MAX_OP);
  if (leafSize <= 0)
  {
    return;
  }
  AllReduceInSlices(ranks, octree.GetBlockMinima(), vtkCommunicator::MIN_OP);
  AllReduceInSlices(ranks, octree.GetBlockMaxima(), vtkCommunicator::MAX_OP);
  if (leavesFromBlocks)
  {
    octree.ComputeLeavesFromOccupancy(0, octree.GetLevel(0).Dims[2]);
  }
  else
  {
    AllReduceInSlices(ranks, octree.GetLeafMinima(), vtkCommunicator::MIN_OP);
    AllReduceInSlices(ranks, octree.GetLeafMaxima(), vtkCommunicator::MAX_OP);
  }
  octree.ComputeUpperLevels();
}
} // namespace detail

template <typename T>
bool BuildSharedBuffer(SharedBuffer& in, MinMaxOctree& octree, vtkMPIController* ranks,
  const T* voxels, const int piece[6], const int dims[3], int leafSize, int brickSize, int apron,
  double cacheFraction, bool hostSharing, std::string& problem)
{
  std::vector<int> pieces;
  if (!detail::PrepareStore<T>(
        in, ranks, piece, dims, brickSize, apron, cacheFraction, hostSharing, pieces, problem))
  {
    return false;
  }
  std::vector<std::vector<char>> ownArrays;
  std::vector<T*> own;
  detail::BuildOwnBricks(in, ranks, voxels, piece, pieces, ownArrays, own);
  const bool leavesFromBlocks = leafSize > 0 && leafSize % MinMaxOctree::BlockSize == 0;
  std::vector<double> lo, hi;
  detail::RangeOwnBricks(in, octree, ranks, dims, leafSize, leavesFromBlocks, ownArrays, own, lo, hi);
  detail::CombineRanges(in, octree, ranks, leafSize, leavesFromBlocks, lo, hi);
  return true;
}

} // namespace orc

#endif
