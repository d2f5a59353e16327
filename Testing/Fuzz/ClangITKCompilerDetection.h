/*=========================================================================
 *
 *  Debian 12's ITK 5.2 headers were generated for GCC only: the real itk_compiler_detection.h
 *  stops with "Unsupported compiler" under clang. The fuzz build (clang is where libFuzzer lives)
 *  includes this file before every source (-include): it reads the real header once as if by
 *  GCC 12, whose language features clang 14 has too; the header's guard makes later inclusions
 *  no-ops.
 *
 *=========================================================================*/
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#pragma push_macro("__GNUC_PATCHLEVEL__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#undef __GNUC_PATCHLEVEL__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#define __GNUC_PATCHLEVEL__ 0
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_PATCHLEVEL__")
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
