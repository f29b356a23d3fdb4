// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTaskQueue.h"

#include <algorithm>

namespace orc
{

std::int64_t TaskQueue::ContiguousShareBegin(
  std::int64_t tasks, int rank, int ranks, const std::vector<std::int64_t>& costs)
{
  if (rank <= 0 || rank >= ranks)
  {
    return rank <= 0 ? 0 : tasks;
  }
  // The costs' sum, in 128 bits: ranks times a sum of 64-bit costs may not fit in 64.
  __int128 total = 0;
  const bool weighted = static_cast<std::int64_t>(costs.size()) == tasks &&
    std::all_of(costs.begin(), costs.end(), [](std::int64_t c) { return c >= 0; });
  if (weighted)
  {
    for (const std::int64_t c : costs)
    {
      total += c;
    }
  }
  if (!weighted || total == 0)
  {
    return tasks * rank / ranks;
  }
  // Task t belongs to the first rank r whose cut r / ranks of the sum is past its middle, at
  // prefix(t) + cost(t) / 2: in twice the units, 2 ranks prefix(t) + ranks cost(t) >= 2 rank total.
  const __int128 cut = 2 * static_cast<__int128>(rank) * total;
  __int128 prefix = 0;
  for (std::int64_t t = 0; t < tasks; ++t)
  {
    if (2 * ranks * prefix + ranks * static_cast<__int128>(costs[t]) >= cut)
    {
      return t;
    }
    prefix += costs[t];
  }
  return tasks;
}

void TaskQueue::Assign(Schedule schedule, std::int64_t tasks, int rank, int ranks, TaskDirection direction,
  const std::vector<std::int64_t>& costs)
{
  this->Tasks.clear();
  this->TaskCount = tasks;
  if (schedule == Schedule::Interleaved || schedule == Schedule::InterleavedStealing)
  {
    for (std::int64_t t = rank; t < tasks; t += ranks)
    {
      this->Tasks.push_back(t);
    }
  }
  else
  {
    const std::int64_t end = ContiguousShareBegin(tasks, rank + 1, ranks, costs);
    for (std::int64_t t = ContiguousShareBegin(tasks, rank, ranks, costs); t < end; ++t)
    {
      this->Tasks.push_back(t);
    }
  }
  if (direction == TaskDirection::Backward)
  {
    std::reverse(this->Tasks.begin(), this->Tasks.end());
  }
}

std::int64_t TaskQueue::Take()
{
  const std::int64_t t = this->Tasks.front();
  this->Tasks.pop_front();
  return t;
}

std::vector<std::int64_t> TaskQueue::GiveHalf()
{
  std::vector<std::int64_t> given;
  const std::size_t count = this->Tasks.size() / 2;
  given.assign(this->Tasks.end() - count, this->Tasks.end());
  this->Tasks.erase(this->Tasks.end() - count, this->Tasks.end());
  return given;
}

void TaskQueue::Add(const std::vector<std::int64_t>& tasks)
{
  this->Tasks.insert(this->Tasks.end(), tasks.begin(), tasks.end());
}

} // namespace orc
