/*=========================================================================
 *
 *  colorvol: the command-line tool's entry point (colorvolMain.cxx holds the tool).
 *
 *=========================================================================*/
#include "colorvolCommands.h"

#include "itkAtomicImageFileWriter.h"
#include "itkRGBPixel.h"

#include <csignal>

int
main(int argc, char * argv[])
{
  // A signal leaves no temporary file behind (the fuzzers, which call ColorvolMain, keep theirs).
  itk::AtomicImageFileWriter<itk::Image<itk::RGBPixel<unsigned char>, 2>>::RemoveTemporaryFilesOnSignals();
  // A file-size limit (ulimit -f) makes a write fail with EFBIG, reported as a failed write naming
  // the file, instead of ending the process.
  std::signal(SIGXFSZ, SIG_IGN);
  return ColorvolMain(argc, argv);
}
