// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::HostWindow
 * @brief   memory that the ranks on one host share: each rank's part, readable by all of them
 *
 * The distributed shared buffer's host sharing (the distributed issue): the ranks that share a node
 * (MPI_Comm_split_type with MPI_COMM_TYPE_SHARED) allocate one MPI shared-memory window
 * (MPI_Win_allocate_shared), each rank its own part, and find the others' parts by
 * MPI_Win_shared_query. A rank writes its part, then Expose() (a fence over the host's ranks) makes
 * it readable by the others; from then on the window is only read. So `mpirun -np 16` on one node
 * holds each brick once, and no brick travels between ranks of one node. It needs no thread support
 * from MPI (MPI_THREAD_SINGLE does): every call is made by the rank's one MPI thread.
 *
 * Create, Expose and the release (Release or the destructor) are collective over the ranks that
 * created it, as MPI_Win_free is; the caster creates and releases windows only in its collective
 * build of the shared buffer and when it is destroyed, which every rank does alike. After
 * MPI_Finalize the release only forgets the window (MPI can no longer free it).
 *
 * For the tests, ORC_TEST_RANKS_PER_HOST=n (orc::TestSwitch) groups the ranks n to a "host" by rank
 * instead (MPI_Comm_split), so that one machine plays several hosts: bricks of other "hosts" then
 * travel by message, from their owners' parts of the windows.
 *
 * @sa orc::BrickStore, orc::BuildSharedBuffer
 */
#ifndef orcHostWindow_h
#define orcHostWindow_h

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

class vtkMPIController;

namespace orc
{

class HostWindow
{
public:
  HostWindow();
  ~HostWindow();
  HostWindow(const HostWindow&) = delete;
  HostWindow& operator=(const HostWindow&) = delete;

  /**
   * Collective over `ranks`: allocate this rank's part of `bytes` in its host's window. False, with
   * a problem, if MPI refuses (the same on every rank of the host).
   */
  bool Create(vtkMPIController* ranks, std::size_t bytes, std::string& problem);
  /// Collective over the host's ranks: the parts written so far become readable by all of them.
  void Expose();
  /// Collective over the host's ranks: free the window (nothing if none was created).
  void Release();

  /// This rank's part, to write before Expose().
  char* Mine() const;
  /// The part of the rank `rank` (of the controller given to Create), or null if it is on another host.
  const char* PartOf(int rank) const;
  /// How many ranks share this host's window (0 before Create).
  int GetNumberOfHostRanks() const;

private:
  struct Internals;
  std::unique_ptr<Internals> Internal;
};

} // namespace orc

#endif
