// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   the shared buffer's messages as bytes: how each is written, and how a received one is
 *          checked before anything reads it
 *
 * Every message of orc::BrickExchange is one buffer: an int32 kind, then its payload.
 *  - BrickRequest: int32 brick ids, at least one, each a brick the receiver owns;
 *  - BrickData:    an int32 brick id, then exactly that brick's voxels;
 *  - StealRequest: nothing;
 *  - StealReply:   an int64, the tasks the sender keeps, then int64 task ids, none or more, each a
 *                  task of this render;
 *  - Done:         nothing: the sender has no more work and will ask for nothing more;
 *  - Closed:       nothing: the sender has answered everything and will send nothing more;
 *  - Abort:        a reason, as text: the sender found a fault, and every rank is to stop.
 *
 * DecodeExchangeMessage() checks a received buffer against what the receiving rank knows (the
 * bricks, their owners and sizes, the number of tasks) and says what is wrong with a malformed one,
 * so that a protocol fault becomes an error, never an out-of-bounds read. The fuzz target
 * Testing/Fuzz/FuzzExchangeMessage.cxx holds it to that.
 *
 * @sa orc::BrickExchange
 */
#ifndef orcExchangeMessage_h
#define orcExchangeMessage_h

#include "OctreeRayCastParallelModule.h" // for export macro

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace orc
{

class BrickStore;

enum class MessageKind : std::int32_t
{
  BrickRequest = 1,
  BrickData = 2,
  StealRequest = 3,
  StealReply = 4,
  Done = 5,
  Closed = 6,
  Abort = 7
};

/// A received message, checked. Its voxels and reason point into the buffer it was decoded from.
struct OCTREERAYCASTPARALLEL_EXPORT ExchangeMessage
{
  MessageKind Kind = MessageKind::Done;
  std::vector<int> Bricks;          // BrickRequest: the bricks asked for; BrickData: the one brick
  std::vector<std::int64_t> Tasks;  // StealReply: the tasks given
  std::int64_t TasksLeft = 0;       // StealReply: how many the giver kept
  const char* Voxels = nullptr;     // BrickData: the brick's voxels
  std::size_t VoxelBytes = 0;
  std::string Reason;               // Abort: why
};

/// What the receiving rank checks a message against.
struct MessageLimits
{
  const BrickStore* Store = nullptr; // the bricks: their number, owners and sizes
  std::int64_t Tasks = 0;            // tasks of this render: ids 0 .. Tasks - 1
};

/// The longest reason an Abort carries; a longer one is cut.
constexpr std::size_t MaxAbortReason = 1024;

/**
 * Decode `size` bytes received from another rank into `message`. False, with what is wrong in
 * `problem`, if they are not a well-formed message within `limits`; nothing beyond `size` is read.
 */
OCTREERAYCASTPARALLEL_EXPORT bool DecodeExchangeMessage(const char* data, std::size_t size,
  const MessageLimits& limits, ExchangeMessage& message, std::string& problem);

/// The bytes of brick data before its voxels: the kind and the brick id.
constexpr std::size_t BrickDataHeaderBytes = 8;

/**
 * Write brick data's header for `brick` to the BrickDataHeaderBytes bytes at `header`. An owner keeps
 * one before each of its bricks (orc::BrickStore::StoreOwn, and the host's window), so that a
 * requested brick is sent from where it is stored, as it is: no copy into a message.
 */
OCTREERAYCASTPARALLEL_EXPORT void WriteBrickDataHeader(int brick, char* header);

///@{
/// The messages, written.
OCTREERAYCASTPARALLEL_EXPORT std::vector<char> EncodeBrickRequest(const std::vector<int>& bricks);
OCTREERAYCASTPARALLEL_EXPORT std::vector<char> EncodeBrickData(
  int brick, const char* voxels, std::size_t bytes);
OCTREERAYCASTPARALLEL_EXPORT std::vector<char> EncodeStealReply(
  const std::vector<std::int64_t>& tasks, std::int64_t tasksLeft);
OCTREERAYCASTPARALLEL_EXPORT std::vector<char> EncodeAbort(const std::string& reason);
/// StealRequest, Done and Closed: the kind alone.
OCTREERAYCASTPARALLEL_EXPORT std::vector<char> EncodeSignal(MessageKind kind);
///@}

} // namespace orc

#endif
