// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * orc-classifier-benchmark: the SIMD classifier (orc::ClassifySamples) alone, on one thread, in
 * nanoseconds a sample.
 *
 * Whole renders on this project's machines vary by a fifth from one minute to the next, which hides
 * the few percent a change to the classifier's kernel makes. This times the kernel by itself: a
 * smooth 16-bit volume of 64^3 voxels (it stays in the caches, as a ray's neighbourhood does in a
 * render), a table of uniform translucent opacity, and 4096 rays whose runs of COUNT samples are
 * classified over and over. Its figure is the fastest of REPEATS passes, so that the machine's slow
 * minutes drop out; alternate two builds (or two runs) to compare them.
 *
 *   orc-classifier-benchmark [--count N] [--repeats R] [--clamped] [--target NAME]
 *
 * --clamped classifies as if no sample lay inside the volume (SampleRun::InsideFirst, InsideLast),
 * so that every lane clamps its point; --target forces an instruction set (orc::ForceClassifierTarget).
 * Pin it to one core (taskset -c 0).
 */
#include "orcSampleClassifier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace
{

/// The samples classified on each ray, in runs of --count.
constexpr int SamplesPerRay = 48;

/// 4096 rays' runs from near the volume's centre, in random directions.
std::vector<orc::SampleRun> MakeRays(const std::vector<short>& voxels, int n, const std::vector<float>& entries,
  bool clamped)
{
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<orc::SampleRun> rays(4096);
  for (orc::SampleRun& run : rays)
  {
    double d[3] = { u(rng), u(rng), u(rng) };
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int a = 0; a < 3; ++a)
    {
      // A ray from near the middle, a quarter of a voxel a step.
      run.Points.Base[a] = static_cast<float>(n / 2 + 4.0 * u(rng));
      run.Points.Stride[a] = static_cast<float>(0.25 * d[a] / length);
      run.Upper[a] = n - 1.0f;
      run.LastCell[a] = n - 2;
      run.CellOrigin[a] = 0;
    }
    run.Voxels = voxels.data();
    run.RowStride = n;
    run.SliceStride = static_cast<std::ptrdiff_t>(n) * n;
    run.LastWord = static_cast<std::int32_t>(voxels.size() * sizeof(short) - 4);
    run.LastPair = static_cast<std::int32_t>(voxels.size() - 2);
    const int table = static_cast<int>(entries.size() / 4);
    run.Entries = entries.data();
    run.Lowest = 0.0;
    run.Scale = (table - 2) / 3000.0;
    run.Top = table - 2;
    run.TopEntry = table - 2;
    run.OpaqueLow = 0.0;
    run.OpaqueHigh = table;
    const std::int64_t last = SamplesPerRay + orc::ClassifiedSamples<float>::MaxSamples - 1;
    if (!clamped && orc::PointsInside(run.Points, run.Upper, run.LastCell, 0, last))
    {
      run.InsideFirst = 0;
      run.InsideLast = last;
    }
  }
  return rays;
}

int Fail(const std::string& message)
{
  std::fprintf(stderr, "orc-classifier-benchmark: %s\n", message.c_str());
  return 2;
}

} // namespace

int main(int argc, char* argv[])
{
  int count = 32, repeats = 40;
  bool clamped = false;
  std::string target;
  for (int i = 1; i < argc; ++i)
  {
    const std::string option = argv[i];
    const bool hasValue = i + 1 < argc;
    if (option == "--count" && hasValue)
    {
      count = std::atoi(argv[++i]);
    }
    else if (option == "--repeats" && hasValue)
    {
      repeats = std::atoi(argv[++i]);
    }
    else if (option == "--target" && hasValue)
    {
      target = argv[++i];
    }
    else if (option == "--clamped")
    {
      clamped = true;
    }
    else
    {
      return Fail("usage: orc-classifier-benchmark [--count N] [--repeats R] [--clamped] [--target NAME]");
    }
  }
  if (count < 1 || count > orc::ClassifiedSamples<float>::MaxSamples || repeats < 1)
  {
    return Fail("--count must be in [1, 32] and --repeats at least 1");
  }
  if (!target.empty() && !orc::ForceClassifierTarget(target))
  {
    return Fail("instruction set " + target + " is not available here");
  }

  const int n = 64;
  std::vector<short> voxels(static_cast<std::size_t>(n) * n * n);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        voxels[(static_cast<std::size_t>(z) * n + y) * n + x] =
          static_cast<short>(1000 + 900 * std::sin(x * 0.05) * std::cos(y * 0.07) + 5 * z);
  std::vector<float> entries(4 * 1024);
  for (int e = 0; e < 1024; ++e)
  {
    const float f = e / 1024.0f;
    const float entry[4] = { f, 0.5f, 1.0f - f, 0.01f + e * 1e-5f };
    std::copy(entry, entry + 4, entries.begin() + 4 * e);
  }
  const std::vector<orc::SampleRun> rays = MakeRays(voxels, n, entries, clamped);
  const std::size_t inside = static_cast<std::size_t>(std::count_if(rays.begin(), rays.end(),
    [](const orc::SampleRun& run) { return run.InsideFirst <= run.InsideLast; }));

  orc::ClassifiedSamples<float> out;
  double best = HUGE_VAL, checksum = 0.0;
  std::int64_t samples = 0;
  for (int r = 0; r < repeats; ++r)
  {
    samples = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int pass = 0; pass < 8; ++pass)
    {
      for (const orc::SampleRun& run : rays)
      {
        for (int k = 0; k < SamplesPerRay; k += count)
        {
          orc::ClassifySamples<short>(run, k, count, out);
          checksum += out.Alpha[0]; // keeps the work
          samples += count;
        }
      }
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::printf("instruction set %s, runs of %d samples, %zu of %zu rays clamp-free: %.3f ns a sample "
              "(%.1f M samples/s; fastest of %d; checksum %.6g)\n",
    orc::ClassifierTarget().c_str(), count, inside, rays.size(), best / samples * 1e9, samples / best / 1e6,
    repeats, checksum);
  return 0;
}
