/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastSubSampleCompositing_h
#define itkRayCastSubSampleCompositing_h

#include "itkRayCastLighting.h"
#include "itkRayCastOpacityCorrection.h"
#include "itkRayCastRay.h"

namespace itk
{
namespace RayCastDetail
{
/** The parts each segment of the part marches (itkRayCastPartMarch.h, itkRayCastAxialPartMarch.h) is composited
 * as, at their middles, two sets of four lanes. */
constexpr unsigned int SubSamples = 8;

/** The length of each of a segment's SubSamples parts, in opacity unit distances (2^power when
 * powerOfTwo). */
struct SubSampleParts
{
  bool powerOfTwo;
  int power;
  double overUnit;
};

/** Four of a segment's parts at \a u of the way along it: their alpha (record units), lit term (RayCastLighting::Lit4,
 * with shading; else 1), opacity a and ratio = a / alpha, which takes the alpha-weighted color to the part's color
 * times its opacity (0 where alpha is 0: such a part adds nothing). Independent of the ray so far, so that the
 * square-root chains of a segment's parts overlap. */
struct FourParts
{
  Float4 u, alphaRecord, lit, a, ratio;
};

/** FourParts of parts whose records' alpha is \a alphaRecord and (with shading) normal \a nx, \a
 * ny, \a nz, at \a u of the way along their segment. */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE FourParts
MakeFourPartsOf(const Float4 u,
                const Float4 alphaRecord,
                const Float4 nx,
                const Float4 ny,
                const Float4 nz,
                const SubSampleParts & parts,
                const RayCastLighting & lighting)
{
  const Float4 ones = { 1.0f, 1.0f, 1.0f, 1.0f };
  FourParts p;
  p.u = u;
  p.alphaRecord = alphaRecord;
  p.lit = ones;
  if constexpr (VShading)
  {
    p.lit = lighting.Lit4(nx, ny, nz);
  }
  // Of the records' alpha: half floats times HalfScale with shading, float without.
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  Float4 alpha = p.alphaRecord * alphaUnit;
  const auto clamped = alpha >= 1.0f;
  alpha = clamped ? ones : alpha;
  if (parts.powerOfTwo && parts.power < 0)
  {
    // 1 - (1 - b)^(2^-n) = b / ((1 + s_1) ... (1 + s_n)), s_1 = sqrt(1 - b), s_i+1 = sqrt(s_i):
    // CorrectOpacityPowerOfTwo's n square-root steps, whose divisions telescope (1 - b / (1 + s)
    // = s), without cancellation. So a / alpha is one division, and alpha's cancels.
    Float4 root = Sqrt4(1.0f - alpha);
    Float4 product = 1.0f + root;
    if (parts.power == -3) // one sample per voxel: eighths
    {
      root = Sqrt4(root);
      product *= 1.0f + root;
      product *= 1.0f + Sqrt4(root);
    }
    else
    {
      for (int n = parts.power + 1; n < 0; ++n)
      {
        root = Sqrt4(root);
        product *= 1.0f + root;
      }
    }
    const Float4 divisor = clamped ? p.alphaRecord : (1.0f / alphaUnit) * product; // clamped: a = 1
    p.ratio = p.alphaRecord > 0.0f ? ones / divisor : Float4{};
    p.a = p.alphaRecord * p.ratio;
  }
  else
  {
    if (parts.powerOfTwo)
    {
      for (int j = 0; j < 4; ++j)
      {
        p.a[j] = CorrectOpacityPowerOfTwo(alpha[j], parts.power);
      }
    }
    else
    {
      p.a = CorrectOpacity4(alpha, static_cast<float>(parts.overUnit));
    }
    p.ratio = p.alphaRecord > 0.0f ? p.a / p.alphaRecord : Float4{};
  }
  return p;
}

/** FourParts of parts whose middles lie at \a u of the way from the records \a s0 to \a s1 (every
 * record channel is s0 + (s1 - s0) u between them), a lane whose \a live is 0 no part. */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE FourParts
MakeFourParts(const float s0[8],
              const float s1[8],
              const Float4 u,
              const Float4 live,
              const SubSampleParts & parts,
              const RayCastLighting & lighting)
{
  const auto at = [&](int c) -> Float4 { return s0[c] + (s1[c] - s0[c]) * u; };
  if constexpr (VShading)
  {
    return MakeFourPartsOf<VShading>(u, at(0) * live, at(4), at(5), at(6), parts, lighting);
  }
  const Float4 none{};
  return MakeFourPartsOf<VShading>(u, at(0) * live, none, none, none, parts, lighting);
}

/** Composites the four parts \a p (MakeFourParts of \a s0, \a s1) front to back. True when the
 * ray reached the termination threshold (it is then completed with the color of its last part
 * with material). */
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositeFourParts(const float s0[8],
                   const float s1[8],
                   const FourParts & p,
                   const MarchConstants & mc,
                   RayAccumulation & ray)
{
  const float threshold = mc.terminate ? mc.threshold : 2.0f;
  // Transmittance through the parts in front of each part (exclusive products), and all four.
  const Float4 keep = 1.0f - p.a;
  const float t1 = keep[0], t2 = t1 * keep[1], t3 = t2 * keep[2], t4 = t3 * keep[3];
  const float front = 1.0f - ray.A;
  // Part j adds front T_j ratio_j lit_j colorScale (alpha-weighted color at u_j): with the color
  // linear in u, the sum is the start's color times the weights' sum plus the color's change times
  // their first moment (two sums instead of three channels of four parts).
  const Float4 weight = (front * mc.colorScale) * (Float4{ 1.0f, t1, t2, t3 } * (p.ratio * p.lit));
  const Float4 moment = weight * p.u;
  const float sum0 = (weight[0] + weight[1]) + (weight[2] + weight[3]);
  const float sum1 = (moment[0] + moment[1]) + (moment[2] + moment[3]);
  for (int c = 0; c < 3; ++c)
  {
    ray.C[c] += s0[1 + c] * sum0 + (s1[1 + c] - s0[1 + c]) * sum1;
  }
  ray.A += front * (1.0f - t4);
  if (ray.A >= threshold)
  {
    int last = 3;
    while (last > 0 && !(p.alphaRecord[last] > 0.0f))
    {
      --last;
    }
    // The rest of the ray in the last part's color: its alpha-weighted color over its alpha (not
    // over its opacity, which may round to 0 where alpha does not).
    const float rest = (1.0f - ray.A) * mc.colorScale * p.lit[last] / p.alphaRecord[last];
    for (int c = 0; c < 3; ++c)
    {
      ray.C[c] += rest * (s0[1 + c] + (s1[1 + c] - s0[1 + c]) * p.u[last]);
    }
    ray.A = 1.0f;
    return true;
  }
  return false;
}

} // namespace RayCastDetail
} // end namespace itk

#endif
