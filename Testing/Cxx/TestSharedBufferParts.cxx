// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The parts of the shared buffer on their own: the brick layout, the pieces' coverage, the brick store's
// LRU cache (budget, pinning, recency), the task queue's schedules and stealing, and the messages.
#include "orcBrickExchange.h"
#include "orcBrickStore.h"
#include "orcExchangeMessage.h"
#include "orcMessageReceiver.h"
#include "orcSharedBuffer.h"
#include "orcTaskQueue.h"
#include "orcTestHelpers.h"

#include "vtkNew.h"
#include "vtkPOctreeRayCaster.h"
#include "vtkDummyCommunicator.h"
#include "vtkDummyController.h"
#include "vtkObjectFactory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <set>
#include <vector>

namespace
{

/// A communicator that says there are two processes, and is not MPI's (what a user could hand over).
class TwoProcessCommunicator : public vtkDummyCommunicator
{
public:
  static TwoProcessCommunicator* New();
  vtkTypeMacro(TwoProcessCommunicator, vtkDummyCommunicator);

protected:
  TwoProcessCommunicator()
  {
    this->MaximumNumberOfProcesses = 2;
    this->NumberOfProcesses = 2;
  }
};
vtkStandardNewMacro(TwoProcessCommunicator);

std::vector<char> Bytes(std::size_t n, char value)
{
  return std::vector<char>(n, value);
}

/// The ranks a thief asks, in order, in one attempt to steal (as BrickExchange::Steal asks them).
std::vector<int> AskingOrder(
  int thief, const std::vector<std::int64_t>& known, const std::vector<std::uint8_t>& done)
{
  std::vector<std::uint8_t> asked(known.size(), 0);
  std::vector<int> order;
  for (int victim; (victim = orc::NextVictim(thief, known, done, asked)) >= 0;)
  {
    EXPECT_FALSE(asked[victim]) << "rank " << victim << " asked twice";
    if (asked[victim])
    {
      break;
    }
    asked[victim] = 1;
    order.push_back(victim);
  }
  return order;
}

} // namespace

TEST(BrickLayout, BricksTileTheCellsWithAOneVoxelApron)
{
  const int dims[3] = { 37, 20, 9 }; // cells 36 x 19 x 8
  orc::BrickLayout layout;
  layout.Initialize(dims, 16);
  ASSERT_EQ(layout.GetBrickDims()[0], 3);
  ASSERT_EQ(layout.GetBrickDims()[1], 2);
  ASSERT_EQ(layout.GetBrickDims()[2], 1);
  // Every voxel lies in some brick's box; every cell's 8 corners lie in one brick's box.
  std::vector<int> covered(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0);
  std::size_t voxels = 0;
  for (int b = 0; b < layout.GetNumberOfBricks(); ++b)
  {
    int box[6];
    layout.VoxelBox(b, box);
    const std::size_t count = static_cast<std::size_t>(box[1] - box[0] + 1) * (box[3] - box[2] + 1) *
      (box[5] - box[4] + 1);
    EXPECT_EQ(layout.VoxelCount(b), count);
    voxels += count;
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_GE(box[2 * k], 0);
      EXPECT_LE(box[2 * k + 1], dims[k] - 1);
      EXPECT_LE(box[2 * k + 1] - box[2 * k], 16); // 16 cells: 17 voxels at most
    }
    for (int z = box[4]; z <= box[5]; ++z)
      for (int y = box[2]; y <= box[3]; ++y)
        for (int x = box[0]; x <= box[1]; ++x)
          covered[(static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x] = 1;
  }
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), static_cast<long>(covered.size()));
  EXPECT_GT(voxels, covered.size()); // the aprons are shared
}

TEST(BrickLayout, AShadingApronHoldsEveryGradientStencilOfTheBricksCells)
{
  // With an apron of 1, brick (a) holds voxels [16a - 1, 16a + 17] clipped: for each of its cells
  // i, the voxels i - 1 .. i + 2 a central-difference gradient reads (where the volume has them).
  // At the near faces its slot of 19 voxels (or the volume's, if fewer) starts at 0 and so holds one
  // more on the far side.
  const int dims[3] = { 37, 20, 9 };
  orc::BrickLayout layout;
  layout.Initialize(dims, 16, 1);
  EXPECT_EQ(layout.GetApron(), 1);
  for (int b = 0; b < layout.GetNumberOfBricks(); ++b)
  {
    int box[6];
    layout.VoxelBox(b, box);
    const int index[3] = { b % 3, (b / 3) % 2, b / 6 };
    for (int k = 0; k < 3; ++k)
    {
      const int firstCell = 16 * index[k], lastCell = std::min(16 * index[k] + 15, dims[k] - 2);
      EXPECT_EQ(box[2 * k], std::max(0, firstCell - 1)) << "brick " << b << " axis " << k;
      const int farApron = index[k] == 0 ? 3 : 2;
      EXPECT_EQ(box[2 * k + 1], std::min(lastCell + farApron, dims[k] - 1)) << "brick " << b << " axis " << k;
      int slot[6];
      layout.SlotBox(b, slot);
      EXPECT_EQ(slot[2 * k], box[2 * k]);
      EXPECT_EQ(slot[2 * k + 1] - slot[2 * k] + 1, layout.GetSlotDims()[k]);
      EXPECT_EQ(layout.GetSlotDims()[k], std::min(19, dims[k]));
    }
  }
}

TEST(SharedBuffer, PiecesCoverTheVolumeExactlyWhenEveryVoxelIsInOne)
{
  // Against brute force: boxes of random extent (some empty, some past the volume's faces), in sets
  // that leave holes or not; and the extent translator's split, whose neighbours share a face.
  std::mt19937 random(7);
  int covering = 0, holed = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    const int dims[3] = { 1 + static_cast<int>(random() % 9), 1 + static_cast<int>(random() % 9),
      1 + static_cast<int>(random() % 9) };
    const int count = 1 + static_cast<int>(random() % 5);
    std::vector<int> pieces(6 * count);
    std::vector<std::uint8_t> held(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0);
    for (int r = 0; r < count; ++r)
    {
      int* p = &pieces[6 * r];
      for (int a = 0; a < 3; ++a)
      {
        // Mostly large boxes, so that some sets cover; -1 and dims[a] reach past the faces.
        p[2 * a] = static_cast<int>(random() % 3) == 0 ? -1 : static_cast<int>(random() % dims[a]);
        p[2 * a + 1] = static_cast<int>(random() % 2) == 0 ? dims[a] : static_cast<int>(random() % dims[a]) - 1;
      }
      for (int z = std::max(p[4], 0); z <= std::min(p[5], dims[2] - 1); ++z)
        for (int y = std::max(p[2], 0); y <= std::min(p[3], dims[1] - 1); ++y)
          for (int x = std::max(p[0], 0); x <= std::min(p[1], dims[0] - 1); ++x)
            held[(static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x] = 1;
    }
    const bool all = std::all_of(held.begin(), held.end(), [](std::uint8_t h) { return h != 0; });
    EXPECT_EQ(orc::detail::PiecesCoverVolume(pieces, count, dims), all) << "trial " << trial;
    (all ? covering : holed) += 1;
  }
  EXPECT_GT(covering, 20); // both answers were asked for
  EXPECT_GT(holed, 20);

  const int dims[3] = { 30, 17, 11 }, whole[6] = { 0, 29, 0, 16, 0, 10 };
  std::vector<int> pieces(6 * 5);
  for (int r = 0; r < 5; ++r)
  {
    vtkPOctreeRayCaster::ComputePieceExtent(r, 5, whole, &pieces[6 * r]);
  }
  EXPECT_TRUE(orc::detail::PiecesCoverVolume(pieces, 5, dims));
  pieces[6 * 2 + 1] -= 2; // one piece two voxels short on x: neighbours share one face voxel only
  EXPECT_FALSE(orc::detail::PiecesCoverVolume(pieces, 5, dims));
}

TEST(vtkPOctreeRayCaster, SeveralProcessesWithoutMPIAreAClearError)
{
  // A controller of two processes that is not a vtkMPIController: refused with the reason, before
  // anything is read or built. With no controller it renders as the serial caster.
  vtkNew<TwoProcessCommunicator> two;
  vtkNew<vtkDummyController> controller;
  controller->SetCommunicator(two);
  ASSERT_EQ(controller->GetNumberOfProcesses(), 2);
  vtkNew<vtkPOctreeRayCaster> caster;
  const int dims[3] = { 9, 8, 7 };
  const double white[3] = { 1, 1, 1 };
  caster->SetInputData(orctest::MakeVolume(dims, [](int i, int j, int k) { return 0.5 * (i + j + k); }));
  caster->SetVolumeProperty(orctest::ConstantProperty(white, 0.2, 1.0));
  caster->SetImageSize(16, 12);
  caster->SetController(controller);
  EXPECT_EQ(caster->GetNumberOfRanks(), 2);
  const std::string error = orctest::RenderError(caster);
  EXPECT_NE(error.find("needs a vtkMPIController, not a vtkDummyController"), std::string::npos) << error;
  caster->SetController(nullptr);
  EXPECT_EQ(orctest::RenderError(caster), "");
  EXPECT_EQ(orctest::Statistic(caster, "Ranks"), 1);
}

TEST(BrickStore, OwnsRoundRobinAndKeepsTheCacheWithinItsBudgetLeastRecentlyUsedFirst)
{
  const int dims[3] = { 33, 33, 33 }; // 2 x 2 x 2 bricks of 16 cells: 17^3 voxels each
  orc::BrickLayout layout;
  layout.Initialize(dims, 16);
  orc::BrickStore store;
  const std::size_t brick = layout.VoxelCount(0);
  store.Initialize(layout, 1, 3, 1, 2 * brick); // rank 1 of 3, room for two bricks
  EXPECT_TRUE(store.IsOwn(1));
  EXPECT_TRUE(store.IsOwn(4));
  EXPECT_FALSE(store.IsOwn(0));
  EXPECT_EQ(store.Owner(5), 2);
  const std::vector<char> ownVoxels = Bytes(store.BrickBytes(1), 1);
  store.StoreOwn(1, orc::EncodeBrickData(1, ownVoxels.data(), ownVoxels.size()));
  EXPECT_EQ(store.GetOwnBytes(), store.BrickBytes(1));
  ASSERT_NE(store.Find(1), nullptr);
  EXPECT_EQ(store.Find(1)[0], 1);
  EXPECT_EQ(store.Find(0), nullptr);

  ASSERT_TRUE(store.Insert(0, Bytes(store.BrickBytes(0), 10)));
  ASSERT_TRUE(store.Insert(2, Bytes(store.BrickBytes(2), 12)));
  EXPECT_EQ(store.GetCacheBytes(), 2 * brick);
  ASSERT_NE(store.Find(0), nullptr); // 0 is now the most recently used: 2 goes first
  ASSERT_TRUE(store.Insert(3, Bytes(store.BrickBytes(3), 13)));
  EXPECT_EQ(store.GetEvictions(), 1);
  EXPECT_EQ(store.Find(2), nullptr);
  ASSERT_NE(store.Find(0), nullptr);
  EXPECT_EQ(store.Find(0)[0], 10);
  EXPECT_EQ(store.Table()[3], store.Find(3));
  EXPECT_EQ(store.Table()[2], nullptr);
  EXPECT_LE(store.GetPeakCacheBytes(), store.GetCacheBudget());

  // Pinned bricks are never evicted: with both cached bricks pinned, a third does not fit.
  std::vector<std::uint8_t> pinned(layout.GetNumberOfBricks(), 0);
  pinned[0] = pinned[3] = 1;
  EXPECT_FALSE(store.Insert(5, Bytes(store.BrickBytes(5), 15), &pinned));
  EXPECT_NE(store.Find(0), nullptr);
  EXPECT_NE(store.Find(3), nullptr);
  EXPECT_EQ(store.Find(5), nullptr);
  pinned[3] = 0;
  EXPECT_TRUE(store.Insert(5, Bytes(store.BrickBytes(5), 15), &pinned));
  EXPECT_EQ(store.Find(3), nullptr);
  EXPECT_LE(store.GetCacheBytes(), store.GetCacheBudget());
}

// An owner answers a request from where its brick is stored: the stored brick is its brick data
// message, which decodes to the brick, with the voxels the store reads; a brick that is not the
// rank's own, or not held, has none.
TEST(BrickStore, AnOwnBrickIsStoredAsTheMessageThatSendsIt)
{
  const int dims[3] = { 33, 17, 17 }; // two bricks
  orc::BrickLayout layout;
  layout.Initialize(dims, 16);
  orc::BrickStore owner, receiver;
  owner.Initialize(layout, 1, 2, 2, layout.VoxelCount(0) * 2); // rank 1 of 2 owns brick 1
  receiver.Initialize(layout, 0, 2, 2, layout.VoxelCount(1) * 2);
  EXPECT_EQ(owner.OwnMessage(1), nullptr); // not held yet
  const std::vector<char> voxels = Bytes(owner.BrickBytes(1), 9);
  owner.StoreOwn(1, orc::EncodeBrickData(1, voxels.data(), voxels.size()));
  const char* stored = owner.OwnMessage(1);
  ASSERT_NE(stored, nullptr);
  EXPECT_EQ(stored + orc::BrickDataHeaderBytes, owner.Find(1));
  EXPECT_EQ(owner.OwnMessage(0), nullptr); // rank 0's
  EXPECT_EQ(receiver.OwnMessage(1), nullptr);

  orc::ExchangeMessage decoded;
  orc::MessageLimits limits;
  limits.Store = &receiver;
  std::string problem;
  ASSERT_TRUE(orc::DecodeExchangeMessage(
    stored, orc::BrickDataHeaderBytes + owner.BrickBytes(1), limits, decoded, problem))
    << problem;
  EXPECT_EQ(decoded.Kind, orc::MessageKind::BrickData);
  ASSERT_EQ(decoded.Bricks.size(), 1u);
  EXPECT_EQ(decoded.Bricks[0], 1);
  EXPECT_EQ(decoded.Voxels, owner.Find(1));
  EXPECT_EQ(decoded.VoxelBytes, voxels.size());
  EXPECT_TRUE(std::equal(voxels.begin(), voxels.end(), decoded.Voxels));
}

// A fetched brick stays in the message it came in: the cache holds the decoded message's own bytes,
// the voxels where the message has them, and counts only the voxels against its budget.
TEST(BrickStore, AFetchedBrickIsKeptInItsMessageWithoutACopy)
{
  const int dims[3] = { 33, 17, 17 }; // two bricks
  orc::BrickLayout layout;
  layout.Initialize(dims, 16);
  orc::BrickStore store;
  store.Initialize(layout, 0, 2, 2, layout.VoxelCount(1) * 2); // room for rank 1's brick of shorts
  const std::vector<char> voxels = Bytes(store.BrickBytes(1), 7);
  std::vector<char> message = orc::EncodeBrickData(1, voxels.data(), voxels.size());
  orc::ExchangeMessage decoded;
  orc::MessageLimits limits;
  limits.Store = &store;
  std::string problem;
  ASSERT_TRUE(orc::DecodeExchangeMessage(message.data(), message.size(), limits, decoded, problem))
    << problem;
  const char* where = decoded.Voxels;
  const std::size_t offset = static_cast<std::size_t>(where - message.data());
  ASSERT_TRUE(store.Insert(1, std::move(message), offset));
  EXPECT_EQ(store.Find(1), where) << "the cache copied the brick";
  EXPECT_EQ(0, std::memcmp(store.Find(1), voxels.data(), voxels.size()));
  EXPECT_EQ(store.GetCacheBytes(), store.BrickBytes(1));
}

TEST(BrickStore, ABrickLargerThanTheBudgetIsRefused)
{
  const int dims[3] = { 33, 17, 17 }; // two bricks
  orc::BrickLayout layout;
  layout.Initialize(dims, 16);
  orc::BrickStore store;
  store.Initialize(layout, 0, 2, 2, 100); // a remote brick of 17^3 shorts does not fit in 100 bytes
  ASSERT_FALSE(store.IsOwn(1));
  EXPECT_FALSE(store.Insert(1, Bytes(store.BrickBytes(1), 1)));
  EXPECT_EQ(store.GetCacheBytes(), 0u);
  EXPECT_EQ(store.Find(1), nullptr);
}

TEST(TaskQueue, SchedulesShareEveryTaskOnceAndThievesTakeTheBackHalf)
{
  const std::int64_t tasks = 23;
  for (orc::Schedule schedule : { orc::Schedule::Contiguous, orc::Schedule::Interleaved,
         orc::Schedule::Stealing, orc::Schedule::InterleavedStealing })
  {
    SCOPED_TRACE(static_cast<int>(schedule));
    std::multiset<std::int64_t> all;
    for (int rank = 0; rank < 4; ++rank)
    {
      orc::TaskQueue queue;
      queue.Assign(schedule, tasks, rank, 4);
      std::int64_t previous = -1;
      while (!queue.Empty())
      {
        const std::int64_t t = queue.Take();
        EXPECT_GT(t, previous); // in curve order
        previous = t;
        if (schedule == orc::Schedule::Interleaved || schedule == orc::Schedule::InterleavedStealing)
        {
          EXPECT_EQ(t % 4, rank); // round-robin
        }
        all.insert(t);
      }
    }
    ASSERT_EQ(all.size(), static_cast<std::size_t>(tasks));
    EXPECT_EQ(std::set<std::int64_t>(all.begin(), all.end()).size(), static_cast<std::size_t>(tasks));
  }
  EXPECT_TRUE(orc::TaskQueue::Steals(orc::Schedule::Stealing));
  EXPECT_FALSE(orc::TaskQueue::Steals(orc::Schedule::Interleaved));

  orc::TaskQueue victim, thief;
  victim.Assign(orc::Schedule::Contiguous, 10, 0, 1); // 0..9
  const std::vector<std::int64_t> given = victim.GiveHalf();
  EXPECT_EQ(given, (std::vector<std::int64_t>{ 5, 6, 7, 8, 9 }));
  EXPECT_EQ(victim.Size(), 5u);
  thief.Add(given);
  EXPECT_EQ(thief.Take(), 5);
  orc::TaskQueue single;
  single.Assign(orc::Schedule::Contiguous, 1, 0, 1);
  EXPECT_TRUE(single.GiveHalf().empty()); // rounded down: the owner keeps its last task
  EXPECT_EQ(single.Size(), 1u);
}

TEST(TaskQueue, ContiguousSharesFollowEarlierCostsAndTileTheTasks)
{
  // Eight cheap tasks and two dear ones: the second rank's share begins at the task whose middle is
  // at half the sum (28): task 8 ends at 18, its middle 13 before it; task 9's middle 23 after.
  const std::vector<std::int64_t> costs = { 1, 1, 1, 1, 1, 1, 1, 1, 10, 10 };
  EXPECT_EQ(orc::TaskQueue::ContiguousShareBegin(10, 1, 2, costs), 9);
  EXPECT_EQ(orc::TaskQueue::ContiguousShareBegin(10, 1, 2), 5); // no costs: equal counts
  orc::TaskQueue first, second;
  first.Assign(orc::Schedule::Stealing, 10, 0, 2, orc::TaskDirection::Forward, costs);
  second.Assign(orc::Schedule::Contiguous, 10, 1, 2, orc::TaskDirection::Backward, costs);
  EXPECT_EQ(first.Size(), 9u);
  EXPECT_EQ(second.Take(), 9);
  orc::TaskQueue interleaved; // round-robin ignores costs
  interleaved.Assign(orc::Schedule::Interleaved, 10, 0, 2, orc::TaskDirection::Forward, costs);
  EXPECT_EQ(interleaved.Size(), 5u);
  // Costs that cannot be followed give equal counts: the wrong number, a negative one, all zero.
  for (const std::vector<std::int64_t>& bad : { std::vector<std::int64_t>(9, 1),
         std::vector<std::int64_t>{ 1, 1, 1, 1, 1, 1, 1, 1, 1, -1 }, std::vector<std::int64_t>(10, 0) })
  {
    EXPECT_EQ(orc::TaskQueue::ContiguousShareBegin(10, 1, 2, bad), 5);
  }
  // Random costs, some huge: for every rank count the shares tile the tasks in order, and each
  // share's cost is within one task's of an equal part.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial)
  {
    const std::int64_t tasks = 1 + static_cast<std::int64_t>(rng() % 300);
    std::vector<std::int64_t> random(static_cast<std::size_t>(tasks));
    std::int64_t dearest = 0;
    for (std::int64_t& c : random)
    {
      c = rng() % 4 == 0 ? static_cast<std::int64_t>(rng() >> 2) : static_cast<std::int64_t>(rng() % 1000);
      dearest = std::max(dearest, c);
    }
    long double total = 0;
    for (const std::int64_t c : random)
    {
      total += c;
    }
    for (int ranks = 1; ranks <= 9; ++ranks)
    {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " tasks " << tasks << " ranks " << ranks);
      std::int64_t begin = orc::TaskQueue::ContiguousShareBegin(tasks, 0, ranks, random);
      EXPECT_EQ(begin, 0);
      for (int rank = 0; rank < ranks; ++rank)
      {
        const std::int64_t end = orc::TaskQueue::ContiguousShareBegin(tasks, rank + 1, ranks, random);
        ASSERT_GE(end, begin);
        long double share = 0;
        for (std::int64_t t = begin; t < end; ++t)
        {
          share += random[static_cast<std::size_t>(t)];
        }
        EXPECT_LE(std::fabs(share - total / ranks), static_cast<long double>(dearest) * 1.0001L);
        orc::TaskQueue queue;
        queue.Assign(orc::Schedule::Contiguous, tasks, rank, ranks, orc::TaskDirection::Forward, random);
        EXPECT_EQ(static_cast<std::int64_t>(queue.Size()), end - begin);
        begin = end;
      }
      EXPECT_EQ(begin, tasks);
    }
  }
}

TEST(TaskQueue, BackwardsARankTakesTheSameShareAgainstTheCurveAndThievesTheEndItReachesLast)
{
  for (orc::Schedule schedule : { orc::Schedule::Stealing, orc::Schedule::InterleavedStealing })
  {
    SCOPED_TRACE(static_cast<int>(schedule));
    for (int rank = 0; rank < 3; ++rank)
    {
      orc::TaskQueue forward, backward;
      forward.Assign(schedule, 20, rank, 3, orc::TaskDirection::Forward);
      backward.Assign(schedule, 20, rank, 3, orc::TaskDirection::Backward);
      std::vector<std::int64_t> ahead, behind;
      while (!forward.Empty())
      {
        ahead.push_back(forward.Take());
      }
      while (!backward.Empty())
      {
        behind.push_back(backward.Take());
      }
      ASSERT_FALSE(ahead.empty());
      EXPECT_EQ(behind, std::vector<std::int64_t>(ahead.rbegin(), ahead.rend()));
    }
  }
  orc::TaskQueue victim;
  victim.Assign(orc::Schedule::Stealing, 10, 0, 1, orc::TaskDirection::Backward); // 9..0
  EXPECT_EQ(victim.GiveHalf(), (std::vector<std::int64_t>{ 4, 3, 2, 1, 0 }));
  EXPECT_EQ(victim.Take(), 9);
}

TEST(BrickExchange, AThiefAsksTheLongestKnownQueueFirstAndEachRankOnce)
{
  // Rank 2 of 6 steals; rank 5 is done. The longest first, equals (1 and 3) nearest after the thief
  // first, the done rank and the thief never.
  EXPECT_EQ(AskingOrder(2, { 4, 9, 0, 9, 1, 30 }, { 0, 0, 0, 0, 0, 1 }), std::vector<int>({ 3, 1, 0, 4 }));
  // Knowing nothing yet (every share alike), a thief asks in rank order after itself, as a ring.
  EXPECT_EQ(AskingOrder(2, std::vector<std::int64_t>(4, 16), std::vector<std::uint8_t>(4, 0)),
    std::vector<int>({ 3, 0, 1 }));
  // One rank: nobody to ask.
  EXPECT_TRUE(AskingOrder(0, { 5 }, { 0 }).empty());
}

TEST(ExchangeMessage, EveryKindDecodesAsItWasEncoded)
{
  const orctest::MessageReceiver rank1;
  orc::ExchangeMessage m;
  EXPECT_EQ(rank1.Problem(orc::EncodeBrickRequest({ 1, 4, 7 }), m), "");
  EXPECT_EQ(m.Kind, orc::MessageKind::BrickRequest);
  EXPECT_EQ(m.Bricks, std::vector<int>({ 1, 4, 7 }));

  const std::vector<char> voxels(rank1.Store.BrickBytes(2), 'v');
  const std::vector<char> brickData = orc::EncodeBrickData(2, voxels.data(), voxels.size());
  EXPECT_EQ(rank1.Problem(brickData, m), ""); // m.Voxels points into brickData
  EXPECT_EQ(m.Voxels, brickData.data() + 8);
  EXPECT_EQ(m.Kind, orc::MessageKind::BrickData);
  ASSERT_EQ(m.VoxelBytes, voxels.size());
  EXPECT_EQ(std::memcmp(m.Voxels, voxels.data(), voxels.size()), 0);

  EXPECT_EQ(rank1.Problem(orc::EncodeStealReply({ 0, 99, 42 }, 7), m), "");
  EXPECT_EQ(m.Tasks, std::vector<std::int64_t>({ 0, 99, 42 }));
  EXPECT_EQ(m.TasksLeft, 7);
  EXPECT_EQ(rank1.Problem(orc::EncodeStealReply({}, 0), m), ""); // nothing to give
  EXPECT_TRUE(m.Tasks.empty());
  EXPECT_EQ(m.TasksLeft, 0);

  for (orc::MessageKind signal :
    { orc::MessageKind::StealRequest, orc::MessageKind::Done, orc::MessageKind::Closed })
  {
    EXPECT_EQ(rank1.Problem(orc::EncodeSignal(signal), m), "");
    EXPECT_EQ(m.Kind, signal);
  }
  EXPECT_EQ(rank1.Problem(orc::EncodeAbort("out of memory"), m), "");
  EXPECT_EQ(m.Reason, "out of memory");
  EXPECT_EQ(orc::EncodeAbort(std::string(5000, 'x')).size(), 4 + orc::MaxAbortReason);
}

TEST(ExchangeMessage, MalformedMessagesAreRefusedWithAReason)
{
  const orctest::MessageReceiver rank1;
  orc::ExchangeMessage m;
  const int bricks = rank1.Store.GetNumberOfBricks();
  const std::vector<char> brickOf2(rank1.Store.BrickBytes(2), 0);
  std::vector<char> requestPlusByte = orc::EncodeBrickRequest({ 1 });
  requestPlusByte.push_back(0);
  std::vector<char> stealReplyCut = orc::EncodeStealReply({ 5 }, 1);
  stealReplyCut.pop_back();
  std::vector<char> doneWithPayload = orc::EncodeSignal(orc::MessageKind::Done);
  doneWithPayload.push_back(1);
  const struct
  {
    std::vector<char> Buffer;
    const char* Reason;
  } cases[] = {
    { {}, "too short for its kind" },
    { { 2, 0, 0 }, "too short for its kind" },
    { orc::EncodeSignal(static_cast<orc::MessageKind>(0)), "unknown kind 0" },
    { orc::EncodeSignal(static_cast<orc::MessageKind>(-7)), "unknown kind -7" },
    { orc::EncodeBrickRequest({}), "at least one" },
    { requestPlusByte, "whole number of ids" },
    { orc::EncodeBrickRequest({ 1, 2 }), "brick 2, which this rank does not own" },
    { orc::EncodeBrickRequest({ -2 }), "brick -2" },
    { orc::EncodeBrickRequest({ bricks + 1 }), "which this rank does not own" },
    { { 2, 0, 0, 0, 2, 0 }, "too short for a brick id" },
    { orc::EncodeBrickData(1, brickOf2.data(), rank1.Store.BrickBytes(1)), "not another rank's brick" },
    { orc::EncodeBrickData(bricks, brickOf2.data(), 0), "not another rank's brick" },
    { orc::EncodeBrickData(2, brickOf2.data(), brickOf2.size() - 1), "bytes instead of" },
    { orc::EncodeStealReply({ 100 }, 0), "task 100 of 100" },
    { orc::EncodeStealReply({ -1 }, 0), "task -1" },
    { orc::EncodeStealReply({ 3 }, -1), "keeping -1 tasks" },
    { orc::EncodeStealReply({}, 101), "keeping 101 tasks of 100" },
    { { 4, 0, 0, 0, 1, 0, 0, 0 }, "a count of tasks kept" },
    { stealReplyCut, "whole task ids" },
    { doneWithPayload, "payload" },
  };
  for (const auto& c : cases)
  {
    const std::string problem = rank1.Problem(c.Buffer, m);
    EXPECT_NE(problem.find(c.Reason), std::string::npos) << "expected '" << c.Reason << "', got '" << problem << "'";
  }
}
