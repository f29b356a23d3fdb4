// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcHostWindow.h"

#include "orcBrickExchange.h" // TestSwitch

#include "vtkMPI.h"
#include "vtkMPICommunicator.h"
#include "vtkMPIController.h"

namespace orc
{

struct HostWindow::Internals
{
  bool Created = false;
  MPI_Comm Host = MPI_COMM_NULL;
  MPI_Win Window = MPI_WIN_NULL;
  char* Mine = nullptr;
  std::vector<const char*> Parts; // by rank of the creating controller; null: another host
};

HostWindow::HostWindow()
  : Internal(new Internals)
{
}

HostWindow::~HostWindow()
{
  this->Release();
}

bool HostWindow::Create(vtkMPIController* ranks, std::size_t bytes, std::string& problem)
{
  this->Release();
  Internals& in = *this->Internal;
  vtkMPICommunicator* communicator = vtkMPICommunicator::SafeDownCast(ranks->GetCommunicator());
  MPI_Comm world = *communicator->GetMPIComm()->GetHandle();
  int rank = 0, count = 0;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &count);
  const int ranksPerHost = TestSwitch("ORC_TEST_RANKS_PER_HOST"); // the tests' emulated hosts
  const int grouped = ranksPerHost > 0
    ? MPI_Comm_split(world, rank / ranksPerHost, rank, &in.Host)
    : MPI_Comm_split_type(world, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &in.Host);
  if (grouped != MPI_SUCCESS)
  {
    problem = "MPI could not group the ranks by host (MPI_Comm_split_type).";
    return false;
  }
  // A part of at least one byte: a rank with no bricks still has a place in the window.
  void* base = nullptr;
  const int allocated = MPI_Win_allocate_shared(static_cast<MPI_Aint>(bytes > 0 ? bytes : 1), 1,
    MPI_INFO_NULL, in.Host, &base, &in.Window);
  int ok = allocated == MPI_SUCCESS ? 1 : 0, allOk = 0;
  MPI_Allreduce(&ok, &allOk, 1, MPI_INT, MPI_MIN, in.Host);
  if (!allOk)
  {
    if (allocated == MPI_SUCCESS)
    {
      MPI_Win_free(&in.Window);
    }
    MPI_Comm_free(&in.Host);
    problem = "MPI could not allocate the host's shared window of bricks (MPI_Win_allocate_shared): "
              "turn HostSharing off.";
    return false;
  }
  in.Created = true;
  in.Mine = static_cast<char*>(base);
  // Which ranks share this host, and where their parts are.
  MPI_Group worldGroup, hostGroup;
  MPI_Comm_group(world, &worldGroup);
  MPI_Comm_group(in.Host, &hostGroup);
  std::vector<int> all(static_cast<std::size_t>(count)), onHost(static_cast<std::size_t>(count));
  for (int r = 0; r < count; ++r)
  {
    all[r] = r;
  }
  MPI_Group_translate_ranks(worldGroup, count, all.data(), hostGroup, onHost.data());
  MPI_Group_free(&worldGroup);
  MPI_Group_free(&hostGroup);
  in.Parts.assign(static_cast<std::size_t>(count), nullptr);
  for (int r = 0; r < count; ++r)
  {
    if (onHost[r] != MPI_UNDEFINED)
    {
      MPI_Aint size = 0;
      int unit = 0;
      void* part = nullptr;
      MPI_Win_shared_query(in.Window, onHost[r], &size, &unit, &part);
      in.Parts[r] = static_cast<const char*>(part);
    }
  }
  return true;
}

void HostWindow::Expose()
{
  if (this->Internal->Created)
  {
    MPI_Win_fence(0, this->Internal->Window);
  }
}

void HostWindow::Release()
{
  Internals& in = *this->Internal;
  if (!in.Created)
  {
    return;
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized)
  {
    MPI_Win_free(&in.Window);
    MPI_Comm_free(&in.Host);
  }
  in = Internals();
}

char* HostWindow::Mine() const
{
  return this->Internal->Mine;
}

const char* HostWindow::PartOf(int rank) const
{
  const std::vector<const char*>& parts = this->Internal->Parts;
  return rank >= 0 && rank < static_cast<int>(parts.size()) ? parts[rank] : nullptr;
}

int HostWindow::GetNumberOfHostRanks() const
{
  int count = 0;
  for (const char* part : this->Internal->Parts)
  {
    count += part ? 1 : 0;
  }
  return count;
}

} // namespace orc
