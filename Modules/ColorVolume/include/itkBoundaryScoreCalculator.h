/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkBoundaryScoreCalculator_h
#define itkBoundaryScoreCalculator_h

#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace itk
{
/** \class BoundaryScoreCalculator
 * \brief How well an opacity delineates the boundaries of a segmentation: the boundary
 * precision, recall and F1 of the thresholded opacity (opacity >= t marks a voxel) at the
 * threshold t = k / 100 (k = 1 ... 100) with the best F1, and the opacity contrast (the mean
 * opacity on boundary voxels minus the mean elsewhere).
 *
 * SetOpacityImage (values in [0, 1]), SetBoundaryImage (non-zero on boundary voxels, e.g.
 * LabelBoundaryImageFilter's output; the same size), Compute, then the Get methods. Both images
 * must be buffered whole. Compute throws when the sizes differ or when the boundary image marks
 * no voxel or every voxel (nothing to score against).
 *
 * \ingroup ColorVolume
 */
template <typename TOpacityImage, typename TBoundaryImage>
class ITK_TEMPLATE_EXPORT BoundaryScoreCalculator : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(BoundaryScoreCalculator);

  using Self = BoundaryScoreCalculator;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(BoundaryScoreCalculator, Object);

  static constexpr int Thresholds = 100;

  itkSetConstObjectMacro(OpacityImage, TOpacityImage);
  itkSetConstObjectMacro(BoundaryImage, TBoundaryImage);

  void
  Compute()
  {
    if (!m_OpacityImage || !m_BoundaryImage)
    {
      itkExceptionMacro(<< "needs an OpacityImage and a BoundaryImage");
    }
    if (m_OpacityImage->GetBufferedRegion().GetSize() != m_BoundaryImage->GetBufferedRegion().GetSize())
    {
      itkExceptionMacro(<< "OpacityImage size " << m_OpacityImage->GetBufferedRegion().GetSize()
                        << " differs from BoundaryImage size " << m_BoundaryImage->GetBufferedRegion().GetSize());
    }
    const size_t n = m_OpacityImage->GetBufferedRegion().GetNumberOfPixels();
    const auto * opacity = m_OpacityImage->GetBufferPointer();
    const auto * boundary = m_BoundaryImage->GetBufferPointer();
    // Counts per threshold bin, then cumulative from the top: voxels with opacity >= t / 100.
    std::vector<size_t> hitsAbove(Thresholds + 1, 0), allAbove(Thresholds + 1, 0);
    double sumBoundary = 0, sumInterior = 0;
    size_t boundaryCount = 0;
    for (size_t i = 0; i < n; ++i)
    {
      const double a = static_cast<double>(opacity[i]);
      const double scaled = std::floor(a * double(Thresholds));
      const int bin = scaled >= double(Thresholds) ? Thresholds : (scaled > 0.0 ? int(scaled) : 0); // NaN: 0
      const bool onBoundary = boundary[i] != 0;
      ++allAbove[bin];
      hitsAbove[bin] += onBoundary ? 1 : 0;
      boundaryCount += onBoundary ? 1 : 0;
      (onBoundary ? sumBoundary : sumInterior) += a;
    }
    if (boundaryCount == 0 || boundaryCount == n)
    {
      itkExceptionMacro(<< "the labels have no boundary to score against");
    }
    for (int b = Thresholds - 1; b >= 0; --b)
    {
      allAbove[b] += allAbove[b + 1];
      hitsAbove[b] += hitsAbove[b + 1];
    }
    m_Contrast = sumBoundary / double(boundaryCount) - sumInterior / double(n - boundaryCount);
    m_Precision = m_Recall = m_F1 = m_Threshold = 0.0;
    for (int b = 1; b <= Thresholds; ++b)
    {
      if (allAbove[b] == 0)
      {
        continue;
      }
      const double precision = double(hitsAbove[b]) / double(allAbove[b]);
      const double recall = double(hitsAbove[b]) / double(boundaryCount);
      const double f1 = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
      if (f1 > m_F1)
      {
        m_Precision = precision;
        m_Recall = recall;
        m_F1 = f1;
        m_Threshold = double(b) / double(Thresholds);
      }
    }
  }

  itkGetConstMacro(Precision, double);
  itkGetConstMacro(Recall, double);
  itkGetConstMacro(F1, double);
  itkGetConstMacro(Threshold, double);
  itkGetConstMacro(Contrast, double);

protected:
  BoundaryScoreCalculator() = default;
  ~BoundaryScoreCalculator() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Precision: " << m_Precision << std::endl;
    os << indent << "Recall: " << m_Recall << std::endl;
    os << indent << "F1: " << m_F1 << std::endl;
    os << indent << "Threshold: " << m_Threshold << std::endl;
    os << indent << "Contrast: " << m_Contrast << std::endl;
  }

private:
  typename TOpacityImage::ConstPointer m_OpacityImage;
  typename TBoundaryImage::ConstPointer m_BoundaryImage;
  double m_Precision{ 0.0 };
  double m_Recall{ 0.0 };
  double m_F1{ 0.0 };
  double m_Threshold{ 0.0 };
  double m_Contrast{ 0.0 };
};
} // end namespace itk

#endif
