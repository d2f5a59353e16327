/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicPhantomImageSource_h
#define itkPhotographicPhantomImageSource_h

#include "itkColorVolumeOutputBufferRecycler.h"
#include "itkImageSource.h"
#include "itkImageRegionIterator.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkRGBPixel.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <cstdint>

namespace itk
{
/** \class PhotographicPhantomImageSource
 * \brief A deterministic, procedural cryosection-like color volume with its label image.
 *
 * A torso-like cross-section extruded along z (the structures also vary slowly with z), in
 * coordinates normalised to the volume's physical extent, so it looks the same at any size and
 * spacing:
 *
 * | label | tissue | color (8-bit RGB, before texture) |
 * |---|---|---|
 * | 0 | blue embedding medium around the body | (40, 80, 185) |
 * | 1 | skin | (200, 150, 120) |
 * | 2 | subcutaneous and intermuscular fat, pale yellow | (236, 214, 150) |
 * | 3, 4, 5 | three muscles, red, with a fibre texture whose direction differs per muscle (0, 60 and 120 degrees in the
 * axial plane) | (150, 42, 36) | | 6 | bone cortex, off-white | (236, 228, 208) | | 7 | bone marrow, darker | (150, 88,
 * 60) | | 8 | an organ (liver-like) | (112, 52, 44) |
 *
 * Texture: muscle fibres modulate the color by +-15% along their normal (period FibrePeriod mm),
 * and every voxel gets a small hash-based noise (NoiseAmplitude codes) from its index and Seed, so
 * the same parameters always give the same voxels. Output 0 is the color volume, output 1
 * (GetLabelOutput()) the labels. Any requested region is generated on its own, without the rest:
 * the source streams and can be made arbitrarily large.
 * \ingroup ColorVolume
 */
template <typename TOutputImage = Image<RGBPixel<unsigned char>, 3>, typename TLabelImage = Image<unsigned char, 3>>
class ITK_TEMPLATE_EXPORT PhotographicPhantomImageSource : public ImageSource<TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PhotographicPhantomImageSource);

  using Self = PhotographicPhantomImageSource;
  using Superclass = ImageSource<TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PhotographicPhantomImageSource, ImageSource);

  using OutputImageType = TOutputImage;
  using LabelImageType = TLabelImage;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using SizeType = typename OutputImageType::SizeType;
  using SpacingType = typename OutputImageType::SpacingType;
  using PointType = typename OutputImageType::PointType;
  using IndexType = typename OutputImageType::IndexType;
  using PixelType = typename OutputImageType::PixelType;
  static constexpr unsigned int ImageDimension = TOutputImage::ImageDimension;
  static_assert(ImageDimension == 3, "the phantom is a volume");

  enum Label : uint8_t
  {
    Medium = 0,
    Skin = 1,
    Fat = 2,
    MuscleA = 3,
    MuscleB = 4,
    MuscleC = 5,
    BoneCortex = 6,
    BoneMarrow = 7,
    Organ = 8,
    NumberOfLabels = 9
  };

  itkSetMacro(Size, SizeType);
  itkGetConstReferenceMacro(Size, SizeType);
  itkSetMacro(Spacing, SpacingType);
  itkGetConstReferenceMacro(Spacing, SpacingType);
  itkSetMacro(Origin, PointType);
  itkGetConstReferenceMacro(Origin, PointType);
  itkSetMacro(Seed, uint32_t);
  itkGetConstMacro(Seed, uint32_t);
  itkSetMacro(NoiseAmplitude, double);
  itkGetConstMacro(NoiseAmplitude, double);
  itkSetMacro(FibrePeriod, double);
  itkGetConstMacro(FibrePeriod, double);

  /** The untextured 8-bit color of a tissue label (Medium: the embedding medium, (40, 80, 185)). */
  static RGBPixel<unsigned char>
  LabelColor(Label label);
  /** LabelColor(Medium): the background of a phantom volume. */
  static RGBPixel<unsigned char>
  MediumColor()
  {
    return LabelColor(Medium);
  }

  LabelImageType *
  GetLabelOutput()
  {
    return static_cast<LabelImageType *>(this->ProcessObject::GetOutput(1));
  }
  const LabelImageType *
  GetLabelOutput() const
  {
    return static_cast<const LabelImageType *>(this->ProcessObject::GetOutput(1));
  }

  /** The label and the untextured color of a physical point (the phantom's definition). */
  uint8_t
  LabelAt(const PointType & p) const;
  /** LabelAt with the slow change along z (the body's swell at p[2]) already computed. */
  uint8_t
  LabelAt(const PointType & p, double swell) const;
  /** The color (and, if \a label is given, the label) of one voxel, computed on its own: the
   * definition that DynamicThreadedGenerateData reproduces line by line, bit for bit. */
  PixelType
  VoxelAt(const IndexType & index, uint8_t * label = nullptr) const;

protected:
  PhotographicPhantomImageSource()
  {
    m_Size.Fill(64);
    m_Spacing.Fill(1.0);
    m_Origin.Fill(0.0);
    this->SetNumberOfRequiredOutputs(2);
    this->SetNthOutput(1, this->MakeOutput(1));
    this->DynamicMultiThreadingOn();
    this->ThreaderUpdateProgressOff();
  }
  ~PhotographicPhantomImageSource() override = default;

  DataObject::Pointer
  MakeOutput(ProcessObject::DataObjectPointerArraySizeType index) override
  {
    if (index == 1)
    {
      return LabelImageType::New().GetPointer();
    }
    return Superclass::MakeOutput(index);
  }
  using Superclass::MakeOutput;

  void
  VerifyPreconditions() ITKv5_CONST override;
  void
  GenerateOutputInformation() override;
  void
  DynamicThreadedGenerateData(const OutputImageRegionType & region) override;
  void
  AfterThreadedGenerateData() override
  {
    this->UpdateProgress(1.0f);
  }
  /** Both outputs' buffers recycled across updates (ColorVolumeDetail::OutputBufferRecycler):
   * a streamed or bricked pipeline asks for one piece after another. */
  void
  AllocateOutputs() override
  {
    m_ColorRecycler.Allocate(this->GetOutput());
    m_LabelRecycler.Allocate(this->GetLabelOutput());
  }
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_ColorRecycler;
  ColorVolumeDetail::OutputBufferRecycler<TLabelImage> m_LabelRecycler;

  /** What a line of voxels along x shares. */
  struct LineFrame
  {
    double p[3]{}; ///< the physical point of the line's voxels; p[0] unused
    double swell{ 1.0 };
    double period{ 1.0 };
    double normals[3][2]{};
    uint32_t hashYZ{ 0 };
  };
  LineFrame
  MakeLineFrame(const IndexType & start) const;
  PixelType
  ColorAt(const LineFrame & frame, IndexValueType x, uint8_t label) const;
  /** The labels of \a length voxels from x0 on the line of \a frame. */
  void
  LineLabels(const LineFrame & frame, IndexValueType x0, SizeValueType length, uint8_t * labels) const;

  SizeType m_Size;
  SpacingType m_Spacing;
  PointType m_Origin;
  uint32_t m_Seed{ 1 };
  double m_NoiseAmplitude{ 4.0 };
  double m_FibrePeriod{ 0.0 }; // 0: 1/40 of the body width
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkPhotographicPhantomImageSource.hxx"
#endif

#endif
