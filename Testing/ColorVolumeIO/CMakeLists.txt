# The IO family: OpenImageIO inside ITK, the file checks, the slice-stack reader, atomic writes.
colorvol_add_gtest(ColorVolumeIOGTest
  itkOpenImageIOImageIOGTest.cxx
  itkEightBitImageIOGTest.cxx
  itkStreamingNrrdImageIOGTest.cxx
  itkImageFileChecksGTest.cxx
  itkSliceStackFileNamesGTest.cxx
  itkSliceStackImageReaderGTest.cxx
  itkAtomicImageFileWriterGTest.cxx
  itkColorImageFileComparisonGTest.cxx)
target_link_libraries(ColorVolumeIOGTest PRIVATE ColorVol::ColorVolumeIO)
