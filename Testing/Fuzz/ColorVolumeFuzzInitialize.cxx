/*=========================================================================
 *
 *  ColorVol fuzzing: the set-up every fuzz target shares.
 *
 *=========================================================================*/
#include "ColorVolumeFuzzCommon.h"

#include "itkMultiThreaderBase.h"
#include "itkOpenImageIOImageIO.h"

void
ColorVolumeFuzz::Initialize()
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
  itk::OpenImageIOImageIOFactory::RegisterOneFactory();
  ::setenv("COLORVOL_MAX_VOXELS", "300000", 1);
  if (::chdir(ScratchFolder().c_str()) != 0)
  {
    std::perror("chdir");
    std::abort();
  }
}
