/*=========================================================================
 *
 *  The whole opacity pipeline (phantom source -> RGBToLuv -> ColorDistanceGradient ->
 *  GradientDotOpacity (eq. 18) -> OpacityTransfer):
 *  - Growth: time and peak memory against volume size, 64^3 ... 512 x 512 x 256, in memory on
 *    1 and 2 threads.
 *  - Scale: a streamed run on a volume the size of the Visible Human Male (2048 x 1216 x 1871,
 *    14 GB of RGB), the 8-bit opacity written to a MetaImage with N stream divisions; wall time
 *    and peak RSS. Only what each division needs is ever in memory.
 *
 *=========================================================================*/
#include "ColorVolumeBenchmarkCommon.h"

#include "itkColorDistanceGradientFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkImage.h"
#include "itkImageFileWriter.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRGBToLuvImageFilter.h"

#include <cstdio>
#include <iostream>
#include <string>

namespace
{
using namespace ColorVolumeBenchmark;
constexpr unsigned int Dimension = 3;
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, Dimension>;
using LuvImage = itk::Image<itk::Vector<float, 3>, Dimension>;
using GradientImage = itk::Image<itk::Vector<float, 3>, Dimension>;
using OpacityImage = itk::Image<float, Dimension>;
using ByteImage = itk::Image<unsigned char, Dimension>;

struct Pipeline
{
  itk::PhotographicPhantomImageSource<RGBImage>::Pointer phantom;
  itk::RGBToLuvImageFilter<RGBImage, LuvImage>::Pointer luv;
  itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::Pointer gradient;
  itk::GradientDotOpacityFilter<GradientImage, OpacityImage>::Pointer dot;
  itk::OpacityTransferImageFilter<OpacityImage>::Pointer transfer;
  std::vector<itk::ProcessObject *>
  Filters() const
  {
    return { phantom, luv, gradient, dot, transfer };
  }
};

Pipeline
MakePipeline(const RGBImage::SizeType & size, unsigned int threads)
{
  Pipeline p;
  p.phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
  p.phantom->SetSize(size);
  p.luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  p.luv->SetInput(p.phantom->GetOutput());
  p.gradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  p.gradient->SetInput(p.luv->GetOutput());
  p.dot = itk::GradientDotOpacityFilter<GradientImage, OpacityImage>::New();
  p.dot->SetInput(p.gradient->GetOutput());
  p.transfer = itk::OpacityTransferImageFilter<OpacityImage>::New();
  p.transfer->SetInput(p.dot->GetOutput());
  p.transfer->SetScale(1.0 / 40.0);
  for (auto * f : p.Filters())
  {
    UseThreads(f, threads);
  }
  return p;
}

void
BM_PipelineGrowth(benchmark::State & state)
{
  const RGBImage::SizeType size = {
    { itk::SizeValueType(state.range(0)), itk::SizeValueType(state.range(1)), itk::SizeValueType(state.range(2)) }
  };
  const unsigned int threads = static_cast<unsigned int>(state.range(3));
  const double voxels = double(size[0]) * double(size[1]) * double(size[2]);
  double peak = 0;
  for (auto _ : state)
  {
    // A new pipeline per iteration: every stage runs and allocates, as in a user's first Update.
    Pipeline p = MakePipeline(size, threads);
    peak = std::max(peak, PeakMemoryOf([&] { p.transfer->Update(); }));
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(voxels));
  state.counters["Mvoxels"] = voxels * 1e-6;
  state.counters["threads"] = threads;
  state.counters["peak_MB"] = peak / double(1 << 20);
  state.counters["peak_bytes_per_voxel"] = peak / voxels;
  state.counters["Mvoxps"] = benchmark::Counter(voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

std::string
ScratchFolder()
{
  const char * folder = std::getenv("COLORVOL_BENCHMARK_SCRATCH");
  if (folder && *folder)
  {
    return folder;
  }
  const char * tmp = std::getenv("TMPDIR");
  return tmp && *tmp ? tmp : "/tmp";
}

/** The streamed run: size from the arguments (default the Visible Human Male), N divisions. */
void
BM_StreamedScale(benchmark::State & state)
{
  const RGBImage::SizeType size = {
    { itk::SizeValueType(state.range(0)), itk::SizeValueType(state.range(1)), itk::SizeValueType(state.range(2)) }
  };
  const unsigned int divisions = static_cast<unsigned int>(state.range(3));
  const double voxels = double(size[0]) * double(size[1]) * double(size[2]);
  const std::string file = ScratchFolder() + "/colorvol-scale-opacity-" + std::to_string(getpid()) + ".mha";
  double peakRSS = 0;
  for (auto _ : state)
  {
    Pipeline p = MakePipeline(size, 2);
    auto bytes = itk::IntensityWindowingImageFilter<OpacityImage, ByteImage>::New();
    bytes->SetInput(p.transfer->GetOutput());
    bytes->SetWindowMinimum(0.0f);
    bytes->SetWindowMaximum(1.0f);
    bytes->SetOutputMinimum(0);
    bytes->SetOutputMaximum(255);
    auto writer = itk::ImageFileWriter<ByteImage>::New();
    writer->SetInput(bytes->GetOutput());
    writer->SetFileName(file);
    writer->SetNumberOfStreamDivisions(divisions);
    // Intermediate buffers are freed once the next stage has consumed them.
    p.phantom->ReleaseDataFlagOn();
    p.luv->ReleaseDataFlagOn();
    p.gradient->ReleaseDataFlagOn();
    p.dot->ReleaseDataFlagOn();
    p.transfer->ReleaseDataFlagOn();
    ResetPeakRSS();
    writer->Update();
    peakRSS = std::max(peakRSS, HighWaterRSSBytes());
  }
  std::FILE * f = std::fopen(file.c_str(), "rb");
  double fileBytes = 0;
  if (f)
  {
    std::fseek(f, 0, SEEK_END);
    fileBytes = double(std::ftell(f));
    std::fclose(f);
  }
  std::remove(file.c_str());
  std::remove((file.substr(0, file.size() - 4) + ".raw").c_str());
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(voxels));
  state.counters["Mvoxels"] = voxels * 1e-6;
  state.counters["rgb_GB"] = voxels * 3.0 * 1e-9;
  state.counters["divisions"] = divisions;
  state.counters["peak_rss_MB"] = peakRSS / double(1 << 20);
  state.counters["written_GB"] = fileBytes * 1e-9;
  state.counters["Mvoxps"] = benchmark::Counter(voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
} // namespace

BENCHMARK(BM_PipelineGrowth)
  ->ArgNames({ "x", "y", "z", "threads" })
  ->Args({ 64, 64, 64, 1 })
  ->Args({ 128, 128, 128, 1 })
  ->Args({ 256, 256, 128, 1 })
  ->Args({ 256, 256, 256, 1 })
  ->Args({ 512, 512, 128, 1 })
  ->Args({ 512, 512, 256, 1 })
  ->Args({ 64, 64, 64, 2 })
  ->Args({ 128, 128, 128, 2 })
  ->Args({ 256, 256, 128, 2 })
  ->Args({ 256, 256, 256, 2 })
  ->Args({ 512, 512, 128, 2 })
  ->Args({ 512, 512, 256, 2 })
  ->Iterations(1)
  ->Repetitions(3)
  ->UseRealTime()
  ->Unit(benchmark::kMillisecond);

// The Visible Human Male: 2048 x 1216 x 1871 voxels, 128 divisions of about 15 slices each.
BENCHMARK(BM_StreamedScale)
  ->ArgNames({ "x", "y", "z", "divisions" })
  ->Args({ 2048, 1216, 1871, 128 })
  ->Iterations(1)
  ->UseRealTime()
  ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
