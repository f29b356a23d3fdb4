// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The receiving rank that the message tests and the message fuzz target decode as.
#ifndef orcMessageReceiver_h
#define orcMessageReceiver_h

#include "orcBrickStore.h"
#include "orcExchangeMessage.h"

#include <string>
#include <vector>

namespace orctest
{

/// Rank 1 of 3, for a 40 x 30 x 20 volume of int16 in bricks of 8 (60 bricks), and 100 tasks.
struct MessageReceiver
{
  orc::BrickStore Store;
  orc::MessageLimits Limits;
  MessageReceiver()
  {
    const int dims[3] = { 40, 30, 20 };
    orc::BrickLayout layout;
    layout.Initialize(dims, 8);
    this->Store.Initialize(layout, 1, 3, 2, 1 << 20);
    this->Limits.Store = &this->Store;
    this->Limits.Tasks = 100;
  }
  /// Why `buffer` is refused ("(no reason given)" if it is without one), or "" if it decodes.
  std::string Problem(const std::vector<char>& buffer, orc::ExchangeMessage& message) const
  {
    std::string problem;
    const bool ok =
      orc::DecodeExchangeMessage(buffer.data(), buffer.size(), this->Limits, message, problem);
    return ok ? std::string() : problem.empty() ? std::string("(no reason given)") : problem;
  }
};

} // namespace orctest

#endif
