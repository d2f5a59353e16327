/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityKernels_h
#define itkGradientDotOpacityKernels_h

#include "itkColorVolumeDispatch.h"
#include "itkGradientDotOpacityFilterEnums.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

/** The kernels of GradientDotOpacityFilter, plain loops that vectorise on every dispatch level
 * (ColorVolumeMath::Dispatch): the unit vectors and norms of a line of gradients, and the dot
 * products of a line with its face neighbours. */
namespace itk
{
namespace ColorVolumeDetail
{
/** One line of GradientDotOpacityFilter's table: for \a n consecutive gradients, the unit vector
 * G = g/|g| into planes 0..C-1 and |g| into plane C (planes \a stride apart). A gradient without a
 * direction (|g|^2 zero or not finite) gets a NaN unit vector and norm 0: every cosine with it is
 * NaN, which the clamps and the running min and max of GradientDotLine pass over, so it
 * contributes nothing and needs no flag of its own. */
template <typename TReal, unsigned int C, typename TInputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotUnits(const TInputPixel * __restrict in, TReal * __restrict planes, size_t stride, size_t n)
{
  const TReal huge = std::numeric_limits<TReal>::max();
  const TReal nan = std::numeric_limits<TReal>::quiet_NaN();
  for (size_t j = 0; j < n; ++j)
  {
    TReal v[C];
    TReal n2 = 0;
    for (unsigned int c = 0; c < C; ++c)
    {
      v[c] = static_cast<TReal>(in[j][c]);
      n2 += v[c] * v[c];
    }
    const bool direction = n2 > TReal(0) && n2 <= huge;
    const TReal r = std::sqrt(direction ? n2 : TReal(1));
    const TReal inv = TReal(1) / r;
    for (unsigned int c = 0; c < C; ++c)
    {
      planes[c * stride + j] = direction ? v[c] * inv : nan;
    }
    planes[C * stride + j] = direction ? r : TReal(0);
  }
}

/** Cells [first, first + count) of a record of C + 1 planes \a stride apart without a direction:
 * NaN unit vector, norm 0 (the cells beside a line, and the lines beyond the image). */
template <typename TReal, unsigned int C>
void
FillNoDirection(TReal * record, size_t stride, size_t first, size_t count)
{
  for (unsigned int c = 0; c < C; ++c)
  {
    std::fill_n(record + c * stride + first, count, std::numeric_limits<TReal>::quiet_NaN());
  }
  std::fill_n(record + C * stride + first, count, TReal(0));
}

/** GradientDotUnits for ColorVolumeMath::Dispatch. */
template <typename TReal, unsigned int VComponents>
struct GradientDotUnitsKernel
{
  template <typename TInputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TInputPixel * in, TReal * planes, size_t stride, size_t n)
  {
    GradientDotUnits<TReal, VComponents>(in, planes, stride, n);
  }
};

/** One scanline of GradientDotOpacityFilter from the table of unit vectors: \a own points at the
 * line's first voxel in its record (planes \a stride apart, with a cell of no direction before and
 * after the line where the image ends), \a lines at the same voxel of the VLines neighbour lines
 * along axes 1..N-1 (a line of no direction where the image ends). Per voxel the cosines
 * G.G_i with its 2N face neighbours (clamped to [-1, 1]; NaN, i.e. a neighbour without a
 * direction, is skipped by the comparisons) are folded into a min and a max held in registers,
 * then the mode's value; one plain loop over the voxels, which vectorises on every level. */
template <typename TReal,
          unsigned int C,
          unsigned int VLines,
          GradientDotOpacityFilterEnums::Mode VMode,
          typename TOutputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotLine(const TReal * own, const TReal * const * lines, size_t stride, TOutputPixel * __restrict out, size_t n)
{
  using ModeEnum = GradientDotOpacityFilterEnums::Mode;
  // The neighbour lines in scalars, not an array: GCC does not vectorise loads through pointers it
  // reads from a local array (up to 4-D images; beyond that a plain loop over the rest).
  const TReal * const l0 = VLines > 0 ? lines[0] : own;
  const TReal * const l1 = VLines > 1 ? lines[1] : own;
  const TReal * const l2 = VLines > 2 ? lines[2] : own;
  const TReal * const l3 = VLines > 3 ? lines[3] : own;
  const TReal * const l4 = VLines > 4 ? lines[4] : own;
  const TReal * const l5 = VLines > 5 ? lines[5] : own;
  const auto fold = [stride](const TReal * g, const TReal * h, TReal & minCos, TReal & maxCos) {
    TReal d = 0;
    for (unsigned int c = 0; c < C; ++c)
    {
      d += g[c] * h[c * stride];
    }
    d = d > TReal(1) ? TReal(1) : (d < TReal(-1) ? TReal(-1) : d);
    minCos = d < minCos ? d : minCos;
    maxCos = d > maxCos ? d : maxCos;
  };
  // The output is never one of the table's lines.
  ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
  for (size_t i = 0; i < n; ++i)
  {
    TReal g[C];
    for (unsigned int c = 0; c < C; ++c)
    {
      g[c] = own[c * stride + i];
    }
    const TReal norm = own[C * stride + i];
    TReal minCos = TReal(2);
    TReal maxCos = TReal(-2);
    fold(g, own + i - 1, minCos, maxCos);
    fold(g, own + i + 1, minCos, maxCos);
    if constexpr (VLines > 0)
    {
      fold(g, l0 + i, minCos, maxCos);
    }
    if constexpr (VLines > 1)
    {
      fold(g, l1 + i, minCos, maxCos);
    }
    if constexpr (VLines > 2)
    {
      fold(g, l2 + i, minCos, maxCos);
    }
    if constexpr (VLines > 3)
    {
      fold(g, l3 + i, minCos, maxCos);
    }
    if constexpr (VLines > 4)
    {
      fold(g, l4 + i, minCos, maxCos);
    }
    if constexpr (VLines > 5)
    {
      fold(g, l5 + i, minCos, maxCos);
    }
    for (unsigned int k = 6; k < VLines; ++k)
    {
      fold(g, lines[k] + i, minCos, maxCos);
    }
    // The mode's value where the voxel and at least one neighbour have a direction.
    const bool valid = norm > TReal(0) && maxCos >= TReal(-1);
    TReal value;
    if constexpr (VMode == ModeEnum::AngularDifference)
    {
      value = TReal(1) - minCos;
    }
    else if constexpr (VMode == ModeEnum::WeightedAngularDifference)
    {
      value = (TReal(1) - minCos) * norm;
    }
    else
    {
      value = (maxCos > TReal(0) ? maxCos : TReal(0)) * norm;
    }
    out[i] = static_cast<TOutputPixel>(valid ? value : TReal(0));
  }
}

/** GradientDotLine for ColorVolumeMath::Dispatch, the mode chosen once per line. */
template <typename TReal, unsigned int VComponents, unsigned int VLines>
struct GradientDotLineKernel
{
  template <typename TOutputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TReal * own,
      const TReal * const * lines,
      size_t stride,
      TOutputPixel * out,
      size_t n,
      GradientDotOpacityFilterEnums::Mode mode)
  {
    using ModeEnum = GradientDotOpacityFilterEnums::Mode;
    switch (mode)
    {
      case ModeEnum::AngularDifference:
        GradientDotLine<TReal, VComponents, VLines, ModeEnum::AngularDifference>(own, lines, stride, out, n);
        break;
      case ModeEnum::WeightedAngularDifference:
        GradientDotLine<TReal, VComponents, VLines, ModeEnum::WeightedAngularDifference>(own, lines, stride, out, n);
        break;
      case ModeEnum::WeightedAlignment:
        GradientDotLine<TReal, VComponents, VLines, ModeEnum::WeightedAlignment>(own, lines, stride, out, n);
        break;
    }
  }
};
} // namespace ColorVolumeDetail
} // end namespace itk

#endif
