/*=========================================================================
 *
 *  The whole opacity pipeline (phantom source -> RGBToLuv -> ColorDistanceGradient ->
 *  GradientDotOpacity (eq. 18) -> OpacityTransfer):
 *  - Growth: time and peak memory against volume size, 64^3 ... 512 x 512 x 256, in memory on
 *    1 and 2 threads.
 *  - Scale: a streamed run on a volume the size of the Visible Human Male (2048 x 1216 x 1871,
 *    14 GB of RGB), the 8-bit opacity written to a MetaImage with N stream divisions; wall time
 *    and peak RSS. Only what each division needs is ever in memory.
 *  - BrickedRender: slices to picture in bricks, as `colorvol render phantom:WxHxD --tf luv-dot18`
 *    does (shading on, 1024^2, 2 GiB budget, two threads): the phantom at a quarter, half and all
 *    of the Visible Male's 1871 slices from the left and from the top (time linear in voxels),
 *    a crop of 1/64 of the volume, and a 64^2 rendering; wall time, peak RSS, bricks built and
 *    the bytes per voxel held.
 *  - StackFrames: a 2048 x 1216 x 64 stack of JPEG slices made from the phantom: the time to the
 *    first 512^2 image from the top (the reader, opacity and caster made anew), then each later
 *    frame at a new view once the bricks are cached.
 *
 *=========================================================================*/
#include "ColorVolumeBenchmarkCommon.h"

#include "itkBorderColorCalculator.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkExtractImageFilter.h"
#include "itkImageFileChecks.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkSliceStackImageReader.h"

#include "itkColorDistanceGradientFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkImage.h"
#include "itkImageFileWriter.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRGBToLuvImageFilter.h"

#include <cmath>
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
using Caster = itk::ColorVolumeRayCastImageFilter<RGBImage, OpacityImage>;
using PhotographicOpacity = itk::PhotographicOpacityImageFilter<RGBImage, OpacityImage>;

/** What `colorvol render IN --tf luv-dot18` builds on the streamed input \a image: the eq. 18
 * opacity with the border color suppressed, pulled by a caster with shading on. */
struct RenderPipeline
{
  PhotographicOpacity::Pointer opacity;
  Caster::Pointer caster;
};

RenderPipeline
MakeRenderPipeline(RGBImage * image, Caster::ViewEnum view, unsigned int size, itk::SizeValueType budget)
{
  RenderPipeline r;
  auto border = itk::BorderColorCalculator<RGBImage>::New();
  border->SetImage(image);
  border->Compute();
  r.opacity = PhotographicOpacity::New();
  r.opacity->SetInput(image);
  r.opacity->SetTransferFunction(itk::PhotographicTransferFunctionEnums::TransferFunction::LuvDot18);
  r.opacity->SetScale(itk::PhotographicTransferFunction::DefaultScale(
    itk::PhotographicTransferFunctionEnums::TransferFunction::LuvDot18));
  r.opacity->SetSuppressBackground(true);
  r.opacity->SetBackgroundRGB(border->GetBorderColor());
  r.caster = Caster::New();
  r.caster->SetColorImage(image);
  r.caster->SetOpacityImage(r.opacity->GetOutput());
  r.caster->SetView(view);
  r.caster->SetOutputSize({ { size, size } });
  r.caster->SetShading(true);
  r.caster->SetMemoryBudget(budget);
  return r;
}

void
SetRenderCounters(benchmark::State & state, const Caster * caster, double voxels, double peakRSS)
{
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(voxels));
  state.counters["Mvoxels"] = voxels * 1e-6;
  state.counters["peak_rss_MB"] = peakRSS / double(1 << 20);
  state.counters["bricks_built"] = double(caster->GetNumberOfBrickBuilds());
  state.counters["bricks"] = double(caster->GetNumberOfBricks());
  state.counters["brick_size"] = double(caster->GetBrickSizeUsed());
  state.counters["records_MB"] = double(caster->GetPeakRecordBytes()) / double(1 << 20);
  state.counters["records_bytes_per_voxel"] = double(caster->GetPeakRecordBytes()) / voxels;
  state.counters["rss_bytes_per_voxel"] = peakRSS / voxels;
  state.counters["Mvoxps"] = benchmark::Counter(voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

/** phantom:WxHxD --spacing 0.33,0.33,1 rendered in bricks: view (0 left, 1 superior), output
 * size, and a crop of 1/crop of every axis's extent (1: none) at the volume's centre. */
void
BM_BrickedRender(benchmark::State & state)
{
  const RGBImage::SizeType size = {
    { itk::SizeValueType(state.range(0)), itk::SizeValueType(state.range(1)), itk::SizeValueType(state.range(2)) }
  };
  const auto view = state.range(3) == 0 ? Caster::ViewEnum::Left : Caster::ViewEnum::Superior;
  const auto pixels = static_cast<unsigned int>(state.range(4));
  const auto crop = static_cast<itk::SizeValueType>(state.range(5));
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(2);
  double voxels = double(size[0]) * double(size[1]) * double(size[2]);
  double peakRSS = 0;
  Caster::Pointer last;
  for (auto _ : state)
  {
    malloc_trim(0);
    ResetPeakRSS();
    auto phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
    phantom->SetSize(size);
    const double spacing[3] = { 0.33, 0.33, 1.0 };
    phantom->SetSpacing(spacing);
    RenderPipeline r = MakeRenderPipeline(phantom->GetOutput(), view, pixels, itk::SizeValueType(2) << 30);
    if (crop > 1)
    {
      RGBImage::RegionType box;
      for (unsigned int k = 0; k < 3; ++k)
      {
        box.SetSize(k, size[k] / crop);
        box.SetIndex(k, itk::IndexValueType((size[k] - box.GetSize(k)) / 2));
      }
      r.caster->SetCropRegion(box);
      voxels = double(box.GetNumberOfPixels());
    }
    r.caster->Update();
    peakRSS = std::max(peakRSS, HighWaterRSSBytes());
    last = r.caster;
  }
  SetRenderCounters(state, last, voxels, peakRSS);
  state.counters["view"] = double(state.range(3));
  state.counters["pixels"] = double(pixels) * pixels;
}

/** A 2048 x 1216 x 64 stack of JPEG slices of the phantom (0.33 x 0.33 x 1 mm), made once. */
std::string
JPEGStack()
{
  // Removed when the program ends.
  static struct Folder
  {
    std::string path;
    ~Folder()
    {
      if (!path.empty())
      {
        std::system(("rm -rf '" + path + "'").c_str());
      }
    }
  } made;
  std::string & folder = made.path;
  if (!folder.empty())
  {
    return folder;
  }
  folder = ScratchFolder() + "/colorvol-jpeg-stack-" + std::to_string(getpid());
  std::system(("mkdir -p '" + folder + "'").c_str());
  itk::ImageFileChecks::PreferOpenImageIOForPNGAndJPEG();
  using Slice = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  auto phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
  phantom->SetSize({ { 2048, 1216, 64 } });
  for (itk::IndexValueType z = 0; z < 64; ++z)
  {
    RGBImage::RegionType slice({ { 0, 0, z } }, { { 2048, 1216, 0 } });
    auto extract = itk::ExtractImageFilter<RGBImage, Slice>::New();
    extract->SetInput(phantom->GetOutput());
    extract->SetExtractionRegion(slice);
    extract->SetDirectionCollapseToSubmatrix();
    auto writer = itk::ImageFileWriter<Slice>::New();
    writer->SetInput(extract->GetOutput());
    char name[32];
    std::snprintf(name, sizeof(name), "/s%03ld.jpg", long(z));
    writer->SetFileName(folder + name);
    writer->Update();
  }
  return folder;
}

/** The bytes of decoded slices `colorvol render` keeps for the stack within \a budget: half the
 * budget at most, no more than the stack's slices occupy. */
itk::SizeValueType
StackCacheBytes(itk::SizeValueType budget)
{
  const RGBImage::RegionType stack(RGBImage::SizeType{ { 2048, 1216, 64 } });
  return std::min<itk::SizeValueType>(budget / 2, itk::SliceStackImageReader<RGBImage>::CacheBytesOf(stack));
}

/** The stack read as `colorvol render STACK --spacing 0.33,0.33,1 --memory-budget B` reads it:
 * streamed, its decoded slices kept within StackCacheBytes(B) (the caster gets the rest). */
itk::SliceStackImageReader<RGBImage>::Pointer
StackReader(itk::SizeValueType budget)
{
  auto reader = itk::SliceStackImageReader<RGBImage>::New();
  reader->SetPattern(JPEGStack());
  itk::SliceStackImageReader<RGBImage>::SpacingType spacing;
  spacing[0] = 0.33;
  spacing[1] = 0.33;
  spacing[2] = 1.0;
  reader->SetOutputSpacing(spacing);
  reader->SetSliceCacheBytes(StackCacheBytes(budget));
  return reader;
}

/** The first 512^2 frame of the JPEG stack from the top: headers, decoding, opacity and rays. */
void
BM_StackFirstFrame(benchmark::State & state)
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(2);
  const itk::SizeValueType budget = itk::SizeValueType(state.range(0)) << 20; // --memory-budget, MiB
  JPEGStack();
  double peakRSS = 0;
  Caster::Pointer last;
  itk::SizeValueType decodes = 0;
  for (auto _ : state)
  {
    malloc_trim(0);
    ResetPeakRSS();
    auto reader = StackReader(budget);
    reader->UpdateOutputInformation();
    RenderPipeline r =
      MakeRenderPipeline(reader->GetOutput(), Caster::ViewEnum::Superior, 512, budget - StackCacheBytes(budget));
    r.caster->SetBrickSize(64);
    r.caster->Update();
    peakRSS = std::max(peakRSS, HighWaterRSSBytes());
    decodes = reader->GetNumberOfSliceDecodes();
    last = r.caster;
  }
  SetRenderCounters(state, last, 2048.0 * 1216.0 * 64.0, peakRSS);
  state.counters["slice_decodes"] = double(decodes);
}

/** Later 512^2 frames of the JPEG stack, each at a new view (the camera turned by 7 degrees about
 * the slice axis and tilted 25 degrees from the top), the bricks cached by the first. */
void
BM_StackLaterFrames(benchmark::State & state)
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(2);
  const itk::SizeValueType budget = itk::SizeValueType(state.range(0)) << 20; // --memory-budget, MiB
  auto reader = StackReader(budget);
  reader->UpdateOutputInformation();
  RenderPipeline r =
    MakeRenderPipeline(reader->GetOutput(), Caster::ViewEnum::Superior, 512, budget - StackCacheBytes(budget));
  r.caster->SetBrickSize(64);
  r.caster->Update();
  const itk::SizeValueType firstBuilds = r.caster->GetNumberOfBrickBuilds();
  itk::SizeValueType builds = 0;
  int frame = 0;
  for (auto _ : state)
  {
    ++frame;
    const double a = 7.0 * frame * 3.14159265358979 / 180.0, tilt = 25.0 * 3.14159265358979 / 180.0;
    const double d[3] = { std::sin(tilt) * std::cos(a), std::sin(tilt) * std::sin(a), -std::cos(tilt) };
    r.caster->SetViewDirection(itk::Vector<double, 3>(d));
    r.caster->SetViewUp(itk::Vector<double, 3>(std::vector<double>{ 0, -1, 0 }.data()));
    r.caster->Update();
    builds += r.caster->GetNumberOfBrickBuilds();
  }
  SetRenderCounters(state, r.caster, 2048.0 * 1216.0 * 64.0, HighWaterRSSBytes());
  state.counters["first_frame_builds"] = double(firstBuilds);
  state.counters["builds_per_later_frame"] = double(builds) / double(state.iterations());
  state.counters["slice_decodes"] = double(reader->GetNumberOfSliceDecodes());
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

// The Visible Male's size at a quarter, half and all of its slices, from the left and the top;
// then a crop of 1/4 of every axis (1/64 of the volume) and a 64^2 rendering, from the left.
BENCHMARK(BM_BrickedRender)
  ->ArgNames({ "x", "y", "z", "view", "pixels", "crop" })
  ->Args({ 2048, 1216, 468, 0, 1024, 1 })
  ->Args({ 2048, 1216, 935, 0, 1024, 1 })
  ->Args({ 2048, 1216, 1871, 0, 1024, 1 })
  ->Args({ 2048, 1216, 468, 1, 1024, 1 })
  ->Args({ 2048, 1216, 935, 1, 1024, 1 })
  ->Args({ 2048, 1216, 1871, 1, 1024, 1 })
  ->Args({ 2048, 1216, 1871, 0, 1024, 4 })
  ->Args({ 2048, 1216, 1871, 0, 64, 1 })
  ->Iterations(1)
  ->UseRealTime()
  ->Unit(benchmark::kSecond);

// Budgets of 2 GiB (a slab's worth of records: later frames rebuild what was evicted) and 4 GiB
// (every brick's shaded records, 16 bytes per voxel, stay: later frames build none).
BENCHMARK(BM_StackFirstFrame)
  ->ArgName("budget_MiB")
  ->Arg(2048)
  ->Arg(4096)
  ->Iterations(1)
  ->Repetitions(3)
  ->UseRealTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StackLaterFrames)
  ->ArgName("budget_MiB")
  ->Arg(2048)
  ->Arg(4096)
  ->Iterations(10)
  ->Repetitions(3)
  ->UseRealTime()
  ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
