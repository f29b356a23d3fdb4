// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcBrickStore.h"

#include <algorithm>

namespace orc
{

void BrickLayout::Initialize(const int pointDims[3], int brickSize, int apron)
{
  this->BrickSize = brickSize;
  this->Apron = apron;
  for (int k = 0; k < 3; ++k)
  {
    this->PointDims[k] = pointDims[k];
    this->BrickDims[k] = (pointDims[k] - 1 + brickSize - 1) / brickSize;
    this->SlotDims[k] = std::min(brickSize + 1 + 2 * apron, pointDims[k]);
  }
}

void BrickLayout::SlotBox(int brick, int box[6]) const
{
  const int index[3] = { brick % this->BrickDims[0], (brick / this->BrickDims[0]) % this->BrickDims[1],
    brick / (this->BrickDims[0] * this->BrickDims[1]) };
  for (int k = 0; k < 3; ++k)
  {
    box[2 * k] = std::max(0, index[k] * this->BrickSize - this->Apron);
    box[2 * k + 1] = box[2 * k] + this->SlotDims[k] - 1;
  }
}

void BrickLayout::VoxelBox(int brick, int box[6]) const
{
  this->SlotBox(brick, box);
  for (int k = 0; k < 3; ++k)
  {
    box[2 * k + 1] = std::min(box[2 * k + 1], this->PointDims[k] - 1);
  }
}

std::size_t BrickLayout::SlotVoxels(int brick) const
{
  int box[6];
  this->VoxelBox(brick, box);
  const std::size_t row = this->SlotDims[0], slice = row * this->SlotDims[1];
  return (box[5] - box[4]) * slice + (box[3] - box[2]) * row + (box[1] - box[0] + 1);
}

std::size_t BrickLayout::VoxelCount(int brick) const
{
  int box[6];
  this->VoxelBox(brick, box);
  return static_cast<std::size_t>(box[1] - box[0] + 1) * (box[3] - box[2] + 1) * (box[5] - box[4] + 1);
}

void BrickStore::Initialize(const BrickLayout& layout, int rank, int ranks, std::size_t elementSize,
  std::size_t cacheBudget)
{
  this->Layout = layout;
  this->Rank = rank;
  this->Ranks = ranks;
  this->ElementSize = elementSize;
  this->Budget = cacheBudget;
  this->CacheBytes = this->PeakCacheBytes = this->OwnBytes = this->HostSharedBytes = 0;
  this->OnHost.assign(layout.GetNumberOfBricks(), 0);
  this->Evictions = 0;
  this->Own.clear();
  this->Cache.clear();
  this->Recency.clear();
  this->Pointers.assign(layout.GetNumberOfBricks(), nullptr);
}

void BrickStore::StoreOwn(int brick, std::vector<char>&& message)
{
  this->OwnBytes += message.size() - BrickDataHeaderBytes;
  std::vector<char>& kept = this->Own[brick];
  kept = std::move(message);
  this->Pointers[brick] = kept.data() + BrickDataHeaderBytes;
}

const char* BrickStore::OwnMessage(int brick) const
{
  const char* voxels = this->IsOwn(brick) ? this->Pointers[brick] : nullptr;
  return voxels ? voxels - BrickDataHeaderBytes : nullptr;
}

void BrickStore::ShareOnHost(int brick, const char* voxels)
{
  (this->IsOwn(brick) ? this->OwnBytes : this->HostSharedBytes) += this->BrickBytes(brick);
  this->Own.erase(brick);
  this->OnHost[brick] = 1;
  this->Pointers[brick] = voxels;
}

const char* BrickStore::Find(int brick)
{
  auto cached = this->Cache.find(brick);
  if (cached != this->Cache.end())
  {
    this->Recency.splice(this->Recency.begin(), this->Recency, cached->second.Use);
  }
  return this->Pointers[brick];
}

bool BrickStore::Insert(
  int brick, std::vector<char>&& buffer, std::size_t offset, const std::vector<std::uint8_t>* pinned)
{
  if (this->Pointers[brick])
  {
    return true; // already held
  }
  const std::size_t bytes = buffer.size() - offset;
  // Evict from the least recently used end, skipping pinned bricks.
  auto victim = this->Recency.end();
  while (this->CacheBytes + bytes > this->Budget && victim != this->Recency.begin())
  {
    --victim;
    const int id = *victim;
    if (pinned && (*pinned)[id])
    {
      continue;
    }
    auto entry = this->Cache.find(id);
    this->CacheBytes -= entry->second.Bytes.size() - entry->second.Offset;
    this->Pointers[id] = nullptr;
    this->Cache.erase(entry);
    victim = this->Recency.erase(victim);
    ++this->Evictions;
  }
  if (this->CacheBytes + bytes > this->Budget)
  {
    return false;
  }
  this->Recency.push_front(brick);
  Entry& entry = this->Cache[brick];
  entry.Bytes = std::move(buffer);
  entry.Offset = offset;
  entry.Use = this->Recency.begin();
  this->Pointers[brick] = entry.Bytes.data() + offset;
  this->CacheBytes += bytes;
  this->PeakCacheBytes = std::max(this->PeakCacheBytes, this->CacheBytes);
  return true;
}

std::size_t BrickStore::GetLargestBrickBytes() const
{
  std::size_t largest = 0;
  for (int b = 0; b < this->Layout.GetNumberOfBricks(); ++b)
  {
    largest = std::max(largest, this->BrickBytes(b));
  }
  return largest;
}

} // namespace orc
