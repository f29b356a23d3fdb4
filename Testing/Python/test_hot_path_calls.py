# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""The march's per-ray and per-run code calls no C library copy or fill, in the built libraries.

GCC 12 turned std::copy of three ints (a brick piece's corner and box) into calls to memcpy with a
size it had lost: three library calls for every piece of a ray in a brick, 2.4 % of a rank's time,
found only by perf. This reads the disassembly (objdump) of the functions a ray goes through once
or more (RayMarcher's and NodeStepMarcher's walks, runs and pieces, the projections' values, the
camera's rays, the classifier) and fails on any call to memcpy,
memmove or memset in them.

usage: test_hot_path_calls.py LIBRARY [LIBRARY ...]
"""
import re
import shutil
import subprocess
import sys
import unittest

LIBRARIES = sys.argv[1:]

# Demangled names of the functions a ray goes through once or more (per ray, run, piece or batch).
HOT = re.compile(
    r"orc::RayMarcher<[^>]*<[^>]*> >::(BeginWalk|Step|StepProjection|TakeValues|ClipToVisibleBox|MarchRun|"
    r"MarchFlatRun|MarchBrickedRun|ClassifyAndComposite|FindBrickSpan|LastSampleInside|GradientFactor|"
    r"LightNarrow|Finish)\(|"
    r"orc::NodeStepMarcher<[^>]*<[^>]*> >::(Begin|Step|Finish)\w*\(|"
    r"orc::RayCamera::PixelRay\(|orc::ClipRayToVolume\(|"
    r"orc::N_[A-Z0-9_]+::(ClassifyNarrow|Classify|EnterBoxLanes)<?|orc::MarchPixels<")
LIBRARY_COPY = re.compile(r"call.*<(memcpy|memmove|memset)(@plt)?[@>]")
FUNCTION = re.compile(r"^[0-9a-f]+ <(.*)>:$")


def hot_calls(library):
    """(function, instruction) for each copy or fill called from a hot function of `library`."""
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", library],
                             check=True, capture_output=True, text=True).stdout
    found, hot_functions, function = [], set(), None
    for line in listing.splitlines():
        m = FUNCTION.match(line)
        if m:
            function = m.group(1)
            if HOT.search(function):
                hot_functions.add(function)
            continue
        if function in hot_functions and LIBRARY_COPY.search(line):
            found.append((function, line.strip()))
    return hot_functions, found


class HotPathCalls(unittest.TestCase):
    def test_no_library_copies_in_the_march(self):
        self.assertIsNotNone(shutil.which("objdump"), "objdump (binutils) is needed")
        self.assertTrue(LIBRARIES)
        classifier = False
        for library in LIBRARIES:
            with self.subTest(library=library):
                hot, found = hot_calls(library)
                # The march's functions are there to be checked (else the pattern is stale).
                for name in ("MarchRun", "NodeStepMarcher"):
                    self.assertTrue(any(name in f for f in hot), f"no {name} functions in {library}")
                classifier = classifier or any("ClassifyNarrow" in f for f in hot)
                self.assertEqual(len(found), 0, "calls to the C library's copies in the march:\n" +
                                 "\n".join(f"{f}: {i}" for f, i in found[:10]))
        self.assertTrue(classifier, "no classifier functions in the libraries")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
