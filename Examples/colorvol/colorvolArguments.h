/*=========================================================================
 *
 *  colorvol: the command line's options, parsed and checked.
 *
 *=========================================================================*/
#ifndef colorvolArguments_h
#define colorvolArguments_h

#include "itkIntTypes.h"

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace colorvol
{
/** A usage error: exit code 2. */
struct UsageError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/** A failure (file, data, parameter value): exit code 1, or the command's own code. */
struct Failure : std::runtime_error
{
  explicit Failure(const std::string & what, int code = 1) : std::runtime_error(what), exitCode(code) {}
  int exitCode;
};

/** The options of one command: name -> values (flags get "1"; repeatable ones accumulate). */
struct Arguments
{
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;

  bool
  Has(const std::string & name) const
  {
    return values.count(name) > 0;
  }
  /** The last value given for \a name, or \a fallback. */
  std::string
  Get(const std::string & name, const std::string & fallback = "") const
  {
    const auto it = values.find(name);
    return it == values.end() ? fallback : it->second.back();
  }
};

/** Parses argv[first ...]: -o FILE, --name VALUE or --name=VALUE for the options in \a withValue,
 * --name for the \a flags, and positional arguments; an unknown option is a usage error. */
Arguments
Parse(int argc,
      char * argv[],
      int first,
      const std::vector<std::string> & withValue,
      const std::vector<std::string> & flags);

/** Parses a command that reads one input IN: its own options plus the input options (InputHelp).
 * Returns false after printing \a help for --help. */
bool
ParseInputCommand(int argc,
                  char * argv[],
                  std::vector<std::string> withValue,
                  const std::vector<std::string> & flags,
                  const std::string & help,
                  Arguments & a);

/** \a count comma-separated finite numbers. */
std::vector<double>
Numbers(const std::string & option, const std::string & text, size_t count);
double
Number(const std::string & option, const std::string & text);

/** A size in bytes: a number with an optional binary suffix K, M, G or T, such as 2G. */
itk::SizeValueType
ByteSize(const std::string & option, const std::string & text);
/** Numbers that are voxel indices or counts: within +-1e9, rounded. */
std::vector<long>
Indices(const std::string & option, const std::string & text, size_t count);
/** on|1|yes or off|0|no. */
bool
OnOff(const std::string & option, const std::string & text);
} // namespace colorvol

#endif
