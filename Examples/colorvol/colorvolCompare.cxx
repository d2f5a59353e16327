/*=========================================================================
 *
 *  colorvol compare: two images channel by channel, for regression tests.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolOutput.h"

#include "itkColorImageFileComparison.h"

#include <iostream>

namespace colorvol
{
const char * const CompareHelp = R"(usage: colorvol compare A B [--tolerance T] [--diff D.png]

Compares the images A (the baseline) and B channel by channel (any format OpenImageIO reads;
values in [0, 1] of the format's range, an 8-bit code is 1/255). Prints one line: equal or not,
the largest difference of each channel, the pixels beyond the tolerance. Exit code (as cmp's
and diff's) 0 when they have the same size and channels and no channel differs by more than T,
1 when they differ, 2 when either cannot be read or for usage.

  --tolerance T            the largest allowed difference (default 0; 0.0079 is 2/255)
  --diff D.png             also write |A - B| (times 8) as an image
)";

int
Compare(int argc, char * argv[])
{
  const Arguments a = Parse(argc, argv, 2, { "--tolerance", "--diff" }, { "--help" });
  if (a.Has("--help"))
  {
    std::cout << CompareHelp;
    return 0;
  }
  if (a.positional.size() != 2)
  {
    throw UsageError("expects two images A B, got " + std::to_string(a.positional.size()));
  }
  const double tolerance = a.Has("--tolerance") ? Number("--tolerance", a.Get("--tolerance")) : 0.0;
  if (!(tolerance >= 0.0))
  {
    throw UsageError("--tolerance expects a number >= 0, got '" + a.Get("--tolerance") + "'");
  }
  auto comparison = itk::ColorImageFileComparison::New();
  comparison->SetBaselineFileName(a.positional[0]);
  comparison->SetTestFileName(a.positional[1]);
  comparison->SetTolerance(tolerance);
  if (a.Has("--diff"))
  {
    try
    {
      // Neither image may be overwritten by the difference image.
      OptionOutputPath(a, "--diff", a.positional[1]);
      comparison->SetDiffFileName(OptionOutputPath(a, "--diff", a.positional[0]));
    }
    catch (const Failure & e)
    {
      throw Failure(e.what(), 2);
    }
  }
  try
  {
    comparison->Compare();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e), 2);
  }
  if (!comparison->GetError().empty())
  {
    throw Failure(comparison->GetError(), 2);
  }
  std::cout << comparison->GetSummary() << "\n";
  return comparison->IsEqual() ? 0 : 1;
}
} // namespace colorvol
