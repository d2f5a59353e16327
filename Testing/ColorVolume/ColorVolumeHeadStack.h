/*=========================================================================
 *
 *  ColorVol tests and benchmarks: the Visible Human head stack of the shared data, in LPS.
 *
 *=========================================================================*/
#ifndef ColorVolumeHeadStack_h
#define ColorVolumeHeadStack_h

#include "itkForegroundRegionCalculator.h"
#include "itkRGBPixel.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkSliceStackImageReader.h"

#include <string>

namespace ColorVolumeTest
{
using HeadImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;

/** vhp-head (1020.jpg ... 1160.jpg, every 5th slice) at 1.32 x 1.32 x 5 mm in LPS (columns to the
 * patient's left, rows to anterior, slice numbers to the feet: direction diag(1, -1, -1)), cropped
 * to the head (ForegroundRegionCalculator against the white background). */
inline HeadImage::Pointer
ReadHead(const std::string & folder)
{
  auto reader = itk::SliceStackImageReader<HeadImage>::New();
  reader->SetPattern(folder);
  const double s[3] = { 1.32, 1.32, 5.0 };
  reader->SetOutputSpacing(HeadImage::SpacingType(s));
  HeadImage::DirectionType direction;
  direction.SetIdentity();
  direction(1, 1) = -1.0;
  direction(2, 2) = -1.0;
  reader->SetOutputDirection(direction);
  reader->Update();
  auto foreground = itk::ForegroundRegionCalculator<HeadImage>::New();
  foreground->SetImage(reader->GetOutput());
  foreground->Compute();
  auto head = itk::RegionOfInterestImageFilter<HeadImage, HeadImage>::New();
  head->SetInput(reader->GetOutput());
  head->SetRegionOfInterest(foreground->GetRegion());
  head->Update();
  HeadImage::Pointer out = head->GetOutput();
  out->DisconnectPipeline();
  return out;
}
} // namespace ColorVolumeTest

#endif
