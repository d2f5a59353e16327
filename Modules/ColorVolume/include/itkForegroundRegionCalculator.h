/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkForegroundRegionCalculator_h
#define itkForegroundRegionCalculator_h

#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"

#include <algorithm>
#include <cmath>

namespace itk
{
/** \class ForegroundRegionCalculator
 * \brief The bounding box of the voxels whose color differs from the background color by more
 * than Tolerance in some channel, padded by Margin voxels and cropped to the image: the
 * specimen's box without the frame around it (what RegionOfInterestImageFilter then extracts).
 *
 * SetImage, SetBackgroundColor (default white for 8-bit), Tolerance (per channel, in the pixel's
 * units, default 20), Margin (default 3), Compute, then GetRegion. An image that is all
 * background has nothing to crop to: its region is the whole image (GetForegroundFound() false).
 *
 * \ingroup ColorVolume
 */
template <typename TImage>
class ITK_TEMPLATE_EXPORT ForegroundRegionCalculator : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ForegroundRegionCalculator);

  using Self = ForegroundRegionCalculator;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ForegroundRegionCalculator, Object);

  using ImageType = TImage;
  using PixelType = typename TImage::PixelType;
  using RegionType = typename TImage::RegionType;
  static constexpr unsigned int ImageDimension = TImage::ImageDimension;

  itkSetConstObjectMacro(Image, ImageType);
  itkSetMacro(BackgroundColor, PixelType);
  itkGetConstReferenceMacro(BackgroundColor, PixelType);
  itkSetMacro(Tolerance, double);
  itkGetConstMacro(Tolerance, double);
  itkSetMacro(Margin, unsigned int);
  itkGetConstMacro(Margin, unsigned int);

  void
  Compute()
  {
    if (!m_Image || m_Image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
    {
      itkExceptionMacro(<< "the image is missing or empty");
    }
    const auto largest = m_Image->GetLargestPossibleRegion();
    Index<ImageDimension> lo = largest.GetUpperIndex(), hi = largest.GetIndex();
    m_ForegroundFound = false;
    ImageRegionConstIteratorWithIndex<ImageType> it(m_Image, largest);
    for (; !it.IsAtEnd(); ++it)
    {
      const PixelType p = it.Get();
      bool foreground = false;
      for (unsigned int c = 0; c < 3; ++c)
      {
        foreground = foreground || std::abs(double(p[c]) - double(m_BackgroundColor[c])) > m_Tolerance;
      }
      if (foreground)
      {
        m_ForegroundFound = true;
        for (unsigned int k = 0; k < ImageDimension; ++k)
        {
          lo[k] = std::min(lo[k], it.GetIndex()[k]);
          hi[k] = std::max(hi[k], it.GetIndex()[k]);
        }
      }
    }
    if (!m_ForegroundFound)
    {
      m_Region = largest;
      return;
    }
    for (unsigned int k = 0; k < ImageDimension; ++k)
    {
      lo[k] -= IndexValueType(m_Margin);
      hi[k] += IndexValueType(m_Margin);
    }
    m_Region.SetIndex(lo);
    for (unsigned int k = 0; k < ImageDimension; ++k)
    {
      m_Region.SetSize(k, static_cast<SizeValueType>(std::max<IndexValueType>(hi[k] - lo[k] + 1, 1)));
    }
    m_Region.Crop(largest);
  }

  const RegionType &
  GetRegion() const
  {
    return m_Region;
  }
  /** Whether the last Compute() found any voxel that is not background. */
  bool
  GetForegroundFound() const
  {
    return m_ForegroundFound;
  }

protected:
  ForegroundRegionCalculator() { m_BackgroundColor.Fill(255); }
  ~ForegroundRegionCalculator() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "BackgroundColor: " << m_BackgroundColor << std::endl;
    os << indent << "Tolerance: " << m_Tolerance << std::endl;
    os << indent << "Margin: " << m_Margin << std::endl;
    os << indent << "Region: " << m_Region << std::endl;
  }

private:
  typename ImageType::ConstPointer m_Image;
  PixelType m_BackgroundColor;
  double m_Tolerance{ 20.0 };
  unsigned int m_Margin{ 3 };
  RegionType m_Region;
  bool m_ForegroundFound{ false };
};
} // end namespace itk

#endif
