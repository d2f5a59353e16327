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
    std::fflush(stderr);
    m_Saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (m_Saved >= 0 && null >= 0)
    {
      ::dup2(null, STDERR_FILENO);
#if ITK_COLORVOLUME_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(m_Saved)));
#endif
    }
    if (null >= 0)
    {
      ::close(null);
    }
  }
  ~QuietStandardError()
  {
    std::fflush(stderr);
    if (m_Saved >= 0)
    {
      ::dup2(m_Saved, STDERR_FILENO);
#if ITK_COLORVOLUME_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(STDERR_FILENO)));
#endif
      ::close(m_Saved);
    }
  }
  QuietStandardError(const QuietStandardError &) = delete;
  QuietStandardError &
  operator=(const QuietStandardError &) = delete;

private:
  int m_Saved{ -1 };
};
} // end namespace itk

#endif
