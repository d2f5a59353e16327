/*=========================================================================
 *
 *  Fuzz target: the colorvol tool's argument parsing. The input is a command line, one argument
 *  per line (at most 24, each cut at 80 bytes); @IN names a small phantom volume, @STACK a folder
 *  of three PNG slices, @LABELS the phantom's labels. Promises checked on every input: exit code
 *  0, 1 or 2 (never a crash), no temporary file left, the inputs unchanged.
 *
 *=========================================================================*/
#include "ColorVolumeFuzzCommon.h"

#include <sstream>

namespace
{
std::string
Slurp(const std::string & path)
{
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Inputs
{
  std::string in, stack, labels, inBytes, labelBytes;
};

const Inputs &
MakeInputs()
{
  static const Inputs inputs = [] {
    Inputs i;
    const std::string dir = ColorVolumeFuzz::ScratchFolder() + "/inputs";
    ::mkdir(dir.c_str(), 0755);
    i.in = dir + "/in.mha";
    i.labels = dir + "/labels.mha";
    i.stack = dir + "/stack";
    ::mkdir(i.stack.c_str(), 0755);
    ColorVolumeFuzz::Require(
      ColorVolumeFuzz::RunTool({ "phantom", "-o", i.in, "--labels", i.labels, "--size", "12,10,4" }) == 0,
      "the phantom input is written");
    for (const char * s : { "/s001.png", "/s002.png", "/s003.png" })
    {
      ColorVolumeFuzz::Require(
        ColorVolumeFuzz::RunTool({ "render", i.in, "-o", i.stack + s, "--size", "12x10", "--quiet" }) == 0,
        "a slice is written");
    }
    i.inBytes = Slurp(i.in);
    i.labelBytes = Slurp(i.labels);
    return i;
  }();
  return inputs;
}
} // namespace

extern "C" int
LLVMFuzzerInitialize(int *, char ***)
{
  ColorVolumeFuzz::Initialize();
  MakeInputs();
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput(const uint8_t * data, size_t size)
{
  const Inputs & inputs = MakeInputs();
  std::vector<std::string> args;
  std::string current;
  for (size_t i = 0; i <= size && args.size() < 24; ++i) // at most 24 arguments
  {
    if (i == size || data[i] == '\n')
    {
      if (current == "@IN")
      {
        current = inputs.in;
      }
      else if (current == "@STACK")
      {
        current = inputs.stack;
      }
      else if (current == "@LABELS")
      {
        current = inputs.labels;
      }
      args.push_back(current);
      current.clear();
    }
    else if (current.size() < 80 && data[i] != '\0')
    {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  // Only the scratch folder may be touched: no absolute paths, no way up.
  for (const auto & a : args)
  {
    if (a.find('/') != std::string::npos && a != inputs.in && a != inputs.stack && a != inputs.labels)
    {
      return 0;
    }
  }
  const std::string command = args.size() > 1 ? args[1] : "";
  const std::string work = ColorVolumeFuzz::ScratchFolder() + "/work";
  ::mkdir(work.c_str(), 0755);
  if (::chdir(work.c_str()) != 0)
  {
    return 0;
  }
  const int code = ColorVolumeFuzz::RunTool(args);
  ColorVolumeFuzz::Require(code == 0 || code == 1 || code == 2, "exit code 0, 1 or 2, got " + std::to_string(code));
  ColorVolumeFuzz::Require(!ColorVolumeFuzz::HasPartialFile(work), "no temporary file left");
  ColorVolumeFuzz::Require(!ColorVolumeFuzz::HasPartialFile(inputs.stack), "no temporary file left");
  // The tool may write over a file it does not read (phantom -o @IN); restore the inputs then.
  if (Slurp(inputs.in) != inputs.inBytes)
  {
    ColorVolumeFuzz::Require(command == "phantom", "an input changed by " + command);
    ColorVolumeFuzz::WriteFile(
      inputs.in, reinterpret_cast<const uint8_t *>(inputs.inBytes.data()), inputs.inBytes.size());
  }
  if (Slurp(inputs.labels) != inputs.labelBytes)
  {
    ColorVolumeFuzz::Require(command == "phantom", "the labels changed by " + command);
    ColorVolumeFuzz::WriteFile(
      inputs.labels, reinterpret_cast<const uint8_t *>(inputs.labelBytes.data()), inputs.labelBytes.size());
  }
  ColorVolumeFuzz::Clear(work);
  return 0;
}
