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
#include <memory>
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
  const InputPixelType * inBuffer = input->GetBufferPointer();
  OutputPixelType * outBuffer = output->GetBufferPointer();

  // Unit vectors and norms of every voxel a band reads (its region and the one-voxel apron inside
  // the image), computed once per voxel into a ring of three cross-sections of the outermost axis Z
  // (the scanlines are visited with Z non-decreasing): Z - 1, Z and Z + 1 are all a line needs.
  // Each line's record holds C + 1 planes of `stride` cells: the apron's line with one cell of no
  // direction before and after it (`stride` fits the widest apron of the work unit). One more record, all of no
  // direction, stands for the neighbour lines outside the image. For a 1-D image the one line is the whole table. In
  // 3-D and more the work unit is walked in bands along axis 1 whose ring stays within about 256 KB (the L2 cache): the
  // whole cross-sections of a 256 x 256 slice would take 3 MB and every line reads three of them (the apron rows of
  // each band are computed twice; a band has at least 8 rows, so that is at most a quarter more).
  constexpr unsigned int Z = ImageDimension - 1;
  constexpr unsigned int C = NumberOfComponents;
  const size_t stride = size_t(std::min(outputRegionForThread.GetSize(0) + 2, largest.GetSize(0))) + 2;
  const size_t record = (C + 1) * stride;
  SizeValueType bandRows = 1;
  if constexpr (ImageDimension >= 3)
  {
    size_t otherLines = 1; // the lines of one cross-section per row of axis 1
    for (unsigned int k = 2; k < Z; ++k)
    {
      otherLines *= size_t(std::min(outputRegionForThread.GetSize(k) + 2, largest.GetSize(k)));
    }
    const size_t fit = (size_t(256) << 10) / (3 * record * sizeof(RealType) * otherLines);
    bandRows = std::min(outputRegionForThread.GetSize(1), SizeValueType(std::max<size_t>(8, fit > 2 ? fit - 2 : 0)));
  }
  std::vector<RealType> ringStorage;

  const auto ProcessBand = [&](const OutputImageRegionType & region) {
    OutputImageRegionType apron = region;
    apron.PadByRadius(1);
    apron.Crop(largest);
    OffsetValueType lineStride[ImageDimension]; // in records, along axes 1..Z-1 within a cross-section
    size_t linesPerSection = 1;
    for (unsigned int k = 1; k < Z; ++k)
    {
      lineStride[k] = OffsetValueType(linesPerSection);
      linesPerSection *= size_t(apron.GetSize(k));
    }
    const size_t ringSlots = ImageDimension == 1 ? 1u : 3u;
    const size_t ringSize = (ringSlots * linesPerSection + 1) * record;
    if (ringStorage.size() < ringSize)
    {
      ringStorage.resize(ringSize);
    }
    RealType * const ring = ringStorage.data();
    const auto fillNoDirection = [&](RealType * rec, size_t first, size_t count) {
      for (unsigned int c = 0; c < C; ++c)
      {
        std::fill_n(rec + c * stride + first, count, std::numeric_limits<RealType>::quiet_NaN());
      }
      std::fill_n(rec + C * stride + first, count, RealType(0));
    };
    RealType * const noDirection = ring + ringSlots * linesPerSection * record;
    fillNoDirection(noDirection, 0, stride);
    // The record of the line through `index` (its cell for apron.GetIndex(0) - 1 first).
    const auto recordOf = [&](const typename OutputImageType::IndexType & index) {
      size_t r = ImageDimension == 1 ? 0 : size_t((index[Z] - apron.GetIndex(Z)) % 3) * linesPerSection;
      for (unsigned int k = 1; k < Z; ++k)
      {
        r += size_t((index[k] - apron.GetIndex(k)) * lineStride[k]);
      }
      return ring + r * record;
    };
    IndexValueType computedUpTo = apron.GetIndex(Z) - 1; // cross-sections computed so far
    const auto computeThrough = [&](IndexValueType z) {
      const IndexValueType lastZ = apron.GetIndex(Z) + IndexValueType(apron.GetSize(Z)) - 1;
      z = ImageDimension == 1 ? lastZ : std::min(z, lastZ);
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
        while (!line.IsAtEnd())
        {
          RealType * rec = recordOf(line.GetIndex());
          fillNoDirection(rec, 0, 1);
          fillNoDirection(rec, size_t(apron.GetSize(0)) + 1, 1);
          ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotUnitsKernel<RealType, NumberOfComponents>>(
            inBuffer + input->ComputeOffset(line.GetIndex()), rec + 1, stride, size_t(apron.GetSize(0)));
          line.NextLine();
        }
        if (ImageDimension == 1)
        {
          computedUpTo = lastZ;
        }
      }
    };

    const SizeValueType n = region.GetSize(0);
    const OffsetValueType x0 = region.GetIndex(0) - apron.GetIndex(0) + 1;
    ImageScanlineIterator<OutputImageType> it(output, region);
    while (!it.IsAtEnd())
    {
      const typename OutputImageType::IndexType index = it.GetIndex();
      OutputPixelType * out = outBuffer + output->ComputeOffset(index);
      computeThrough(index[Z] + 1);
      // The neighbour lines along axes 1..N-1, or the line of no direction where the image ends.
      const RealType * lines[2 * ImageDimension];
      for (unsigned int k = 1; k < ImageDimension; ++k)
      {
        const IndexValueType first = largest.GetIndex(k);
        const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
        auto neighbour = index;
        --neighbour[k];
        lines[2 * (k - 1)] = (index[k] > first ? recordOf(neighbour) : noDirection) + x0;
        neighbour[k] += 2;
        lines[2 * (k - 1) + 1] = (index[k] < last ? recordOf(neighbour) : noDirection) + x0;
      }
      ColorVolumeMath::Dispatch<
        ColorVolumeDetail::GradientDotLineKernel<RealType, NumberOfComponents, 2 * (ImageDimension - 1)>>(
        static_cast<const RealType *>(recordOf(index) + x0),
        static_cast<const RealType * const *>(lines),
        stride,
        out,
        size_t(n),
        m_Mode);
      it.NextLine();
      progress.Completed(n);
    }
  };

  if constexpr (ImageDimension >= 3)
  {
    OutputImageRegionType band = outputRegionForThread;
    const IndexValueType end1 = outputRegionForThread.GetIndex(1) + IndexValueType(outputRegionForThread.GetSize(1));
    for (IndexValueType start1 = outputRegionForThread.GetIndex(1); start1 < end1; start1 += IndexValueType(bandRows))
    {
      band.SetIndex(1, start1);
      band.SetSize(1, SizeValueType(std::min<IndexValueType>(IndexValueType(bandRows), end1 - start1)));
      ProcessBand(band);
    }
  }
  else
  {
    ProcessBand(outputRegionForThread);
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
