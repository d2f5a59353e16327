/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSpecimenMaskImageFilter_h
#define itkSpecimenMaskImageFilter_h

#include "itkColorProfile.h"
#include "itkEmbeddingMediumModel.h"
#include "itkImage.h"
#include "itkImageToImageFilter.h"
#include "itkRGBToLuvFunctor.h"
#include "itkVector.h"

#include <memory>

namespace itk
{
namespace SpecimenMaskDetail
{
struct SlicePixels;
}

/** \class SpecimenMaskImageFilter
 * \brief The specimen of a photographic RGB image: the connected tissue inside its embedding
 * medium, without the frame, cards, labels and markers around it. Output: InsideValue (default 1)
 * on the specimen, 0 elsewhere (the medium, the frame, everything that does not lie in the medium
 * as tissue does).
 *
 * With the medium's model (EmbeddingMediumCalculator), each slice is classified on its own, with
 * the same rules for every slice of a stack:
 * - medium: the colors the model holds; frame (when the model has one): the gray pixels (chroma
 *   C*uv at most half their lightness L*: dark tissue keeps its hue) within FrameDistance
 *   (15 dE*uv) of the frame's color and connected to the slice's border through such pixels
 *   (ConnectedComponentImageFilter), which wins over medium;
 * - the rest, opened with a box of OpeningRadius (1: one-pixel bridges and specks go;
 *   GrayscaleMorphologicalOpeningImageFilter, the binary opening on 0/1 pixels), is split into
 *   4-connected components (ConnectedComponentImageFilter);
 * - a component is tissue when at least MinimumMediumOutline (0.75) of its outline (its
 *   4-neighbours outside it and inside the slice: the edge of a crop does not count) is medium,
 *   since a specimen lies in the medium while a card, a label or a strip at the frame lies against
 *   it, and when its median chroma C*uv is at least MinimumChroma (8 dE*uv), since gray cards,
 *   white labels and metal markers are neutral and tissue is not;
 * - the specimen is the largest tissue component and every tissue component of at least
 *   MinimumRelativeArea (0.01) of its area whose mean hue (of its pixels of chroma at least
 *   MinimumChroma) lies within MaximumHueDifference (60 degrees; 180: any hue) of the largest's: the other arm,
 *   the fingers (one body looks alike), not the specks, nor a cast gray card or frost on the
 *   medium's block;
 * - what the opening took from the specimen's own outline is given back (the pixels of the rest
 *   within OpeningRadius of it: GrayscaleDilateImageFilter), and the holes inside it are filled
 *   (BinaryFillholeImageFilter):
 *   tissue enclosed by the specimen is specimen whatever its color.
 * No model, or a model that found no medium: the whole image is specimen.
 *
 * Each output slice needs the whole input slice (the requested region grows to whole slices);
 * the work units take whole slices when there are several (one slice's filters share them
 * otherwise). The result depends on the image alone, not on threads or stream divisions.
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<unsigned char, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT SpecimenMaskImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SpecimenMaskImageFilter);

  using Self = SpecimenMaskImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SpecimenMaskImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename TInputImage::PixelType;
  using OutputPixelType = typename TOutputImage::PixelType;
  using OutputRegionType = typename TOutputImage::RegionType;
  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  static_assert(ImageDimension == 2 || ImageDimension == 3, "slices or stacks");

  /** The medium (null, the default, or a model that found none: everything is specimen). */
  void
  SetMediumModel(std::shared_ptr<const EmbeddingMediumModel> medium)
  {
    if (medium != m_MediumModel)
    {
      m_MediumModel = std::move(medium);
      this->Modified();
    }
  }
  const std::shared_ptr<const EmbeddingMediumModel> &
  GetMediumModel() const
  {
    return m_MediumModel;
  }
  itkSetMacro(Profile, ColorProfile);
  itkGetConstReferenceMacro(Profile, ColorProfile);
  itkSetMacro(InsideValue, OutputPixelType);
  itkGetConstMacro(InsideValue, OutputPixelType);
  itkSetMacro(FrameDistance, double);
  itkGetConstMacro(FrameDistance, double);
  itkSetMacro(OpeningRadius, unsigned int);
  itkGetConstMacro(OpeningRadius, unsigned int);
  itkSetMacro(MinimumMediumOutline, double);
  itkGetConstMacro(MinimumMediumOutline, double);
  itkSetMacro(MinimumChroma, double);
  itkGetConstMacro(MinimumChroma, double);
  itkSetMacro(MinimumRelativeArea, double);
  itkGetConstMacro(MinimumRelativeArea, double);
  itkSetMacro(MaximumHueDifference, double);
  itkGetConstMacro(MaximumHueDifference, double);

protected:
  SpecimenMaskImageFilter() = default;
  ~SpecimenMaskImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override;
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(DataObject * output) override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** The classes, frame candidates, chroma and hue of the in-plane slice at \a z. */
  void
  ClassifySlice(IndexValueType z, SpecimenMaskDetail::SlicePixels & px) const;

  /** The mask of the in-plane slice at \a z (0 for a 2-D image) into \a out (nx * ny values), its
   * ITK filters on \a units work units. */
  void
  MaskSlice(IndexValueType z, unsigned char * out, ThreadIdType units) const;

  std::shared_ptr<const EmbeddingMediumModel> m_MediumModel;
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  OutputPixelType m_InsideValue{ 1 };
  double m_FrameDistance{ 15.0 };
  unsigned int m_OpeningRadius{ 1 };
  double m_MinimumMediumOutline{ 0.75 };
  double m_MinimumChroma{ 8.0 };
  double m_MinimumRelativeArea{ 0.01 };
  double m_MaximumHueDifference{ 60.0 };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkSpecimenMaskImageFilter.hxx"
#endif

#endif
