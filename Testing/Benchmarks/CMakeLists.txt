# Speed-against-error benchmarks (Google Benchmark). Not tests: run them with
# scripts/run-benchmarks.sh.
find_package(benchmark REQUIRED)
add_executable(ColorVolumeLuvBenchmark ColorVolumeLuvBenchmark.cxx)
target_link_libraries(ColorVolumeLuvBenchmark PRIVATE ColorVol::ColorVolume benchmark::benchmark)
