/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkBorderColorCalculator_h
#define itkBorderColorCalculator_h

#include "itkImageRegionConstIterator.h"
#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"

#include <cmath>
#include <vector>

namespace itk
{
/** \class BorderColorCalculator
 * \brief The mean color of the in-plane border of every slice (axes 0 and 1) of an RGB image,
 * rounded to the pixel's component type: the background color of a photographic stack whose
 * slices are framed by the medium (an estimate; the medium fills the border only when the
 * specimen does not touch it).
 *
 * SetImage, Compute, then GetBorderColor. An empty image throws. Ties nothing to the data's
 * extremes: every border pixel weighs the same. Only the border is read: an image made by a
 * pipeline has just its border strips generated (a streamed source stays cheap).
 *
 * \ingroup ColorVolume
 */
template <typename TImage>
class ITK_TEMPLATE_EXPORT BorderColorCalculator : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(BorderColorCalculator);

  using Self = BorderColorCalculator;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(BorderColorCalculator, Object);

  using ImageType = TImage;
  using PixelType = typename TImage::PixelType;
  using ComponentType = typename PixelType::ValueType;
  static_assert(TImage::ImageDimension >= 2, "slices have two in-plane axes");

  itkSetConstObjectMacro(Image, ImageType);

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
    const auto region = m_Image->GetLargestPossibleRegion();
    // The border strips of all slices: the first and last rows, then the first and last columns
    // between them (each border pixel once).
    std::vector<typename ImageType::RegionType> strips;
    const IndexValueType x0 = region.GetIndex(0), y0 = region.GetIndex(1);
    const IndexValueType x1 = x0 + IndexValueType(region.GetSize(0)) - 1,
                         y1 = y0 + IndexValueType(region.GetSize(1)) - 1;
    for (const IndexValueType y : { y0, y1 })
    {
      auto strip = region;
      strip.SetIndex(1, y);
      strip.SetSize(1, 1);
      strips.push_back(strip);
      if (y1 == y0)
      {
        break;
      }
    }
    if (y1 - y0 >= 2)
    {
      for (const IndexValueType x : { x0, x1 })
      {
        auto strip = region;
        strip.SetIndex(0, x);
        strip.SetSize(0, 1);
        strip.SetIndex(1, y0 + 1);
        strip.SetSize(1, SizeValueType(y1 - y0 - 1));
        strips.push_back(strip);
        if (x1 == x0)
        {
          break;
        }
      }
    }
    double sum[3] = { 0, 0, 0 };
    double n = 0;
    for (const auto & strip : strips)
    {
      if (m_Image->GetSource())
      {
        // From a pipeline: only the strip is generated.
        auto * image = const_cast<ImageType *>(m_Image.GetPointer());
        image->SetRequestedRegion(strip);
        image->PropagateRequestedRegion();
        image->UpdateOutputData();
      }
      if (!m_Image->GetBufferedRegion().IsInside(strip))
      {
        itkExceptionMacro(<< "the image's buffer " << m_Image->GetBufferedRegion() << " does not hold its border "
                          << strip);
      }
      ImageRegionConstIterator<ImageType> it(m_Image, strip);
      for (; !it.IsAtEnd(); ++it)
      {
        for (int c = 0; c < 3; ++c)
        {
          sum[c] += it.Get()[c];
        }
        n += 1;
      }
    }
    for (unsigned int k = 0; k < 3; ++k)
    {
      m_BorderColor[k] =
        static_cast<ComponentType>(std::is_integral<ComponentType>::value ? std::lround(sum[k] / n) : sum[k] / n);
    }
  }

  const PixelType &
  GetBorderColor() const
  {
    return m_BorderColor;
  }

protected:
  BorderColorCalculator() = default;
  ~BorderColorCalculator() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "BorderColor: " << m_BorderColor << std::endl;
  }

private:
  typename ImageType::ConstPointer m_Image;
  PixelType m_BorderColor{};
};
} // end namespace itk

#endif
