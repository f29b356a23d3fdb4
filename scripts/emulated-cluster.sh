#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Run a command (an mpirun of the caster) on an emulated cluster network: a private network namespace
# whose loopback is limited to RATE by a token bucket (tc tbf), with Open MPI told to use its TCP
# transport over that loopback instead of shared memory. Every message between ranks then crosses a
# link of that bandwidth, as between the nodes of a cluster. Needs root (ip netns, tc).
#   scripts/emulated-cluster.sh RATE COMMAND...     RATE as tc writes it: 1gbit, 100mbit, ...
#   e.g. scripts/emulated-cluster.sh 100mbit mpirun -np 2 build/bin/orc-render head.vti out.png --threads 1
# Exit status: the command's; 2 for a bad call; 77 where the machine cannot do it (not root, no ip or
# tc, no network namespaces), so that a test can be skipped rather than failed.
# (This kernel has no netem: latency is not emulated, only bandwidth. The loopback's MTU is lowered to
# 9000 so that the bucket's burst holds a whole packet; with the default 65536 every large packet is
# dropped and MPI hangs.)
set -euo pipefail
if (($# < 2)); then
  echo "usage: $0 RATE COMMAND..." >&2
  exit 2
fi
rate=$1
shift
if [[ ! $rate =~ ^[0-9]+(\.[0-9]+)?(bit|kbit|mbit|gbit)$ ]]; then
  echo "$0: the rate must be a number and a unit as tc writes it (1gbit, 100mbit, ...), not '$rate'" >&2
  exit 2
fi
if ((EUID != 0)) || ! command -v ip > /dev/null || ! command -v tc > /dev/null; then
  echo "$0: cannot run an emulated cluster here: it needs root and iproute2 (ip, tc)" >&2
  exit 77
fi
namespace=orc-cluster-$$
if ! ip netns add "$namespace"; then
  echo "$0: cannot run an emulated cluster here: no network namespace could be made" >&2
  exit 77
fi
trap 'ip netns del "$namespace" 2> /dev/null || true' EXIT
ip -n "$namespace" link set lo mtu 9000
ip -n "$namespace" link set lo up
ip netns exec "$namespace" tc qdisc add dev lo root tbf rate "$rate" burst 2mb latency 50ms
export OMPI_MCA_btl=tcp,self OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
ip netns exec "$namespace" "$@"
