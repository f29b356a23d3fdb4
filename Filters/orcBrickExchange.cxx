#include "orcBrickExchange.h"

#include <ctime>

#include "orcBrickStore.h"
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
    "cpu_planning_seconds", "cpu_march_seconds", "cpu_serving_seconds", "cpu_waiting_seconds" };
  return names;
}

int TestSwitch(const char* name)
{
  const char* value = std::getenv(name);
  return value && *value ? std::atoi(value) : -1;
}

double ProcessCpuSeconds()
{
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct BrickExchange::PendingSend
{
  std::vector<char> Buffer;
  vtkMPICommunicator::Request Request;
};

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
V Read(const std::vector<char>& buffer, std::size_t offset)
{
  V value;
  std::memcpy(&value, buffer.data() + offset, sizeof(V));
  return value;
}

} // namespace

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
{
}

BrickExchange::~BrickExchange()
{
  this->CompleteSends(true);
}

void BrickExchange::Send(int destination, std::vector<char>&& message)
{
  auto pending = std::make_unique<PendingSend>();
  pending->Buffer = std::move(message);
  this->Statistics[orc::RankStatistics::BytesSent] += pending->Buffer.size();
  this->Controller->NoBlockSend(pending->Buffer.data(), static_cast<int>(pending->Buffer.size()),
    destination, Tag, pending->Request);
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

void BrickExchange::Handle(int source, std::vector<char>& message)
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
  const Kind kind = static_cast<Kind>(Read<std::int32_t>(message, 0));
  // Answering another rank (its bricks, its steal) is serving; the rest of the exchange is waiting.
  const bool serves = kind == BrickRequest || kind == StealRequest;
  const double cpuBefore = serves ? ProcessCpuSeconds() : 0.0;
  this->HandleMessage(kind, source, message);
  if (serves)
  {
    this->Statistics[RankStatistics::CpuServingSeconds] += ProcessCpuSeconds() - cpuBefore;
  }
}

void BrickExchange::HandleMessage(Kind kind, int source, std::vector<char>& message)
{
  switch (kind)
  {
    case BrickRequest:
    {
      for (std::size_t at = 4; at + 4 <= message.size(); at += 4)
      {
        const std::int32_t brick = Read<std::int32_t>(message, at);
        const char* voxels = this->Store.Find(brick);
        const std::size_t bytes = this->Store.BrickBytes(brick);
        std::vector<char> reply;
        Append(reply, static_cast<std::int32_t>(BrickData));
        Append(reply, brick);
        reply.resize(8 + bytes);
        std::memcpy(reply.data() + 8, voxels, bytes);
        this->Send(source, std::move(reply));
      }
      break;
    }
    case BrickData:
    {
      const std::int32_t brick = Read<std::int32_t>(message, 4);
      std::vector<char> voxels(message.begin() + 8, message.end());
      this->Statistics[orc::RankStatistics::BytesReceived] += message.size();
      ++this->Statistics[orc::RankStatistics::BricksFetched];
      this->Store.Insert(brick, std::move(voxels), this->Pinned);
      --this->Outstanding;
      break;
    }
    case StealRequest:
    {
      ++this->Statistics[orc::RankStatistics::StealRequests];
      const std::vector<std::int64_t> given = this->Queue.GiveHalf();
      this->Statistics[orc::RankStatistics::TasksGiven] += given.size();
      std::vector<char> reply;
      Append(reply, static_cast<std::int32_t>(StealReply));
      for (std::int64_t t : given)
      {
        Append(reply, t);
      }
      this->Send(source, std::move(reply));
      break;
    }
    case StealReply:
    {
      this->Reply.clear();
      for (std::size_t at = 4; at + 8 <= message.size(); at += 8)
      {
        this->Reply.push_back(Read<std::int64_t>(message, at));
      }
      this->AwaitingReply = false;
      break;
    }
    case Done:
      ++this->DoneRanks;
      break;
  }
}

void BrickExchange::RequestBricks(const std::vector<int>& bricks)
{
  std::vector<std::vector<char>> requests(this->Ranks);
  for (int brick : bricks)
  {
    std::vector<char>& request = requests[this->Store.Owner(brick)];
    if (request.empty())
    {
      Append(request, static_cast<std::int32_t>(BrickRequest));
    }
    Append(request, static_cast<std::int32_t>(brick));
    ++this->Outstanding;
  }
  for (int owner = 0; owner < this->Ranks; ++owner)
  {
    if (!requests[owner].empty())
    {
      this->Send(owner, std::move(requests[owner]));
    }
  }
}

void BrickExchange::AwaitBricks()
{
  while (this->Outstanding > 0)
  {
    this->WaitForOne();
  }
}

bool BrickExchange::Steal()
{
  for (int k = 1; k < this->Ranks; ++k)
  {
    const int victim = (this->Rank + k) % this->Ranks;
    std::vector<char> request;
    Append(request, static_cast<std::int32_t>(StealRequest));
    this->AwaitingReply = true;
    this->Send(victim, std::move(request));
    while (this->AwaitingReply)
    {
      this->WaitForOne();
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
  for (int k = 1; k < this->Ranks; ++k)
  {
    std::vector<char> done;
    Append(done, static_cast<std::int32_t>(Done));
    this->Send((this->Rank + k) % this->Ranks, std::move(done));
  }
  while (this->DoneRanks < this->Ranks - 1)
  {
    this->WaitForOne();
  }
  this->CompleteSends(true);
}

} // namespace orc
