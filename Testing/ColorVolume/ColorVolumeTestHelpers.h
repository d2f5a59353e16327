/*=========================================================================
 *
 *  ColorVol: shared helpers of the GoogleTest suites.
 *
 *=========================================================================*/
#ifndef ColorVolumeTestHelpers_h
#define ColorVolumeTestHelpers_h

#include "itkGTest.h"
#include "itkImage.h"
#include "itkImageDuplicator.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkCastImageFilter.h"
#include "itkStreamingImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <functional>
#include "itkCommand.h"

#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>

namespace ColorVolumeTest
{

/** The shared Visible Human data folder ($COLORVOL_DATA_DIR overrides the configured one). */
inline std::string
DataDir()
{
  if (const char * env = std::getenv("COLORVOL_DATA_DIR"))
  {
    return env;
  }
  return COLORVOL_SHARED_DATA_DIR;
}

inline bool
FileExists(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

/** Path of a shared data file, or "" when absent (the caller skips). */
inline std::string
DataFile(const std::string & relative)
{
  const std::string path = DataDir() + "/" + relative;
  return FileExists(path) ? path : std::string();
}

inline std::string
OutputDir()
{
  return COLORVOL_TEST_OUTPUT_DIR;
}

/** \a name in the test output folder. */
inline std::string
OutputFile(const std::string & name)
{
  return OutputDir() + "/" + name;
}

inline std::string
BaselineDir()
{
  return COLORVOL_BASELINE_DIR;
}

#define COLORVOL_REQUIRE_DATA(var, relative)                                                                           \
  const std::string var = ColorVolumeTest::DataFile(relative);                                                         \
  if (var.empty())                                                                                                     \
  {                                                                                                                    \
    GTEST_SKIP() << "shared data file " << relative << " not found under " << ColorVolumeTest::DataDir();              \
  }

template <typename TImage>
typename TImage::Pointer
ReadImage(const std::string & path)
{
  auto reader = itk::ImageFileReader<TImage>::New();
  reader->SetFileName(path);
  reader->Update();
  typename TImage::Pointer out = reader->GetOutput();
  out->DisconnectPipeline();
  return out;
}

template <typename TImage>
void
WriteImage(const TImage * image, const std::string & path, bool compress = true)
{
  auto writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->SetUseCompression(compress);
  writer->Update();
}

template <typename TImage>
typename TImage::Pointer
DeepCopy(const TImage * image)
{
  auto dup = itk::ImageDuplicator<TImage>::New();
  dup->SetInputImage(image);
  dup->Update();
  return dup->GetOutput();
}

/** An image of \a size whose pixels are f(index). */
template <typename TPixel, unsigned int D>
typename itk::Image<TPixel, D>::Pointer
MakeImage(const itk::Size<D> & size, const std::function<TPixel(const itk::Index<D> &)> & f)
{
  using ImageType = itk::Image<TPixel, D>;
  auto image = ImageType::New();
  image->SetRegions(size);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    it.Set(f(it.GetIndex()));
  }
  return image;
}

/** A 1 x 1 image of \a p. */
template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
OnePixel(const TPixel & p)
{
  auto image = itk::Image<TPixel, 2>::New();
  image->SetRegions(typename itk::Image<TPixel, 2>::SizeType{ { 1, 1 } });
  image->Allocate();
  image->FillBuffer(p);
  return image;
}

/** True when both images have the same buffered region and identical bytes. */
template <typename TImage>
bool
BitIdentical(const TImage * a, const TImage * b)
{
  if (a->GetBufferedRegion() != b->GetBufferedRegion())
  {
    return false;
  }
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  return std::memcmp(a->GetBufferPointer(), b->GetBufferPointer(), n * sizeof(typename TImage::PixelType)) == 0;
}

/** A pass-through stage that produces only the region asked of it, so that the filter after it
 * sees an input whose buffered region is exactly what it requested. */
template <typename TImage>
typename itk::CastImageFilter<TImage, TImage>::Pointer
MakeStreamingSource(const TImage * image)
{
  auto cast = itk::CastImageFilter<TImage, TImage>::New();
  cast->SetInput(image);
  cast->InPlaceOff();
  return cast;
}

/** Runs \a filter with 1 work unit, with many work units, and streamed in \a divisions pieces,
 * and expects the three outputs to be bit-identical. Returns the 1-work-unit output. */
template <typename TFilter>
typename TFilter::OutputImageType::Pointer
ExpectThreadAndStreamInvariance(TFilter * filter, unsigned int divisions = 7)
{
  using OutputImageType = typename TFilter::OutputImageType;
  filter->SetNumberOfWorkUnits(1);
  filter->Modified();
  filter->UpdateLargestPossibleRegion();
  typename OutputImageType::Pointer single = DeepCopy(filter->GetOutput());

  filter->SetNumberOfWorkUnits(13);
  filter->Modified();
  filter->UpdateLargestPossibleRegion();
  EXPECT_TRUE(BitIdentical(single.GetPointer(), filter->GetOutput())) << "1 vs 13 work units differ";

  auto streamer = itk::StreamingImageFilter<OutputImageType, OutputImageType>::New();
  streamer->SetInput(filter->GetOutput());
  streamer->SetNumberOfStreamDivisions(divisions);
  filter->Modified();
  streamer->Update();
  EXPECT_TRUE(BitIdentical(single.GetPointer(), streamer->GetOutput()))
    << "1 vs " << divisions << " stream divisions differ";
  filter->SetNumberOfWorkUnits(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads());
  return single;
}

/** Records the progress a filter reports: the number of progress events and the largest value. */
class ProgressRecorder : public itk::Command
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ProgressRecorder);
  using Self = ProgressRecorder;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  float largest{ 0.0f };
  unsigned int events{ 0 };
  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject & event) override
  {
    if (itk::ProgressEvent().CheckEvent(&event))
    {
      largest = std::max(largest, static_cast<const itk::ProcessObject *>(caller)->GetProgress());
      ++events;
    }
  }

protected:
  ProgressRecorder() = default;
};

/** Expects \a filter to report progress events that reach 1 during an update of its whole output. */
template <typename TFilter>
void
ExpectProgressReported(TFilter * filter)
{
  auto recorder = ProgressRecorder::New();
  const unsigned long tag = filter->AddObserver(itk::ProgressEvent(), recorder);
  filter->Modified();
  filter->UpdateLargestPossibleRegion();
  filter->RemoveObserver(tag);
  EXPECT_GE(recorder->events, 2u) << filter->GetNameOfClass();
  EXPECT_FLOAT_EQ(recorder->largest, 1.0f) << filter->GetNameOfClass();
}

/** Expects \a setter to bump the filter's MTime. */
#define COLORVOL_EXPECT_MTIME_BUMP(filter, setterCall)                                                                 \
  {                                                                                                                    \
    const itk::ModifiedTimeType before = (filter)->GetMTime();                                                         \
    (filter)->setterCall;                                                                                              \
    EXPECT_GT((filter)->GetMTime(), before) << #setterCall " did not call Modified()";                                 \
  }

/** Expects \a statement to throw an itk::ExceptionObject whose description contains each of the
 * given substrings. */
#define COLORVOL_EXPECT_ITK_EXCEPTION(statement, ...)                                                                  \
  {                                                                                                                    \
    bool thrown = false;                                                                                               \
    try                                                                                                                \
    {                                                                                                                  \
      statement;                                                                                                       \
    }                                                                                                                  \
    catch (const itk::ExceptionObject & e)                                                                             \
    {                                                                                                                  \
      thrown = true;                                                                                                   \
      const std::string what = e.GetDescription();                                                                     \
      for (const char * part : { __VA_ARGS__ })                                                                        \
      {                                                                                                                \
        EXPECT_NE(what.find(part), std::string::npos) << "message \"" << what << "\" lacks \"" << part << "\"";        \
      }                                                                                                                \
    }                                                                                                                  \
    EXPECT_TRUE(thrown) << #statement " did not throw";                                                                \
  }

} // namespace ColorVolumeTest

#endif
