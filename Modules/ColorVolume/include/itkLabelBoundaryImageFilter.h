/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkLabelBoundaryImageFilter_h
#define itkLabelBoundaryImageFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

namespace itk
{
/** \class LabelBoundaryImageFilter
 * \brief Marks the boundary voxels of a label image: 1 where one of the voxel's 2N face
 * neighbours inside the image has another label, 0 elsewhere. Both sides of a boundary are
 * marked, and every label counts (the embedding medium's too), so that an opacity can be scored
 * against the boundaries (BoundaryScoreCalculator).
 *
 * Streams (the input's requested region is the output's padded by one voxel) and gives the same
 * output for any number of threads.
 *
 * \ingroup ColorVolume
 */
template <typename TLabelImage, typename TOutputImage = Image<unsigned char, TLabelImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT LabelBoundaryImageFilter
  : public ColorVolumeImageFilter<ImageToImageFilter<TLabelImage, TOutputImage>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LabelBoundaryImageFilter);

  using Self = LabelBoundaryImageFilter;
  using Superclass = ColorVolumeImageFilter<ImageToImageFilter<TLabelImage, TOutputImage>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LabelBoundaryImageFilter, ImageToImageFilter);

  static constexpr unsigned int ImageDimension = TLabelImage::ImageDimension;
  using OutputImageRegionType = typename TOutputImage::RegionType;

protected:
  LabelBoundaryImageFilter()
  {
    this->SetInputRadius(1);
    this->DynamicMultiThreadingOn();
    this->ThreaderUpdateProgressOff();
  }
  ~LabelBoundaryImageFilter() override = default;

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & region) override
  {
    const TLabelImage * labels = this->GetInput();
    TOutputImage * output = this->GetOutput();
    TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
    const auto & largest = labels->GetLargestPossibleRegion();
    const auto & strides = labels->GetOffsetTable();
    const SizeValueType n = region.GetSize(0);
    ImageScanlineIterator<TOutputImage> it(output, region);
    while (!it.IsAtEnd())
    {
      auto index = it.GetIndex();
      const typename TLabelImage::PixelType * line = labels->GetBufferPointer() + labels->ComputeOffset(index);
      for (SizeValueType x = 0; x < n; ++x, ++index[0])
      {
        const auto * p = line + x;
        bool boundary = false;
        for (unsigned int k = 0; k < ImageDimension && !boundary; ++k)
        {
          const IndexValueType first = largest.GetIndex(k);
          const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
          const OffsetValueType s = strides[k];
          boundary = (index[k] > first && p[-s] != *p) || (index[k] < last && p[s] != *p);
        }
        it.Set(boundary ? 1 : 0);
        ++it;
      }
      it.NextLine();
      progress.Completed(n);
    }
  }
};
} // end namespace itk

#endif
