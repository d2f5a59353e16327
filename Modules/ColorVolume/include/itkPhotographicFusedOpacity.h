/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicFusedOpacity_h
#define itkPhotographicFusedOpacity_h

#include "itkBackgroundSuppressionImageFilter.h"
#include "itkColorDistanceGradientKernels.h"
#include "itkGradientDotOpacityFilterEnums.h"
#include "itkGradientDotOpacityKernels.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicTransferFunction.h"
#include "itkRGBToLuvFunctor.h"
#include "itkTotalProgressReporter.h"
#include "itkVector.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

namespace itk
{
namespace PhotographicDetail
{
/** The photographic opacity of a gradient transfer function in one pass over a 3-D region
 * (PhotographicOpacityImageFilter's default for them): RGB -> L*u*v* -> color distance gradient
 * -> magnitude (eq. 14/15) or the gradient's unit vectors and dot products (eq. 16-18) -> eq. 13
 * (-> background suppression), with no intermediate image.
 *
 * A work unit walks bands of rows through its slices. Per band, a ring of three L*u*v* slices
 * (the band and the two-voxel apron its stencils read, inside the image) and a ring of three
 * slices of unit vectors and norms (the band and its one-voxel apron) slide along z: slice z + 2
 * is converted, the gradient of slice z + 1 taken from the L*u*v* ring and reduced to its unit
 * vectors, and the dot products of slice z read from the unit ring; the output line then goes
 * through eq. 13 and the suppression in place. A wide region is cut into tiles of at most 512
 * columns, and a tile into bands of rows whose rings hold about 768 KiB (at least 16 rows), so
 * that a slice's records are still in the second-level cache when the next two slices read them
 * and no intermediate reaches memory; a band's apron rows and a tile's apron columns are computed
 * twice.
 *
 * Every line goes through the same kernels, with the same operands, as the separate filters
 * (Functor::RGBToLuv::Convert, ColorDistanceGradientClampedLine with the neighbours clamped at
 * the image's bounds, GradientDotUnits and GradientDotLine, itk::Vector::GetNorm, the opacity
 * transfer's and the suppression's line kernels): the result is the same bits as the filter
 * pipeline's, for every thread count and stream division (tested). */
template <typename TInputImage, typename TOutputImage>
class FusedOpacity
{
public:
  static constexpr unsigned int Dimension = 3;
  using InputPixelType = typename TInputImage::PixelType;
  using OutputPixelType = typename TOutputImage::PixelType;
  using RegionType = typename TOutputImage::RegionType;
  using IndexType = typename TOutputImage::IndexType;
  using LuvPixelType = Vector<float, 3>;
  using GradientPixelType = Vector<float, 3>;
  using LuvFunctorType = Functor::RGBToLuv<InputPixelType, LuvPixelType>;
  using TransferFunctorType = Functor::OpacityTransfer<OutputPixelType, OutputPixelType>;
  using SuppressionFunctorType = Functor::BackgroundSuppression<LuvPixelType, OutputPixelType>;
  using TransferFunctionEnum = PhotographicTransferFunctionEnums::TransferFunction;
  using ModeEnum = GradientDotOpacityFilterEnums::Mode;

  /** Whether this pass applies to these image types: 3-D, 3-component input, floating-point
   * output. */
  static constexpr bool SupportsImages = TInputImage::ImageDimension == Dimension &&
                                         PixelTraits<InputPixelType>::Dimension == 3 &&
                                         std::is_floating_point<OutputPixelType>::value;
  /** Whether it computes \a tf: the gradient functions (the components need no stencil). */
  static bool
  Computes(TransferFunctionEnum tf)
  {
    return PhotographicTransferFunction::UsesGradient(tf);
  }

  struct Settings
  {
    TransferFunctionEnum transferFunction;
    ColorProfile profile;
    double scale, exponent;
    bool suppress;
    typename SuppressionFunctorType::LuvType background;
    double tolerance;
    std::shared_ptr<const EmbeddingMediumModel> medium;
  };

  FusedOpacity(const TInputImage * input, TOutputImage * output, const Settings & settings)
    : m_Input(input), m_Output(output), m_Largest(input->GetLargestPossibleRegion())
  {
    namespace P = PhotographicTransferFunction;
    const TransferFunctionEnum tf = settings.transferFunction;
    m_RGBGradient = P::UsesRGBGradient(tf);
    m_Dot = P::UsesDotProducts(tf);
    if (m_Dot)
    {
      const unsigned int equation = P::DotEquation(tf);
      m_Mode = equation == 16 ? ModeEnum::AngularDifference
                              : (equation == 17 ? ModeEnum::WeightedAngularDifference : ModeEnum::WeightedAlignment);
    }
    m_Luv.SetProfile(settings.profile);
    m_Luv.SetStreamingStores(false);
    m_Transfer.SetScale(settings.scale);
    m_Transfer.SetExponent(settings.exponent);
    m_Suppress = settings.suppress;
    m_Suppression.SetBackground(settings.background);
    m_Suppression.SetTolerance(settings.tolerance);
    m_Suppression.SetMedium(settings.medium);
#if ITK_COLORVOLUME_DISPATCH
    m_AVX512 = ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512;
#endif
  }

  /** The output over \a region (inside the output's buffered region), reporting to \a progress. */
  void
  Run(const RegionType & region, TotalProgressReporter & progress) const
  {
    if (region.GetNumberOfPixels() == 0)
    {
      return;
    }
    // Tiles of at most TileWidth columns (their apron columns cost 4 / TileWidth more), so that
    // a band of a wide image holds more rows.
    Scratch scratch;
    const SizeValueType width = region.GetSize(0);
    const SizeValueType tiles = (width + TileWidth - 1) / TileWidth;
    RegionType tile = region;
    for (SizeValueType t = 0; t < tiles; ++t)
    {
      const SizeValueType first = width * t / tiles, last = width * (t + 1) / tiles;
      tile.SetIndex(0, region.GetIndex(0) + IndexValueType(first));
      tile.SetSize(0, last - first);
      const SizeValueType rows = this->BandRows(tile);
      RegionType band = tile;
      const IndexValueType y0 = tile.GetIndex(1), y1 = y0 + IndexValueType(tile.GetSize(1));
      for (IndexValueType y = y0; y < y1; y += IndexValueType(rows))
      {
        band.SetIndex(1, y);
        band.SetSize(1, SizeValueType(std::min<IndexValueType>(IndexValueType(rows), y1 - y)));
        this->RunBand(band, scratch, progress);
      }
    }
  }

private:
  static constexpr unsigned int C = 3;
  static constexpr size_t RingBytes = size_t(768) << 10;
  static constexpr SizeValueType TileWidth = 512;

  /** A band's rings and line buffers, reused across the bands of a work unit. */
  struct Scratch
  {
    std::vector<LuvPixelType> luv;
    std::vector<float> units;
    std::vector<GradientPixelType> gradient;
    std::vector<LuvPixelType> luvLine;
  };

  /** A ring of three slices of a region \a apron: slot of slice z, row y, column x. */
  struct RingGeometry
  {
    RegionType apron;
    size_t rowLength, sliceLength;
    size_t
    Slot(IndexValueType z) const
    {
      return size_t(z - apron.GetIndex(2)) % 3;
    }
  };

  /** The pad of the L*u*v* and gradient aprons: the gradient's stencil reads one voxel, the dot
   * products one more. */
  IndexValueType
  GradientPad() const
  {
    return m_Dot ? 1 : 0;
  }
  bool
  NeedsLuvRing() const
  {
    return !m_RGBGradient;
  }

  RegionType
  Apron(const RegionType & band, IndexValueType pad) const
  {
    RegionType apron = band;
    apron.PadByRadius(pad);
    apron.Crop(m_Largest);
    return apron;
  }

  /** Rows per band: the rings of a band and its aprons within RingBytes, at least 16 rows. */
  SizeValueType
  BandRows(const RegionType & region) const
  {
    const size_t width = size_t(region.GetSize(0)) + 4;
    size_t rowBytes = 0;
    if (this->NeedsLuvRing())
    {
      rowBytes += 3 * width * sizeof(LuvPixelType);
    }
    if (m_Dot)
    {
      rowBytes += 3 * (C + 1) * (width + 2) * sizeof(float);
    }
    const size_t pad = size_t(2 * (this->GradientPad() + (this->NeedsLuvRing() ? 1 : 0)));
    const size_t fit = RingBytes / std::max<size_t>(rowBytes, 1);
    return std::min(region.GetSize(1), SizeValueType(std::max<size_t>(16, fit > pad ? fit - pad : 0)));
  }

  void
  RunBand(const RegionType & band, Scratch & s, TotalProgressReporter & progress) const
  {
    const RegionType gradientApron = this->Apron(band, this->GradientPad());
    RingGeometry luv{};
    if (this->NeedsLuvRing())
    {
      luv.apron = this->Apron(band, this->GradientPad() + 1);
      luv.rowLength = size_t(luv.apron.GetSize(0));
      luv.sliceLength = luv.rowLength * size_t(luv.apron.GetSize(1));
      s.luv.resize(3 * luv.sliceLength);
    }
    RingGeometry units{};
    size_t stride = 0, record = 0;
    float * noDirection = nullptr;
    if (m_Dot)
    {
      units.apron = gradientApron;
      stride = size_t(gradientApron.GetSize(0)) + 2;
      record = (C + 1) * stride;
      units.rowLength = record;
      units.sliceLength = record * size_t(gradientApron.GetSize(1));
      s.units.resize(3 * units.sliceLength + record);
      noDirection = s.units.data() + 3 * units.sliceLength;
      ColorVolumeDetail::FillNoDirection<float, C>(noDirection, stride, 0, stride);
    }
    s.gradient.resize(size_t(gradientApron.GetSize(0)));
    if (m_Suppress && !this->NeedsLuvRing())
    {
      s.luvLine.resize(size_t(band.GetSize(0)));
    }

    const IndexValueType z0 = band.GetIndex(2), z1 = z0 + IndexValueType(band.GetSize(2)) - 1;
    const IndexValueType y0 = band.GetIndex(1), y1 = y0 + IndexValueType(band.GetSize(1)) - 1;
    const IndexValueType x0 = band.GetIndex(0);
    const SizeValueType n = band.GetSize(0);
    IndexValueType luvDone = luv.apron.GetIndex(2) - 1;
    IndexValueType unitsDone = gradientApron.GetIndex(2) - 1;
    const IndexValueType luvLast = luv.apron.GetIndex(2) + IndexValueType(luv.apron.GetSize(2)) - 1;
    const IndexValueType unitsLast = gradientApron.GetIndex(2) + IndexValueType(gradientApron.GetSize(2)) - 1;
    const auto luvThrough = [&](IndexValueType z) {
      for (z = std::min(z, luvLast); luvDone < z;)
      {
        this->ConvertSlice(luv, ++luvDone, s.luv.data());
      }
    };
    for (IndexValueType z = z0; z <= z1; ++z)
    {
      if (m_Dot)
      {
        for (const IndexValueType last = std::min(z + 1, unitsLast); unitsDone < last;)
        {
          ++unitsDone;
          if (this->NeedsLuvRing())
          {
            luvThrough(unitsDone + 1);
          }
          this->UnitsSlice(gradientApron, unitsDone, luv, s, units, stride);
        }
      }
      else if (this->NeedsLuvRing())
      {
        luvThrough(z + 1);
      }
      for (IndexValueType y = y0; y <= y1; ++y)
      {
        OutputPixelType * out = m_Output->GetBufferPointer() + m_Output->ComputeOffset(IndexType{ { x0, y, z } });
        if (m_Dot)
        {
          const OffsetValueType cell = x0 - gradientApron.GetIndex(0) + 1;
          const auto recordOf = [&](IndexValueType yy, IndexValueType zz) {
            return s.units.data() + units.Slot(zz) * units.sliceLength +
                   size_t(yy - gradientApron.GetIndex(1)) * record + cell;
          };
          const float * lines[4] = {
            y > m_Largest.GetIndex(1) ? recordOf(y - 1, z) : noDirection + cell,
            y < this->LastIndex(1) ? recordOf(y + 1, z) : noDirection + cell,
            z > m_Largest.GetIndex(2) ? recordOf(y, z - 1) : noDirection + cell,
            z < this->LastIndex(2) ? recordOf(y, z + 1) : noDirection + cell,
          };
          ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotLineKernel<float, C, 4>>(
            static_cast<const float *>(recordOf(y, z)),
            static_cast<const float * const *>(lines),
            stride,
            out,
            size_t(n),
            m_Mode);
        }
        else
        {
          GradientPixelType * g = s.gradient.data();
          this->GradientLine(band, y, z, luv, s, g);
          for (SizeValueType i = 0; i < n; ++i)
          {
            out[i] = static_cast<OutputPixelType>(g[i].GetNorm());
          }
        }
        this->Finish(out, size_t(n), x0, y, z, luv, s);
        progress.Completed(n);
      }
    }
  }

  /** eq. 13 and the suppression of one output line, in place. */
  void
  Finish(OutputPixelType * out,
         size_t n,
         IndexValueType x0,
         IndexValueType y,
         IndexValueType z,
         const RingGeometry & luv,
         Scratch & s) const
  {
    m_Transfer.TransferLine(out, out, n);
    if (!m_Suppress)
    {
      return;
    }
    const LuvPixelType * c = nullptr;
    if (this->NeedsLuvRing())
    {
      c = s.luv.data() + luv.Slot(z) * luv.sliceLength + size_t(y - luv.apron.GetIndex(1)) * luv.rowLength +
          size_t(x0 - luv.apron.GetIndex(0));
    }
    else
    {
      m_Luv.Convert(
        m_Input->GetBufferPointer() + m_Input->ComputeOffset(IndexType{ { x0, y, z } }), s.luvLine.data(), n);
      c = s.luvLine.data();
    }
    ColorVolumeMath::Dispatch<typename SuppressionFunctorType::LineKernel>(
      c, static_cast<const OutputPixelType *>(out), out, n, &m_Suppression);
  }

  IndexValueType
  LastIndex(unsigned int k) const
  {
    return m_Largest.GetIndex(k) + IndexValueType(m_Largest.GetSize(k)) - 1;
  }

  /** Slice \a z of the L*u*v* ring's apron, row by row. */
  void
  ConvertSlice(const RingGeometry & luv, IndexValueType z, LuvPixelType * ring) const
  {
    LuvPixelType * slice = ring + luv.Slot(z) * luv.sliceLength;
    const IndexValueType ya = luv.apron.GetIndex(1), xa = luv.apron.GetIndex(0);
    for (SizeValueType r = 0; r < luv.apron.GetSize(1); ++r)
    {
      const IndexType index{ { xa, ya + IndexValueType(r), z } };
      m_Luv.Convert(
        m_Input->GetBufferPointer() + m_Input->ComputeOffset(index), slice + r * luv.rowLength, luv.rowLength);
    }
  }

  /** The gradient of row \a y, slice \a z over the x range of \a apron, into \a g: from the
   * L*u*v* ring or the RGB input, neighbours clamped at the image's bounds. */
  void
  GradientLine(const RegionType & apron,
               IndexValueType y,
               IndexValueType z,
               const RingGeometry & luv,
               const Scratch & s,
               GradientPixelType * g) const
  {
    const IndexValueType xa = apron.GetIndex(0), xb = xa + IndexValueType(apron.GetSize(0)) - 1;
    OffsetValueType hi[Dimension], lo[Dimension];
    const bool up = y<this->LastIndex(1), down = y> m_Largest.GetIndex(1);
    const bool next = z<this->LastIndex(2), previous = z> m_Largest.GetIndex(2);
    const float weights[C] = { 1.0f, 1.0f, 1.0f };
    const float scale[Dimension] = { 1.0f, 1.0f, 1.0f };
    if (this->NeedsLuvRing())
    {
      const auto at = [&](IndexValueType yy, IndexValueType zz) {
        return s.luv.data() + luv.Slot(zz) * luv.sliceLength + size_t(yy - luv.apron.GetIndex(1)) * luv.rowLength +
               size_t(xa - luv.apron.GetIndex(0));
      };
      const LuvPixelType * in = at(y, z);
      hi[1] = up ? OffsetValueType(luv.rowLength) : 0;
      lo[1] = down ? -OffsetValueType(luv.rowLength) : 0;
      hi[2] = next ? OffsetValueType(at(y, z + 1) - in) : 0;
      lo[2] = previous ? OffsetValueType(at(y, z - 1) - in) : 0;
      ColorVolumeDetail::ColorDistanceGradientClampedLine<float, Dimension, C>(
        in, g, xa, xb, m_Largest.GetIndex(0), this->LastIndex(0), hi, lo, weights, scale, m_AVX512);
      return;
    }
    const auto & strides = m_Input->GetOffsetTable();
    hi[1] = up ? OffsetValueType(strides[1]) : 0;
    lo[1] = down ? -OffsetValueType(strides[1]) : 0;
    hi[2] = next ? OffsetValueType(strides[2]) : 0;
    lo[2] = previous ? -OffsetValueType(strides[2]) : 0;
    ColorVolumeDetail::ColorDistanceGradientClampedLine<float, Dimension, C>(
      m_Input->GetBufferPointer() + m_Input->ComputeOffset(IndexType{ { xa, y, z } }),
      g,
      xa,
      xb,
      m_Largest.GetIndex(0),
      this->LastIndex(0),
      hi,
      lo,
      weights,
      scale,
      m_AVX512);
  }

  /** Slice \a z of the unit ring: each row's gradient, then its unit vectors and norms. */
  void
  UnitsSlice(const RegionType & apron,
             IndexValueType z,
             const RingGeometry & luv,
             Scratch & s,
             const RingGeometry & units,
             size_t stride) const
  {
    const size_t nx = size_t(apron.GetSize(0));
    float * slice = s.units.data() + units.Slot(z) * units.sliceLength;
    for (SizeValueType r = 0; r < apron.GetSize(1); ++r)
    {
      const IndexValueType y = apron.GetIndex(1) + IndexValueType(r);
      float * rec = slice + r * units.rowLength;
      this->GradientLine(apron, y, z, luv, s, s.gradient.data());
      ColorVolumeDetail::FillNoDirection<float, C>(rec, stride, 0, 1);
      ColorVolumeDetail::FillNoDirection<float, C>(rec, stride, nx + 1, 1);
      ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotUnitsKernel<float, C>>(
        static_cast<const GradientPixelType *>(s.gradient.data()), rec + 1, stride, nx);
    }
  }

  const TInputImage * m_Input;
  TOutputImage * m_Output;
  RegionType m_Largest;
  bool m_RGBGradient{ false };
  bool m_Dot{ false };
  ModeEnum m_Mode{ ModeEnum::WeightedAlignment };
  LuvFunctorType m_Luv;
  TransferFunctorType m_Transfer;
  bool m_Suppress{ false };
  SuppressionFunctorType m_Suppression;
  bool m_AVX512{ false };
};
} // namespace PhotographicDetail
} // end namespace itk

#endif
