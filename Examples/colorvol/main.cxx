/*=========================================================================
 *
 *  colorvol: the command-line tool's entry point (colorvolMain.cxx holds the tool).
 *
 *=========================================================================*/
#include "colorvolCommands.h"

#include "itkAtomicImageFileWriter.h"
#include "itkRGBPixel.h"

int
main(int argc, char * argv[])
{
  // A signal leaves no temporary file behind (the fuzzers, which call ColorvolMain, keep theirs).
  itk::AtomicImageFileWriter<itk::Image<itk::RGBPixel<unsigned char>, 2>>::RemoveTemporaryFilesOnSignals();
  return ColorvolMain(argc, argv);
}
