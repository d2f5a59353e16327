/*=========================================================================
 *
 *  Runs the fuzz targets on saved inputs without libFuzzer (GCC builds, the test suite):
 *    ColorVolumeFuzzReplay TARGET PATH...
 *  runs TARGET once on every file named, or inside a folder named. CTest replays the seeds and
 *  every input that once crashed (Testing/Data/Fuzz/TARGET/). The targets are compiled here with
 *  their libFuzzer entry points renamed, so that one program holds them all.
 *
 *=========================================================================*/
#include <algorithm>
#include <climits>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/stat.h>
#include <vector>

#define COLORVOL_DECLARE_TARGET(name)                                                                                  \
  extern "C" int name##Initialize(int * argc, char *** argv);                                                          \
  extern "C" int name##TestOneInput(const uint8_t * data, size_t size);
COLORVOL_DECLARE_TARGET(colorvolArgumentsFuzzer)
COLORVOL_DECLARE_TARGET(colorvolOptionsFuzzer)
COLORVOL_DECLARE_TARGET(colorvolSliceStackFuzzer)
COLORVOL_DECLARE_TARGET(itkOpenImageIOImageIOFuzzer)

namespace
{
struct Target
{
  const char * name;
  int (*initialize)(int *, char ***);
  int (*test)(const uint8_t *, size_t);
};
#define COLORVOL_TARGET(name)                                                                                          \
  Target                                                                                                               \
  {                                                                                                                    \
#    name, name##Initialize, name##TestOneInput                                                                        \
  }
const Target targets[] = { COLORVOL_TARGET(colorvolArgumentsFuzzer),
                           COLORVOL_TARGET(colorvolOptionsFuzzer),
                           COLORVOL_TARGET(colorvolSliceStackFuzzer),
                           COLORVOL_TARGET(itkOpenImageIOImageIOFuzzer) };
} // namespace

int
main(int argc, char * argv[])
{
  const Target * target = nullptr;
  for (const auto & t : targets)
  {
    target = argc > 1 && std::strcmp(argv[1], t.name) == 0 ? &t : target;
  }
  if (!target)
  {
    std::fprintf(
      stderr,
      "usage: %s colorvolArgumentsFuzzer|colorvolOptionsFuzzer|colorvolSliceStackFuzzer|itkOpenImageIOImageIOFuzzer "
      "PATH...\n",
      argv[0]);
    return 2;
  }
  std::vector<std::string> files;
  for (int i = 2; i < argc; ++i)
  {
    struct stat st;
    if (::stat(argv[i], &st) == 0 && S_ISDIR(st.st_mode))
    {
      if (DIR * d = ::opendir(argv[i]))
      {
        while (const dirent * e = ::readdir(d))
        {
          if (e->d_name[0] != '.')
          {
            files.push_back(std::string(argv[i]) + "/" + e->d_name);
          }
        }
        ::closedir(d);
      }
    }
    else
    {
      files.push_back(argv[i]);
    }
  }
  std::sort(files.begin(), files.end());
  for (auto & f : files) // the targets work in their own folder
  {
    char resolved[PATH_MAX];
    if (::realpath(f.c_str(), resolved))
    {
      f = resolved;
    }
  }
  if (files.empty())
  {
    std::fprintf(stderr, "no inputs to replay\n");
    return 1;
  }
  target->initialize(&argc, &argv);
  for (const auto & f : files)
  {
    std::ifstream in(f, std::ios::binary);
    if (!in)
    {
      std::fprintf(stderr, "cannot read %s\n", f.c_str());
      return 1;
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "%s: %s (%zu bytes)\n", target->name, f.c_str(), bytes.size());
    target->test(reinterpret_cast<const uint8_t *>(bytes.data()), bytes.size());
  }
  std::fprintf(stderr, "%s: %zu inputs replayed, every promise kept\n", target->name, files.size());
  return 0;
}
