// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcExchangeMessage.h"

#include "orcBrickStore.h"

#include <algorithm>
#include <cstring>

namespace orc
{
namespace
{

template <typename V>
void Append(std::vector<char>& buffer, const V& value)
{
  const std::size_t at = buffer.size();
  buffer.resize(at + sizeof(V));
  std::memcpy(buffer.data() + at, &value, sizeof(V));
}

template <typename V>
V Read(const char* data, std::size_t offset)
{
  V value;
  std::memcpy(&value, data + offset, sizeof(V));
  return value;
}

std::vector<char> Begin(MessageKind kind)
{
  std::vector<char> buffer;
  Append(buffer, static_cast<std::int32_t>(kind));
  return buffer;
}

/// A brick request: whole int32 ids, at least one, each of a brick the receiver owns.
bool DecodeBrickRequest(const char* data, std::size_t size, const BrickStore& store,
  ExchangeMessage& message, std::string& problem)
{
  const std::size_t payload = size - 4;
  if (payload == 0 || payload % 4 != 0)
  {
    problem = "a brick request of " + std::to_string(payload) + " bytes (a whole number of ids, "
      "at least one, was expected)";
    return false;
  }
  for (std::size_t at = 4; at < size; at += 4)
  {
    const std::int32_t brick = Read<std::int32_t>(data, at);
    if (brick < 0 || brick >= store.GetNumberOfBricks() || !store.IsOwn(brick))
    {
      problem = "a request for brick " + std::to_string(brick) + ", which this rank does not own";
      return false;
    }
    message.Bricks.push_back(brick);
  }
  return true;
}

/// A brick's voxels: the id of a brick that another rank owns, then exactly its bytes.
bool DecodeBrickData(const char* data, std::size_t size, const BrickStore& store,
  ExchangeMessage& message, std::string& problem)
{
  if (size < 8)
  {
    problem = "brick data of " + std::to_string(size) + " bytes, too short for a brick id";
    return false;
  }
  const std::int32_t brick = Read<std::int32_t>(data, 4);
  if (brick < 0 || brick >= store.GetNumberOfBricks() || store.IsOwn(brick))
  {
    problem = "data of brick " + std::to_string(brick) + ", which is not another rank's brick";
    return false;
  }
  if (size - 8 != store.BrickBytes(brick))
  {
    problem = "data of brick " + std::to_string(brick) + " with " + std::to_string(size - 8) +
      " bytes instead of " + std::to_string(store.BrickBytes(brick));
    return false;
  }
  message.Bricks.push_back(brick);
  message.Voxels = data + 8;
  message.VoxelBytes = size - 8;
  return true;
}

/// A steal reply: the tasks the giver kept, then whole int64 task ids, each of a task of this render.
bool DecodeStealReply(const char* data, std::size_t size, std::int64_t tasks,
  ExchangeMessage& message, std::string& problem)
{
  if (size < 12 || (size - 12) % 8 != 0)
  {
    problem = "a steal reply of " + std::to_string(size - 4) +
      " bytes (a count of tasks kept and whole task ids expected)";
    return false;
  }
  message.TasksLeft = Read<std::int64_t>(data, 4);
  if (message.TasksLeft < 0 || message.TasksLeft > tasks)
  {
    problem = "a steal reply keeping " + std::to_string(message.TasksLeft) + " tasks of " +
      std::to_string(tasks);
    return false;
  }
  for (std::size_t at = 12; at < size; at += 8)
  {
    const std::int64_t task = Read<std::int64_t>(data, at);
    if (task < 0 || task >= tasks)
    {
      problem = "a steal reply giving task " + std::to_string(task) + " of " + std::to_string(tasks);
      return false;
    }
    message.Tasks.push_back(task);
  }
  return true;
}

} // namespace

bool DecodeExchangeMessage(const char* data, std::size_t size, const MessageLimits& limits,
  ExchangeMessage& message, std::string& problem)
{
  message = ExchangeMessage();
  if (size < 4)
  {
    problem = "a message of " + std::to_string(size) + " bytes, too short for its kind";
    return false;
  }
  const std::int32_t kind = Read<std::int32_t>(data, 0);
  message.Kind = static_cast<MessageKind>(kind);
  switch (message.Kind)
  {
    case MessageKind::BrickRequest:
      return DecodeBrickRequest(data, size, *limits.Store, message, problem);
    case MessageKind::BrickData:
      return DecodeBrickData(data, size, *limits.Store, message, problem);
    case MessageKind::StealReply:
      return DecodeStealReply(data, size, limits.Tasks, message, problem);
    case MessageKind::StealRequest:
    case MessageKind::Done:
    case MessageKind::Closed:
      if (size != 4)
      {
        problem = "a signal (kind " + std::to_string(kind) + ") with " + std::to_string(size - 4) +
          " bytes of payload";
        return false;
      }
      return true;
    case MessageKind::Abort:
      message.Reason.assign(data + 4, std::min(size - 4, MaxAbortReason));
      return true;
  }
  problem = "a message of unknown kind " + std::to_string(kind);
  return false;
}

std::vector<char> EncodeBrickRequest(const std::vector<int>& bricks)
{
  std::vector<char> buffer = Begin(MessageKind::BrickRequest);
  for (int brick : bricks)
  {
    Append(buffer, static_cast<std::int32_t>(brick));
  }
  return buffer;
}

void WriteBrickDataHeader(int brick, char* header)
{
  const std::int32_t fields[2] = { static_cast<std::int32_t>(MessageKind::BrickData),
    static_cast<std::int32_t>(brick) };
  static_assert(sizeof(fields) == BrickDataHeaderBytes, "kind and brick id");
  std::memcpy(header, fields, sizeof(fields));
}

std::vector<char> EncodeBrickData(int brick, const char* voxels, std::size_t bytes)
{
  std::vector<char> buffer(BrickDataHeaderBytes);
  buffer.reserve(BrickDataHeaderBytes + bytes);
  WriteBrickDataHeader(brick, buffer.data());
  buffer.insert(buffer.end(), voxels, voxels + bytes); // written once, not zeroed first
  return buffer;
}

std::vector<char> EncodeStealReply(const std::vector<std::int64_t>& tasks, std::int64_t tasksLeft)
{
  std::vector<char> buffer = Begin(MessageKind::StealReply);
  Append(buffer, tasksLeft);
  for (std::int64_t task : tasks)
  {
    Append(buffer, task);
  }
  return buffer;
}

std::vector<char> EncodeAbort(const std::string& reason)
{
  std::vector<char> buffer = Begin(MessageKind::Abort);
  const std::size_t length = std::min(reason.size(), MaxAbortReason);
  buffer.resize(4 + length);
  std::memcpy(buffer.data() + 4, reason.data(), length);
  return buffer;
}

std::vector<char> EncodeSignal(MessageKind kind)
{
  return Begin(kind);
}

} // namespace orc
