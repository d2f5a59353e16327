/*=========================================================================
 *
 *  colorvol: the command-line tool's entry point (colorvolMain.cxx holds the tool).
 *
 *=========================================================================*/
#include "colorvolCommands.h"

#include "itkAtomicImageFileWriter.h"
#include "itkRGBPixel.h"

#include <csignal>
#if defined(__GLIBC__)
#  include <malloc.h>
#endif

int
main(int argc, char * argv[])
{
  // A signal leaves no temporary file behind (the fuzzers, which call ColorvolMain, keep theirs).
  itk::AtomicImageFileWriter<itk::Image<itk::RGBPixel<unsigned char>, 2>>::RemoveTemporaryFilesOnSignals();
  // A file-size limit (ulimit -f) makes a write fail with EFBIG, reported as a failed write naming
  // the file, instead of ending the process.
  std::signal(SIGXFSZ, SIG_IGN);
#if defined(__GLIBC__)
  // Freed blocks of up to 32 MiB stay in the process for the next one (glibc's defaults map a
  // block above 128 KiB afresh and unmap it when freed): the image decoders' per-slice buffers and
  // the per-brick blocks of a bricked render then reuse warm memory instead of faulting in fresh
  // pages, which costs about 2 s per GB in a VM (docs/performance.md). At most 256 MiB of free
  // memory is kept per arena.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  return ColorvolMain(argc, argv);
}
