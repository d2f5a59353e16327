/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkEmbeddingMediumCalculator_h
#define itkEmbeddingMediumCalculator_h

#include "itkColorProfile.h"
#include "itkEmbeddingMediumBlocks.h"
#include "itkEmbeddingMediumModel.h"
#include "itkImageRegion.h"
#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkRGBToLuvFunctor.h"
#include "itkVector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace itk
{
/** \class EmbeddingMediumCalculator
 * \brief Finds the embedding medium of a photographic RGB image (a slice, or a stack: estimated
 * once from up to MaximumSlices slices spread over it, so that every slice of a body is cut the
 * same way) and describes it as an EmbeddingMediumModel: a few clusters in L*u*v* with their own
 * spread, enough for a gel's lighter streaks and dark shadows.
 *
 * Each sampled slice is read as blocks (at least 4 x 4 pixels, at most 256 blocks along its longer
 * side, so that the pixels' noise averages out): a block's mean color,
 * and four of its pixels for the spread. A block is smooth when its mean is within SmoothDistance
 * (6 dE*uv) of its neighbours' average along each axis (a step is not smooth, a gradual shadow is).
 * Then:
 * - The border: the smooth blocks of each slice's outer ring (3 % of its shorter side) are grouped
 *   by the modes of their color histogram (8 dE*uv bins, each bin climbing to its highest
 *   neighbour). When no mode holds 40 % of the ring, the data has no medium at its border (a crop
 *   inside tissue): nothing is medium.
 * - The frame: a dominant border color darker than L* 20 is the camera's unlit surround (the
 *   holder's black frame), not a medium; the medium is then the dominant smooth color just inside
 *   the frame (the blocks within three blocks of it), if one holds 30 % of them.
 * - The medium's region: from the blocks of the medium's color (within 10 dE*uv), the smooth
 *   blocks (a block is its neighbours' average) reached through neighbours within twice
 *   SmoothDistance of each other, within 60 dE*uv of that color or of its chromaticity (its
 *   shadows; not the specimen across its edge, whose blocks are not smooth, nor the frame), and the
 *   blocks of thin structures inside it (streaks: three or four neighbours in it).
 * - Its model: k-means of the region's sampled pixels (three clusters, merged when closer than
 *   8 dE*uv, dropped below 3 % of the region), each cluster's mean and covariance from its pixels
 *   (every spread at least MinimumSpread dE*uv per axis), its radius the distance that holds
 *   Coverage of those pixels (a uniform medium, with no spread beyond MinimumSpread, keeps
 *   MaximumRadius: the 12 dE*uv sphere of a single color); fitted again after adding the blocks
 *   along the region whose four pixels the first model holds within MaximumRadius (streaks and
 *   shadows that are not smooth).
 * With a SampleRegion (an in-plane box, the tool's --background sample:X,Y,W,H) the model is fitted
 * to the box's pixels on the sampled slices instead.
 *
 * An image made by a pipeline has only the sampled slices generated, one at a time. GetFinding()
 * says in one line what was found. The result depends on the image alone (not on threads or
 * streaming).
 * \ingroup ColorVolume
 */
template <typename TImage>
class ITK_TEMPLATE_EXPORT EmbeddingMediumCalculator : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(EmbeddingMediumCalculator);

  using Self = EmbeddingMediumCalculator;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(EmbeddingMediumCalculator, Object);

  using ImageType = TImage;
  static constexpr unsigned int ImageDimension = TImage::ImageDimension;
  using PixelType = typename TImage::PixelType;
  using RegionType = typename TImage::RegionType;
  using LuvType = Vector<float, 3>;
  static_assert(ImageDimension == 2 || ImageDimension == 3, "slices or stacks");

  itkSetConstObjectMacro(Image, ImageType);
  itkSetMacro(Profile, ColorProfile);
  itkSetMacro(MaximumSlices, unsigned int);
  itkGetConstMacro(MaximumSlices, unsigned int);
  itkSetMacro(SmoothDistance, double);
  itkGetConstMacro(SmoothDistance, double);
  /** The smallest standard deviation of a cluster along each axis (default 12 / 3.5 dE*uv: a
   * uniform medium, such as a replaced white background, is then the 12 dE*uv sphere around it). */
  itkSetMacro(MinimumSpread, double);
  itkGetConstMacro(MinimumSpread, double);
  /** The share of the medium's own sampled pixels the model's radius holds (default 0.99), and
   * the largest radius in standard deviations (default 3.5). */
  itkSetMacro(Coverage, double);
  itkGetConstMacro(Coverage, double);
  itkSetMacro(MaximumRadius, double);
  itkGetConstMacro(MaximumRadius, double);

  /** Fit the model to this in-plane box (on every sampled slice) instead of finding the medium. */
  void
  SetSampleRegion(const ImageRegion<2> & box)
  {
    m_SampleRegion = box;
    m_UseSampleRegion = true;
    this->Modified();
  }
  void
  ClearSampleRegion()
  {
    m_UseSampleRegion = false;
    this->Modified();
  }

  void
  Compute()
  {
    if (m_Image && m_Image->GetSource())
    {
      const_cast<ImageType *>(m_Image.GetPointer())->UpdateOutputInformation();
    }
    if (!m_Image || m_Image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
    {
      itkExceptionMacro(<< "the image is missing or empty");
    }
    m_Luv.SetProfile(m_Profile);
    m_Model = EmbeddingMediumModel{};
    m_Slices.clear();
    const RegionType largest = m_Image->GetLargestPossibleRegion();
    if (m_UseSampleRegion)
    {
      this->FitSampleRegion(largest);
      return;
    }
    this->ReadBlocks(largest);
    this->FindMedium();
  }

  const EmbeddingMediumModel &
  GetModel() const
  {
    return m_Model;
  }
  /** One line: the medium found (its clusters and the share of the sampled area), or why none. */
  const std::string &
  GetFinding() const
  {
    return m_Finding;
  }

protected:
  EmbeddingMediumCalculator() = default;
  ~EmbeddingMediumCalculator() override = default;

private:
  using Color = EmbeddingMediumDetail::Color;
  using Slice = EmbeddingMediumDetail::BlockSlice;
  static constexpr int PixelsPerBlock = EmbeddingMediumDetail::PixelsPerBlock;

  std::vector<IndexValueType>
  SampledSlices(const RegionType & largest) const
  {
    std::vector<IndexValueType> z;
    if constexpr (ImageDimension == 2)
    {
      z.push_back(0);
    }
    else
    {
      const SizeValueType nz = largest.GetSize(2);
      const SizeValueType n = std::max<SizeValueType>(1, std::min<SizeValueType>(nz, m_MaximumSlices));
      for (SizeValueType i = 0; i < n; ++i)
      {
        z.push_back(largest.GetIndex(2) + IndexValueType((2 * i + 1) * nz / (2 * n)));
      }
    }
    return z;
  }

  /** The slice region of \a z (generated when the image comes from a pipeline). */
  RegionType
  PullSlice(const RegionType & largest, IndexValueType z) const
  {
    RegionType slice = largest;
    if constexpr (ImageDimension == 3)
    {
      slice.SetIndex(2, z);
      slice.SetSize(2, 1);
    }
    if (m_Image->GetSource())
    {
      auto * image = const_cast<ImageType *>(m_Image.GetPointer());
      image->SetRequestedRegion(slice);
      image->Update();
    }
    return slice;
  }

  /** Row \a y of slice \a z in L*u*v*. */
  void
  ConvertRow(const RegionType & slice, IndexValueType y, std::vector<LuvType> & row) const
  {
    typename ImageType::IndexType index = slice.GetIndex();
    index[1] = y;
    row.resize(size_t(slice.GetSize(0)));
    m_Luv.Convert(m_Image->GetBufferPointer() + m_Image->ComputeOffset(index), row.data(), row.size());
  }

  void
  ReadBlocks(const RegionType & largest)
  {
    const long nx = long(largest.GetSize(0)), ny = long(largest.GetSize(1));
    m_Block = std::max(4L, long(std::ceil(double(std::max(nx, ny)) / 256.0)));
    std::vector<LuvType> row;
    for (const IndexValueType z : this->SampledSlices(largest))
    {
      const RegionType slice = this->PullSlice(largest, z);
      Slice s;
      s.width = (nx + m_Block - 1) / m_Block;
      s.height = (ny + m_Block - 1) / m_Block;
      const size_t blocks = size_t(s.width * s.height);
      std::vector<std::array<double, 3>> sum(blocks, { 0.0, 0.0, 0.0 });
      std::vector<double> count(blocks, 0.0);
      std::vector<uint8_t> filled(blocks, 0);
      s.pixels.assign(blocks, {});
      for (long y = 0; y < ny; ++y)
      {
        this->ConvertRow(slice, largest.GetIndex(1) + y, row);
        const long by = y / m_Block, ry = y % m_Block;
        for (long x = 0; x < nx; ++x)
        {
          const size_t b = size_t(by * s.width + x / m_Block);
          const LuvType & c = row[size_t(x)];
          if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2])))
          {
            continue;
          }
          for (int k = 0; k < 3; ++k)
          {
            sum[b][k] += c[k];
          }
          count[b] += 1.0;
          // Four pixels of the block: (0, 0), (h, 0), (0, h) and (h, h) with h half its edge (all
          // four the one pixel of a block of one); a slot the image's edge cuts off stays unfilled.
          const long rx = x % m_Block, half = m_Block / 2;
          for (int p = 0; p < PixelsPerBlock; ++p)
          {
            if (rx == (p & 1) * half && ry == (p >> 1) * half)
            {
              s.pixels[b][size_t(p)] = { c[0], c[1], c[2] };
              filled[b] |= uint8_t(1u << p);
            }
          }
        }
      }
      s.mean.resize(blocks);
      for (size_t b = 0; b < blocks; ++b)
      {
        const double n = std::max(count[b], 1.0);
        s.mean[b] = { float(sum[b][0] / n), float(sum[b][1] / n), float(sum[b][2] / n) };
        for (int p = 0; p < PixelsPerBlock; ++p)
        {
          // A block the image's edge cuts (the slice's last) may miss a slot: its mean stands in.
          if (!(filled[b] & (1u << p)))
          {
            s.pixels[b][size_t(p)] = s.mean[b];
          }
        }
      }
      s.smooth.assign(blocks, 0);
      for (long by = 0; by < s.height; ++by)
      {
        for (long bx = 0; bx < s.width; ++bx)
        {
          const size_t b = size_t(by * s.width + bx);
          // Smooth: the block's color is its neighbours' average along each axis (a step is not,
          // a gradual shadow is), or its one neighbour's where the grid ends.
          double worst = 0.0;
          for (int axis = 0; axis < 2; ++axis)
          {
            const long dx = axis == 0 ? 1 : 0, dy = axis == 1 ? 1 : 0;
            const bool lo = bx - dx >= 0 && by - dy >= 0, hi = bx + dx < s.width && by + dy < s.height;
            if (!lo && !hi)
            {
              continue;
            }
            const Color & a = s.mean[size_t((by - (lo ? dy : -dy)) * s.width + (bx - (lo ? dx : -dx)))];
            const Color & c = s.mean[size_t((by + (hi ? dy : -dy)) * s.width + (bx + (hi ? dx : -dx)))];
            const Color expected =
              lo && hi ? Color{ 0.5f * (a[0] + c[0]), 0.5f * (a[1] + c[1]), 0.5f * (a[2] + c[2]) } : (lo ? a : c);
            worst = std::max(worst, EmbeddingMediumDetail::Distance(s.mean[b], expected));
          }
          s.smooth[b] = worst < m_SmoothDistance ? 1 : 0;
        }
      }
      s.frame.assign(blocks, 0);
      s.medium.assign(blocks, 0);
      m_Slices.push_back(std::move(s));
    }
  }

  /** Whether \a c may be the medium of color \a seed: within ColorReach dE*uv of it, or (a
   * shadow or a lighter streak: the same light, more or less of it) of its chromaticity,
   * (u* / 13 L*, v* / 13 L*) within 0.03, where L* is at least 5. */
  bool
  Reaches(const Color & c, const Color & seed) const
  {
    if (EmbeddingMediumDetail::Distance(c, seed) <= m_ColorReach)
    {
      return true;
    }
    if (c[0] < 5.0f || seed[0] < 5.0f)
    {
      return false;
    }
    const double du = double(c[1]) / (13.0 * c[0]) - double(seed[1]) / (13.0 * seed[0]);
    const double dv = double(c[2]) / (13.0 * c[0]) - double(seed[2]) / (13.0 * seed[0]);
    return du * du + dv * dv <= 0.03 * 0.03;
  }

  /** The medium's color: the border's dominant smooth color, or the largest smooth color along
   * a dark frame; false (m_Finding says why) when there is none. Marks the frame's blocks. */
  bool
  FindSeed(Color & seed, bool & framed)
  {
    std::ostringstream why;
    // The border's dominant smooth color.
    std::vector<Color> ring;
    size_t ringBlocks = 0;
    for (const Slice & s : m_Slices)
    {
      for (long b = 0; b < long(s.mean.size()); ++b)
      {
        if (EmbeddingMediumDetail::InRing(s, b))
        {
          ++ringBlocks;
          if (s.smooth[size_t(b)])
          {
            ring.push_back(s.mean[size_t(b)]);
          }
        }
      }
    }
    const auto ringModes = EmbeddingMediumDetail::Modes(ring);
    const double share =
      ringModes.empty() ? 0.0 : double(ringModes[0].second) / double(std::max<size_t>(ringBlocks, 1));
    if (share < 0.4)
    {
      why.precision(0);
      why.setf(std::ios::fixed);
      why << "no medium: no color fills the slices' borders (the largest smooth one holds " << 100.0 * share
          << "% of them)";
      m_Finding = why.str();
      return false;
    }
    seed = ringModes[0].first;
    framed = false;
    if (seed[0] < 20.0f)
    {
      // A dark surround is the frame: the medium lies just inside it.
      const Color frame = seed;
      m_Frame = frame;
      std::vector<Color> band; // the smooth blocks within three blocks of the frame

      for (Slice & s : m_Slices)
      {
        EmbeddingMediumDetail::Flood(
          s,
          s.frame,
          [&](long b) {
            return EmbeddingMediumDetail::InRing(s, b) &&
                   EmbeddingMediumDetail::Distance(s.mean[size_t(b)], frame) <= 15.0;
          },
          [&](long, long n) { return EmbeddingMediumDetail::Distance(s.mean[size_t(n)], frame) <= 15.0; });
        std::vector<uint8_t> near(s.frame);
        for (int i = 0; i < 3; ++i)
        {
          std::vector<uint8_t> grown(near);
          for (long b = 0; b < long(near.size()); ++b)
          {
            grown[size_t(b)] = near[size_t(b)] || s.Touches(near, b);
          }
          near.swap(grown);
        }
        for (long b = 0; b < long(near.size()); ++b)
        {
          if (near[size_t(b)] && !s.frame[size_t(b)] && s.smooth[size_t(b)])
          {
            band.push_back(s.mean[size_t(b)]);
          }
        }
      }
      // The largest smooth color apart from the frame that also lies along the frame (fat may
      // be larger in a slice, but the specimen's tissue does not touch the frame).
      std::vector<Color> rest;
      for (const Slice & s : m_Slices)
      {
        for (size_t b = 0; b < s.mean.size(); ++b)
        {
          if (!s.frame[b] && s.smooth[b])
          {
            rest.push_back(s.mean[b]);
          }
        }
      }
      bool found = false;
      for (const auto & mode : EmbeddingMediumDetail::Modes(rest))
      {
        if (double(mode.second) < 0.1 * double(rest.size()))
        {
          break;
        }
        const size_t along = size_t(std::count_if(band.begin(), band.end(), [&mode](const Color & c) {
          return EmbeddingMediumDetail::Distance(c, mode.first) <= 10.0;
        }));
        if (double(along) >= 0.05 * double(band.size()))
        {
          seed = mode.first;
          found = true;
          break;
        }
      }
      if (!found)
      {
        why << "no medium: a dark frame (L* " << int(std::lround(frame[0])) << ") and no large smooth color along it";
        m_Finding = why.str();
        return false;
      }
      framed = true;
    }
    return true;
  }

  /** The medium's region from the blocks of \a seed's color: flooded through smooth blocks it
   * reaches, and thin structures filled, until nothing more is added; its blocks' pixels into
   * \a pixels. Returns the region's share of the sampled blocks. */
  double
  GrowRegion(const Color & seed, std::vector<std::array<Color, PixelsPerBlock>> & pixels)
  {
    size_t total = 0, region = 0;
    for (Slice & s : m_Slices)
    {
      // Flood and fill until nothing more is added (a fill opens the strips between streaks).
      for (int round = 0; round < 8; ++round)
      {
        const size_t before = size_t(std::count(s.medium.begin(), s.medium.end(), uint8_t(1)));
        EmbeddingMediumDetail::Flood(
          s,
          s.medium,
          [&](long b) {
            return s.smooth[size_t(b)] && !s.frame[size_t(b)] &&
                   EmbeddingMediumDetail::Distance(s.mean[size_t(b)], seed) <= 10.0;
          },
          [&](long b, long n) {
            return s.smooth[size_t(n)] && !s.frame[size_t(n)] &&
                   EmbeddingMediumDetail::Distance(s.mean[size_t(n)], s.mean[size_t(b)]) < 2.0 * m_SmoothDistance &&
                   this->Reaches(s.mean[size_t(n)], seed);
          });
        // Thin structures inside it (streaks a block wide, not smooth on either side): blocks with
        // three or four of their neighbours in the region, twice.
        for (int pass = 0; pass < 2; ++pass)
        {
          std::vector<uint8_t> grown(s.medium);
          for (long b = 0; b < long(s.mean.size()); ++b)
          {
            const long bx = b % s.width, by = b / s.width;
            if (s.medium[size_t(b)] || s.frame[size_t(b)] || bx == 0 || by == 0 || bx + 1 == s.width ||
                by + 1 == s.height)
            {
              continue;
            }
            const int around = s.medium[size_t(b - 1)] + s.medium[size_t(b + 1)] + s.medium[size_t(b - s.width)] +
                               s.medium[size_t(b + s.width)];
            grown[size_t(b)] = around >= 3 && this->Reaches(s.mean[size_t(b)], seed) ? 1 : 0;
          }
          s.medium.swap(grown);
        }
        if (size_t(std::count(s.medium.begin(), s.medium.end(), uint8_t(1))) == before)
        {
          break;
        }
      }
      total += s.mean.size();
      for (size_t b = 0; b < s.mean.size(); ++b)
      {
        if (s.medium[b])
        {
          pixels.push_back(s.pixels[b]);
          ++region;
        }
      }
    }
    return double(region) / double(std::max<size_t>(total, 1));
  }

  /** Adds to the region (and \a pixels) the blocks along it whose four pixels the model holds
   * within MaximumRadius (streak and shadow blocks that are not smooth; a block across the
   * specimen's edge has pixels of tissue, far from every cluster), up to four times. */
  void
  AddHeldBlocks(std::vector<std::array<Color, PixelsPerBlock>> & pixels)
  {
    EmbeddingMediumModel wide = m_Model;
    wide.radius = m_MaximumRadius;
    const auto held = [&wide](const std::array<Color, PixelsPerBlock> & px) {
      return std::all_of(px.begin(), px.end(), [&wide](const Color & p) {
        const double l[3] = { p[0], p[1], p[2] };
        return wide.Contains(l);
      });
    };
    for (int round = 0; round < 4 && m_Model.Found(); ++round)
    {
      size_t added = 0;
      for (Slice & s : m_Slices)
      {
        std::vector<uint8_t> grown(s.medium);
        for (long b = 0; b < long(s.mean.size()); ++b)
        {
          if (!s.medium[size_t(b)] && !s.frame[size_t(b)] && s.Touches(s.medium, b) && held(s.pixels[size_t(b)]))
          {
            grown[size_t(b)] = 1;
            pixels.push_back(s.pixels[size_t(b)]);
            ++added;
          }
        }
        s.medium.swap(grown);
      }
      if (added == 0)
      {
        break;
      }
    }
  }

  void
  FindMedium()
  {
    Color seed;
    bool framed = false;
    if (!this->FindSeed(seed, framed))
    {
      return;
    }
    std::vector<std::array<Color, PixelsPerBlock>> pixels;
    const double area = this->GrowRegion(seed, pixels);
    if (area < 0.02)
    {
      m_Finding = "no medium: the border's color covers under 2% of the slices";
      return;
    }
    m_Model = EmbeddingMediumDetail::FitClusters(pixels, seed, m_MinimumSpread, m_Coverage, m_MaximumRadius);
    this->AddHeldBlocks(pixels);
    m_Model = EmbeddingMediumDetail::FitClusters(pixels, seed, m_MinimumSpread, m_Coverage, m_MaximumRadius);
    m_Model.framed = framed;
    for (int k = 0; k < 3; ++k)
    {
      m_Model.frame[k] = framed ? double(m_Frame[size_t(k)]) : 0.0;
    }
    std::ostringstream found;
    found << "medium " << m_Model.Describe() << ", " << int(std::lround(100.0 * area)) << "% of the sampled slices"
          << (framed ? ", inside a dark frame" : "");
    m_Finding = found.str();
  }

  void
  FitSampleRegion(const RegionType & largest)
  {
    ImageRegion<2> inPlane;
    for (unsigned int k = 0; k < 2; ++k)
    {
      inPlane.SetIndex(k, largest.GetIndex(k));
      inPlane.SetSize(k, largest.GetSize(k));
    }
    if (m_SampleRegion.GetNumberOfPixels() == 0 || !inPlane.IsInside(m_SampleRegion))
    {
      itkExceptionMacro(<< "SampleRegion " << m_SampleRegion.GetIndex() << " " << m_SampleRegion.GetSize()
                        << " is empty or not inside the slices " << inPlane.GetIndex() << " " << inPlane.GetSize());
    }
    std::vector<Color> blocks;
    std::vector<std::array<Color, PixelsPerBlock>> pixels;
    std::vector<LuvType> row;
    for (const IndexValueType z : this->SampledSlices(largest))
    {
      RegionType slice = this->PullSlice(largest, z);
      for (SizeValueType y = 0; y < m_SampleRegion.GetSize(1); ++y)
      {
        this->ConvertRow(slice, m_SampleRegion.GetIndex(1) + IndexValueType(y), row);
        for (SizeValueType x = 0; x < m_SampleRegion.GetSize(0); ++x)
        {
          const LuvType & c = row[size_t(m_SampleRegion.GetIndex(0) - largest.GetIndex(0)) + x];
          if (std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]))
          {
            const Color p{ c[0], c[1], c[2] };
            blocks.push_back(p);
            pixels.push_back({ p, p, p, p });
          }
        }
      }
    }
    Color mean{ 0.0f, 0.0f, 0.0f };
    for (const Color & b : blocks)
    {
      for (int k = 0; k < 3; ++k)
      {
        mean[size_t(k)] += b[size_t(k)] / float(std::max<size_t>(blocks.size(), 1));
      }
    }
    m_Model = EmbeddingMediumDetail::FitClusters(pixels, mean, m_MinimumSpread, m_Coverage, m_MaximumRadius);
    m_Finding = "medium from the sample region: " + m_Model.Describe();
  }

  typename ImageType::ConstPointer m_Image;
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  Functor::RGBToLuv<PixelType, LuvType> m_Luv;
  unsigned int m_MaximumSlices{ 8 };
  double m_SmoothDistance{ 6.0 };
  double m_MinimumSpread{ 12.0 / 3.5 };
  double m_Coverage{ 0.99 };
  double m_MaximumRadius{ 3.5 };
  double m_ColorReach{ 60.0 };
  bool m_UseSampleRegion{ false };
  ImageRegion<2> m_SampleRegion;
  long m_Block{ 1 };
  Color m_Frame{ 0.0f, 0.0f, 0.0f };
  std::vector<Slice> m_Slices;
  EmbeddingMediumModel m_Model;
  std::string m_Finding;
};
} // end namespace itk

#endif
