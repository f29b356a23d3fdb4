// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   lighting of volume samples: vtkVolumeProperty's Shade, Ambient, Diffuse, Specular and
 *          SpecularPower under one white headlight
 *
 * The paper's caster composites the transfer function's colour as it is; this is what the caster
 * adds when the property's Shade is on. The model, under a white light along the camera's direction
 * of projection (a headlight, as vtkRenderer makes by default):
 *
 *     colour = (Ka + Kd |n.l|) C + Ks |n.l|^P
 *
 * with C the transfer function's colour, l the unit vector towards the light, and n = -grad s / |grad s|
 * the unit normal of the scalar field s in world space. Both sides of a surface are lit (|n.l|), as
 * vtkGPUVolumeRayCastMapper lights them; its ambient term is also this one (Ka C), which is what an
 * OpenGL surface gets under a headlight (vtkFixedPointVolumeRayCastMapper's differs).
 *
 * The gradient is that of the trilinear field, by central differences at one voxel: in index space,
 * (s(p + e_a) - s(p - e_a)) / 2 along each axis a, which is exactly the trilinear interpolation, with
 * the sample's own weights, of the voxels' central differences (v[i + 1] - v[i - 1]) / 2; at the
 * volume's faces the voxels' differences are one-sided. It is taken to world space by the inverse
 * transpose of the index-to-world map (spacing and direction matrix), so that anisotropic or rotated
 * volumes are lit by their real normals. A sample whose gradient vanishes (a constant neighbourhood,
 * or a NaN voxel in it) has no normal: it is lit as if it faced the light, |n.l| = 1.
 *
 * Only samples with opacity are lit, so shading costs nothing where the march skips or finds
 * nothing, and it never changes which samples are taken.
 *
 * @sa orc::RayMarcher vtkVolumeProperty
 */
#ifndef orcShading_h
#define orcShading_h

#include <cmath>
#include <cstddef>
#include <limits>

namespace orc
{

/**
 * The model's numbers in one precision R (float for the voxels that are sampled in single precision,
 * double otherwise): the SIMD lanes and the scalar code both compute with these, operation by
 * operation alike, so that every path lights a sample the same.
 */
template <typename R>
struct LightingTerms
{
  R Ambient, Diffuse, Specular, SpecularPower;
  R GradientToWorld[9]; // inverse transpose of index-to-world
  R ToLight[3];         // world, unit
  int WholePower;       // SpecularPower if it is a whole number up to 64 (powers by squaring), else -1
  int Dims[3];          // the volume's voxels per axis: where central differences become one-sided
};

/// The lighting of one render: vtkVolumeProperty's coefficients and the headlight.
struct ShadingModel
{
  bool On = false;
  double Ambient = 0.1, Diffuse = 0.7, Specular = 0.2, SpecularPower = 10.0; // vtkVolumeProperty's
  double GradientToWorld[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  double ToLight[3] = { 0, 0, 1 };

  /**
   * Set the headlight and the index-to-world map: world = origin + M ijk. `toLight` is the unit
   * vector from the scene towards the camera (minus the direction of projection).
   */
  void SetFrame(const double worldToIndex[9], const double toLight[3])
  {
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        this->GradientToWorld[3 * r + c] = worldToIndex[3 * c + r]; // (M^-1)^T
      }
      this->ToLight[r] = toLight[r];
    }
  }

  /// The terms in precision R, for a volume of `dims` voxels.
  template <typename R>
  LightingTerms<R> Terms(const int dims[3]) const
  {
    LightingTerms<R> t;
    t.Ambient = static_cast<R>(this->Ambient);
    t.Diffuse = static_cast<R>(this->Diffuse);
    t.Specular = static_cast<R>(this->Specular);
    t.SpecularPower = static_cast<R>(this->SpecularPower);
    for (int k = 0; k < 9; ++k)
    {
      t.GradientToWorld[k] = static_cast<R>(this->GradientToWorld[k]);
    }
    for (int k = 0; k < 3; ++k)
    {
      t.ToLight[k] = static_cast<R>(this->ToLight[k]);
      t.Dims[k] = dims[k];
    }
    const double p = this->SpecularPower;
    t.WholePower = p >= 0.0 && p <= 64.0 && p == std::floor(p) ? static_cast<int>(p) : -1;
    return t;
  }
};

/// |n.l| for an index-space gradient g; 1 where the gradient vanishes (or is not finite).
template <typename R>
inline R Facing(const LightingTerms<R>& l, const R g[3])
{
  const R* m = l.GradientToWorld;
  const R w[3] = { m[0] * g[0] + m[1] * g[1] + m[2] * g[2], m[3] * g[0] + m[4] * g[1] + m[5] * g[2],
    m[6] * g[0] + m[7] * g[1] + m[8] * g[2] };
  const R squared = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const R dot = w[0] * l.ToLight[0] + w[1] * l.ToLight[1] + w[2] * l.ToLight[2];
  R facing = std::fabs(dot) / std::sqrt(squared);
  facing = facing < R(1) ? facing : R(1);
  return squared > R(0) && squared < std::numeric_limits<R>::infinity() ? facing : R(1);
}

/// facing^P: by squaring for a whole power up to 64 (VTK's default is 10), else std::pow.
template <typename R>
inline R Highlight(const LightingTerms<R>& l, R facing)
{
  if (l.WholePower < 0)
  {
    return std::pow(facing, l.SpecularPower);
  }
  R result = 1, power = facing;
  for (unsigned n = static_cast<unsigned>(l.WholePower); n != 0; n >>= 1)
  {
    result = (n & 1u) ? result * power : result;
    power = power * power;
  }
  return result;
}

/// Light a colour in place, given the sample's |n.l|: (Ka + Kd |n.l|) C + Ks |n.l|^P.
template <typename R>
inline void LightColour(const LightingTerms<R>& l, R facing, R rgb[3])
{
  const R lit = l.Ambient + l.Diffuse * facing;
  const R highlight = l.Specular > R(0) ? l.Specular * Highlight(l, facing) : R(0);
  for (int c = 0; c < 3; ++c)
  {
    rgb[c] = lit * rgb[c] + highlight;
  }
}

/**
 * The index-space gradient of the trilinear field at `place` in `cell`, whose corner voxel is
 * `corner` in an array of the given row and slice strides (a flat volume, or a brick with a
 * one-voxel apron: the voxels one before and one after the cell along each axis are read):
 * the trilinear interpolation of the voxels' central differences, one-sided at the volume's faces,
 * in precision R. Along axis a (with b, c the next two), on each of the cell's four edges parallel
 * to a, the near end's difference (v1 - before) s and the far end's (after - v0) s, s being 1/2, or 1
 * where one-sided, are interpolated at place[a]; the four edges then bilinearly at place[b], place[c].
 */
template <typename T, typename R>
inline void InterpolatedGradient(const T* corner, std::ptrdiff_t row, std::ptrdiff_t slice,
  const int dims[3], const int cell[3], const R place[3], R g[3])
{
  const std::ptrdiff_t stride[3] = { 1, row, slice };
  const T* origin = corner;
  const auto lerp = [](R a, R b, R f) { return a + f * (b - a); };
  for (int a = 0; a < 3; ++a)
  {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const std::ptrdiff_t s = stride[a];
    const bool hasBefore = cell[a] > 0, hasAfter = cell[a] < dims[a] - 2;
    const R nearScale = hasBefore ? R(0.5) : R(1), farScale = hasAfter ? R(0.5) : R(1);
    R edge[2][2];
    for (int jb = 0; jb < 2; ++jb)
    {
      for (int jc = 0; jc < 2; ++jc)
      {
        const T* v = origin + jb * stride[b] + jc * stride[c];
        const R v0 = static_cast<R>(v[0]), v1 = static_cast<R>(v[s]);
        const R before = hasBefore ? static_cast<R>(v[-s]) : v0;
        const R after = hasAfter ? static_cast<R>(v[2 * s]) : v1;
        const R nearEnd = (v1 - before) * nearScale, farEnd = (after - v0) * farScale;
        edge[jb][jc] = lerp(nearEnd, farEnd, place[a]);
      }
    }
    g[a] = lerp(lerp(edge[0][0], edge[1][0], place[b]), lerp(edge[0][1], edge[1][1], place[b]), place[c]);
  }
}

/// Light the colour of a sample at `place` in `cell`: its gradient, |n.l|, then the model.
template <typename T, typename R>
inline void LightSampleColour(const T* corner, std::ptrdiff_t row, std::ptrdiff_t slice,
  const LightingTerms<R>& l, const int cell[3], const R place[3], R rgb[3])
{
  R g[3];
  InterpolatedGradient(corner, row, slice, l.Dims, cell, place, g);
  LightColour(l, Facing(l, g), rgb);
}

} // namespace orc

#endif
