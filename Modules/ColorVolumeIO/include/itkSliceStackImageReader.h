/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSliceStackImageReader_h
#define itkSliceStackImageReader_h

#include "itkColorVolumeOutputBufferRecycler.h"
#include "itkImageAlgorithm.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkMetaImageIO.h"
#include "itkImageSeriesReader.h"
#include "itkSliceStackFileNames.h"

#include <atomic>
#include <cstring>
#include <list>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace itk
{
/** \class SliceStackImageReader
 * \brief Reads a photographic slice stack, a folder, glob or printf pattern of numbered slices
 * (SliceStackFileNames), into one volume, in numeric order, through ITK's ImageSeriesReader, after
 * checking that the slices make one grid.
 *
 * Every slice passes ImageFileChecks::ReadHeader (not empty, readable, a known format, a sane
 * header); then the stack must be one format, one size and one channel count, hold only 2-D
 * images, and its slice numbers, when there are three or more, must be evenly spaced (a missing
 * slice would silently shift everything after it); the whole stack must fit the voxel budget
 * (ImageFileChecks::CheckVoxelBudget). Each failure throws at Update() an ExceptionObject whose
 * description names the slice and what differs. The slices are read with the IO
 * ImageFileChecks::CreateReadIOFor picks for the first (8-bit components scaled from 16-bit and
 * float slices, not cast: EightBitImageIO).
 *
 * Only the slices of the requested region are decoded, several at a time (one per work unit of
 * the reader's MultiThreader, each slice with its own IO), into the requested region's buffer:
 * a pipeline that asks for a slab reads that slab's slices and no others. The slices' own
 * metadata dictionaries are not gathered (GetMetaDataDictionaryArray stays empty): photographs
 * carry no geometry, and reading every header twice would cost a second pass over the stack.
 *
 * A consumer that pulls the stack brick by brick (a bricked ray caster, a border-color estimate)
 * asks for many small regions of the same slices. With SliceCacheBytes above 0 the reader decodes
 * each slice whole and keeps it, least recently used evicted first, within that many bytes, so
 * that while the slices fit each is decoded once however many regions are asked of it
 * (GetNumberOfSliceDecodes counts the decodes). Photographic formats (JPEG, PNG, TIFF strips)
 * cannot decode a column range, so a stack larger than the cache is decoded again for every part
 * of its slices that a new request needs.
 *
 * \ingroup ColorVolumeIO
 */
template <typename TOutputImage>
class ITK_TEMPLATE_EXPORT SliceStackImageReader : public ImageSeriesReader<TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SliceStackImageReader);

  using Self = SliceStackImageReader;
  using Superclass = ImageSeriesReader<TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SliceStackImageReader, ImageSeriesReader);

  /** A folder, a glob or a printf pattern (SliceStackFileNames). */
  void
  SetPattern(const std::string & pattern)
  {
    if (pattern != m_Names->GetPattern())
    {
      m_Names->SetPattern(pattern);
      this->Modified();
    }
  }
  std::string
  GetPattern() const
  {
    return m_Names->GetPattern();
  }
  /** Only the slices numbered \a first ... \a last. */
  void
  SetSliceRange(long first, long last)
  {
    m_Names->SetSliceRange(first, last);
    this->Modified();
  }

  using SpacingType = typename TOutputImage::SpacingType;
  using DirectionType = typename TOutputImage::DirectionType;
  /** The volume's spacing and direction, instead of what the slices say (photographs carry no
   * geometry of their own: a stack of JPEG slices reads as 1 mm voxels along the index axes). */
  void
  SetOutputSpacing(const SpacingType & spacing)
  {
    m_OutputSpacing = spacing;
    m_UseOutputSpacing = true;
    this->Modified();
  }
  void
  SetOutputDirection(const DirectionType & direction)
  {
    m_OutputDirection = direction;
    m_UseOutputDirection = true;
    this->Modified();
  }

  /** The most bytes of decoded slices kept between requests (0, default: none kept), counted as the
   * memory their buffers occupy (whole 2 MiB pages for a slice of 2 MiB or more). Changing it
   * empties the cache. */
  void
  SetSliceCacheBytes(SizeValueType bytes)
  {
    if (bytes != m_SliceCacheBytes)
    {
      m_SliceCacheBytes = bytes;
      const std::lock_guard<std::mutex> lock(m_CacheMutex);
      ClearCache();
      this->Modified();
    }
  }
  itkGetConstMacro(SliceCacheBytes, SizeValueType);
  /** The slices decoded since the reader was made (each decode of a slice file counts once). */
  SizeValueType
  GetNumberOfSliceDecodes() const
  {
    return m_SliceDecodes.load();
  }
  /** The bytes the cache counts for the decoded slices of \a region, whole slices of its size
   * along the first axes (each the memory its buffer occupies: ColorVolumeDetail::AllocatedBytes):
   * SetSliceCacheBytes(CacheBytesOf(whole)) keeps a whole stack. */
  static SizeValueType
  CacheBytesOf(const typename TOutputImage::RegionType & region)
  {
    constexpr unsigned int SliceAxis = TOutputImage::ImageDimension - 1;
    size_t slice = sizeof(typename TOutputImage::PixelType);
    for (unsigned int k = 0; k < SliceAxis; ++k)
    {
      slice *= size_t(region.GetSize(k));
    }
    return SizeValueType(ColorVolumeDetail::AllocatedBytes(slice)) * SizeValueType(region.GetSize(SliceAxis));
  }
  /** The bytes of decoded slices the cache holds now. */
  SizeValueType
  GetSliceCacheBytesUsed() const
  {
    const std::lock_guard<std::mutex> lock(m_CacheMutex);
    return m_CachedBytes;
  }

  /** The slice files of the pattern (after the last Update, or now). */
  std::vector<std::string>
  GetSliceFileNames() const
  {
    return m_Names->GetFileNames();
  }

  /** Throws when the slices \a files do not make one grid (see the class documentation). */
  static void
  CheckSliceStack(const std::vector<std::string> & files);

protected:
  SliceStackImageReader() = default;
  ~SliceStackImageReader() override = default;

  /** Finds and checks the slices, then reads the first one's information (ImageSeriesReader). */
  void
  GenerateOutputInformation() override;
  /** Decodes the requested region's slices in parallel. */
  void
  GenerateData() override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    m_Names->Print(os, indent);
  }

private:
  /** One decoded slice file, whole, as the file reader gave it. */
  struct CachedSlice
  {
    std::string file;
    typename TOutputImage::Pointer image;
    SizeValueType bytes;
  };
  using CacheList = std::list<CachedSlice>;

  void
  ClearCache()
  {
    m_Cache.clear();
    m_CacheIndex.clear();
    m_CachedBytes = 0;
  }
  /** The cached decode of \a file (moved to the front), or null. */
  typename TOutputImage::Pointer
  FindCached(const std::string & file);
  /** Keeps \a image, the decode of \a file, evicting the least recently used beyond the budget. */
  void
  Keep(const std::string & file, TOutputImage * image);

  SliceStackFileNames::Pointer m_Names{ SliceStackFileNames::New() };
  SizeValueType m_SliceCacheBytes{ 0 };
  mutable std::mutex m_CacheMutex;
  CacheList m_Cache; // most recently used first
  std::map<std::string, typename CacheList::iterator> m_CacheIndex;
  SizeValueType m_CachedBytes{ 0 };
  std::vector<std::string> m_CachedFiles; // the stack the cache was filled from
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
  std::atomic<SizeValueType> m_SliceDecodes{ 0 };
  SpacingType m_OutputSpacing{};
  bool m_UseOutputSpacing{ false };
  DirectionType m_OutputDirection{};
  bool m_UseOutputDirection{ false };
};

template <typename TOutputImage>
void
SliceStackImageReader<TOutputImage>::CheckSliceStack(const std::vector<std::string> & files)
{
  std::vector<long> numbers;
  for (const auto & f : files)
  {
    numbers.push_back(SliceStackFileNames::SliceNumber(f));
  }
  if (files.size() >= 3 && std::find(numbers.begin(), numbers.end(), -1L) == numbers.end())
  {
    const long step = numbers[1] - numbers[0];
    for (size_t i = 2; i < numbers.size(); ++i)
    {
      if (numbers[i] - numbers[i - 1] != step)
      {
        ImageFileChecks::Fail("slice numbering has a gap: '" + files[i - 1] + "' is followed by '" + files[i] +
                              "' (step " + std::to_string(numbers[i] - numbers[i - 1]) + ", before " +
                              std::to_string(step) + ")");
      }
    }
  }
  ImageIOBase::Pointer first;
  for (const auto & f : files)
  {
    auto io = ImageFileChecks::ReadHeader(f);
    if (io->GetNumberOfDimensions() > 2 && io->GetDimensions(2) > 1)
    {
      ImageFileChecks::Fail("slice '" + f + "' is a volume (" + std::to_string(io->GetDimensions(2)) +
                            " slices), not a 2-D image");
    }
    if (!first)
    {
      first = io;
      continue;
    }
    if (std::strcmp(io->GetNameOfClass(), first->GetNameOfClass()) != 0)
    {
      ImageFileChecks::Fail("slice '" + f + "' is read by " + io->GetNameOfClass() + ", the first slice '" + files[0] +
                            "' by " + first->GetNameOfClass() + ": a stack is one format");
    }
    if (io->GetDimensions(0) != first->GetDimensions(0) || io->GetDimensions(1) != first->GetDimensions(1))
    {
      ImageFileChecks::Fail("slice '" + f + "' is " + std::to_string(io->GetDimensions(0)) + "x" +
                            std::to_string(io->GetDimensions(1)) + ", the first slice '" + files[0] + "' is " +
                            std::to_string(first->GetDimensions(0)) + "x" + std::to_string(first->GetDimensions(1)));
    }
    if (io->GetNumberOfComponents() != first->GetNumberOfComponents())
    {
      ImageFileChecks::Fail("slice '" + f + "' has " + std::to_string(io->GetNumberOfComponents()) +
                            " channels, the first slice '" + files[0] + "' has " +
                            std::to_string(first->GetNumberOfComponents()));
    }
  }
}

template <typename TOutputImage>
void
SliceStackImageReader<TOutputImage>::GenerateOutputInformation()
{
  const std::vector<std::string> files = m_Names->GetFileNames();
  if (files.empty())
  {
    ImageFileChecks::Fail("no slice files match '" + std::string(m_Names->GetPattern()) + "'" +
                          (m_Names->GetUseSliceRange() ? " within the slice range" : ""));
  }
  CheckSliceStack(files);
  const auto first = ImageFileChecks::ReadHeader(files[0]);
  ImageFileChecks::CheckVoxelBudget(double(first->GetDimensions(0)) * first->GetDimensions(1) * double(files.size()),
                                    "the slice stack '" + std::string(m_Names->GetPattern()) + "'");
  this->SetFileNames(files);
  {
    // A cache filled from other files (a new pattern or range) is of no use.
    const std::lock_guard<std::mutex> lock(m_CacheMutex);
    if (files != m_CachedFiles)
    {
      ClearCache();
      m_CachedFiles = files;
    }
  }
  this->SetImageIO(
    ImageFileChecks::CreateReadIOFor<TOutputImage>(files[0])); // CheckSliceStack: every slice has its format
  Superclass::GenerateOutputInformation();
  if (m_UseOutputSpacing)
  {
    this->GetOutput()->SetSpacing(m_OutputSpacing);
  }
  if (m_UseOutputDirection)
  {
    this->GetOutput()->SetDirection(m_OutputDirection);
  }
}
template <typename TOutputImage>
void
SliceStackImageReader<TOutputImage>::GenerateData()
{
  constexpr unsigned int Dimension = TOutputImage::ImageDimension;
  constexpr unsigned int SliceAxis = Dimension - 1;
  using RegionType = typename TOutputImage::RegionType;
  using ReaderType = ImageFileReader<TOutputImage>;
  if (this->m_NumberOfDimensionsInImage != int(SliceAxis))
  {
    Superclass::GenerateData(); // not a stack of 2-D slices into a volume
    return;
  }
  TOutputImage * output = this->GetOutput();
  const RegionType requested = output->GetRequestedRegion();
  m_OutputRecycler.Allocate(output); // a brick after a brick reuses the buffer: no page faults
  const std::vector<std::string> & files = this->GetFileNames();
  const auto count = static_cast<IndexValueType>(files.size());
  const typename TOutputImage::SizeType sliceSize = output->GetLargestPossibleRegion().GetSize();
  std::mutex failureMutex;
  std::string failure;
  const bool cache = m_SliceCacheBytes > 0;
  // ITK 5.2 makes its global singletons on first use without a lock (SingletonIndex's map), so two
  // slices' readers making one at once corrupt the map (seen: DataObject's release flag, a crash
  // one run in a few dozen): make those the readers touch here, on one thread, first.
  (void)DataObject::GetGlobalReleaseDataFlag();
  (void)Object::GetGlobalWarningDisplay();
  (void)MetaImageIO::GetDefaultDoublePrecision();
  this->GetMultiThreader()->ParallelizeArray(
    0,
    requested.GetSize(SliceAxis),
    [&](SizeValueType k) {
      const IndexValueType z = requested.GetIndex(SliceAxis) + static_cast<IndexValueType>(k);
      const std::string & file = files[size_t(this->GetReverseOrder() ? count - 1 - z : z)];
      try
      {
        RegionType slice = requested;
        slice.SetIndex(SliceAxis, 0);
        slice.SetSize(SliceAxis, 1);
        typename TOutputImage::Pointer decoded = cache ? FindCached(file) : nullptr;
        if (!decoded)
        {
          auto reader = ReaderType::New();
          // Line- or huge-page-aligned and not constructed pixel by pixel (ImportImageContainer's
          // new[] runs RGBPixel's zero fill, a second pass over the slice): the reader keeps it.
          reader->GetOutput()->SetPixelContainer(
            ColorVolumeDetail::AlignedImportImageContainer<typename TOutputImage::PixelContainer::ElementIdentifier,
                                                           typename TOutputImage::PixelType>::New());
          reader->SetFileName(file);
          reader->SetImageIO(ImageFileChecks::CreateReadIOFor<TOutputImage>(file));
          RegionType whole = output->GetLargestPossibleRegion();
          whole.SetIndex(SliceAxis, 0);
          whole.SetSize(SliceAxis, 1);
          reader->GetOutput()->SetRequestedRegion(cache ? whole : slice);
          reader->Update();
          ++m_SliceDecodes;
          typename TOutputImage::SizeType size = reader->GetOutput()->GetLargestPossibleRegion().GetSize();
          size[SliceAxis] = sliceSize[SliceAxis];
          if (size != sliceSize)
          {
            ImageFileChecks::Fail("slice '" + file + "' changed size since the stack was checked");
          }
          decoded = reader->GetOutput();
          decoded->DisconnectPipeline();
          if (cache)
          {
            Keep(file, decoded);
          }
        }
        RegionType into = slice;
        into.SetIndex(SliceAxis, z);
        ImageAlgorithm::Copy(decoded.GetPointer(), output, slice, into);
      }
      catch (const ExceptionObject & e)
      {
        const std::lock_guard<std::mutex> lock(failureMutex);
        failure = failure.empty() ? std::string(e.GetDescription()) : failure;
      }
      catch (const std::exception & e)
      {
        const std::lock_guard<std::mutex> lock(failureMutex);
        failure = failure.empty() ? "cannot read '" + file + "': " + e.what() : failure;
      }
    },
    this);
  if (!failure.empty())
  {
    ImageFileChecks::Fail(failure);
  }
}

template <typename TOutputImage>
auto
SliceStackImageReader<TOutputImage>::FindCached(const std::string & file) -> typename TOutputImage::Pointer
{
  const std::lock_guard<std::mutex> lock(m_CacheMutex);
  const auto found = m_CacheIndex.find(file);
  if (found == m_CacheIndex.end())
  {
    return nullptr;
  }
  m_Cache.splice(m_Cache.begin(), m_Cache, found->second);
  return found->second->image;
}

template <typename TOutputImage>
void
SliceStackImageReader<TOutputImage>::Keep(const std::string & file, TOutputImage * image)
{
  const SizeValueType bytes = CacheBytesOf(image->GetBufferedRegion());
  const std::lock_guard<std::mutex> lock(m_CacheMutex);
  if (bytes > m_SliceCacheBytes || m_CacheIndex.count(file))
  {
    return;
  }
  while (m_CachedBytes + bytes > m_SliceCacheBytes)
  {
    m_CachedBytes -= m_Cache.back().bytes;
    m_CacheIndex.erase(m_Cache.back().file);
    m_Cache.pop_back();
  }
  m_Cache.push_front(CachedSlice{ file, image, bytes });
  m_CacheIndex[file] = m_Cache.begin();
  m_CachedBytes += bytes;
}
} // end namespace itk

#endif
