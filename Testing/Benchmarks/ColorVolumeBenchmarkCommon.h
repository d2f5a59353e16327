/*=========================================================================
 *
 *  Shared by the ColorVol benchmarks: the memory-bandwidth bound measured in the same run,
 *  peak memory, thread control and the counters every benchmark reports, so that speed is always
 *  read as a fraction of the bound and beside its error.
 *
 *=========================================================================*/
#ifndef ColorVolumeBenchmarkCommon_h
#define ColorVolumeBenchmarkCommon_h

#include "itkMultiThreaderBase.h"
#include "itkProcessObject.h"

#include <benchmark/benchmark.h>

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace ColorVolumeBenchmark
{
/** Bytes of each STREAM array: far beyond any last-level cache, so the kernels measure DRAM. */
constexpr size_t StreamBytes = size_t(256) << 20;

/** A buffer that is not zero-initialised by the library (the kernels touch it first). */
template <typename T>
struct Buffer
{
  explicit Buffer(size_t n) : size(n), data(static_cast<T *>(std::aligned_alloc(64, ((n * sizeof(T) + 63) / 64) * 64)))
  {}
  ~Buffer() { std::free(data); }
  Buffer(const Buffer &) = delete;
  Buffer &
  operator=(const Buffer &) = delete;
  size_t size;
  T * data;
};

/** Runs f(begin, end) on \a threads std::threads over [0, n), in contiguous parts. */
template <typename F>
void
Parallel(unsigned int threads, size_t n, F && f)
{
  if (threads <= 1)
  {
    f(size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned int t = 0; t < threads; ++t)
  {
    pool.emplace_back([&, t] { f(n * t / threads, n * (t + 1) / threads); });
  }
  for (auto & th : pool)
  {
    th.join();
  }
}

/** STREAM copy (c = a) and triad (a = b + s c) on \a threads threads, in bytes/s counted as STREAM
 * does (reads + writes, no write-allocate traffic). */
struct Bandwidth
{
  double copy = 0;
  double triad = 0;
  double
  Bound() const
  {
    return std::max(copy, triad);
  }
};

/** The three STREAM arrays, allocated and first touched once per program (a fresh first touch of
 * 768 MB would cost seconds on this kind of VM at every measurement). */
struct StreamArrays
{
  static constexpr size_t Count = StreamBytes / sizeof(double);
  Buffer<double> a{ Count }, b{ Count }, c{ Count };
  StreamArrays()
  {
    for (size_t i = 0; i < Count; ++i)
    {
      a.data[i] = 1.0;
      b.data[i] = 2.0;
      c.data[i] = 0.5;
    }
  }
};

inline StreamArrays &
Arrays()
{
  static StreamArrays arrays;
  return arrays;
}

/** The median of \a runs timed runs of each kernel, after one warm-up. */
inline Bandwidth
MeasureBandwidth(unsigned int threads, int runs = 5)
{
  const size_t n = StreamArrays::Count;
  StreamArrays & arrays = Arrays();
  const auto time = [&](auto && kernel) {
    std::vector<double> seconds;
    for (int rep = 0; rep <= runs; ++rep)
    {
      const auto t0 = std::chrono::steady_clock::now();
      Parallel(threads, n, kernel);
      const auto t1 = std::chrono::steady_clock::now();
      if (rep > 0)
      {
        seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
      }
    }
    std::sort(seconds.begin(), seconds.end());
    return seconds[seconds.size() / 2];
  };
  Bandwidth bw;
  bw.copy = 2.0 * double(StreamBytes) / time([&](size_t lo, size_t hi) {
              double * __restrict dst = arrays.c.data;
              const double * __restrict src = arrays.a.data;
              for (size_t i = lo; i < hi; ++i)
              {
                dst[i] = src[i];
              }
            });
  bw.triad = 3.0 * double(StreamBytes) / time([&](size_t lo, size_t hi) {
               double * __restrict dst = arrays.a.data;
               const double * __restrict x = arrays.b.data;
               const double * __restrict y = arrays.c.data;
               for (size_t i = lo; i < hi; ++i)
               {
                 dst[i] = x[i] + 3.0 * y[i];
               }
             });
  benchmark::DoNotOptimize(arrays.a.data);
  benchmark::DoNotOptimize(arrays.c.data);
  return bw;
}

/** Registers BM_Bandwidth/threads:{1,2}: the machine's bandwidth at that point of the program's run
 * (the filters' fractions use their own measurement, taken right after their timing). */
inline void
RegisterBandwidthBenchmarks()
{
  for (unsigned int threads : { 1u, 2u })
  {
    benchmark::RegisterBenchmark(("BM_Bandwidth/threads:" + std::to_string(threads)).c_str(),
                                 [threads](benchmark::State & state) {
                                   Bandwidth bw;
                                   for (auto _ : state)
                                   {
                                     bw = MeasureBandwidth(threads);
                                   }
                                   state.counters["copy_GBps"] = bw.copy * 1e-9;
                                   state.counters["triad_GBps"] = bw.triad * 1e-9;
                                   state.counters["bound_GBps"] = bw.Bound() * 1e-9;
                                 })
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  }
}

/** Sets the counters of a filter run over \a voxels voxels per iteration, moving \a bytesPerVoxel
 * bytes (in + out): Mvoxel/s, the bandwidth bound in Mvoxel/s for \a threads threads, and the
 * fraction of that bound reached. The bound is measured here, right after the timed iterations
 * (median of 3 runs of each STREAM kernel), so that each repetition's fraction compares two
 * figures of the same moment: this VM's bandwidth drifts by 20-30 % between phases of a run, and
 * a bound measured once per program made the fractions follow the phase in which it fell. Uses
 * the real time per iteration (the benchmarks UseRealTime). */
inline void
SetThroughputCounters(benchmark::State & state, double voxels, double bytesPerVoxel, unsigned int threads)
{
  const Bandwidth now = MeasureBandwidth(threads, 3);
  const double bound = now.Bound() / bytesPerVoxel;
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(voxels));
  state.SetBytesProcessed(int64_t(double(state.iterations()) * voxels * bytesPerVoxel));
  state.counters["threads"] = threads;
  state.counters["bytes_per_voxel"] = bytesPerVoxel;
  state.counters["bound_GBps"] = now.Bound() * 1e-9;
  state.counters["bound_Mvoxps"] = bound * 1e-6;
  // Filled in per iteration by the rate counter, then divided by the bound below.
  state.counters["Mvoxps"] = benchmark::Counter(voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bound_fraction"] = benchmark::Counter(voxels / bound, benchmark::Counter::kIsIterationInvariantRate);
}

/** Peak resident set size of this process so far, in bytes. */
inline double
PeakRSSBytes()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) * 1024.0;
}

/** Current resident set size, in bytes (from /proc/self/statm). */
inline double
CurrentRSSBytes()
{
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * double(sysconf(_SC_PAGESIZE));
}

/** Resets the kernel's peak-RSS mark (VmHWM) to the current RSS (Linux >= 4.0); false if it
 * could not. */
inline bool
ResetPeakRSS()
{
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return bool(clear);
}

/** The kernel's peak-RSS mark VmHWM, in bytes (since the last ResetPeakRSS). */
inline double
HighWaterRSSBytes()
{
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key)
  {
    if (key == "VmHWM:")
    {
      double kb = 0;
      status >> kb;
      return kb * 1024.0;
    }
    status.ignore(4096, '\n');
  }
  return PeakRSSBytes();
}

/** The memory an operation adds at its peak: the high-water RSS during \a f minus the RSS before. */
template <typename F>
double
PeakMemoryOf(F && f)
{
  // Freed memory that malloc kept would hide the operation's allocations: hand it back first,
  // and keep large blocks mmap-ed (no growing threshold) so that frees return them.
  static const bool fixedThreshold = mallopt(M_MMAP_THRESHOLD, 1 << 20) != 0;
  (void)fixedThreshold;
  malloc_trim(0);
  const double before = CurrentRSSBytes();
  ResetPeakRSS();
  f();
  return HighWaterRSSBytes() - before;
}

/** Makes \a filter run on exactly \a threads threads: as many work units, and the global pool
 * no larger. */
inline void
UseThreads(itk::ProcessObject * filter, unsigned int threads)
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
  filter->GetMultiThreader()->SetMaximumNumberOfThreads(threads);
  filter->SetNumberOfWorkUnits(threads);
}

/** Google Benchmark's main: runs the registered benchmarks (1 for an unknown argument). */
inline int
RunBenchmarks(int argc, char ** argv)
{
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
  {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

} // namespace ColorVolumeBenchmark

#endif
