# A downstream project: nothing but find_package(ColorVol) and the exported targets.
cmake_minimum_required(VERSION 3.25)
project(ColorVolConsumer LANGUAGES C CXX)
find_package(ColorVol REQUIRED)
add_executable(colorvol_consumer main.cxx)
target_link_libraries(colorvol_consumer PRIVATE ColorVol::ColorVolume ColorVol::VolumeRender)
