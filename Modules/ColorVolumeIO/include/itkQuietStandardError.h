/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkQuietStandardError_h
#define itkQuietStandardError_h

#include <cstdint>
#include <cstdio>
#include <fcntl.h>
#include <mutex>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#  define ITK_COLORVOLUME_HAS_SANITIZER 1
#elif defined(__has_feature)
#  if __has_feature(address_sanitizer)
#    define ITK_COLORVOLUME_HAS_SANITIZER 1
#  endif
#endif
#ifndef ITK_COLORVOLUME_HAS_SANITIZER
#  define ITK_COLORVOLUME_HAS_SANITIZER 0
#endif
#if ITK_COLORVOLUME_HAS_SANITIZER
#  include <sanitizer/common_interface_defs.h>
#endif

namespace itk
{
/** \class QuietStandardError
 * \brief While it lives, the process's standard error goes to /dev/null (restored on
 * destruction; sanitizer reports still reach the real one): libraries such as libpng and
 * libtiff print their own diagnostics while probing or reading a damaged file, and a tool that
 * reports one line per error wraps their calls in one.
 * \ingroup ColorVolumeIO
 */
class QuietStandardError
{
public:
  QuietStandardError()
  {
    Shared & shared = GetShared();
    const std::lock_guard<std::mutex> lock(shared.mutex);
    if (shared.depth++ > 0)
    {
      return; // already quiet: an enclosing scope, or another thread, restores it
    }
    std::fflush(stderr);
    shared.saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (shared.saved >= 0 && null >= 0)
    {
      ::dup2(null, STDERR_FILENO);
#if ITK_COLORVOLUME_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(shared.saved)));
#endif
    }
    if (null >= 0)
    {
      ::close(null);
    }
  }
  ~QuietStandardError()
  {
    Shared & shared = GetShared();
    const std::lock_guard<std::mutex> lock(shared.mutex);
    if (--shared.depth > 0)
    {
      return;
    }
    std::fflush(stderr);
    if (shared.saved >= 0)
    {
      ::dup2(shared.saved, STDERR_FILENO);
#if ITK_COLORVOLUME_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(STDERR_FILENO)));
#endif
      ::close(shared.saved);
      shared.saved = -1;
    }
  }
  QuietStandardError(const QuietStandardError &) = delete;
  QuietStandardError &
  operator=(const QuietStandardError &) = delete;

private:
  /** File descriptor 2 is the process's: the scopes of every thread share one redirection, made
   * by the first and undone by the last (each scope saving and restoring its own would let two
   * threads' scopes interleave and leave standard error on /dev/null). */
  struct Shared
  {
    std::mutex mutex;
    int depth{ 0 };
    int saved{ -1 };
  };
  static Shared &
  GetShared()
  {
    static Shared shared;
    return shared;
  }
};
} // end namespace itk

#endif
