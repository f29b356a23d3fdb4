// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcBrickExchange.h"


#include "orcBrickStore.h"
#include "orcExchangeMessage.h"
#include "orcTaskQueue.h"

#include "vtkMPICommunicator.h"
#include "vtkMPIController.h"
#include "vtkTimerLog.h"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace orc
{

const char* const* RankStatistics::Names()
{
  static const char* const names[Count] = { "rays", "samples", "tasks_done", "steals",
    "tasks_stolen", "tasks_given", "steal_requests", "bricks_fetched", "bytes_received",
    "bytes_sent", "cache_hits", "cache_misses", "evictions", "peak_brick_bytes", "own_brick_bytes",
    "peak_cache_bytes", "busy_seconds", "idle_seconds", "faulted_tasks", "cpu_seconds",
    "cpu_planning_seconds", "cpu_march_seconds", "cpu_serving_seconds", "cpu_waiting_seconds",
    "image_bytes_sent", "host_shared_bytes", "peak_resident_bytes", "parked_rays", "fetch_rounds" };
  return names;
}

int TestSwitch(const char* name)
{
  const char* value = std::getenv(name);
  return value && *value ? std::atoi(value) : -1;
}

struct BrickExchange::PendingSend
{
  std::vector<char> Buffer; // the message, if the send owns it (empty for one sent from storage)
  vtkMPICommunicator::Request Request;
};

BrickExchange::BrickExchange(
  vtkMPIController* controller, BrickStore& store, TaskQueue& queue, RankStatistics& statistics)
  : Controller(controller)
  , Store(store)
  , Queue(queue)
  , Statistics(statistics)
  , Rank(controller->GetLocalProcessId())
  , Ranks(controller->GetNumberOfProcesses())
  , DelayMicroseconds(TestSwitch("ORC_TEST_MESSAGE_DELAY_US"))
  , DelayState(0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(this->Rank + 1))
  , DoneFrom(this->Ranks, 0)
  , ClosedFrom(this->Ranks, 0)
  , KnownQueue(this->Ranks, static_cast<std::int64_t>(queue.Size())) // every share alike, at first
{
}

int NextVictim(int thief, const std::vector<std::int64_t>& known, const std::vector<std::uint8_t>& done,
  const std::vector<std::uint8_t>& asked)
{
  const int ranks = static_cast<int>(known.size());
  int best = -1;
  for (int k = 1; k < ranks; ++k)
  {
    const int rank = (thief + k) % ranks;
    if (!done[rank] && !asked[rank] && (best < 0 || known[rank] > known[best]))
    {
      best = rank;
    }
  }
  return best;
}

BrickExchange::~BrickExchange()
{
  this->CompleteSends(true);
}

void BrickExchange::Send(int destination, std::vector<char>&& message)
{
  auto pending = std::make_unique<PendingSend>();
  pending->Buffer = std::move(message);
  const char* data = pending->Buffer.data(); // taken before `pending` moves; the buffer stays put
  this->Post(destination, data, pending->Buffer.size(), std::move(pending));
}

void BrickExchange::SendStored(int destination, const char* message, std::size_t bytes)
{
  this->Post(destination, message, bytes, std::make_unique<PendingSend>());
}

void BrickExchange::Post(
  int destination, const char* message, std::size_t bytes, std::unique_ptr<PendingSend>&& pending)
{
  this->Statistics[orc::RankStatistics::BytesSent] += bytes;
  this->Controller->NoBlockSend(message, static_cast<int>(bytes), destination, Tag, pending->Request);
  this->Sends.push_back(std::move(pending));
}

void BrickExchange::CompleteSends(bool wait)
{
  for (auto it = this->Sends.begin(); it != this->Sends.end();)
  {
    if (wait)
    {
      (*it)->Request.Wait();
    }
    if (wait || (*it)->Request.Test())
    {
      it = this->Sends.erase(it);
    }
    else
    {
      ++it;
    }
  }
}

bool BrickExchange::ReceiveOne()
{
  vtkMPICommunicator* comm = vtkMPICommunicator::SafeDownCast(this->Controller->GetCommunicator());
  int flag = 0, source = -1, size = 0;
  comm->Iprobe(vtkMultiProcessController::ANY_SOURCE, Tag, &flag, &source,
    static_cast<const char*>(nullptr), &size);
  if (!flag)
  {
    return false;
  }
  std::vector<char> message(static_cast<std::size_t>(size));
  this->Controller->Receive(message.data(), size, source, Tag);
  this->Handle(source, message);
  return true;
}

void BrickExchange::Poll()
{
  while (this->ReceiveOne())
  {
  }
  this->CompleteSends(false);
}

void BrickExchange::WaitForOne()
{
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  // Spin briefly, then sleep a little between probes: ranks may outnumber cores.
  for (int spins = 0; !this->ReceiveOne(); ++spins)
  {
    if (spins > 64)
    {
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  }
  this->CompleteSends(false);
  timer->StopTimer();
  this->Statistics[orc::RankStatistics::IdleSeconds] += timer->GetElapsedTime();
}

void BrickExchange::Handle(int source, std::vector<char>& buffer)
{
  if (this->DelayMicroseconds > 0)
  {
    // The fault tests' random delay (xorshift: no shared state between threads or ranks).
    this->DelayState ^= this->DelayState << 13;
    this->DelayState ^= this->DelayState >> 7;
    this->DelayState ^= this->DelayState << 17;
    std::this_thread::sleep_for(std::chrono::microseconds(
      static_cast<long>(this->DelayState % static_cast<std::uint64_t>(this->DelayMicroseconds + 1))));
  }
  ExchangeMessage message;
  MessageLimits limits;
  limits.Store = &this->Store;
  limits.Tasks = this->Queue.GetNumberOfTasks();
  std::string problem;
  if (!DecodeExchangeMessage(buffer.data(), buffer.size(), limits, message, problem) ||
    !(problem = this->OutOfPlace(source, message)).empty())
  {
    this->Abort("rank " + std::to_string(this->Rank) + " received a malformed message from rank " +
      std::to_string(source) + ": " + problem + ".");
    return;
  }
  // Answering another rank (its bricks, its steal) is serving; the rest of the exchange is waiting.
  const bool serves =
    message.Kind == MessageKind::BrickRequest || message.Kind == MessageKind::StealRequest;
  const double cpuBefore = serves ? ProcessCpuSeconds() : 0.0;
  this->HandleMessage(source, message, buffer);
  if (serves)
  {
    this->Statistics[RankStatistics::CpuServingSeconds] += ProcessCpuSeconds() - cpuBefore;
  }
}

std::string BrickExchange::OutOfPlace(int source, const ExchangeMessage& message) const
{
  switch (message.Kind)
  {
    case MessageKind::Done:
      return this->DoneFrom[source] ? "a second Done" : "";
    case MessageKind::Closed:
      return this->ClosedFrom[source] ? "a second Closed"
        : !this->DoneFrom[source]     ? "Closed before Done"
                                      : "";
    default:
      break;
  }
  if (this->Aborted())
  {
    return ""; // after an abort, replies to abandoned waits still arrive
  }
  if (message.Kind == MessageKind::BrickData && this->Outstanding <= 0)
  {
    return "brick data that nobody asked for";
  }
  if (message.Kind == MessageKind::StealReply && !this->AwaitingReply)
  {
    return "a steal reply that nobody awaited";
  }
  return "";
}

void BrickExchange::HandleMessage(int source, const ExchangeMessage& message, std::vector<char>& buffer)
{
  switch (message.Kind)
  {
    case MessageKind::BrickRequest:
      for (int brick : message.Bricks)
      {
        // Sent from where the brick is stored, header and all (BrickStore::OwnMessage): no copy.
        const char* stored = this->Store.OwnMessage(brick);
        if (!stored) // every own brick is held: this would be a flaw of the store, not of the message
        {
          this->Abort("rank " + std::to_string(this->Rank) + " does not hold its own brick " +
            std::to_string(brick) + ".");
          return;
        }
        this->SendStored(source, stored, BrickDataHeaderBytes + this->Store.BrickBytes(brick));
      }
      break;
    case MessageKind::BrickData:
    {
      this->Statistics[orc::RankStatistics::BytesReceived] += 8 + message.VoxelBytes;
      ++this->Statistics[orc::RankStatistics::BricksFetched];
      // The cache keeps the message as it came, its voxels where they are in it.
      const std::size_t offset = static_cast<std::size_t>(message.Voxels - buffer.data());
      this->Store.Insert(message.Bricks[0], std::move(buffer), offset, this->Pinned);
      --this->Outstanding;
      break;
    }
    case MessageKind::StealRequest:
    {
      ++this->Statistics[orc::RankStatistics::StealRequests];
      const std::vector<std::int64_t> given = this->Queue.GiveHalf();
      this->Statistics[orc::RankStatistics::TasksGiven] += given.size();
      this->KnownQueue[source] = static_cast<std::int64_t>(given.size()); // a thief's queue was empty
      this->Send(source, EncodeStealReply(given, static_cast<std::int64_t>(this->Queue.Size())));
      break;
    }
    case MessageKind::StealReply:
      this->Reply = message.Tasks;
      this->KnownQueue[source] = message.TasksLeft;
      this->AwaitingReply = false;
      break;
    case MessageKind::Done:
      this->DoneFrom[source] = 1;
      this->KnownQueue[source] = 0;
      ++this->DoneRanks;
      break;
    case MessageKind::Closed:
      this->ClosedFrom[source] = 1;
      ++this->ClosedRanks;
      break;
    case MessageKind::Abort:
      if (this->Problem.empty())
      {
        this->Problem = message.Reason; // the first fault's reason, as its rank wrote it
      }
      break;
  }
}

void BrickExchange::Abort(const std::string& reason)
{
  if (!this->Problem.empty())
  {
    return; // one abort per rank: the first reason stands
  }
  this->Problem = reason;
  this->SendToAll(EncodeAbort(reason));
}

void BrickExchange::SendToAll(const std::vector<char>& message)
{
  for (int k = 1; k < this->Ranks; ++k)
  {
    this->Send((this->Rank + k) % this->Ranks, std::vector<char>(message));
  }
}

void BrickExchange::SendMalformedMessage(int variant)
{
  std::vector<char> message;
  switch (variant)
  {
    case 1: message = EncodeBrickRequest({ this->Store.GetNumberOfBricks() }); break;
    case 2: message = EncodeBrickData(0, "abc", 3); break;
    case 3: message = EncodeSignal(static_cast<MessageKind>(99)); break;
    case 4: message = { 1, 0 }; break;
    default: message = EncodeStealReply({ -1 }, 0); break;
  }
  this->Send((this->Rank + 1) % this->Ranks, std::move(message));
}

void BrickExchange::RequestBricks(const std::vector<int>& bricks)
{
  std::vector<std::vector<int>> byOwner(this->Ranks);
  for (int brick : bricks)
  {
    byOwner[this->Store.Owner(brick)].push_back(brick);
    ++this->Outstanding;
  }
  for (int owner = 0; owner < this->Ranks; ++owner)
  {
    if (!byOwner[owner].empty())
    {
      this->Send(owner, EncodeBrickRequest(byOwner[owner]));
    }
  }
}

void BrickExchange::AwaitBricks()
{
  while (this->Outstanding > 0 && !this->Aborted())
  {
    this->WaitForOne();
  }
}

bool BrickExchange::Steal()
{
  std::vector<std::uint8_t> asked(this->Ranks, 0);
  for (int victim; !this->Aborted() &&
       (victim = NextVictim(this->Rank, this->KnownQueue, this->DoneFrom, asked)) >= 0;)
  {
    asked[victim] = 1;
    this->AwaitingReply = true;
    this->Send(victim, EncodeSignal(MessageKind::StealRequest));
    while (this->AwaitingReply && !this->Aborted())
    {
      this->WaitForOne();
    }
    if (this->Aborted())
    {
      return false;
    }
    if (!this->Reply.empty())
    {
      ++this->Statistics[orc::RankStatistics::Steals];
      this->Statistics[orc::RankStatistics::TasksStolen] += this->Reply.size();
      this->Queue.Add(this->Reply);
      return true;
    }
  }
  return false;
}

bool BrickExchange::HasLeftoverMessage()
{
  this->Controller->Barrier();
  vtkMPICommunicator* comm = vtkMPICommunicator::SafeDownCast(this->Controller->GetCommunicator());
  int flag = 0, source = -1, size = 0;
  comm->Iprobe(vtkMultiProcessController::ANY_SOURCE, Tag, &flag, &source,
    static_cast<const char*>(nullptr), &size);
  return flag != 0;
}

void BrickExchange::Finish()
{
  this->SendToAll(EncodeSignal(MessageKind::Done));
  while (this->DoneRanks < this->Ranks - 1)
  {
    this->WaitForOne();
  }
  // Every request meant for this rank has arrived (each came before its sender's Done) and has been
  // answered: nothing more will be sent from here.
  this->SendToAll(EncodeSignal(MessageKind::Closed));
  while (this->ClosedRanks < this->Ranks - 1)
  {
    this->WaitForOne();
  }
  this->CompleteSends(true);
}

} // namespace orc
