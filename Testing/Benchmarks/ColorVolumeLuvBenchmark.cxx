/*=========================================================================
 *
 *  RGB -> L*u*v*: the fast cube root against libm's, and the conversion loop with each, against
 *  the memory-bandwidth bound measured in the same run. Each benchmark reports its max dE*uv
 *  against a double reference on the same voxels, so speed is always read beside error.
 *
 *=========================================================================*/
#include "itkRGBToLuvImageFilter.h"
#include "itkRGBPixel.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace
{
using RGB8 = itk::RGBPixel<unsigned char>;
using LuvF = itk::Vector<float, 3>;
using Functor = itk::Functor::RGBToLuv<RGB8, LuvF>;
constexpr size_t Voxels = 1u << 22; // 4 Mvoxel: 12 MB in, 48 MB out, well beyond the caches

const std::vector<RGB8> &
Input()
{
  static const std::vector<RGB8> input = [] {
    std::vector<RGB8> v(Voxels);
    std::mt19937 rng(1);
    for (auto & p : v)
    {
      const uint32_t r = rng();
      p[0] = r & 255;
      p[1] = (r >> 8) & 255;
      p[2] = (r >> 16) & 255;
    }
    return v;
  }();
  return input;
}

/** The same conversion as Functor::RGBToLuv::LinearToLuv with libm's cbrt: the peer. */
void
LinearToLuvStdCbrt(const itk::ColorProfile & p, const RGB8 * in, LuvF * out, size_t n)
{
  static const auto table = [] {
    std::vector<float> t(256);
    for (int i = 0; i < 256; ++i)
    {
      t[i] = static_cast<float>(itk::ColorProfile::SRGB().ToLinear(i / 255.0));
    }
    return t;
  }();
  const auto & m = p.GetRGBToXYZMatrix();
  const float un = static_cast<float>(p.GetWhiteUPrime()), vn = static_cast<float>(p.GetWhiteVPrime());
  for (size_t i = 0; i < n; ++i)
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
}

double
MaxDeltaE(const std::vector<LuvF> & out)
{
  const itk::ColorProfile p = itk::ColorProfile::SRGB();
  double worst = 0;
  const auto & in = Input();
  for (size_t i = 0; i < Voxels; i += 7) // a deterministic sample of the voxels
  {
    const double rgb[3] = { p.ToLinear(in[i][0] / 255.0), p.ToLinear(in[i][1] / 255.0), p.ToLinear(in[i][2] / 255.0) };
    double luv[3];
    p.LinearRGBToLuv(rgb, luv);
    const double d0 = out[i][0] - luv[0], d1 = out[i][1] - luv[1], d2 = out[i][2] - luv[2];
    worst = std::max(worst, std::sqrt(d0 * d0 + d1 * d1 + d2 * d2));
  }
  return worst;
}

void
BM_MemoryCopy(benchmark::State & state)
{
  // The bandwidth bound: bytes read + written by a plain copy of the conversion's output size.
  std::vector<char> a(Voxels * sizeof(LuvF), 1), b(Voxels * sizeof(LuvF));
  for (auto _ : state)
  {
    std::memcpy(b.data(), a.data(), a.size());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(2 * a.size()));
}

void
BM_RGBToLuv_FastCbrt(benchmark::State & state)
{
  Functor f;
  std::vector<LuvF> out(Voxels);
  for (auto _ : state)
  {
    f.Convert(Input().data(), out.data(), Voxels);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * Voxels);
  state.SetBytesProcessed(int64_t(state.iterations()) * Voxels * (sizeof(RGB8) + sizeof(LuvF)));
  state.counters["maxDeltaE"] = MaxDeltaE(out);
}

void
BM_RGBToLuv_StdCbrt(benchmark::State & state)
{
  const itk::ColorProfile p = itk::ColorProfile::SRGB();
  std::vector<LuvF> out(Voxels);
  for (auto _ : state)
  {
    LinearToLuvStdCbrt(p, Input().data(), out.data(), Voxels);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * Voxels);
  state.SetBytesProcessed(int64_t(state.iterations()) * Voxels * (sizeof(RGB8) + sizeof(LuvF)));
  state.counters["maxDeltaE"] = MaxDeltaE(out);
}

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
      for (size_t i = 0; i < x.size(); ++i)
      {
        y[i] = itk::ColorVolumeMath::FastCbrt(x[i]);
      }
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
  state.SetLabel(fast ? "ColorVolumeMath::FastCbrt" : "std::cbrt");
}
} // namespace

BENCHMARK(BM_MemoryCopy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RGBToLuv_FastCbrt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RGBToLuv_StdCbrt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cbrt)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
