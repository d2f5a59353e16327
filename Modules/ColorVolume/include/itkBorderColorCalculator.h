/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkBorderColorCalculator_h
#define itkBorderColorCalculator_h

#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"

#include <cmath>

namespace itk
{
/** \class BorderColorCalculator
 * \brief The mean color of the in-plane border of every slice (axes 0 and 1) of an RGB image,
 * rounded to the pixel's component type: the background color of a photographic stack whose
 * slices are framed by the medium (an estimate; the medium fills the border only when the
 * specimen does not touch it).
 *
 * SetImage, Compute, then GetBorderColor. An empty image throws. Ties nothing to the data's
 * extremes: every border pixel weighs the same.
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
    if (!m_Image || m_Image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
    {
      itkExceptionMacro(<< "the image is missing or empty");
    }
    const auto region = m_Image->GetLargestPossibleRegion();
    double sum[3] = { 0, 0, 0 };
    double n = 0;
    ImageRegionConstIteratorWithIndex<ImageType> it(m_Image, region);
    for (; !it.IsAtEnd(); ++it)
    {
      const auto & i = it.GetIndex();
      bool border = false;
      for (unsigned int k = 0; k < 2; ++k)
      {
        border = border || i[k] == region.GetIndex(k) ||
                 i[k] == region.GetIndex(k) + static_cast<IndexValueType>(region.GetSize(k)) - 1;
      }
      if (border)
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
