// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the shared buffer's message decoder (brick requests and data, steals, the end's
// signals, aborts). Whatever the bytes, DecodeExchangeMessage either refuses them with a reason or
// returns a message within the receiver's limits; AddressSanitizer checks that nothing past the
// buffer is read, and the checks below that the limits hold.
#include "orcBrickStore.h"
#include "orcExchangeMessage.h"
#include "orcMessageReceiver.h"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace
{

void Require(bool condition)
{
  if (!condition)
  {
    std::abort(); // a decoded message outside the limits: the fuzzer reports the input
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const orctest::MessageReceiver receiver; // rank 1 of 3, 60 bricks, 100 tasks
  const std::string copy(reinterpret_cast<const char*>(data), size); // exactly `size` bytes on the heap
  orc::ExchangeMessage message;
  std::string problem;
  if (!orc::DecodeExchangeMessage(copy.data(), copy.size(), receiver.Limits, message, problem))
  {
    Require(!problem.empty());
    return 0;
  }
  const orc::BrickStore& store = receiver.Store;
  switch (message.Kind)
  {
    case orc::MessageKind::BrickRequest:
      Require(!message.Bricks.empty());
      for (int brick : message.Bricks)
      {
        Require(brick >= 0 && brick < store.GetNumberOfBricks() && store.IsOwn(brick));
      }
      break;
    case orc::MessageKind::BrickData:
    {
      Require(message.Bricks.size() == 1 && !store.IsOwn(message.Bricks[0]));
      Require(message.VoxelBytes == store.BrickBytes(message.Bricks[0]));
      unsigned sum = 0; // read every voxel byte: out of bounds, AddressSanitizer stops here
      for (std::size_t i = 0; i < message.VoxelBytes; ++i)
      {
        sum += static_cast<unsigned char>(message.Voxels[i]);
      }
      Require(sum <= 255u * message.VoxelBytes);
      break;
    }
    case orc::MessageKind::StealReply:
      Require(message.TasksLeft >= 0 && message.TasksLeft <= receiver.Limits.Tasks);
      for (std::int64_t task : message.Tasks)
      {
        Require(task >= 0 && task < receiver.Limits.Tasks);
      }
      break;
    case orc::MessageKind::Abort:
      Require(message.Reason.size() <= orc::MaxAbortReason);
      break;
    case orc::MessageKind::StealRequest:
    case orc::MessageKind::Done:
    case orc::MessageKind::Closed:
      Require(size == 4);
      break;
    default:
      Require(false); // an unknown kind must have been refused
  }
  return 0;
}
