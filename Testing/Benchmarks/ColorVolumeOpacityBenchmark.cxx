/*=========================================================================
 *
 *  The opacity stages on the same 256 x 256 x 128 L*u*v* volume (the phantom, converted once):
 *  itk::ColorDistanceGradientFilter against ITK's VectorGradientMagnitudeImageFilter (default
 *  principal-components mode and non-PC mode), itk::GradientDotOpacityFilter in its three modes
 *  and itk::OpacityTransferImageFilter, and the phantom source that feeds them, on 1 and 2
 *  threads, each as a fraction of the bandwidth bound measured in the same run, with the memory
 *  each filter adds at its peak (the kernel's high-water RSS mark, reset before the filter's first
 *  update). SpecimenMask: SpecimenMaskImageFilter on the phantom and on 16 copies of the real
 *  half-slice, against ITK's ConnectedComponentImageFilter on the same voxels.
 *
 *=========================================================================*/
#include "ColorVolumeBenchmarkCommon.h"

#include "itkBinaryThresholdImageFilter.h"
#include "itkColorDistanceGradientFilter.h"
#include "itkConnectedComponentImageFilter.h"
#include "itkEmbeddingMediumCalculator.h"
#include "itkImageFileReader.h"
#include "itkSpecimenMaskImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkImage.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkStreamingImageFilter.h"
#include "itkVectorGradientMagnitudeImageFilter.h"
#include "itksys/SystemTools.hxx"

#include "ColorVolumeHeadStack.h"

#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace
{
using namespace ColorVolumeBenchmark;
constexpr unsigned int Dimension = 3;
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, Dimension>;
using LuvImage = itk::Image<itk::Vector<float, 3>, Dimension>;
using GradientImage = itk::Image<itk::Vector<float, 3>, Dimension>;
using OpacityImage = itk::Image<float, Dimension>;
constexpr unsigned int SizeX = 256, SizeY = 256, SizeZ = 128;
constexpr double Voxels = double(SizeX) * SizeY * SizeZ;

/** Runs \a filter and returns its output, detached from the pipeline (a benchmark's fixed input). */
template <typename TFilter>
typename TFilter::OutputImageType::Pointer
DetachedOutput(TFilter * filter)
{
  filter->Update();
  typename TFilter::OutputImageType::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return out;
}

RGBImage::Pointer
MakeRGB()
{
  auto phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
  phantom->SetSize(RGBImage::SizeType{ { SizeX, SizeY, SizeZ } });
  return DetachedOutput(phantom.GetPointer());
}

const RGBImage *
RGB()
{
  static const auto image = MakeRGB();
  return image.GetPointer();
}

std::map<itk::ProcessObject *, std::vector<itk::ProcessObject::Pointer>> &
Upstream()
{
  static std::map<itk::ProcessObject *, std::vector<itk::ProcessObject::Pointer>> upstream;
  return upstream;
}

/** Forgets the chains of a benchmark's filters when it ends: a filter made later at the same
 * address would otherwise find a chain not its own, modify that instead of itself, and never run. */
struct ForgetChains
{
  std::vector<itk::ProcessObject *> filters;
  ~ForgetChains()
  {
    for (auto * f : filters)
    {
      const auto found = Upstream().find(f);
      if (found == Upstream().end())
      {
        continue;
      }
      for (const auto & inner : found->second) // a streamed chain names its last filter's too
      {
        Upstream().erase(inner.GetPointer());
      }
      Upstream().erase(found);
    }
  }
};

LuvImage::Pointer
MakeLuv()
{
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(RGB());
  return DetachedOutput(luv.GetPointer());
}

const LuvImage *
Luv()
{
  static const auto image = MakeLuv();
  return image.GetPointer();
}

GradientImage::Pointer
MakeGradient()
{
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  gradient->SetInput(Luv());
  return DetachedOutput(gradient.GetPointer());
}

const GradientImage *
Gradient()
{
  static const auto image = MakeGradient();
  return image.GetPointer();
}

OpacityImage::Pointer
MakeOpacity()
{
  auto dot = itk::GradientDotOpacityFilter<GradientImage, OpacityImage>::New();
  dot->SetInput(Gradient());
  return DetachedOutput(dot.GetPointer());
}

/** eq. 18 opacity from 8-bit RGB by the separate filters in sequence (L*u*v*, gradient, dot
 * products, eq. 13): the last one, whose update runs them all. */
itk::ProcessObject::Pointer
MakeSeparateEq18(const RGBImage * rgb = RGB())
{
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  gradient->SetInput(luv->GetOutput());
  auto dot = itk::GradientDotOpacityFilter<GradientImage, OpacityImage>::New();
  dot->SetInput(gradient->GetOutput());
  dot->SetMode(itk::GradientDotOpacityFilterEnums::Mode::WeightedAlignment);
  auto transfer = itk::OpacityTransferImageFilter<OpacityImage>::New();
  transfer->SetInput(dot->GetOutput());
  transfer->SetScale(
    itk::PhotographicTransferFunction::DefaultScale(itk::PhotographicTransferFunction::TransferFunctionEnum::LuvDot18));
  Upstream()[transfer.GetPointer()] = { luv.GetPointer(), gradient.GetPointer(), dot.GetPointer() };
  return transfer.GetPointer();
}

/** eq. 18 opacity from 8-bit RGB by PhotographicOpacityImageFilter (its one pass). */
itk::ProcessObject::Pointer
MakeFusedEq18(const RGBImage * rgb)
{
  auto f = itk::PhotographicOpacityImageFilter<RGBImage, OpacityImage>::New();
  f->SetInput(rgb);
  f->SetTransferFunction(itk::PhotographicTransferFunction::TransferFunctionEnum::LuvDot18);
  return f.GetPointer();
}

/** The inputs of the fused-against-separate pairs: 0 the 256 x 256 x 128 phantom, 1 a phantom
 * as wide and high as a Visible Human frame (2048 x 1216 x 16), 2 the real head stack (vhp-head,
 * cropped to the head; null when the shared data is absent). */
const RGBImage *
PairInput(int which)
{
  if (which == 0)
  {
    return RGB();
  }
  if (which == 1)
  {
    static const auto wide = [] {
      auto phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
      phantom->SetSize(RGBImage::SizeType{ { 2048, 1216, 16 } });
      return DetachedOutput(phantom.GetPointer());
    }();
    return wide.GetPointer();
  }
  static const auto head = [] {
    const std::string folder = std::string(COLORVOL_SHARED_DATA_DIR) + "/vhp-head";
    return itksys::SystemTools::FileExists(folder + "/1020.jpg") ? ColorVolumeTest::ReadHead(folder)
                                                                 : RGBImage::Pointer();
  }();
  return head.GetPointer();
}

/** A measured filter's internal chain: thread counts are set on each and the first one is the
 * one modified, so that every stage runs in each update. */
void
UseThreadsOnChain(itk::ProcessObject * filter, unsigned int threads)
{
  UseThreads(filter, threads);
  for (const auto & f : Upstream()[filter])
  {
    UseThreads(f, threads);
  }
}

void
ModifyChain(itk::ProcessObject * filter)
{
  auto & chain = Upstream()[filter];
  (chain.empty() ? filter : chain.front().GetPointer())->Modified();
  if (filter->GetNameOfClass() == std::string("PhotographicOpacityImageFilter"))
  {
    // Its internal stages keep their outputs: a new input runs them all.
    filter->GetInputs().front()->Modified();
  }
}

/** Each measured filter, built on its input: the name is used by --peak-memory too. */
itk::ProcessObject::Pointer
MakeFilter(const std::string & name)
{
  if (name == "ColorDistanceGradient")
  {
    auto f = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
    f->SetInput(Luv());
    return f.GetPointer();
  }
  if (name == "VectorGradientMagnitude_PC" || name == "VectorGradientMagnitude_NonPC")
  {
    auto f = itk::VectorGradientMagnitudeImageFilter<LuvImage, float, OpacityImage>::New();
    f->SetInput(Luv());
    f->SetUsePrincipleComponents(name == "VectorGradientMagnitude_PC");
    return f.GetPointer();
  }
  if (name.rfind("GradientDot_", 0) == 0)
  {
    using Mode = itk::GradientDotOpacityFilterEnums::Mode;
    auto f = itk::GradientDotOpacityFilter<GradientImage, OpacityImage>::New();
    f->SetInput(Gradient());
    const std::string mode = name.substr(12);
    f->SetMode(mode == "AngularDifference"           ? Mode::AngularDifference
               : mode == "WeightedAngularDifference" ? Mode::WeightedAngularDifference
                                                     : Mode::WeightedAlignment);
    return f.GetPointer();
  }
  if (name == "PhotographicPhantom")
  {
    auto f = itk::PhotographicPhantomImageSource<RGBImage>::New();
    f->SetSize(RGBImage::SizeType{ { SizeX, SizeY, SizeZ } });
    return f.GetPointer();
  }
  if (name == "PhotographicOpacity_LuvDot18")
  {
    return MakeFusedEq18(RGB());
  }
  if (name == "SeparateFilters_LuvDot18")
  {
    return MakeSeparateEq18();
  }
  if (name.rfind("StreamedFilters_LuvDot18/", 0) == 0)
  {
    auto last = MakeSeparateEq18();
    auto stream = itk::StreamingImageFilter<OpacityImage, OpacityImage>::New();
    stream->SetInput(static_cast<itk::ImageSource<OpacityImage> *>(last.GetPointer())->GetOutput());
    stream->SetNumberOfStreamDivisions(std::stoi(name.substr(25)));
    auto chain = Upstream()[last.GetPointer()];
    chain.push_back(last);
    Upstream()[stream.GetPointer()] = chain;
    return stream.GetPointer();
  }
  if (name == "OpacityTransfer")
  {
    static const auto opacity = MakeOpacity();
    auto f = itk::OpacityTransferImageFilter<OpacityImage>::New();
    f->SetInput(opacity);
    f->SetScale(0.02);
    f->SetExponent(1.5);
    return f.GetPointer();
  }
  return nullptr;
}

/** Bytes in + out per voxel of each filter. */
double
BytesPerVoxel(const std::string & name)
{
  if (name == "ColorDistanceGradient")
  {
    return 12 + 12;
  }
  if (name.rfind("VectorGradientMagnitude", 0) == 0)
  {
    return 12 + 4;
  }
  if (name.rfind("GradientDot_", 0) == 0)
  {
    return 12 + 4;
  }
  if (name == "PhotographicPhantom")
  {
    return 3 + 1; // writes RGB and the label
  }
  if (name.find("LuvDot18") != std::string::npos)
  {
    return 3 + 4; // reads RGB, writes the opacity
  }
  return 4 + 4;
}

void
BM_Filter(benchmark::State & state, const std::string & name)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  auto filter = MakeFilter(name);
  const ForgetChains forget{ { filter.GetPointer() } };
  UseThreadsOnChain(filter, threads);
  filter->UpdateOutputInformation(); // the inputs exist: the first update's peak is the filter's
  const double peak = PeakMemoryOf([&] { filter->Update(); });
  for (auto _ : state)
  {
    ModifyChain(filter);
    filter->Update();
  }
  SetThroughputCounters(state, Voxels, BytesPerVoxel(name), threads);
  state.counters["peak_MB"] = peak / double(1 << 20);
}

/** Updates \a a and \a b in turn (each with its chain modified) once per iteration; the summed
 * seconds of each. Paired so that a slow phase of this VM falls on both. */
std::pair<double, double>
PairedSeconds(benchmark::State & state, itk::ProcessObject * a, itk::ProcessObject * b)
{
  double aSeconds = 0.0, bSeconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    ModifyChain(a);
    a->Update();
    const auto t1 = std::chrono::steady_clock::now();
    ModifyChain(b);
    b->Update();
    const auto t2 = std::chrono::steady_clock::now();
    aSeconds += std::chrono::duration<double>(t1 - t0).count();
    bSeconds += std::chrono::duration<double>(t2 - t1).count();
  }
  return { aSeconds, bSeconds };
}

/** The 2-thread speed-up of \a name, frame by frame: the filter on one thread and a second one on
 * two threads update in turn, and the ratio of the two sums is reported (speedup). Two separate
 * benchmarks' medians can fall into different phases of this VM (20-30 % apart). */
void
BM_SpeedUp(benchmark::State & state, const std::string & name)
{
  auto one = MakeFilter(name), two = MakeFilter(name);
  const ForgetChains forget{ { one.GetPointer(), two.GetPointer() } };
  UseThreadsOnChain(one, 1);
  UseThreadsOnChain(two, 2);
  one->Update();
  two->Update();
  const auto [oneSeconds, twoSeconds] = PairedSeconds(state, one, two);
  state.counters["speedup"] = twoSeconds > 0.0 ? oneSeconds / twoSeconds : 0.0;
}

/** The one-pass eq. 18 opacity against the separate filters in sequence on \a threads, update by
 * update in turn: the ratio of their summed times (separate_over_fused, above 1 when the one pass
 * is faster), paired so that a slow phase of this VM falls on both. */
void
BM_FusedOverSeparate(benchmark::State & state)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(1));
  const RGBImage * rgb = PairInput(int(state.range(0)));
  if (rgb == nullptr)
  {
    state.SkipWithError("vhp-head not found under COLORVOL_SHARED_DATA_DIR");
    return;
  }
  auto fused = MakeFusedEq18(rgb), separate = MakeSeparateEq18(rgb);
  const ForgetChains forget{ { fused.GetPointer(), separate.GetPointer() } };
  UseThreadsOnChain(fused, threads);
  UseThreadsOnChain(separate, threads);
  fused->Update();
  separate->Update();
  const auto [fusedSeconds, separateSeconds] = PairedSeconds(state, fused, separate);
  state.counters["separate_over_fused"] = fusedSeconds > 0.0 ? separateSeconds / fusedSeconds : 0.0;
  const double voxels = double(rgb->GetLargestPossibleRegion().GetNumberOfPixels());
  state.counters["fused_Mvoxps"] = fusedSeconds > 0.0 ? voxels * double(state.iterations()) / fusedSeconds / 1e6 : 0.0;
  state.counters["separate_Mvoxps"] =
    separateSeconds > 0.0 ? voxels * double(state.iterations()) / separateSeconds / 1e6 : 0.0;
}

/** The specimen mask's input: the phantom (0) or 16 copies of the real half-slice (1, null without
 * the shared data). */
const RGBImage *
MaskInput(int which)
{
  if (which == 0)
  {
    return RGB();
  }
  static const auto gel = []() -> RGBImage::Pointer {
    const std::string path = std::string(COLORVOL_SHARED_DATA_DIR) + "/vhf-gel/avf1432a_left.png";
    if (!itksys::SystemTools::FileExists(path))
    {
      return nullptr;
    }
    using Slice = itk::Image<itk::RGBPixel<unsigned char>, 2>;
    auto reader = itk::ImageFileReader<Slice>::New();
    reader->SetFileName(path);
    reader->Update();
    const Slice * slice = reader->GetOutput();
    const auto size = slice->GetLargestPossibleRegion().GetSize();
    auto stack = RGBImage::New();
    stack->SetRegions(RGBImage::SizeType{ { size[0], size[1], 16 } });
    stack->Allocate();
    const size_t n = size_t(size[0]) * size_t(size[1]);
    for (size_t z = 0; z < 16; ++z)
    {
      std::copy(slice->GetBufferPointer(), slice->GetBufferPointer() + n, stack->GetBufferPointer() + z * n);
    }
    return stack;
  }();
  return gel.GetPointer();
}

/** SpecimenMaskImageFilter (the medium found once beforehand) against ITK's 3-D
 * ConnectedComponentImageFilter of the same voxels' non-medium mask, update by update in turn:
 * mask_over_components is the ratio of their times (the whole mask costs that many labellings). */
void
BM_SpecimenMask(benchmark::State & state)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(1));
  const RGBImage * rgb = MaskInput(int(state.range(0)));
  if (rgb == nullptr)
  {
    state.SkipWithError("vhf-gel not found under COLORVOL_SHARED_DATA_DIR");
    return;
  }
  using MaskImage = itk::Image<unsigned char, Dimension>;
  auto calculator = itk::EmbeddingMediumCalculator<RGBImage>::New();
  calculator->SetImage(rgb);
  calculator->Compute();
  const auto model = std::make_shared<const itk::EmbeddingMediumModel>(calculator->GetModel());
  auto mask = itk::SpecimenMaskImageFilter<RGBImage, MaskImage>::New();
  mask->SetInput(rgb);
  mask->SetMediumModel(model);
  // The peer's input: the voxels the mask keeps, as a binary image (a fixed input).
  mask->Update();
  auto binary = itk::BinaryThresholdImageFilter<MaskImage, MaskImage>::New();
  binary->SetInput(mask->GetOutput());
  binary->SetLowerThreshold(1);
  const auto kept = DetachedOutput(binary.GetPointer());
  auto components = itk::ConnectedComponentImageFilter<MaskImage, itk::Image<uint32_t, Dimension>>::New();
  components->SetInput(kept);
  const ForgetChains forget{ { mask.GetPointer(), components.GetPointer() } };
  UseThreadsOnChain(mask, threads);
  UseThreadsOnChain(components, threads);
  components->Update();
  const auto [maskSeconds, componentSeconds] = PairedSeconds(state, mask, components);
  const double voxels = double(rgb->GetLargestPossibleRegion().GetNumberOfPixels());
  state.counters["mask_Mvoxps"] = maskSeconds > 0.0 ? voxels * double(state.iterations()) / maskSeconds / 1e6 : 0.0;
  state.counters["mask_over_components"] = componentSeconds > 0.0 ? maskSeconds / componentSeconds : 0.0;
}

} // namespace

int
main(int argc, char ** argv)
{
  for (const char * name : { "ColorDistanceGradient",
                             "VectorGradientMagnitude_NonPC",
                             "VectorGradientMagnitude_PC",
                             "GradientDot_AngularDifference",
                             "GradientDot_WeightedAngularDifference",
                             "GradientDot_WeightedAlignment",
                             "OpacityTransfer",
                             "PhotographicPhantom",
                             "PhotographicOpacity_LuvDot18",
                             "SeparateFilters_LuvDot18",
                             "StreamedFilters_LuvDot18/16" })
  {
    benchmark::RegisterBenchmark(name, BM_Filter, std::string(name))
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  }
  for (const char * name : { "ColorDistanceGradient", "GradientDot_WeightedAlignment", "PhotographicOpacity_LuvDot18" })
  {
    benchmark::RegisterBenchmark((std::string("SpeedUp/") + name).c_str(), BM_SpeedUp, std::string(name))
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("FusedOverSeparate/LuvDot18", BM_FusedOverSeparate)
    ->ArgNames({ "input", "threads" })
    ->ArgsProduct({ { 0, 1, 2 }, { 1, 2 } })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("SpecimenMask", BM_SpecimenMask)
    ->ArgNames({ "input", "threads" })
    ->ArgsProduct({ { 0, 1 }, { 1, 2 } })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
  RegisterBandwidthBenchmarks();
  return ColorVolumeBenchmark::RunBenchmarks(argc, argv);
}
