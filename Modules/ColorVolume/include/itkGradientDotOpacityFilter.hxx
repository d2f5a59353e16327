/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilter_hxx
#define itkGradientDotOpacityFilter_hxx

#include "itkGradientDotOpacityFilter.h"
#include "itkColorVolumeMath.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <limits>

namespace itk
{

template <typename TInputImage, typename TOutputImage>
GradientDotOpacityFilter<TInputImage, TOutputImage>::GradientDotOpacityFilter()
{
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  ColorVolumeDetail::VerifyInputNotEmpty(this);
  ColorVolumeDetail::PadAndCropRequestedRegion(
    const_cast<InputImageType *>(this->GetInput()), this->GetOutput()->GetRequestedRegion(), 1);
}

namespace ColorVolumeDetail
{
/** Block length of GradientDotScanline's planar arrays. */
constexpr size_t GradientDotBlock = 128;

/** |g| and 1/|g| of m planar gradients, both 0 where g has no direction (|g|^2 zero or not finite). */
template <typename TReal, unsigned int C>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotNormalise(const TReal (*g)[GradientDotBlock + 2], size_t m, TReal * norm, TReal * inv)
{
  const TReal huge = std::numeric_limits<TReal>::max();
  for (size_t j = 0; j < m; ++j)
  {
    TReal n2 = 0;
    for (unsigned int c = 0; c < C; ++c)
    {
      n2 += g[c][j] * g[c][j];
    }
    const bool direction = n2 > TReal(0) && n2 <= huge;
    const TReal r = std::sqrt(direction ? n2 : TReal(1));
    norm[j] = direction ? r : TReal(0);
    inv[j] = direction ? TReal(1) / r : TReal(0);
  }
}

/** Folds neighbour h (planar \a hc, reciprocal norms \a invH) into minCos/maxCos for m voxels of
 * the line g (at j = i + 1), where the neighbour has a direction. (g.h / |g|) / |h| cannot
 * overflow: g.h / |g| <= |h|. */
template <typename TReal, unsigned int C>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotFold(const TReal (*g)[GradientDotBlock + 2],
                const TReal * inv,
                const TReal * const * hc,
                const TReal * invH,
                size_t m,
                TReal * minCos,
                TReal * maxCos)
{
  for (size_t i = 0; i < m; ++i)
  {
    TReal d = 0;
    for (unsigned int c = 0; c < C; ++c)
    {
      d += g[c][i + 1] * hc[c][i];
    }
    TReal cosine = (d * inv[i + 1]) * invH[i];
    cosine = cosine > TReal(1) ? TReal(1) : (cosine < TReal(-1) ? TReal(-1) : cosine);
    const bool direction = invH[i] > TReal(0);
    minCos[i] = direction && cosine < minCos[i] ? cosine : minCos[i];
    maxCos[i] = direction && cosine > maxCos[i] ? cosine : maxCos[i];
  }
}

/** One scanline of GradientDotOpacityFilter, in blocks of planar arrays so that every loop is a
 * plain, branch-free loop that vectorises: the gradient's norm and reciprocal norm per voxel of
 * the line (and of the voxels left and right of it), then per neighbour the cosine
 * (g.h / |g|) / |h|, clamped, folded into the running min and max where the neighbour has a
 * direction, then the mode's value. A voxel "has a direction" when |g|^2 is positive and finite;
 * a missing voxel (outside the image) is treated as one without a direction, which is the same
 * as not existing. \a lineOffsets are the offsets of the neighbour lines that exist. */
template <typename TReal, unsigned int VComponents, typename TInputPixel, typename TOutputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotScanline(const TInputPixel * in,
                    TOutputPixel * out,
                    size_t n,
                    bool hasLeft,
                    bool hasRight,
                    const OffsetValueType * lineOffsets,
                    unsigned int numberOfLines,
                    GradientDotOpacityFilterEnums::Mode mode)
{
  using ModeEnum = GradientDotOpacityFilterEnums::Mode;
  constexpr size_t Block = GradientDotBlock;
  constexpr unsigned int C = VComponents;
  const TReal huge = std::numeric_limits<TReal>::max();
  alignas(64) TReal g[C][Block + 2]; // the line's gradients, j = i + 1 (j = 0 and m + 1: x neighbours)
  alignas(64) TReal norm[Block + 2];
  alignas(64) TReal inv[Block + 2]; // 1/|g| where g has a direction, else 0
  alignas(64) TReal h[C][Block];
  alignas(64) TReal invH[Block];
  alignas(64) TReal minCos[Block];
  alignas(64) TReal maxCos[Block];

  for (size_t start = 0; start < n; start += Block)
  {
    const size_t m = std::min(Block, n - start);
    const TInputPixel * line = in + start;
    // The line and its left and right neighbours (zero where they do not exist).
    const bool left = start > 0 || hasLeft;
    const bool right = start + m < n || hasRight;
    for (unsigned int c = 0; c < C; ++c)
    {
      g[c][0] = left ? static_cast<TReal>(line[-1][c]) : TReal(0);
      g[c][m + 1] = right ? static_cast<TReal>(line[m][c]) : TReal(0);
    }
    for (size_t i = 0; i < m; ++i)
    {
      for (unsigned int c = 0; c < C; ++c)
      {
        g[c][i + 1] = static_cast<TReal>(line[i][c]);
      }
    }
    GradientDotNormalise<TReal, C>(g, m + 2, norm, inv);
    for (size_t i = 0; i < m; ++i)
    {
      minCos[i] = TReal(2);
      maxCos[i] = TReal(-2);
    }
    const TReal * hc[C];
    for (unsigned int c = 0; c < C; ++c)
    {
      hc[c] = g[c]; // left: j = i
    }
    GradientDotFold<TReal, C>(g, inv, hc, inv, m, minCos, maxCos);
    for (unsigned int c = 0; c < C; ++c)
    {
      hc[c] = g[c] + 2; // right: j = i + 2
    }
    GradientDotFold<TReal, C>(g, inv, hc, inv + 2, m, minCos, maxCos);
    for (unsigned int k = 0; k < numberOfLines; ++k)
    {
      const TInputPixel * other = line + lineOffsets[k];
      for (size_t i = 0; i < m; ++i)
      {
        TReal n2 = 0;
        for (unsigned int c = 0; c < C; ++c)
        {
          const TReal v = static_cast<TReal>(other[i][c]);
          h[c][i] = v;
          n2 += v * v;
        }
        const bool direction = n2 > TReal(0) && n2 <= huge;
        invH[i] = direction ? TReal(1) / std::sqrt(direction ? n2 : TReal(1)) : TReal(0);
      }
      for (unsigned int c = 0; c < C; ++c)
      {
        hc[c] = h[c];
      }
      GradientDotFold<TReal, C>(g, inv, hc, invH, m, minCos, maxCos);
    }
    // The mode's value where the voxel and at least one neighbour have a direction.
    TOutputPixel * o = out + start;
    switch (mode)
    {
      case ModeEnum::AngularDifference:
        for (size_t i = 0; i < m; ++i)
        {
          const bool valid = inv[i + 1] > TReal(0) && maxCos[i] >= TReal(-1);
          o[i] = static_cast<TOutputPixel>(valid ? TReal(1) - minCos[i] : TReal(0));
        }
        break;
      case ModeEnum::WeightedAngularDifference:
        for (size_t i = 0; i < m; ++i)
        {
          const bool valid = inv[i + 1] > TReal(0) && maxCos[i] >= TReal(-1);
          o[i] = static_cast<TOutputPixel>(valid ? (TReal(1) - minCos[i]) * norm[i + 1] : TReal(0));
        }
        break;
      case ModeEnum::WeightedAlignment:
        for (size_t i = 0; i < m; ++i)
        {
          const bool valid = inv[i + 1] > TReal(0) && maxCos[i] >= TReal(-1);
          const TReal positive = maxCos[i] > TReal(0) ? maxCos[i] : TReal(0);
          o[i] = static_cast<TOutputPixel>(valid ? positive * norm[i + 1] : TReal(0));
        }
        break;
    }
  }
}

/** GradientDotScanline for ColorVolumeMath::Dispatch. */
template <typename TReal, unsigned int VComponents>
struct GradientDotScanlineKernel
{
  template <typename TInputPixel, typename TOutputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TInputPixel * in,
      TOutputPixel * out,
      size_t n,
      bool hasLeft,
      bool hasRight,
      const OffsetValueType * lineOffsets,
      unsigned int numberOfLines,
      GradientDotOpacityFilterEnums::Mode mode)
  {
    GradientDotScanline<TReal, VComponents>(in, out, n, hasLeft, hasRight, lineOffsets, numberOfLines, mode);
  }
};
} // namespace ColorVolumeDetail

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  const InputImageType * input = this->GetInput();
  OutputImageType * output = this->GetOutput();
  if (outputRegionForThread.GetNumberOfPixels() == 0)
  {
    return;
  }
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());

  const auto & largest = input->GetLargestPossibleRegion();
  const auto & offsetTable = input->GetOffsetTable();
  const InputPixelType * inBuffer = input->GetBufferPointer();
  OutputPixelType * outBuffer = output->GetBufferPointer();

  const SizeValueType n = outputRegionForThread.GetSize(0);
  const IndexValueType first0 = largest.GetIndex(0);
  const IndexValueType last0 = first0 + static_cast<IndexValueType>(largest.GetSize(0)) - 1;
  ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType index = it.GetIndex();
    const InputPixelType * in = inBuffer + input->ComputeOffset(index);
    OutputPixelType * out = outBuffer + output->ComputeOffset(index);

    // Neighbour lines along axes 1..N-1 exist or not for the whole scanline.
    OffsetValueType lineOffsets[2 * ImageDimension];
    unsigned int numberOfLineNeighbours = 0;
    for (unsigned int k = 1; k < ImageDimension; ++k)
    {
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      if (index[k] > first)
      {
        lineOffsets[numberOfLineNeighbours++] = -offsetTable[k];
      }
      if (index[k] < last)
      {
        lineOffsets[numberOfLineNeighbours++] = offsetTable[k];
      }
    }
    const bool hasLeft = index[0] > first0;
    const bool hasRight = index[0] + static_cast<IndexValueType>(n) - 1 < last0;
    ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotScanlineKernel<RealType, NumberOfComponents>>(
      in,
      out,
      size_t(n),
      hasLeft,
      hasRight,
      static_cast<const OffsetValueType *>(lineOffsets),
      numberOfLineNeighbours,
      m_Mode);
    it.NextLine();
    progress.Completed(n);
  }
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << m_Mode << std::endl;
}

} // end namespace itk

#endif
