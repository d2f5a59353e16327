/*=========================================================================
 *
 *  RGB -> L*u*v*: itk::RGBToLuvImageFilter (8-bit and float input, float and double output) on 1
 *  and 2 threads against the memory-bandwidth bound measured in the same run, against OpenCV's
 *  cv::cvtColor(COLOR_RGB2Luv) on 8-bit and on float input, and the fast cube root against
 *  libm's; float input on the real head stack too. Every conversion reports its max and mean dE*uv against an exact
 *double reference on the same voxels, so speed is always read beside error.
 *
 *=========================================================================*/
#include "ColorVolumeBenchmarkCommon.h"
#include "ColorVolumeHeadStack.h"

#include "itkImage.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvImageFilter.h"
#include "itksys/SystemTools.hxx"

#ifdef COLORVOL_HAVE_OPENCV
#  include <opencv2/core.hpp>
#  include <opencv2/imgproc.hpp>
#endif

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>

namespace
{
using namespace ColorVolumeBenchmark;
using RGB8 = itk::RGBPixel<unsigned char>;
using RGBF = itk::RGBPixel<float>;
using LuvF = itk::Vector<float, 3>;
using LuvD = itk::Vector<double, 3>;
constexpr unsigned int Dimension = 3;
// 256 x 256 x 128 = 8 Mvoxel: 24 MB of 8-bit RGB in, 96 MB of float L*u*v* out.
constexpr unsigned int SizeX = 256, SizeY = 256, SizeZ = 128;
constexpr size_t Voxels = size_t(SizeX) * SizeY * SizeZ;

template <typename TPixel>
typename itk::Image<TPixel, Dimension>::Pointer
RandomImage()
{
  auto image = itk::Image<TPixel, Dimension>::New();
  typename itk::Image<TPixel, Dimension>::SizeType size = { { SizeX, SizeY, SizeZ } };
  image->SetRegions(size);
  image->Allocate();
  std::mt19937 rng(1);
  TPixel * p = image->GetBufferPointer();
  for (size_t i = 0; i < Voxels; ++i)
  {
    const uint32_t r = rng();
    for (unsigned int c = 0; c < 3; ++c)
    {
      const unsigned int code = (r >> (8 * c)) & 255;
      if constexpr (std::is_integral<typename TPixel::ComponentType>::value)
      {
        p[i][c] = static_cast<typename TPixel::ComponentType>(code);
      }
      else
      {
        p[i][c] = static_cast<float>(code) / 255.0f; // float input carries the same colors
      }
    }
  }
  return image;
}

const itk::Image<RGB8, Dimension> *
Input8()
{
  static const auto image = RandomImage<RGB8>();
  return image.GetPointer();
}

/** max and mean dE*uv of \a luv (3 components per voxel, any layout via \a at) against the exact
 * double conversion of the \a voxels 8-bit colors \a in (Input8() by default), on every 7th voxel. */
template <typename F>
void
SetErrorCounters(benchmark::State & state, F && at, const RGB8 * in = nullptr, size_t voxels = Voxels)
{
  const itk::ColorProfile p = itk::ColorProfile::SRGB();
  in = in != nullptr ? in : Input8()->GetBufferPointer();
  double worst = 0, sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < voxels; i += 7)
  {
    const double rgb[3] = { p.ToLinear(in[i][0] / 255.0), p.ToLinear(in[i][1] / 255.0), p.ToLinear(in[i][2] / 255.0) };
    double luv[3];
    p.LinearRGBToLuv(rgb, luv);
    double got[3];
    at(i, got);
    const double d0 = got[0] - luv[0], d1 = got[1] - luv[1], d2 = got[2] - luv[2];
    const double e = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    worst = std::max(worst, e);
    sum += e;
    ++count;
  }
  state.counters["maxDeltaE"] = worst;
  state.counters["meanDeltaE"] = sum / double(count);
}

template <typename TInPixel, typename TOutPixel>
void
BM_RGBToLuvImageFilter(benchmark::State & state)
{
  using InImage = itk::Image<TInPixel, Dimension>;
  using OutImage = itk::Image<TOutPixel, Dimension>;
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  typename InImage::Pointer input;
  if constexpr (std::is_same<TInPixel, RGB8>::value)
  {
    input = const_cast<InImage *>(Input8());
  }
  else
  {
    input = RandomImage<TInPixel>();
  }
  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(input);
  UseThreads(filter, threads);
  filter->Update(); // allocate once: the iterations measure the conversion
  for (auto _ : state)
  {
    filter->Modified();
    filter->Update();
    benchmark::DoNotOptimize(filter->GetOutput()->GetBufferPointer());
  }
  SetThroughputCounters(state, double(Voxels), double(sizeof(TInPixel) + sizeof(TOutPixel)), threads);
  const TOutPixel * out = filter->GetOutput()->GetBufferPointer();
  SetErrorCounters(state, [out](size_t i, double * luv) {
    for (unsigned int c = 0; c < 3; ++c)
    {
      luv[c] = double(out[i][c]);
    }
  });
}

/** The real head stack (ColorVolumeTest::ReadHead, cropped to the head), repeated along z up to at
 * least 256 x 256 x 128 voxels so that it does not fit the caches: its 8-bit colors (null without
 * the shared data). */
const itk::Image<RGB8, Dimension> *
HeadTiled8()
{
  static const auto image = []() -> itk::Image<RGB8, Dimension>::Pointer {
    const std::string folder = std::string(COLORVOL_SHARED_DATA_DIR) + "/vhp-head";
    if (!itksys::SystemTools::FileExists(folder + "/1020.jpg"))
    {
      return nullptr;
    }
    const auto head = ColorVolumeTest::ReadHead(folder);
    const auto size = head->GetLargestPossibleRegion().GetSize();
    const size_t slice = size_t(size[0]) * size[1];
    const size_t copies = (Voxels + slice * size[2] - 1) / (slice * size[2]);
    auto tiled = itk::Image<RGB8, Dimension>::New();
    tiled->SetRegions(itk::Image<RGB8, Dimension>::SizeType{ { size[0], size[1], size[2] * copies } });
    tiled->Allocate();
    for (size_t c = 0; c < copies; ++c)
    {
      std::copy(head->GetBufferPointer(),
                head->GetBufferPointer() + slice * size[2],
                tiled->GetBufferPointer() + c * slice * size[2]);
    }
    return tiled;
  }();
  return image.GetPointer();
}

/** Float RGB -> float L*u*v* on real tissue: HeadTiled8() as float (code / 255), as
 * BM_RGBToLuvImageFilter<RGBF, LuvF> measures the random colors. */
void
BM_RGBToLuvImageFilter_HeadFloat(benchmark::State & state)
{
  using InImage = itk::Image<RGBF, Dimension>;
  using OutImage = itk::Image<LuvF, Dimension>;
  const auto * head8 = HeadTiled8();
  if (head8 == nullptr)
  {
    state.SkipWithError("vhp-head not found under COLORVOL_SHARED_DATA_DIR");
    return;
  }
  const size_t voxels = head8->GetLargestPossibleRegion().GetNumberOfPixels();
  auto input = InImage::New();
  input->SetRegions(head8->GetLargestPossibleRegion());
  input->Allocate();
  for (size_t i = 0; i < voxels; ++i)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      input->GetBufferPointer()[i][c] = static_cast<float>(head8->GetBufferPointer()[i][c]) / 255.0f;
    }
  }
  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(input);
  UseThreads(filter, static_cast<unsigned int>(state.range(0)));
  filter->Update();
  for (auto _ : state)
  {
    filter->Modified();
    filter->Update();
    benchmark::DoNotOptimize(filter->GetOutput()->GetBufferPointer());
  }
  SetThroughputCounters(
    state, double(voxels), double(sizeof(RGBF) + sizeof(LuvF)), static_cast<unsigned int>(state.range(0)));
  const LuvF * out = filter->GetOutput()->GetBufferPointer();
  SetErrorCounters(
    state,
    [out](size_t i, double * luv) {
      for (unsigned int c = 0; c < 3; ++c)
      {
        luv[c] = double(out[i][c]);
      }
    },
    head8->GetBufferPointer(),
    voxels);
  state.counters["voxels"] = double(voxels);
}

/** Functor::RGBToLuv<RGB8, LuvF>::Convert (streaming stores) on one thread with the dispatch capped at one level
 * (0 baseline, 1 AVX2, 2 AVX-512 without VBMI, 3 AVX-512 with VBMI, the default where the CPU
 * has it): what each instruction-set level gives, in the same run. */
void
BM_RGBToLuv_u8ToFloat_Level(benchmark::State & state)
{
  namespace M = itk::ColorVolumeMath;
  const bool vbmi = state.range(0) == 3;
  const auto level = static_cast<M::InstructionSet>(std::min<int64_t>(state.range(0), 2));
  if (static_cast<int>(level) > static_cast<int>(M::GetSupportedInstructionSet()) || (vbmi && !M::UseAVX512VBMI()))
  {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  itk::Functor::RGBToLuv<RGB8, LuvF> functor;
  functor.SetStreamingStores(true); // as the filter for this 96 MB output
  std::vector<LuvF> out(Voxels);
  const RGB8 * in = Input8()->GetBufferPointer();
  M::SetInstructionSetLimit(level);
  M::SetAVX512VBMIAllowed(vbmi);
  for (auto _ : state)
  {
    functor.Convert(in, out.data(), Voxels);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  M::SetInstructionSetLimit(M::InstructionSet::AVX512);
  M::SetAVX512VBMIAllowed(true);
  state.SetLabel(std::string(M::InstructionSetName(level)) + (vbmi ? " VBMI" : ""));
  SetThroughputCounters(state, double(Voxels), double(sizeof(RGB8) + sizeof(LuvF)), 1);
  SetErrorCounters(state, [&out](size_t i, double * luv) {
    for (unsigned int c = 0; c < 3; ++c)
    {
      luv[c] = double(out[i][c]);
    }
  });
}

/** The same conversion loop as Functor::RGBToLuv's with libm's cube root: the peer that shows
 * what ColorVolumeMath::FastCbrt buys. */
void
BM_RGBToLuv_StdCbrtLoop(benchmark::State & state)
{
  const itk::ColorProfile p = itk::ColorProfile::SRGB();
  std::vector<float> table(256);
  for (int i = 0; i < 256; ++i)
  {
    table[i] = static_cast<float>(p.ToLinear(i / 255.0));
  }
  const auto & m = p.GetRGBToXYZMatrix();
  const float un = static_cast<float>(p.GetWhiteUPrime()), vn = static_cast<float>(p.GetWhiteVPrime());
  std::vector<LuvF> out(Voxels);
  const RGB8 * in = Input8()->GetBufferPointer();
  for (auto _ : state)
  {
    for (size_t i = 0; i < Voxels; ++i)
    {
      const float R = table[in[i][0]], G = table[in[i][1]], B = table[in[i][2]];
      const float X = float(m(0, 0)) * R + float(m(0, 1)) * G + float(m(0, 2)) * B;
      const float Y = float(m(1, 0)) * R + float(m(1, 1)) * G + float(m(1, 2)) * B;
      const float Z = float(m(2, 0)) * R + float(m(2, 1)) * G + float(m(2, 2)) * B;
      const float L = Y > 216.0f / 24389.0f ? 116.0f * std::cbrt(Y) - 16.0f : 24389.0f / 27.0f * Y;
      const float d = X + 15.0f * Y + 3.0f * Z;
      out[i][0] = L;
      out[i][1] = d != 0.0f ? 13.0f * L * (4.0f * X / d - un) : 0.0f;
      out[i][2] = d != 0.0f ? 13.0f * L * (9.0f * Y / d - vn) : 0.0f;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  SetThroughputCounters(state, double(Voxels), double(sizeof(RGB8) + sizeof(LuvF)), 1);
  SetErrorCounters(state, [&out](size_t i, double * luv) {
    for (unsigned int c = 0; c < 3; ++c)
    {
      luv[c] = double(out[i][c]);
    }
  });
}

#ifdef COLORVOL_HAVE_OPENCV
cv::Mat
InputMat8()
{
  // The same voxels as Input8(), as one (256*128) x 256 three-channel image, without a copy.
  return cv::Mat(int(SizeY * SizeZ), int(SizeX), CV_8UC3, const_cast<RGB8 *>(Input8()->GetBufferPointer()));
}

/** OpenCV on 8-bit input: 8-bit output, L*255/100, u*354/255 - 134... quantised. */
void
BM_OpenCV_RGB2Luv_8bit(benchmark::State & state)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  cv::setNumThreads(int(threads));
  const cv::Mat in = InputMat8();
  cv::Mat out;
  cv::cvtColor(in, out, cv::COLOR_RGB2Luv);
  for (auto _ : state)
  {
    cv::cvtColor(in, out, cv::COLOR_RGB2Luv);
    benchmark::DoNotOptimize(out.data);
  }
  SetThroughputCounters(state, double(Voxels), 3.0 + 3.0, threads);
  const unsigned char * o = out.ptr<unsigned char>();
  SetErrorCounters(state, [o](size_t i, double * luv) {
    // OpenCV's documented 8-bit scaling: L = L*255/100, u = (u + 134) 255/354, v = (v + 140) 255/262.
    luv[0] = o[3 * i] * 100.0 / 255.0;
    luv[1] = o[3 * i + 1] * 354.0 / 255.0 - 134.0;
    luv[2] = o[3 * i + 2] * 262.0 / 255.0 - 140.0;
  });
}

/** OpenCV's float path from 8-bit data, as a user would write it: convertTo(CV_32F, 1/255), then
 * cvtColor (float L*u*v* out). The task is the same as BM_RGBToLuvImageFilter<RGB8, LuvF>. */
void
BM_OpenCV_RGB2Luv_8bitToFloat(benchmark::State & state)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  cv::setNumThreads(int(threads));
  const cv::Mat in = InputMat8();
  cv::Mat f, out;
  in.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, out, cv::COLOR_RGB2Luv);
  for (auto _ : state)
  {
    in.convertTo(f, CV_32F, 1.0 / 255.0);
    cv::cvtColor(f, out, cv::COLOR_RGB2Luv);
    benchmark::DoNotOptimize(out.data);
  }
  SetThroughputCounters(state, double(Voxels), double(sizeof(RGB8) + sizeof(LuvF)), threads);
  const float * o = out.ptr<float>();
  SetErrorCounters(state, [o](size_t i, double * luv) {
    for (unsigned int c = 0; c < 3; ++c)
    {
      luv[c] = double(o[3 * i + c]);
    }
  });
}

/** OpenCV on float input already in memory (cvtColor alone). */
void
BM_OpenCV_RGB2Luv_Float(benchmark::State & state)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  cv::setNumThreads(int(threads));
  cv::Mat f, out;
  InputMat8().convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, out, cv::COLOR_RGB2Luv);
  for (auto _ : state)
  {
    cv::cvtColor(f, out, cv::COLOR_RGB2Luv);
    benchmark::DoNotOptimize(out.data);
  }
  SetThroughputCounters(state, double(Voxels), 12.0 + 12.0, threads);
  const float * o = out.ptr<float>();
  SetErrorCounters(state, [o](size_t i, double * luv) {
    for (unsigned int c = 0; c < 3; ++c)
    {
      luv[c] = double(o[3 * i + c]);
    }
  });
}
#endif

/** FastCbrt over an array, compiled for the CPU's level as the filters' loops are (on the SSE2
 * baseline its std::fma is a libm call and nothing vectorises). */
struct FastCbrtKernel
{
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const float * x, float * y, size_t n)
  {
    for (size_t i = 0; i < n; ++i)
    {
      y[i] = itk::ColorVolumeMath::FastCbrt(x[i]);
    }
  }
};

void
BM_Cbrt(benchmark::State & state)
{
  std::vector<float> x(1 << 16), y(1 << 16);
  std::mt19937 rng(3);
  for (auto & v : x)
  {
    v = 0.0089f + float(rng() % 100000) / 100000.0f;
  }
  const bool fast = state.range(0) != 0;
  for (auto _ : state)
  {
    if (fast)
    {
      itk::ColorVolumeMath::Dispatch<FastCbrtKernel>(x.data(), y.data(), x.size());
    }
    else
    {
      for (size_t i = 0; i < x.size(); ++i)
      {
        y[i] = std::cbrt(x[i]);
      }
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i)
  {
    worst = std::max(worst, std::abs(double(y[i]) / std::cbrt(double(x[i])) - 1.0));
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(x.size()));
  state.counters["maxRelError"] = worst;
  state.SetLabel(fast ? std::string("ColorVolumeMath::FastCbrt, ") +
                          itk::ColorVolumeMath::InstructionSetName(itk::ColorVolumeMath::GetInstructionSet())
                      : std::string("std::cbrt"));
}
} // namespace

#define COLORVOL_THREADS ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_RGBToLuvImageFilter, RGB8, LuvF)->COLORVOL_THREADS;
BENCHMARK_TEMPLATE(BM_RGBToLuvImageFilter, RGB8, LuvD)->COLORVOL_THREADS;
BENCHMARK_TEMPLATE(BM_RGBToLuvImageFilter, RGBF, LuvF)->COLORVOL_THREADS;
BENCHMARK_TEMPLATE(BM_RGBToLuvImageFilter, RGBF, LuvD)->COLORVOL_THREADS;
BENCHMARK(BM_RGBToLuvImageFilter_HeadFloat)->COLORVOL_THREADS;
BENCHMARK(BM_RGBToLuv_StdCbrtLoop)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RGBToLuv_u8ToFloat_Level)
  ->ArgName("level")
  ->Arg(0)
  ->Arg(1)
  ->Arg(2)
  ->Arg(3)
  ->UseRealTime()
  ->Unit(benchmark::kMillisecond);
#ifdef COLORVOL_HAVE_OPENCV
BENCHMARK(BM_OpenCV_RGB2Luv_8bit)->COLORVOL_THREADS;
BENCHMARK(BM_OpenCV_RGB2Luv_8bitToFloat)->COLORVOL_THREADS;
BENCHMARK(BM_OpenCV_RGB2Luv_Float)->COLORVOL_THREADS;
#endif
BENCHMARK(BM_Cbrt)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

int
main(int argc, char ** argv)
{
#ifndef COLORVOL_HAVE_OPENCV
  std::cerr << "ColorVolumeLuvBenchmark: OpenCV (libopencv-dev) was not found at configure time; "
               "the OpenCV peers are skipped.\n";
#endif
  RegisterBandwidthBenchmarks();
  return ColorVolumeBenchmark::RunBenchmarks(argc, argv);
}
