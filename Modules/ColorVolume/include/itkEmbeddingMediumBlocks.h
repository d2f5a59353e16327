/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkEmbeddingMediumBlocks_h
#define itkEmbeddingMediumBlocks_h

#include "itkEmbeddingMediumModel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <utility>
#include <vector>

/** The parts of EmbeddingMediumCalculator that know no image: a slice as blocks, the modes of a
 * color histogram, flooding the block grid, and fitting the clusters of an EmbeddingMediumModel. */
namespace itk
{
namespace EmbeddingMediumDetail
{
using Color = std::array<float, 3>;
constexpr int PixelsPerBlock = 4;

/** A sampled slice as blocks: mean colors, four pixels each, and the per-block marks. */
struct BlockSlice
{
  long width{ 0 }, height{ 0 };
  std::vector<Color> mean;
  std::vector<std::array<Color, PixelsPerBlock>> pixels;
  std::vector<uint8_t> smooth, frame, medium;

  /** Whether a 4-neighbour of block \a b is marked in \a mark. */
  bool
  Touches(const std::vector<uint8_t> & mark, long b) const
  {
    const long bx = b % width, by = b / width;
    return (bx > 0 && mark[size_t(b - 1)]) || (bx + 1 < width && mark[size_t(b + 1)]) ||
           (by > 0 && mark[size_t(b - width)]) || (by + 1 < height && mark[size_t(b + width)]);
  }
};

inline double
Distance(const Color & a, const Color & b)
{
  const double d0 = double(a[0]) - b[0], d1 = double(a[1]) - b[1], d2 = double(a[2]) - b[2];
  return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/** The modes of \a colors' histogram (bins of 8 dE*uv, each climbing to its fullest
 * neighbour): the mean color and count of each, largest first. */
inline std::vector<std::pair<Color, size_t>>
Modes(const std::vector<Color> & colors)
{
  constexpr double Bin = 8.0;
  using Key = std::array<int, 3>;
  std::map<Key, std::pair<size_t, std::array<double, 3>>> bins;
  const auto keyOf = [](const Color & c) {
    return Key{ int(std::floor(c[0] / Bin)), int(std::floor(c[1] / Bin)), int(std::floor(c[2] / Bin)) };
  };
  for (const Color & c : colors)
  {
    auto & bin = bins[keyOf(c)];
    ++bin.first;
    for (int k = 0; k < 3; ++k)
    {
      bin.second[size_t(k)] += c[size_t(k)];
    }
  }
  // Each bin's peak: climb to the fullest of its 26 neighbours while one is fuller.
  std::map<Key, Key> peakOf;
  const auto climb = [&bins](Key k) {
    for (;;)
    {
      Key best = k;
      size_t bestCount = bins.at(k).first;
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c)
          {
            const Key n{ k[0] + a, k[1] + b, k[2] + c };
            const auto it = bins.find(n);
            if (it != bins.end() && (it->second.first > bestCount || (it->second.first == bestCount && n < best)))
            {
              best = n;
              bestCount = it->second.first;
            }
          }
      if (best == k)
      {
        return k;
      }
      k = best;
    }
  };
  std::map<Key, std::pair<size_t, std::array<double, 3>>> modes;
  for (const auto & bin : bins)
  {
    auto & mode = modes[climb(bin.first)];
    mode.first += bin.second.first;
    for (int k = 0; k < 3; ++k)
    {
      mode.second[size_t(k)] += bin.second.second[size_t(k)];
    }
  }
  std::vector<std::pair<Color, size_t>> out;
  for (const auto & mode : modes)
  {
    const double n = double(mode.second.first);
    out.push_back(
      { Color{ float(mode.second.second[0] / n), float(mode.second.second[1] / n), float(mode.second.second[2] / n) },
        mode.second.first });
  }
  std::sort(out.begin(), out.end(), [](const auto & a, const auto & b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  return out;
}

/** Floods \a mark from the blocks marked and those \a seed accepts through 4-neighbours \a step
 * accepts. */
template <typename TSeed, typename TStep>
void
Flood(const BlockSlice & s, std::vector<uint8_t> & mark, TSeed seed, TStep step)
{
  std::deque<long> queue;
  for (long b = 0; b < long(s.mean.size()); ++b)
  {
    if (mark[size_t(b)] || seed(b))
    {
      mark[size_t(b)] = 1;
      queue.push_back(b);
    }
  }
  while (!queue.empty())
  {
    const long b = queue.front();
    queue.pop_front();
    const long bx = b % s.width, by = b / s.width;
    const long nb[4][2] = { { bx - 1, by }, { bx + 1, by }, { bx, by - 1 }, { bx, by + 1 } };
    for (const auto & q : nb)
    {
      if (q[0] < 0 || q[0] >= s.width || q[1] < 0 || q[1] >= s.height)
      {
        continue;
      }
      const long n = q[1] * s.width + q[0];
      if (!mark[size_t(n)] && step(b, n))
      {
        mark[size_t(n)] = 1;
        queue.push_back(n);
      }
    }
  }
}

inline bool
InRing(const BlockSlice & s, long b)
{
  const long r = std::max(1L, long(std::lround(0.03 * double(std::min(s.width, s.height)))));
  const long bx = b % s.width, by = b / s.width;
  return bx < r || by < r || bx >= s.width - r || by >= s.height - r;
}

/** The index of the center nearest to \a c. */
inline size_t
Nearest(const std::vector<Color> & centers, const Color & c)
{
  size_t best = 0;
  for (size_t k = 1; k < centers.size(); ++k)
  {
    if (Distance(c, centers[k]) < Distance(c, centers[best]))
    {
      best = k;
    }
  }
  return best;
}

/** k-means of \a samples: three clusters from \a seed and the 1st and 99th percentiles of L*,
 * centers merged below 8 dE*uv apart; the centers. */
inline std::vector<Color>
KMeansCenters(const std::vector<Color> & samples, const Color & seed)
{
  std::vector<Color> centers{ seed };
  if (!samples.empty())
  {
    std::vector<Color> byL(samples);
    const auto lighter = [](const Color & a, const Color & b) { return a[0] < b[0]; };
    const size_t lo = byL.size() / 100, hi = byL.size() - 1 - byL.size() / 100;
    std::nth_element(byL.begin(), byL.begin() + std::ptrdiff_t(lo), byL.end(), lighter);
    centers.push_back(byL[lo]);
    std::nth_element(byL.begin(), byL.begin() + std::ptrdiff_t(hi), byL.end(), lighter);
    centers.push_back(byL[hi]);
  }
  for (int iteration = 0; iteration < 20; ++iteration)
  {
    std::vector<std::array<double, 4>> acc(centers.size(), { 0.0, 0.0, 0.0, 0.0 });
    for (const Color & c : samples)
    {
      auto & a = acc[Nearest(centers, c)];
      for (int k = 0; k < 3; ++k)
      {
        a[size_t(k)] += c[size_t(k)];
      }
      a[3] += 1.0;
    }
    std::vector<Color> next;
    for (const auto & a : acc)
    {
      if (a[3] > 0.0)
      {
        next.push_back({ float(a[0] / a[3]), float(a[1] / a[3]), float(a[2] / a[3]) });
      }
    }
    // Merge centers closer than 8 dE*uv (the later into the earlier).
    std::vector<Color> merged;
    for (const Color & c : next)
    {
      if (std::none_of(merged.begin(), merged.end(), [&](const Color & m) { return Distance(m, c) < 8.0; }))
      {
        merged.push_back(c);
      }
    }
    const bool same = merged.size() == centers.size() &&
                      std::equal(merged.begin(), merged.end(), centers.begin(), [](const Color & a, const Color & b) {
                        return Distance(a, b) < 1e-3;
                      });
    centers = merged;
    if (same)
    {
      break;
    }
  }
  return centers;
}

/** The model of the region's pixels: KMeansCenters, clusters below 3 % of the pixels dropped;
 * each cluster's mean and covariance from its pixels (every spread at least \a minimumSpread per
 * axis), and the radius that holds \a coverage of them (at most \a maximumRadius, which a uniform
 * medium keeps). */
inline EmbeddingMediumModel
FitClusters(const std::vector<std::array<Color, PixelsPerBlock>> & pixels,
            const Color & seed,
            double minimumSpread,
            double coverage,
            double maximumRadius)
{
  std::vector<Color> samples;
  samples.reserve(pixels.size() * PixelsPerBlock);
  for (const auto & block : pixels)
  {
    samples.insert(samples.end(), block.begin(), block.end());
  }
  const std::vector<Color> centers = KMeansCenters(samples, seed);
  // The clusters' pixel statistics.
  struct Moments
  {
    double n{ 0.0 };
    double s[3]{};
    double ss[3][3]{};
  };
  std::vector<Moments> moments(centers.size());
  for (const Color & p : samples)
  {
    Moments & m = moments[Nearest(centers, p)];
    m.n += 1.0;
    for (int a = 0; a < 3; ++a)
    {
      m.s[a] += p[size_t(a)];
      for (int b = 0; b < 3; ++b)
      {
        m.ss[a][b] += double(p[size_t(a)]) * double(p[size_t(b)]);
      }
    }
  }
  EmbeddingMediumModel model;
  model.radius = maximumRadius;
  double all = 0.0;
  for (const Moments & m : moments)
  {
    all += m.n;
  }
  const double floor2 = minimumSpread * minimumSpread;
  bool uniform = true; // every cluster's own spread below the floor along every axis
  for (const Moments & m : moments)
  {
    if (m.n < 0.03 * all || m.n < 2.0)
    {
      continue;
    }
    EmbeddingMediumModel::Cluster c;
    for (int a = 0; a < 3; ++a)
    {
      c.mean[a] = m.s[a] / m.n;
    }
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        c.covariance[a][b] = m.ss[a][b] / m.n - c.mean[a] * c.mean[b];
      }
      uniform = uniform && c.covariance[a][a] < floor2;
      c.covariance[a][a] = std::max(c.covariance[a][a], 0.0) + floor2;
    }
    c.share = m.n / all;
    if (EmbeddingMediumModel::Invert(c))
    {
      model.clusters.push_back(c);
    }
  }
  // The radius: what holds Coverage of the medium's own pixels (at most MaximumRadius), so that
  // the tolerance follows the medium's spread and not a fixed number of deviations. A uniform
  // medium (a replaced background: no spread beyond the floor) keeps MaximumRadius, the sphere of
  // MinimumSpread x MaximumRadius (12 dE*uv, the tolerance of a single color).
  std::vector<double> distances;
  for (const auto & block : pixels)
  {
    for (const Color & p : block)
    {
      const double l[3] = { p[0], p[1], p[2] };
      double best = std::numeric_limits<double>::infinity();
      for (const auto & c : model.clusters)
      {
        best = std::min(best, EmbeddingMediumModel::Distance2(c, l));
      }
      distances.push_back(std::sqrt(best));
    }
  }
  if (!distances.empty() && model.Found() && !uniform)
  {
    const size_t k = std::min(distances.size() - 1, size_t(coverage * double(distances.size())));
    std::nth_element(distances.begin(), distances.begin() + std::ptrdiff_t(k), distances.end());
    model.radius = std::min(maximumRadius, std::max(1.0, distances[k]));
  }
  return model;
}

} // namespace EmbeddingMediumDetail
} // end namespace itk

#endif
