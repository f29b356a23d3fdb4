// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::BrickExchange
 * @brief   the messages between ranks: brick fetches, task stealing, termination
 *
 * Sections 2.4-2.5 of the paper, over a vtkMPIController (a private one, split from the global
 * controller, so ParaView's own RMI traffic is never touched). All of it runs on the one thread that
 * calls it (RequestData's): pvbatch gives MPI_THREAD_SINGLE. Sends are non-blocking; receives take
 * only messages an Iprobe has seen, so a rank that waits for a brick or a steal reply keeps serving
 * the other ranks' brick and steal requests, and no two ranks can wait on each other.
 *
 * Stealing: a thief asks the other ranks one at a time, the one with the most tasks it knows of
 * first (orc::NextVictim), and is given the back half of that rank's queue. What a rank knows of the
 * others' queues comes with the messages: a steal reply says how many tasks its giver kept, a steal
 * request says that its sender's queue is empty, and so does Done (a rank that is done is not asked
 * again); a rank it has heard nothing from holds its first share still, as far as it knows.
 *
 * Termination: a rank whose queue is empty and whose steal attempts all came back empty tells every
 * other rank it is done, and keeps serving until every rank has said so. Work only moves from queues
 * to thieves, so once a rank has found all queues empty in turn it can never be needed for work
 * again, only for bricks. No global lock-step per task is needed.
 *
 * The end has two rounds. Done says a rank will ask for nothing more; once a rank has every other
 * rank's Done, every request meant for it has arrived and been answered, and it says Closed. A rank
 * leaves when it has every other rank's Closed: by then every reply meant for it has arrived, so no
 * message is left over, even from a render that stopped early.
 *
 * Faults: a received message is checked (orc::DecodeExchangeMessage) and against the protocol's
 * state (no brick data or steal reply that nobody awaits, one Done and one Closed per rank). A
 * malformed one, or Abort() on this rank, sends Abort to every rank; from then on no wait waits for
 * work or bricks, each rank's loop stops at its next poll, and all end, through the two rounds, with
 * the first rank's reason as their error.
 *
 * Every message is one buffer on one tag (kind, then payload), so the order of messages between two
 * ranks is kept (MPI's non-overtaking rule).
 *
 * @sa orc::DecodeExchangeMessage
 */
#ifndef orcBrickExchange_h
#define orcBrickExchange_h

#include "OctreeRayCastParallelModule.h" // for export macro
#include "orcExchangeMessage.h"
#include "orcProcessResources.h" // the ranks' CPU and memory statistics

#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <vector>

class vtkMPIController;

namespace orc
{

class BrickStore;
class TaskQueue;

/**
 * A fault-injection switch for the tests, from the environment: the integer value of variable
 * `name`, or -1 where it is unset. ORC_TEST_FAIL_RANK=r makes rank r fail after its first task, as
 * an error in the middle of a render would; ORC_TEST_MESSAGE_DELAY_US=n delays the handling of each
 * message by a random 0..n microseconds. Neither is meant for use outside the tests.
 */
OCTREERAYCASTPARALLEL_EXPORT int TestSwitch(const char* name);

/// What one rank did: an array of named statistics, in the order they are gathered.
struct OCTREERAYCASTPARALLEL_EXPORT RankStatistics
{
  enum Statistic
  {
    Rays, Samples, TasksDone, Steals, TasksStolen, TasksGiven, StealRequests, BricksFetched,
    BytesReceived, BytesSent, CacheHits, CacheMisses, Evictions, PeakBrickBytes, OwnBrickBytes,
    PeakCacheBytes, BusySeconds, IdleSeconds, FaultedTasks,
    CpuSeconds,         // CPU time of the rank's loop, all its threads (process CPU clock)
    CpuPlanningSeconds, // of it: finding the tasks' bricks (their footprints on the screen)
    CpuMarchSeconds,    // of it: marching (with the polls between a task's chunks, but not their serving)
    CpuServingSeconds,  // of it: answering other ranks (their bricks, their steals)
    CpuWaitingSeconds,  // of it: the rest (waiting for bricks, steals and the end; receiving)
    ImageBytesSent,     // the rank's lit pixels sent to the image's gatherer (index, RGBA bytes or floats)
    HostSharedBytes,    // other ranks' bricks read from this host's shared window (HostSharing)
    PeakResidentBytes,  // the process's peak resident memory so far (the window's pages count in each)
    ParkedRays,         // rays parked at a brick not held (each time one parks), fetching on demand
    FetchRounds,        // rounds of fetches for parked rays (each a wait for their bricks)
    Count
  };
  double Values[Count] = {};
  double& operator[](Statistic s) { return this->Values[s]; }
  double operator[](Statistic s) const { return this->Values[s]; }
  double* Data() { return this->Values; }
  /// The statistics' names, as orc-render's JSON and the field data's PerRank_ arrays call them.
  static const char* const* Names();
};

/**
 * The rank a thief asks next for work: of the ranks not yet `asked` in this attempt, not done and not
 * the thief itself, the one whose queue is known to be the longest (`known`, by rank), the nearest
 * after the thief in rank order among equals; -1 if none is left.
 */
OCTREERAYCASTPARALLEL_EXPORT int NextVictim(int thief, const std::vector<std::int64_t>& known,
  const std::vector<std::uint8_t>& done, const std::vector<std::uint8_t>& asked);

class OCTREERAYCASTPARALLEL_EXPORT BrickExchange
{
public:
  BrickExchange(vtkMPIController* controller, BrickStore& store, TaskQueue& queue,
    RankStatistics& statistics);
  ~BrickExchange();

  /// Ask the owners for remote bricks, all together, without waiting. They go into the store's
  /// cache as they arrive (in Poll, AwaitBricks, or any other wait).
  void RequestBricks(const std::vector<int>& bricks);

  /// Wait, serving others, until every brick asked for has arrived.
  void AwaitBricks();

  /// Bricks (marked by id) the cache must not evict to make room for arriving ones; null: any.
  void SetPinned(const std::vector<std::uint8_t>* pinned) { this->Pinned = pinned; }

  /// Ask the other ranks in turn (NextVictim) for work; true once some tasks were added to the queue.
  bool Steal();

  /// Serve whatever has arrived, without waiting.
  void Poll();

  /// Announce that this rank's work is done, then serve until every rank has closed (see above).
  void Finish();

  /// Stop the render on every rank, for `reason` (the first reason is kept).
  void Abort(const std::string& reason);
  /// True once this rank or another has aborted the render; then GetProblem() says why.
  bool Aborted() const { return !this->Problem.empty(); }
  const std::string& GetProblem() const { return this->Problem; }

  /**
   * For the fault tests (ORC_TEST_CORRUPT_MESSAGE): send the next rank a malformed message of
   * `variant` 1-5 (a request for a brick it does not own, brick data of the wrong size, an unknown
   * kind, a message too short for a kind, a steal reply with a task that does not exist).
   */
  void SendMalformedMessage(int variant);

  /**
   * After every rank's Finish() (collective: a barrier first): true if a message of the exchange is
   * still waiting here, which would be a flaw of the protocol (a reply nobody awaited).
   */
  bool HasLeftoverMessage();

private:
  static constexpr int Tag = 100;

  bool ReceiveOne();
  void WaitForOne(); // receive one message, idling meanwhile
  /// Check a message, time the serving, then HandleMessage; brick data keeps `buffer` (no copy).
  void Handle(int source, std::vector<char>& buffer);
  void HandleMessage(int source, const ExchangeMessage& message, std::vector<char>& buffer);
  /// Why a well-formed message is out of place in the protocol's state, or "".
  std::string OutOfPlace(int source, const ExchangeMessage& message) const;
  struct PendingSend;
  void Send(int destination, std::vector<char>&& message);
  /// Send `bytes` from `message`, which stays where it is until the send completes (an own brick in
  /// the store, which holds it for the whole render: CompleteSends waits before the render ends).
  void SendStored(int destination, const char* message, std::size_t bytes);
  void Post(
    int destination, const char* message, std::size_t bytes, std::unique_ptr<PendingSend>&& pending);
  void SendToAll(const std::vector<char>& message);
  void CompleteSends(bool wait);

  vtkMPIController* Controller;
  BrickStore& Store;
  TaskQueue& Queue;
  RankStatistics& Statistics;
  int Rank, Ranks;
  int Outstanding = 0;                  // bricks asked for, not yet arrived
  const std::vector<std::uint8_t>* Pinned = nullptr;
  bool AwaitingReply = false;
  std::vector<std::int64_t> Reply;
  int DoneRanks = 0, ClosedRanks = 0;
  std::vector<std::uint8_t> DoneFrom, ClosedFrom; // by rank
  std::vector<std::int64_t> KnownQueue;           // by rank: its queue's length, as last heard
  std::string Problem;                           // why the render was aborted; "" if it was not
  int DelayMicroseconds = -1; // ORC_TEST_MESSAGE_DELAY_US: random delays before handling messages
  std::uint64_t DelayState = 0;
  std::list<std::unique_ptr<PendingSend>> Sends;
};

} // namespace orc

#endif
