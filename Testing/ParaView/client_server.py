# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Run a pvpython client script against `mpirun -np RANKS pvserver`, both on the display of the
xvfb-run the test runs under.

usage: client_server.py MPIEXEC RANKS PVSERVER PVPYTHON PORT SCRIPT [ARGS...]
The client runs SCRIPT ARGS --connect localhost:PORT; the exit status is the client's (2 if the server
never listened). The server ends when its client disconnects, or is killed after 60 s. When the client
fails, the server's own output is printed after the client's, so that a crash on the server is seen.
"""
import os
import signal
import subprocess
import sys
import threading

mpiexec, ranks, pvserver, pvpython, port, script, *args = sys.argv[1:]
server = subprocess.Popen([mpiexec, "-np", ranks, pvserver, f"--server-port={port}"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True)
server_log = []
listening = False
for line in server.stdout:
    server_log.append(line)
    if "Accepting connection" in line:
        listening = True
        break
# Keep reading, so that a chatty server never blocks on a full pipe and its last words are kept.
reader = threading.Thread(target=lambda: server_log.extend(server.stdout), daemon=True)
reader.start()
status = 2
if listening:
    # Debian's pvpython puts VTK 9.1's own Python package first on sys.path: drop it for the client.
    shim = ("import os, runpy, sys\n"
            "sys.path = [p for p in sys.path if os.path.realpath(p) != '/usr/lib/python3/dist-packages']\n"
            "sys.argv = sys.argv[1:]\n"
            "runpy.run_path(sys.argv[0], run_name='__main__')\n")
    client = subprocess.run([pvpython, "-c", shim, script, *args, "--connect", f"localhost:{port}"])
    status = client.returncode
try:
    server.wait(timeout=60)
except subprocess.TimeoutExpired:
    os.killpg(server.pid, signal.SIGKILL)
    server.wait()
reader.join(timeout=10)
server.stdout.close()
if status != 0:
    print(f"client_server.py: the client exited with {status}; the server ({mpiexec} -np {ranks}) "
          f"exited with {server.returncode} and printed:", file=sys.stderr)
    sys.stderr.write("".join(server_log))
sys.exit(status)
