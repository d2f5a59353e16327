# Speed-against-error benchmarks (Google Benchmark). Not tests: run them with
# scripts/run-benchmarks.sh, which also writes the tables and plots.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# Peers, benchmark-only dependencies: each is skipped (with a message) when absent.
find_package(OpenCV QUIET COMPONENTS core imgproc)
if(OpenCV_FOUND)
  message(STATUS "Benchmarks: OpenCV ${OpenCV_VERSION} found, the Luv benchmark compares with cv::cvtColor")
else()
  message(STATUS "Benchmarks: OpenCV not found (libopencv-dev), the Luv benchmark skips its peer")
endif()
find_package(VTK QUIET COMPONENTS RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2 CommonCore
             CommonDataModel InteractionStyle)
if(VTK_FOUND)
  message(STATUS "Benchmarks: VTK ${VTK_VERSION} found, the ray-cast benchmark compares with vtkFixedPointVolumeRayCastMapper")
else()
  message(STATUS "Benchmarks: VTK not found (libvtk9-dev), the ray-cast benchmark skips its peer")
endif()

function(colorvol_add_benchmark name)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark Threads::Threads)
endfunction()

colorvol_add_benchmark(ColorVolumeLuvBenchmark ColorVol::ColorVolume)
if(OpenCV_FOUND)
  target_compile_definitions(ColorVolumeLuvBenchmark PRIVATE COLORVOL_HAVE_OPENCV)
  target_include_directories(ColorVolumeLuvBenchmark SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(ColorVolumeLuvBenchmark PRIVATE opencv_core opencv_imgproc)
endif()
colorvol_add_benchmark(ColorVolumeOpacityBenchmark ColorVol::ColorVolume)
