/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkHeldRegionImageSource_h
#define itkHeldRegionImageSource_h

#include "itkImageSource.h"

namespace itk
{
/** \class HeldRegionImageSource
 * \brief The source of a volume of which one region is held in memory: its output's largest
 * region and geometry are the whole volume's, its buffer the held region's (no copy).
 *
 * For a chunk of a volume no process holds whole (a Dask chunk, a brick read elsewhere): a
 * filter downstream sees the whole volume's geometry (a ray caster frames its camera on it) and
 * reads the held region. An image without a source cannot do this: ITK makes its largest region
 * its buffer's. SetImage takes an image whose buffered region is the held one, SetLargestRegion
 * the whole volume's index region (it must contain the held one). A request for more than the
 * held region throws, naming both.
 *
 * \ingroup ColorVolume
 */
template <typename TImage>
class ITK_TEMPLATE_EXPORT HeldRegionImageSource : public ImageSource<TImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(HeldRegionImageSource);

  using Self = HeldRegionImageSource;
  using Superclass = ImageSource<TImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(HeldRegionImageSource, ImageSource);

  using ImageType = TImage;
  using RegionType = typename TImage::RegionType;
  static constexpr unsigned int ImageDimension = TImage::ImageDimension;

  /** The held region's pixels and the volume's spacing, origin and direction. */
  void
  SetImage(TImage * image)
  {
    if (image != m_Image)
    {
      m_Image = image;
      this->Modified();
    }
  }
  itkGetModifiableObjectMacro(Image, TImage);
  /** The whole volume's index region. */
  itkSetMacro(LargestRegion, RegionType);
  itkGetConstReferenceMacro(LargestRegion, RegionType);

protected:
  HeldRegionImageSource() = default;
  ~HeldRegionImageSource() override = default;

  void
  GenerateOutputInformation() override
  {
    if (!m_Image)
    {
      itkExceptionMacro(<< "no Image set");
    }
    if (!m_LargestRegion.IsInside(m_Image->GetBufferedRegion()))
    {
      itkExceptionMacro(<< "the held region " << m_Image->GetBufferedRegion() << " is not inside LargestRegion "
                        << m_LargestRegion);
    }
    TImage * output = this->GetOutput();
    output->CopyInformation(m_Image);
    output->SetLargestPossibleRegion(m_LargestRegion);
  }
  void
  EnlargeOutputRequestedRegion(DataObject *) override
  {
    const RegionType requested = this->GetOutput()->GetRequestedRegion();
    if (!m_Image->GetBufferedRegion().IsInside(requested))
    {
      itkExceptionMacro(<< "the requested region " << requested << " is not inside the held region "
                        << m_Image->GetBufferedRegion());
    }
  }
  void
  GenerateData() override
  {
    TImage * output = this->GetOutput();
    output->SetPixelContainer(m_Image->GetPixelContainer());
    output->SetBufferedRegion(m_Image->GetBufferedRegion());
  }
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "LargestRegion: " << m_LargestRegion << std::endl;
    os << indent << "Image: " << m_Image.GetPointer() << std::endl;
  }

private:
  typename TImage::Pointer m_Image;
  RegionType m_LargestRegion{};
};
} // end namespace itk

#endif
