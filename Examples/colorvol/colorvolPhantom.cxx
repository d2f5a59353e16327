/*=========================================================================
 *
 *  colorvol phantom: write the photographic phantom and its labels.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include "itkPhotographicPhantomImageSource.h"

#include <cmath>
#include <iostream>

namespace colorvol
{
const char * const PhantomHelp = R"(usage: colorvol phantom -o OUT.mha [options]

  --labels L.mha           also write the label image
  --size X,Y,Z             default 128,128,32
  --spacing SX,SY,SZ       default 1,1,1 mm
  --seed N                 noise seed (default 1)
)";

int
Phantom(int argc, char * argv[])
{
  const Arguments a = Parse(argc, argv, 2, { "--labels", "--size", "--spacing", "--seed" }, { "--help" });
  if (a.Has("--help"))
  {
    std::cout << PhantomHelp;
    return 0;
  }
  if (!a.positional.empty())
  {
    throw UsageError("takes no input, got '" + a.positional[0] + "'");
  }
  const std::string out = OutputPath(a);
  using Source = itk::PhotographicPhantomImageSource<RGBImage>;
  auto source = Source::New();
  const auto size = Numbers("--size", a.Get("--size", "128,128,32"), 3);
  const auto spacing = Numbers("--spacing", a.Get("--spacing", "1,1,1"), 3);
  double voxels = 1.0;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (!(size[k] >= 1 && size[k] <= 100000 && size[k] == std::floor(size[k])))
    {
      throw UsageError("--size expects three whole numbers in 1..100000, got '" + a.Get("--size") + "'");
    }
    if (!(spacing[k] > 0))
    {
      throw UsageError("--spacing expects positive numbers, got '" + a.Get("--spacing") + "'");
    }
    voxels *= size[k];
  }
  CheckVoxelBudget(voxels, "--size " + a.Get("--size"));
  if (voxels > 4e9)
  {
    throw Failure("--size " + a.Get("--size") + " is " + std::to_string(voxels) +
                  " voxels; write volumes that large through a streaming pipeline");
  }
  source->SetSize({ { itk::SizeValueType(size[0]), itk::SizeValueType(size[1]), itk::SizeValueType(size[2]) } });
  Source::SpacingType s;
  for (unsigned int k = 0; k < 3; ++k)
  {
    s[k] = spacing[k];
  }
  source->SetSpacing(s);
  if (a.Has("--seed"))
  {
    source->SetSeed(static_cast<uint32_t>(Number("--seed", a.Get("--seed"))));
  }
  try
  {
    source->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  Write(source->GetOutput(), out);
  std::cout << out << "\n";
  if (a.Has("--labels"))
  {
    const std::string path = OptionOutputPath(a, "--labels");
    Write(source->GetLabelOutput(), path);
    std::cout << path << "\n";
  }
  return 0;
}
} // namespace colorvol
