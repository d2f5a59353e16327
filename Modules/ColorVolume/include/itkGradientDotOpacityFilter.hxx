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
#include "itkImageScanlineConstIterator.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <limits>
#include <vector>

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
constexpr size_t GradientDotBlock = 256;

/** 1/|g| of \a n consecutive gradients (0 where g has no direction: |g|^2 zero or not finite).
 * GradientDotOpacityFilter computes it once per voxel of a work unit's region (and its one-voxel
 * apron) and every scanline then reads it for itself and its neighbour lines, instead of
 * normalising each neighbour line again (a voxel is the neighbour of 2N lines). */
template <typename TReal, unsigned int C, typename TInputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
GradientDotInverseNorms(const TInputPixel * in, TReal * inv, size_t n)
{
  const TReal huge = std::numeric_limits<TReal>::max();
  for (size_t j = 0; j < n; ++j)
  {
    TReal n2 = 0;
    for (unsigned int c = 0; c < C; ++c)
    {
      const TReal v = static_cast<TReal>(in[j][c]);
      n2 += v * v;
    }
    const bool direction = n2 > TReal(0) && n2 <= huge;
    const TReal r = std::sqrt(direction ? n2 : TReal(1));
    inv[j] = direction ? TReal(1) / r : TReal(0);
  }
}

/** GradientDotInverseNorms for ColorVolumeMath::Dispatch. */
template <typename TReal, unsigned int VComponents>
struct GradientDotInverseNormsKernel
{
  template <typename TInputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TInputPixel * in, TReal * inv, size_t n)
  {
    GradientDotInverseNorms<TReal, VComponents>(in, inv, n);
  }
};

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
                    const TReal * invLine,
                    TOutputPixel * out,
                    size_t n,
                    bool hasLeft,
                    bool hasRight,
                    const OffsetValueType * lineOffsets,
                    const OffsetValueType * invLineOffsets,
                    unsigned int numberOfLines,
                    GradientDotOpacityFilterEnums::Mode mode)
{
  using ModeEnum = GradientDotOpacityFilterEnums::Mode;
  constexpr size_t Block = GradientDotBlock;
  constexpr unsigned int C = VComponents;
  alignas(64) TReal g[C][Block + 2]; // the line's gradients, j = i + 1 (j = 0 and m + 1: x neighbours)
  alignas(64) TReal norm[Block + 2];
  alignas(64) TReal inv[Block + 2]; // 1/|g| where g has a direction, else 0
  alignas(64) TReal h[C][Block];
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
    // 1/|g| from the work unit's table (the x neighbours' too, where they exist); |g| for the
    // weighted modes.
    inv[0] = left ? invLine[ptrdiff_t(start) - 1] : TReal(0);
    inv[m + 1] = right ? invLine[start + m] : TReal(0);
    for (size_t i = 0; i < m; ++i)
    {
      inv[i + 1] = invLine[start + i];
    }
    for (size_t i = 0; i < m; ++i)
    {
      TReal n2 = 0;
      for (unsigned int c = 0; c < C; ++c)
      {
        n2 += g[c][i + 1] * g[c][i + 1];
      }
      norm[i + 1] = inv[i + 1] > TReal(0) ? std::sqrt(n2) : TReal(0);
    }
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
        for (unsigned int c = 0; c < C; ++c)
        {
          h[c][i] = static_cast<TReal>(other[i][c]);
        }
      }
      for (unsigned int c = 0; c < C; ++c)
      {
        hc[c] = h[c];
      }
      GradientDotFold<TReal, C>(g, inv, hc, invLine + invLineOffsets[k] + start, m, minCos, maxCos);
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
      const TReal * invLine,
      TOutputPixel * out,
      size_t n,
      bool hasLeft,
      bool hasRight,
      const OffsetValueType * lineOffsets,
      const OffsetValueType * invLineOffsets,
      unsigned int numberOfLines,
      GradientDotOpacityFilterEnums::Mode mode)
  {
    GradientDotScanline<TReal, VComponents>(
      in, invLine, out, n, hasLeft, hasRight, lineOffsets, invLineOffsets, numberOfLines, mode);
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

  // 1/|g| of every voxel this work unit reads (its region and the one-voxel apron inside the
  // image), computed once per voxel into a ring of three cross-sections of the outermost axis Z
  // (the scanlines are visited with Z non-decreasing): Z - 1, Z and Z + 1 are all a line needs.
  // For a 1-D image the one line is the whole table.
  constexpr unsigned int Z = ImageDimension - 1;
  OutputImageRegionType apron = outputRegionForThread;
  apron.PadByRadius(1);
  apron.Crop(largest);
  OffsetValueType invStride[ImageDimension];
  invStride[0] = 1;
  for (unsigned int k = 1; k < ImageDimension; ++k)
  {
    invStride[k] = invStride[k - 1] * OffsetValueType(apron.GetSize(k - 1));
  }
  const size_t sliceSize = ImageDimension == 1 ? apron.GetNumberOfPixels() : size_t(invStride[Z]);
  const unsigned int ringSlots = ImageDimension == 1 ? 1u : 3u;
  std::vector<RealType> ring(ringSlots * sliceSize);
  const auto slot = [&](IndexValueType z) {
    return ImageDimension == 1 ? size_t(0) : size_t((z - apron.GetIndex(Z)) % 3) * sliceSize;
  };
  IndexValueType computedUpTo = apron.GetIndex(Z) - 1; // cross-sections computed so far
  const auto computeThrough = [&](IndexValueType z) {
    const IndexValueType lastZ = apron.GetIndex(Z) + IndexValueType(apron.GetSize(Z)) - 1;
    z = std::min(z, lastZ);
    while (computedUpTo < z)
    {
      ++computedUpTo;
      OutputImageRegionType section = apron;
      if (ImageDimension > 1)
      {
        section.SetIndex(Z, computedUpTo);
        section.SetSize(Z, 1);
      }
      ImageScanlineConstIterator<InputImageType> line(input, section);
      RealType * inv = ring.data() + slot(computedUpTo);
      const SizeValueType apronLine = section.GetSize(0);
      while (!line.IsAtEnd())
      {
        ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotInverseNormsKernel<RealType, NumberOfComponents>>(
          inBuffer + input->ComputeOffset(line.GetIndex()), inv, size_t(apronLine));
        inv += apronLine;
        line.NextLine();
      }
      if (ImageDimension == 1)
      {
        computedUpTo = lastZ;
      }
    }
  };
  const auto invOffset = [&](const typename OutputImageType::IndexType & index) {
    OffsetValueType offset = OffsetValueType(slot(index[Z]));
    for (unsigned int k = 0; k < (ImageDimension == 1 ? 1u : Z); ++k)
    {
      offset += (index[k] - apron.GetIndex(k)) * invStride[k];
    }
    return offset;
  };

  const SizeValueType n = outputRegionForThread.GetSize(0);
  const IndexValueType first0 = largest.GetIndex(0);
  const IndexValueType last0 = first0 + static_cast<IndexValueType>(largest.GetSize(0)) - 1;
  ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType index = it.GetIndex();
    const InputPixelType * in = inBuffer + input->ComputeOffset(index);
    OutputPixelType * out = outBuffer + output->ComputeOffset(index);
    computeThrough(index[Z] + 1);
    const OffsetValueType ownOffset = invOffset(index);

    // Neighbour lines along axes 1..N-1 exist or not for the whole scanline.
    OffsetValueType lineOffsets[2 * ImageDimension];
    OffsetValueType invLineOffsets[2 * ImageDimension];
    unsigned int numberOfLineNeighbours = 0;
    for (unsigned int k = 1; k < ImageDimension; ++k)
    {
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      // Within a cross-section a neighbour line is one stride away; across them, in another slot.
      if (index[k] > first)
      {
        auto neighbour = index;
        --neighbour[k];
        invLineOffsets[numberOfLineNeighbours] = k == Z ? invOffset(neighbour) - ownOffset : -invStride[k];
        lineOffsets[numberOfLineNeighbours++] = -offsetTable[k];
      }
      if (index[k] < last)
      {
        auto neighbour = index;
        ++neighbour[k];
        invLineOffsets[numberOfLineNeighbours] = k == Z ? invOffset(neighbour) - ownOffset : invStride[k];
        lineOffsets[numberOfLineNeighbours++] = offsetTable[k];
      }
    }
    const bool hasLeft = index[0] > first0;
    const bool hasRight = index[0] + static_cast<IndexValueType>(n) - 1 < last0;
    ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotScanlineKernel<RealType, NumberOfComponents>>(
      in,
      static_cast<const RealType *>(ring.data() + ownOffset),
      out,
      size_t(n),
      hasLeft,
      hasRight,
      static_cast<const OffsetValueType *>(lineOffsets),
      static_cast<const OffsetValueType *>(invLineOffsets),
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
