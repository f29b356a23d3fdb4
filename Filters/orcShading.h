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

namespace orc
{

/// The lighting of one render: vtkVolumeProperty's coefficients and the headlight.
struct ShadingModel
{
  bool On = false;
  double Ambient = 0.1, Diffuse = 0.7, Specular = 0.2, SpecularPower = 10.0; // vtkVolumeProperty's
  double GradientToWorld[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // inverse transpose of index-to-world
  double ToLight[3] = { 0, 0, 1 };                            // world, unit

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

  /// |n.l| for an index-space gradient g; 1 where the gradient vanishes (or is not finite).
  double Facing(const double g[3]) const
  {
    const double* m = this->GradientToWorld;
    const double w[3] = { m[0] * g[0] + m[1] * g[1] + m[2] * g[2],
      m[3] * g[0] + m[4] * g[1] + m[5] * g[2], m[6] * g[0] + m[7] * g[1] + m[8] * g[2] };
    const double squared = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    if (!(squared > 0.0) || !(squared < HUGE_VAL))
    {
      return 1.0;
    }
    const double facing =
      std::fabs(w[0] * this->ToLight[0] + w[1] * this->ToLight[1] + w[2] * this->ToLight[2]) /
      std::sqrt(squared);
    return facing < 1.0 ? facing : 1.0;
  }

  /// Light a sample's colour in place, given its |n.l|.
  void Light(double facing, double& red, double& green, double& blue) const
  {
    const double lit = this->Ambient + this->Diffuse * facing;
    const double highlight = this->Specular > 0.0 ? this->Specular * this->Highlight(facing) : 0.0;
    red = lit * red + highlight;
    green = lit * green + highlight;
    blue = lit * blue + highlight;
  }

  /// facing^P: by squaring for a whole power up to 64 (VTK's default is 10), else std::pow.
  double Highlight(double facing) const
  {
    const double p = this->SpecularPower;
    if (!(p >= 0.0 && p <= 64.0 && p == std::floor(p)))
    {
      return std::pow(facing, p);
    }
    double result = 1.0, power = facing;
    for (unsigned n = static_cast<unsigned>(p); n != 0; n >>= 1)
    {
      if (n & 1u)
      {
        result *= power;
      }
      power *= power;
    }
    return result;
  }
};

/**
 * The index-space gradient of the trilinear field at `place` in `cell` of a flat volume of `dims`
 * voxels (x fastest): the trilinear interpolation of the voxels' central differences, one-sided at
 * the volume's faces. Each of the 32 voxels of the stencil (the cell's 8 corners, and the 8 beyond
 * them on each side along each axis) is read once.
 */
template <typename T>
inline void InterpolatedGradient(
  const T* voxels, const int dims[3], const int cell[3], const double place[3], double g[3])
{
  const std::ptrdiff_t stride[3] = { 1, dims[0], static_cast<std::ptrdiff_t>(dims[0]) * dims[1] };
  const T* origin = voxels + cell[0] * stride[0] + cell[1] * stride[1] + cell[2] * stride[2];
  const auto lerp = [](double a, double b, double f) { return a + f * (b - a); };
  double corner[2][2][2]; // [z][y][x]
  for (int z = 0; z < 2; ++z)
  {
    for (int y = 0; y < 2; ++y)
    {
      for (int x = 0; x < 2; ++x)
      {
        corner[z][y][x] = static_cast<double>(origin[x + y * stride[1] + z * stride[2]]);
      }
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const std::ptrdiff_t s = stride[a];
    // The voxels before the cell and after it along a, where they exist (else one-sided).
    const bool hasBefore = cell[a] > 0, hasAfter = cell[a] + 2 <= dims[a] - 1;
    const double nearScale = hasBefore ? 0.5 : 1.0, farScale = hasAfter ? 0.5 : 1.0;
    double edge[2][2]; // the difference along a, on each of the cell's four edges parallel to a
    for (int jb = 0; jb < 2; ++jb)
    {
      for (int jc = 0; jc < 2; ++jc)
      {
        int at[3];
        at[b] = jb;
        at[c] = jc;
        at[a] = 0;
        const double v0 = corner[at[2]][at[1]][at[0]];
        at[a] = 1;
        const double v1 = corner[at[2]][at[1]][at[0]];
        const T* v = origin + jb * stride[b] + jc * stride[c];
        const double before = hasBefore ? static_cast<double>(v[-s]) : v0;
        const double after = hasAfter ? static_cast<double>(v[2 * s]) : v1;
        edge[jb][jc] = lerp((v1 - before) * nearScale, (after - v0) * farScale, place[a]);
      }
    }
    g[a] = lerp(lerp(edge[0][0], edge[1][0], place[b]), lerp(edge[0][1], edge[1][1], place[b]), place[c]);
  }
}

} // namespace orc

#endif
