// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTaskQueue.h"

#include <algorithm>

namespace orc
{

void TaskQueue::Assign(Schedule schedule, std::int64_t tasks, int rank, int ranks, TaskDirection direction)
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
    for (std::int64_t t = tasks * rank / ranks; t < tasks * (rank + 1) / ranks; ++t)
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
