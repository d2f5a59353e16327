/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeImageFilter_h
#define itkColorVolumeImageFilter_h

#include "itkColorVolumeOutputBufferRecycler.h"
#include "itkImageToImageFilter.h"

#include <sstream>

namespace itk
{
namespace ColorVolumeDetail
{
/** Runs \a work, which updates a filter's mini-pipeline ending in \a last; when it throws (an abort,
 * a failure), resets the mini-pipeline before the exception propagates. ProcessObject resets only
 * upstream of the filter that throws, so the internal filters downstream of it would stay marked as
 * updating, and the next update would return at once with their outputs empty. */
template <typename TWork>
void
ResetMiniPipelineOnFailure(ProcessObject * last, TWork && work)
{
  try
  {
    work();
  }
  catch (...)
  {
    last->ResetPipeline();
    throw;
  }
}

/** Throws when \a filter's input is empty (a zero-size axis): there is nothing to compute, and ITK
 * would otherwise return an empty image silently. Called at Update() (from
 * GenerateInputRequestedRegion). An empty *requested* region of a non-empty input is not an
 * error: ITK's ImageBase::UpdateOutputData skips it by design, so that a filter may leave one of
 * its inputs un-updated; such a request never reaches the filter. */
template <typename TFilter>
void
VerifyInputNotEmpty(const TFilter * filter)
{
  const auto * input = filter->GetInput();
  if (input && input->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    std::ostringstream message;
    message << "ITK ERROR: " << filter->GetNameOfClass() << "(" << filter << "): the input is empty (size "
            << input->GetLargestPossibleRegion().GetSize() << ")";
    throw ExceptionObject(__FILE__, __LINE__, message.str(), ITK_LOCATION);
  }
}

/** Sets \a input's requested region to \a outputRequested padded by \a radius along every axis and
 * cropped to the input's largest region (beyond it the filters' boundary rules apply). */
template <typename TInputImage, typename TRegion>
void
PadAndCropRequestedRegion(TInputImage * input, const TRegion & outputRequested, unsigned int radius)
{
  if (input == nullptr)
  {
    return;
  }
  typename TInputImage::RegionType requested = outputRequested;
  requested.PadByRadius(radius);
  requested.Crop(input->GetLargestPossibleRegion());
  input->SetRequestedRegion(requested);
}
/** Calls \a function(index, n) for runs of n pixels of \a region, from \a index along x, that
 * lie one after the other in the buffer of each of \a images (which hold \a region): whole
 * lines, merged across lines and slices wherever the region spans the buffers' width (and
 * height), so that a kernel's set-up and the walk to the next line come once per run, not once
 * per short line (a brick's lines are some 70 pixels). */
template <typename TRegion, typename TFunction, typename... TImages>
void
ForEachRun(const TRegion & region, TFunction && function, const TImages *... images)
{
  constexpr unsigned int Dimension = TRegion::ImageDimension;
  if (region.GetNumberOfPixels() == 0)
  {
    return;
  }
  size_t run = region.GetSize(0);
  unsigned int merged = 1; // dimensions 0 ... merged - 1 make one run
  while (merged < Dimension)
  {
    bool spans = true;
    for (const auto & buffered : { images->GetBufferedRegion()... })
    {
      spans = spans && buffered.GetSize(merged - 1) == region.GetSize(merged - 1);
    }
    if (!spans)
    {
      break;
    }
    run *= region.GetSize(merged);
    ++merged;
  }
  typename TRegion::IndexType index = region.GetIndex();
  while (true)
  {
    function(index, run);
    unsigned int d = merged;
    for (; d < Dimension; ++d)
    {
      if (++index[d] < region.GetIndex(d) + static_cast<IndexValueType>(region.GetSize(d)))
      {
        break;
      }
      index[d] = region.GetIndex(d);
    }
    if (d == Dimension)
    {
      return;
    }
  }
}
} // end namespace ColorVolumeDetail

/** \class ColorVolumeImageFilter
 * \brief The pipeline behaviour every ColorVolume filter shares, written once, on top of any
 * ITK image-to-image filter class \a TSuperclass (ImageToImageFilter, UnaryFunctorImageFilter).
 *
 * - An empty input (a zero-size axis) is an error at Update(), not an empty image.
 * - The input's requested region is the output's padded by the filter's stencil radius
 *   (SetInputRadius, from the derived filter's constructor; 0 keeps the superclass's request) and
 *   cropped to the input's largest region.
 * - Progress 1 is reported from the calling thread after the threads have joined (the worker
 *   threads' reports may not reach observers).
 *
 * \ingroup ColorVolume
 */
template <typename TSuperclass>
class ITK_TEMPLATE_EXPORT ColorVolumeImageFilter : public TSuperclass
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ColorVolumeImageFilter);

  using Self = ColorVolumeImageFilter;
  using Superclass = TSuperclass;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkTypeMacro(ColorVolumeImageFilter, TSuperclass);

  using InputImageType = typename TSuperclass::InputImageType;

protected:
  ColorVolumeImageFilter() = default;
  ~ColorVolumeImageFilter() override = default;

  /** The stencil radius of the filter: its output at a pixel reads the input that far away. */
  void
  SetInputRadius(unsigned int radius)
  {
    m_InputRadius = radius;
  }

  void
  GenerateInputRequestedRegion() override
  {
    Superclass::GenerateInputRequestedRegion();
    ColorVolumeDetail::VerifyInputNotEmpty(this);
    if (m_InputRadius > 0)
    {
      ColorVolumeDetail::PadAndCropRequestedRegion(
        const_cast<InputImageType *>(this->GetInput()), this->GetOutput()->GetRequestedRegion(), m_InputRadius);
    }
  }

  void
  AfterThreadedGenerateData() override
  {
    Superclass::AfterThreadedGenerateData();
    this->UpdateProgress(1.0f);
  }

private:
  unsigned int m_InputRadius{ 0 };
};

/** \class ColorVolumeRecycledOutputImageFilter
 * \brief A ColorVolumeImageFilter on ImageToImageFilter whose output buffer is reused across
 * updates when nobody else holds it (ColorVolumeDetail::OutputBufferRecycler: no page faults on
 * re-execution or for the next piece of a streamed pipeline), allocated at 64-byte lines, with
 * dynamic multi-threading and progress reported by the filter's own threads.
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage>
class ITK_TEMPLATE_EXPORT ColorVolumeRecycledOutputImageFilter
  : public ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ColorVolumeRecycledOutputImageFilter);

  using Self = ColorVolumeRecycledOutputImageFilter;
  using Superclass = ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkTypeMacro(ColorVolumeRecycledOutputImageFilter, ColorVolumeImageFilter);

  /** The pixel container kept for the next update (null when none). */
  const typename TOutputImage::PixelContainer *
  GetRecycledOutputContainer() const
  {
    return m_OutputRecycler.GetKeptContainer();
  }

protected:
  ColorVolumeRecycledOutputImageFilter()
  {
    this->DynamicMultiThreadingOn();
    this->ThreaderUpdateProgressOff();
  }
  ~ColorVolumeRecycledOutputImageFilter() override = default;

  void
  AllocateOutputs() override
  {
    m_OutputRecycler.Allocate(this->GetOutput());
  }

private:
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
};
} // end namespace itk

#endif
