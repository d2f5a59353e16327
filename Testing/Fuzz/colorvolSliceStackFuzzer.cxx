/*=========================================================================
 *
 *  Fuzz target: the colorvol tool's input reading: one file or a stack of slices, in any format
 *  the tool reads. The first byte picks the format (PNG, TIFF, JPEG, MetaImage, BMP, PNM) and
 *  whether the files form a folder of slices; the rest is split at "@@SLICE@@" into up to four
 *  files s001.ext, s002.ext, ... The tool computes an L* opacity volume from them. Promises: exit
 *  code 0 with an output, or 1 without one; no temporary file left.
 *
 *=========================================================================*/
#include "ColorVolumeFuzzCommon.h"

#include <algorithm>

extern "C" int
LLVMFuzzerInitialize(int *, char ***)
{
  ColorVolumeFuzz::Initialize();
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput(const uint8_t * data, size_t size)
{
  if (size < 1)
  {
    return 0;
  }
  static const char * const extensions[] = { ".png", ".tif", ".jpg", ".mha", ".bmp", ".pnm" };
  const std::string ext = extensions[(data[0] & 0x7f) % 6];
  const bool folder = (data[0] & 0x80) != 0;
  const std::string dir = ColorVolumeFuzz::ScratchFolder() + "/slices";
  ::mkdir(dir.c_str(), 0755);
  ColorVolumeFuzz::Clear(dir);
  const std::string separator = "@@SLICE@@";
  const uint8_t * begin = data + 1;
  const uint8_t * end = data + size;
  std::vector<std::string> files;
  while (files.size() < 4)
  {
    const uint8_t * cut = std::search(begin, end, separator.begin(), separator.end());
    char name[32];
    std::snprintf(name, sizeof(name), "/s%03zu", files.size() + 1);
    files.push_back(dir + name + ext);
    ColorVolumeFuzz::WriteFile(files.back(), begin, static_cast<size_t>(cut - begin));
    if (cut == end)
    {
      break;
    }
    begin = cut + separator.size();
  }
  const std::string out = ColorVolumeFuzz::ScratchFolder() + "/opacity.mha";
  ::unlink(out.c_str());
  const int code = ColorVolumeFuzz::RunTool({ "opacity", folder ? dir : files[0], "-o", out, "--tf", "L" });
  ColorVolumeFuzz::Require(code == 0 || code == 1, "exit code 0 or 1, got " + std::to_string(code));
  ColorVolumeFuzz::Require((code == 0) == ColorVolumeFuzz::Exists(out), "an output exactly when the run succeeds");
  ColorVolumeFuzz::Require(!ColorVolumeFuzz::HasPartialFile(ColorVolumeFuzz::ScratchFolder()),
                           "no temporary file left");
  return 0;
}
