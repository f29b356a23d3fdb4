/**
 * @class   orc::RayMarcher
 * @brief   octree-classified ray casting of one ray: skip, sample, composite, stop early
 *
 * The paper's section 1.3. A ray is clipped to the volume, then the min-max octree is walked depth
 * first, children front to back: a transparent node is skipped whole, an opaque node is sampled
 * whole, a translucent node is split into its children (and sampled if it is a leaf). The pieces of
 * the ray left over are the segments that are marched; because "over" is associative, compositing
 * the segments one after the other gives the same colour as compositing the whole ray.
 *
 * Sampling is fixed along the ray, whatever the octree does: with tEnter, tExit the ray's chord
 * through the volume and Δs the step, sample k sits at the middle of [tEnter + kΔs, tEnter + (k+1)Δs],
 * the last interval being cut at tExit. Each sample stands for its interval, so its opacity is
 * corrected to the interval's length: α' = 1 − (1 − α)^(ℓ / u). A segment takes every sample whose
 * position can fall inside it (one more at each end, against rounding), in order, never twice.
 * Samples of transparent nodes have opacity exactly 0 and leave colour and transmittance exactly as
 * they were; so the image with the octree is bit for bit the image without it, and early ray
 * termination stops at the same sample in both.
 *
 * Compositing is front to back in double precision: C += T α c, T *= 1 − α; the result is
 * premultiplied colour C and opacity 1 − T. The ray stops once 1 − T reaches the termination
 * opacity, or when T is exactly 0 (nothing after can change it).
 *
 * Samples are trilinear in the volume's index space (voxel i at coordinate i). A sample whose stencil
 * touches a NaN voxel is empty.
 *
 * @warning The volume must have at least two voxels along each axis and the table at least two entries.
 */
#ifndef orcRayMarcher_h
#define orcRayMarcher_h

#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace orc
{

struct MarchSettings
{
  double Step = 1.0;               // world distance between samples
  double TerminationOpacity = 2.0; // stop once opacity reaches this; above 1: only at T == 0
};

/// What marching did; summed over rays by the caller.
struct MarchCounters
{
  std::int64_t Rays = 0;                    // rays that met the volume
  std::int64_t Samples = 0;                 // trilinear samples taken
  std::int64_t Segments = 0;                // ray segments marched (opaque nodes and leaves)
  std::int64_t TransparentNodesSkipped = 0; // transparent nodes the rays stepped over
  std::int64_t EarlyTerminations = 0;       // rays stopped before leaving the volume

  MarchCounters& operator+=(const MarchCounters& o)
  {
    this->Rays += o.Rays;
    this->Samples += o.Samples;
    this->Segments += o.Segments;
    this->TransparentNodesSkipped += o.TransparentNodesSkipped;
    this->EarlyTerminations += o.EarlyTerminations;
    return *this;
  }
};

/**
 * Where the voxels come from: one flat array (a volume held whole). A source finds the trilinear
 * stencil of cell (i, j, k): a pointer to its corner voxel and the strides to the next row and slice,
 * or false when the cell is known to be empty (the sample is then skipped).
 */
template <typename T>
class FlatVolume
{
public:
  static constexpr bool RecordsCells = false; // a source that is read (see RayMarcher::RecordCells)

  FlatVolume(const T* voxels, const int dims[3])
    : Voxels(voxels)
    , RowStride(dims[0])
    , SliceStride(static_cast<std::ptrdiff_t>(dims[0]) * dims[1])
  {
  }
  bool Stencil(const int cell[3], const T*& corner, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    corner = this->Voxels + cell[0] + cell[1] * this->RowStride + cell[2] * this->SliceStride;
    row = this->RowStride;
    slice = this->SliceStride;
    return true;
  }

private:
  const T* Voxels;
  std::ptrdiff_t RowStride, SliceStride;
};

template <typename T, typename Source = FlatVolume<T>>
class RayMarcher
{
public:
  /// `octree` may be null: then every ray is one segment from entry to exit.
  RayMarcher(const Source& source, const int dims[3], const TransferFunctionTable& table,
    const MinMaxOctree* octree, const MarchSettings& settings)
    : Voxels(source)
    , Table(table)
    , Entries(table.GetEntries())
    , TopEntry(table.GetSize() - 2)
    , Octree(octree)
    , Settings(settings)
  {
    for (int k = 0; k < 3; ++k)
    {
      this->Dims[k] = dims[k];
    }
  }

  /// Cast one ray; writes premultiplied (r, g, b) and opacity.
  void March(const Ray& ray, float rgba[4], MarchCounters& counters) const
  {
    RayState s;
    s.Path = &ray;
    s.Counters = &counters;
    double lo[3] = { 0, 0, 0 };
    double hi[3] = { this->Dims[0] - 1.0, this->Dims[1] - 1.0, this->Dims[2] - 1.0 };
    for (int k = 0; k < 3; ++k)
    {
      s.Inverse[k] = 1.0 / ray.Direction[k];
    }
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    if (this->ClipToBox(s, lo, hi, t0, t1) && t1 > t0)
    {
      ++counters.Rays;
      s.Enter = t0;
      s.Exit = t1;
      s.Count = static_cast<std::int64_t>(std::ceil((t1 - t0) / this->Settings.Step));
      s.Count = std::max<std::int64_t>(s.Count, 1);
      s.LastStart = t0 + (s.Count - 1) * this->Settings.Step;
      s.LastFraction = std::max(0.0, std::min(1.0, (t1 - s.LastStart) / this->Settings.Step));
      bool finished;
      if (this->Octree)
      {
        const int top = this->Octree->GetNumberOfLevels() - 1;
        finished = this->VisitNode(s, top, 0, 0, 0);
      }
      else
      {
        finished = this->MarchSegment(s, t0, t1);
      }
      if (finished && s.NextSample < s.Count)
      {
        ++counters.EarlyTerminations;
      }
    }
    rgba[0] = static_cast<float>(s.Color[0]);
    rgba[1] = static_cast<float>(s.Color[1]);
    rgba[2] = static_cast<float>(s.Color[2]);
    rgba[3] = static_cast<float>(1.0 - s.Transmittance);
  }

private:
  struct RayState
  {
    const orc::Ray* Path;
    MarchCounters* Counters;
    double Inverse[3];
    double Enter = 0, Exit = 0;
    std::int64_t Count = 0;      // samples on the chord
    std::int64_t NextSample = 0; // first sample not yet taken
    double LastStart = 0;        // start of the last, possibly shorter, interval
    double LastFraction = 1;     // its length over the step
    double Color[3] = { 0, 0, 0 };
    double Transmittance = 1.0;
  };

  /// Intersect the ray with the box [lo, hi], narrowing [t0, t1]; false if they miss.
  static bool ClipToBox(const RayState& s, const double lo[3], const double hi[3], double& t0,
    double& t1)
  {
    for (int k = 0; k < 3; ++k)
    {
      const double o = s.Path->Origin[k];
      if (s.Path->Direction[k] == 0.0)
      {
        if (o < lo[k] || o > hi[k])
        {
          return false;
        }
        continue;
      }
      double ta = (lo[k] - o) * s.Inverse[k];
      double tb = (hi[k] - o) * s.Inverse[k];
      if (ta > tb)
      {
        std::swap(ta, tb);
      }
      t0 = ta > t0 ? ta : t0;
      t1 = tb < t1 ? tb : t1;
    }
    return t0 <= t1;
  }

  /// Depth-first, front-to-back walk of the octree; true once the ray is finished.
  bool VisitNode(RayState& s, int level, int a, int b, int c) const
  {
    const MinMaxOctree& tree = *this->Octree;
    const int node[3] = { a, b, c };
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k)
    {
      int l, h;
      tree.NodeBounds(level, node[k], k, l, h);
      lo[k] = l;
      hi[k] = h;
    }
    double t0 = s.Enter, t1 = s.Exit;
    if (!this->ClipToBox(s, lo, hi, t0, t1))
    {
      return false;
    }
    const MinMaxOctree::Level& nodes = tree.GetLevel(level);
    const NodeState state = nodes.State[nodes.Index(a, b, c)];
    if (state == NodeState::Transparent)
    {
      ++s.Counters->TransparentNodesSkipped;
      return false;
    }
    if (state == NodeState::Opaque || level == 0)
    {
      return this->MarchSegment(s, t0, t1);
    }
    const MinMaxOctree::Level& children = tree.GetLevel(level - 1);
    // Visiting children in the order i XOR (signs of the direction) is front to back for this ray.
    const int mask = (s.Path->Direction[0] < 0 ? 1 : 0) | (s.Path->Direction[1] < 0 ? 2 : 0) |
      (s.Path->Direction[2] < 0 ? 4 : 0);
    for (int i = 0; i < 8; ++i)
    {
      const int child = i ^ mask;
      const int ca = 2 * a + (child & 1), cb = 2 * b + ((child >> 1) & 1),
                cc = 2 * c + ((child >> 2) & 1);
      if (ca < children.Dims[0] && cb < children.Dims[1] && cc < children.Dims[2] &&
        this->VisitNode(s, level - 1, ca, cb, cc))
      {
        return true;
      }
    }
    return false;
  }

  /// Take, in order, every sample not yet taken whose position can lie in [t0, t1].
  bool MarchSegment(RayState& s, double t0, double t1) const
  {
    ++s.Counters->Segments;
    const double step = this->Settings.Step;
    const double first = std::floor((t0 - s.Enter) / step - 0.5);
    const double last = std::ceil((t1 - s.Enter) / step - 0.5);
    std::int64_t k = std::max<std::int64_t>(s.NextSample, static_cast<std::int64_t>(std::max(first, 0.0)));
    const std::int64_t end = std::min<std::int64_t>(s.Count - 1, static_cast<std::int64_t>(last));
    if constexpr (Source::RecordsCells)
    {
      // A dry run: tell the source which cells samples k..end fall in, without sampling.
      if (k <= end)
      {
        this->RecordCells(s, k, end);
      }
      s.NextSample = std::max(s.NextSample, end + 1);
      return false;
    }
    else
    {
      for (; k <= end; ++k)
      {
        if (this->Sample(s, k))
        {
          s.NextSample = k + 1;
          return true;
        }
      }
      s.NextSample = std::max(s.NextSample, end + 1);
      return false;
    }
  }

  /// Where sample k is: its cell and its place in the cell.
  void Locate(const RayState& s, std::int64_t k, int cell[3], double p[3]) const
  {
    const double t = k == s.Count - 1 ? s.LastStart + 0.5 * s.LastFraction * this->Settings.Step
                                      : s.Enter + (k + 0.5) * this->Settings.Step;
    for (int a = 0; a < 3; ++a)
    {
      const double x = s.Path->Origin[a] + t * s.Path->Direction[a];
      int i = static_cast<int>(x);
      i = i < 0 ? 0 : (i > this->Dims[a] - 2 ? this->Dims[a] - 2 : i);
      p[a] = x - i;
      cell[a] = i;
    }
  }

  /**
   * Give the source the cells of samples first..last, by bisection: a sample's cell index is
   * monotone along each axis in k (positions are affine in k, and rounding and clamping keep order),
   * so if the first and last samples of a run share a group of cells (a brick), so do all between.
   */
  void RecordCells(const RayState& s, std::int64_t first, std::int64_t last) const
  {
    int a[3], b[3];
    double p[3];
    this->Locate(s, first, a, p);
    this->Locate(s, last, b, p);
    if (this->Voxels.SameGroup(a, b) || last - first <= 1)
    {
      this->Voxels.Record(a);
      this->Voxels.Record(b);
      return;
    }
    const std::int64_t middle = first + (last - first) / 2;
    this->RecordCells(s, first, middle);
    this->RecordCells(s, middle, last);
  }

  /// Take sample k; true if the ray is finished after it.
  bool Sample(RayState& s, std::int64_t k) const
  {
    ++s.Counters->Samples;
    const bool lastSample = k == s.Count - 1;
    double p[3];
    int cell[3];
    this->Locate(s, k, cell, p);
    const T* corner;
    std::ptrdiff_t sy, sz;
    if (!this->Voxels.Stencil(cell, corner, sy, sz))
    {
      return false; // known empty
    }
    const double value = Trilinear(corner, sy, sz, p);
    if (value != value)
    {
      return false; // NaN stencil: empty
    }
    const double x = this->Table.Coordinate(value);
    int e = static_cast<int>(x);
    e = e > this->TopEntry ? this->TopEntry : e;
    const double f = x - e;
    const float* lo = this->Entries + 4 * e;
    double alpha = lo[3] + f * (lo[7] - lo[3]);
    if (lastSample && s.LastFraction < 1.0)
    {
      alpha = 1.0 - std::pow(1.0 - alpha, s.LastFraction);
    }
    if (!(alpha > 0.0))
    {
      return false;
    }
    const double weight = s.Transmittance * alpha;
    for (int c = 0; c < 3; ++c)
    {
      s.Color[c] += weight * (lo[c] + f * (lo[c + 4] - lo[c]));
    }
    s.Transmittance *= 1.0 - alpha;
    return 1.0 - s.Transmittance >= this->Settings.TerminationOpacity || !(s.Transmittance > 0.0);
  }

  static double Trilinear(const T* v, std::ptrdiff_t sy, std::ptrdiff_t sz, const double p[3])
  {
    const double c00 = Lerp(v[0], v[1], p[0]);
    const double c10 = Lerp(v[sy], v[sy + 1], p[0]);
    const double c01 = Lerp(v[sz], v[sz + 1], p[0]);
    const double c11 = Lerp(v[sz + sy], v[sz + sy + 1], p[0]);
    return Lerp(Lerp(c00, c10, p[1]), Lerp(c01, c11, p[1]), p[2]);
  }

  static double Lerp(double a, double b, double f) { return a + f * (b - a); }

  const Source& Voxels;
  int Dims[3];
  const TransferFunctionTable& Table;
  const float* Entries;
  int TopEntry;
  const MinMaxOctree* Octree;
  MarchSettings Settings;
};

/**
 * The image's share of a render: the rays, the pixel order (the Hilbert curve or scan lines) cut
 * into tasks of SegmentLength pixels, and where results go (4 floats per pixel).
 */
struct PixelJob
{
  const RayCamera* Camera;
  const std::int32_t* Order;
  std::size_t Pixels;
  int Width;
  int SegmentLength;
  float* Result;

  std::int64_t NumberOfTasks() const
  {
    return static_cast<std::int64_t>((this->Pixels + this->SegmentLength - 1) / this->SegmentLength);
  }
  std::size_t TaskBegin(std::int64_t task) const
  {
    return static_cast<std::size_t>(task) * this->SegmentLength;
  }
  std::size_t TaskEnd(std::int64_t task) const
  {
    return std::min(this->Pixels, this->TaskBegin(task) + this->SegmentLength);
  }
};

/// March the pixels at positions [first, last) of the job's pixel order.
template <typename T, typename Source>
void MarchPixels(const RayMarcher<T, Source>& marcher, const PixelJob& job, std::size_t first,
  std::size_t last, MarchCounters& counters)
{
  for (std::size_t p = first; p < last; ++p)
  {
    const std::int32_t pixel = job.Order[p];
    const Ray ray = job.Camera->PixelRay(pixel % job.Width, pixel / job.Width);
    marcher.March(ray, job.Result + 4 * static_cast<std::size_t>(pixel), counters);
  }
}

} // namespace orc

#endif
