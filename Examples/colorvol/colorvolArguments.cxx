/*=========================================================================
 *
 *  colorvol: the command line's options, parsed and checked.
 *
 *=========================================================================*/
#include "colorvolArguments.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace colorvol
{
/** The options every command that reads a volume takes (InputHelp). */
static const std::vector<std::string> InputOptionNames = { "--spacing", "--direction",  "--region",
                                                           "--slices",  "--background", "--background-tolerance",
                                                           "--specimen" };

Arguments
Parse(int argc,
      char * argv[],
      int first,
      const std::vector<std::string> & withValue,
      const std::vector<std::string> & flags)
{
  Arguments a;
  for (int i = first; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-o")
    {
      if (i + 1 >= argc)
      {
        throw UsageError("-o needs a file name");
      }
      a.values["-o"].push_back(argv[++i]);
    }
    else if (arg.rfind("--", 0) == 0)
    {
      std::string name = arg, value;
      const auto eq = arg.find('=');
      if (eq != std::string::npos)
      {
        name = arg.substr(0, eq);
        value = arg.substr(eq + 1);
      }
      if (std::find(flags.begin(), flags.end(), name) != flags.end())
      {
        a.values[name].push_back("1");
      }
      else if (std::find(withValue.begin(), withValue.end(), name) != withValue.end())
      {
        if (eq == std::string::npos)
        {
          if (i + 1 >= argc)
          {
            throw UsageError(name + " needs a value");
          }
          value = argv[++i];
        }
        a.values[name].push_back(value);
      }
      else
      {
        throw UsageError("unknown option " + name);
      }
    }
    else
    {
      a.positional.push_back(arg);
    }
  }
  return a;
}

bool
ParseInputCommand(int argc,
                  char * argv[],
                  std::vector<std::string> withValue,
                  const std::vector<std::string> & flags,
                  const std::string & help,
                  Arguments & a)
{
  withValue.insert(withValue.end(), InputOptionNames.begin(), InputOptionNames.end());
  std::vector<std::string> allFlags = flags;
  allFlags.push_back("--help");
  a = Parse(argc, argv, 2, withValue, allFlags);
  if (a.Has("--help"))
  {
    std::cout << help;
    return false;
  }
  if (a.positional.size() != 1)
  {
    throw UsageError("expects one input, got " + std::to_string(a.positional.size()));
  }
  return true;
}

std::vector<double>
Numbers(const std::string & option, const std::string & text, size_t count)
{
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
  {
    char * end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x))
    {
      throw UsageError(option + " expects " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
    }
    v.push_back(x);
  }
  if (v.size() != count)
  {
    throw UsageError(option + " expects " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
  }
  return v;
}

double
Number(const std::string & option, const std::string & text)
{
  return Numbers(option, text, 1)[0];
}

/** A size in bytes: a number with an optional binary suffix K, M, G or T (1024-based). */
itk::SizeValueType
ByteSize(const std::string & option, const std::string & text)
{
  double factor = 1.0;
  std::string digits = text;
  if (!digits.empty())
  {
    const char last = static_cast<char>(std::toupper(static_cast<unsigned char>(digits.back())));
    const std::string units = "KMGT";
    const size_t unit = units.find(last);
    if (unit != std::string::npos)
    {
      factor = std::ldexp(1.0, 10 * int(unit + 1));
      digits.pop_back();
    }
  }
  char * end = nullptr;
  const double x = std::strtod(digits.c_str(), &end);
  const double bytes = x * factor;
  if (digits.empty() || end == digits.c_str() || *end != '\0' || !(bytes >= 1.0 && bytes <= std::ldexp(1.0, 60)))
  {
    throw UsageError(option + " expects a size in bytes with an optional K, M, G or T, such as 2G, got '" + text + "'");
  }
  return static_cast<itk::SizeValueType>(bytes);
}

/** Numbers that are voxel indices or counts: within +-1e9, rounded. */
std::vector<long>
Indices(const std::string & option, const std::string & text, size_t count)
{
  std::vector<long> out;
  for (const double v : Numbers(option, text, count))
  {
    if (!(std::abs(v) <= 1e9))
    {
      throw UsageError(option + " expects voxel indices within +-1e9, got '" + text + "'");
    }
    out.push_back(std::lround(v));
  }
  return out;
}

bool
OnOff(const std::string & option, const std::string & text)
{
  if (text == "on" || text == "1" || text == "yes")
  {
    return true;
  }
  if (text == "off" || text == "0" || text == "no")
  {
    return false;
  }
  throw UsageError(option + " expects on or off, got '" + text + "'");
}
} // namespace colorvol
