/*=========================================================================
 *
 *  ColorVol fuzzing: what the fuzz targets share. Each target runs in its own scratch folder
 *  (made once per process under $TMPDIR), writes the fuzzer's bytes into files there and checks
 *  the promises of issue 6 on every input: exit code 0, 1 or 2, an output only on success, no
 *  temporary file left. A broken promise aborts, which libFuzzer reports as a crash.
 *
 *=========================================================================*/
#ifndef ColorVolumeFuzzCommon_h
#define ColorVolumeFuzzCommon_h

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

/** The command-line tool as a function (Examples/colorvol/colorvolMain.cxx). */
int
ColorvolMain(int argc, char * argv[]);

namespace ColorVolumeFuzz
{
void
Clear(const std::string & dir);

/** The process's scratch folder (absolute), under $TMPDIR; removed at exit. (Never destroyed:
 * the exit handler that removes it runs after the destructors of static objects.) */
inline const std::string &
ScratchFolder()
{
  static const std::string & dir = *[] {
    const char * tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/colorvol-fuzz-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (!::mkdtemp(buffer.data()))
    {
      std::perror("mkdtemp");
      std::abort();
    }
    return new std::string(buffer.data());
  }();
  static const bool cleanup = std::atexit([] {
                                if (::chdir("/") == 0)
                                {
                                  Clear(ScratchFolder());
                                  ::rmdir(ScratchFolder().c_str());
                                }
                              }) == 0;
  (void)cleanup;
  return dir;
}

inline void
WriteFile(const std::string & path, const uint8_t * data, size_t size)
{
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
}

/** Removes everything inside \a dir (not \a dir itself), recursively. */
inline void
Clear(const std::string & dir)
{
  DIR * d = ::opendir(dir.c_str());
  if (!d)
  {
    return;
  }
  while (const dirent * e = ::readdir(d))
  {
    const std::string name = e->d_name;
    if (name == "." || name == "..")
    {
      continue;
    }
    const std::string path = dir + "/" + name;
    struct stat st;
    if (::lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    {
      Clear(path);
      ::rmdir(path.c_str());
    }
    else
    {
      ::unlink(path.c_str());
    }
  }
  ::closedir(d);
}

/** Whether any file under \a dir has ".partial" in its name (a temporary output left behind). */
inline bool
HasPartialFile(const std::string & dir)
{
  bool found = false;
  if (DIR * d = ::opendir(dir.c_str()))
  {
    while (const dirent * e = ::readdir(d))
    {
      const std::string name = e->d_name;
      if (name == "." || name == "..")
      {
        continue;
      }
      struct stat st;
      const std::string path = dir + "/" + name;
      found = found || name.find(".partial") != std::string::npos ||
              (::lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && HasPartialFile(path));
    }
    ::closedir(d);
  }
  return found;
}

inline bool
Exists(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

/** Runs the tool with \a args, its standard output sent to /dev/null. */
inline int
RunTool(std::vector<std::string> args)
{
  args.insert(args.begin(), "colorvol");
  std::vector<char *> argv;
  for (auto & a : args)
  {
    argv.push_back(&a[0]);
  }
  argv.push_back(nullptr);
  // Standard output (the tool's file names) is dropped; standard error stays, so that a sanitizer
  // report reaches libFuzzer (which runs with -close_fd_mask to keep its own output readable).
  std::fflush(stdout);
  const int out = ::dup(STDOUT_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  ::dup2(null, STDOUT_FILENO);
  ::close(null);
  const int code = ColorvolMain(static_cast<int>(args.size()), argv.data());
  std::fflush(stdout);
  ::dup2(out, STDOUT_FILENO);
  ::close(out);
  const bool verbose = std::getenv("COLORVOL_FUZZ_VERBOSE") != nullptr;
  if (verbose)
  {
    std::string line = "  colorvol";
    for (size_t i = 1; i < args.size(); ++i)
    {
      line += " " + args[i];
    }
    std::fprintf(stderr, "%s -> exit %d\n", line.c_str(), code);
  }
  return code;
}

/** Aborts (a crash for libFuzzer) with a message when \a promise is broken. */
inline void
Require(bool promise, const std::string & what)
{
  if (!promise)
  {
    std::fprintf(stderr, "broken promise: %s\n", what.c_str());
    std::abort();
  }
}

/** Sets the tool up for fuzzing: one thread (reproducible) and a voxel cap, so that an input asking
 * for a huge volume or rendering is refused instead of running for minutes. */
void
Initialize();
} // namespace ColorVolumeFuzz

#endif
