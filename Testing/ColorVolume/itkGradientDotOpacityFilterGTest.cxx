/*=========================================================================
 *
 *  Tests of GradientDotOpacityFilter (eq. 16-18).
 *
 *=========================================================================*/
#include "itkGradientDotOpacityFilter.h"
#include "itkColorDistanceGradientFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkRGBPixel.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "ColorVolumeTestHelpers.h"

#include <cmath>
#include <functional>
#include <random>
#include <cstring>
#include <vector>
#include "itkImageRegionConstIteratorWithIndex.h"

namespace
{
using LuvF = itk::Vector<float, 3>;
using Grad3 = itk::Vector<float, 3>;
using Mode = itk::GradientDotOpacityFilterEnums::Mode;
using LuvImage3 = itk::Image<LuvF, 3>;
using GradImage3 = itk::Image<Grad3, 3>;
using DotFilter3 = itk::GradientDotOpacityFilter<GradImage3>;

LuvF
Luv(float L, float u, float v)
{
  LuvF p;
  p[0] = L;
  p[1] = u;
  p[2] = v;
  return p;
}

const LuvF colorA = Luv(40.0f, 60.0f, 20.0f);
const LuvF colorB = Luv(85.0f, 5.0f, 30.0f);

float
DeltaE()
{
  const LuvF d = colorA - colorB;
  return static_cast<float>(std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]));
}

using ColorVolumeTest::MakeImage;

/** Color volume -> color distance gradient -> dot opacity, in one mode. */
itk::Image<float, 3>::Pointer
DotOpacity(const LuvImage3 * colors, Mode mode)
{
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage3>::New();
  gradient->SetInput(colors);
  auto dot = DotFilter3::New();
  dot->SetInput(gradient->GetOutput());
  dot->SetMode(mode);
  dot->Update();
  itk::Image<float, 3>::Pointer out = dot->GetOutput();
  out->DisconnectPipeline();
  return out;
}
} // namespace

TEST(GradientDotOpacityFilter, PlanarInterface)
{
  // A planar step at x = 4: the two layers beside it share the gradient (dE, 0, 0). Along the plane
  // eq. 16 and 17 are 0 and eq. 18 is |g| = dE; uniform regions are 0 in every mode.
  auto colors =
    MakeImage<LuvF, 3>(itk::Size<3>{ { 8, 6, 5 } }, [](const itk::Index<3> & i) { return i[0] < 4 ? colorA : colorB; });
  auto eq16 = DotOpacity(colors, Mode::AngularDifference);
  auto eq17 = DotOpacity(colors, Mode::WeightedAngularDifference);
  auto eq18 = DotOpacity(colors, Mode::WeightedAlignment);
  itk::ImageRegionConstIteratorWithIndex<itk::Image<float, 3>> it(eq16, eq16->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto i = it.GetIndex();
    const bool interface = i[0] == 3 || i[0] == 4;
    EXPECT_NEAR(eq16->GetPixel(i), 0.0f, 1e-6f) << i;
    EXPECT_NEAR(eq17->GetPixel(i), 0.0f, 1e-4f) << i;
    if (interface)
    {
      EXPECT_FLOAT_EQ(eq18->GetPixel(i), DeltaE()) << i;
    }
    else
    {
      EXPECT_EQ(eq18->GetPixel(i), 0.0f) << i;
      EXPECT_EQ(eq16->GetPixel(i), 0.0f) << i;
    }
  }
}

TEST(GradientDotOpacityFilter, Corner)
{
  // An edge where two planes meet (A where x < 3 and y < 3): the corner voxel (2, 2) has gradient
  // (dE, dE, 0), its neighbour (1, 2) has (0, dE, 0): cos = 1/sqrt(2).
  auto colors = MakeImage<LuvF, 3>(itk::Size<3>{ { 6, 6, 4 } },
                                   [](const itk::Index<3> & i) { return (i[0] < 3 && i[1] < 3) ? colorA : colorB; });
  auto eq16 = DotOpacity(colors, Mode::AngularDifference);
  auto eq17 = DotOpacity(colors, Mode::WeightedAngularDifference);
  auto eq18 = DotOpacity(colors, Mode::WeightedAlignment);
  const double c = 1.0 / std::sqrt(2.0);
  const double norm = std::sqrt(2.0) * DeltaE();
  const itk::Index<3> corner{ { 2, 2, 1 } };
  EXPECT_GT(eq16->GetPixel(corner), 0.25f);
  EXPECT_NEAR(eq16->GetPixel(corner), 1.0 - c, 1e-6);
  EXPECT_NEAR(eq17->GetPixel(corner), (1.0 - c) * norm, 1e-4);
  // Its z neighbours (2, 2, z +- 1) share its gradient exactly: cos 1, so eq. 18 is |g|.
  EXPECT_NEAR(eq18->GetPixel(corner), norm, 1e-4);
  // Voxel (1, 2): gradient (0, dE, 0); neighbour (2, 2) differs by 45 degrees.
  EXPECT_NEAR(eq16->GetPixel({ { 1, 2, 1 } }), 1.0 - c, 1e-6);
  // Far from the corner the planes are flat again.
  EXPECT_NEAR(eq16->GetPixel({ { 0, 2, 1 } }), 0.0f, 1e-6);
  EXPECT_EQ(eq16->GetPixel({ { 5, 5, 1 } }), 0.0f);
}

TEST(GradientDotOpacityFilter, ZeroGradientsHaveNoDirection)
{
  // A single voxel with a gradient among zero gradients: no neighbour has a direction -> 0 in every
  // mode. A zero-gradient voxel next to gradients -> 0.
  auto grad = MakeImage<Grad3, 3>(itk::Size<3>{ { 5, 5, 5 } }, [](const itk::Index<3> & i) {
    Grad3 g;
    g.Fill(0.0f);
    if (i[0] == 2 && i[1] == 2 && i[2] == 2)
    {
      g[0] = 3.0f;
      g[1] = 4.0f;
    }
    if (i[0] == 0 && i[1] == 0)
    {
      g[2] = 1.0f; // a line of aligned gradients along z at (0, 0)
    }
    return g;
  });
  auto dot = DotFilter3::New();
  dot->SetInput(grad);
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    dot->SetMode(m);
    dot->Update();
    EXPECT_EQ(dot->GetOutput()->GetPixel({ { 2, 2, 2 } }), 0.0f) << m;
    EXPECT_EQ(dot->GetOutput()->GetPixel({ { 1, 2, 2 } }), 0.0f) << m;
    EXPECT_EQ(dot->GetOutput()->GetPixel({ { 1, 0, 2 } }), 0.0f) << m;
  }
  dot->SetMode(Mode::WeightedAlignment);
  dot->Update();
  EXPECT_FLOAT_EQ(dot->GetOutput()->GetPixel({ { 0, 0, 2 } }), 1.0f);
  EXPECT_FLOAT_EQ(dot->GetOutput()->GetPixel({ { 0, 0, 0 } }), 1.0f); // only one neighbour exists
}

TEST(GradientDotOpacityFilter, SizeOneAxisChangesNothing)
{
  // Neighbours outside the image do not exist: a 2-D slice and the same slice as a one-slice
  // volume give the same opacity.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 5.0f);
  std::vector<float> values(6 * 5 * 2);
  for (auto & v : values)
  {
    v = u(rng) < 1.0f ? 0.0f : u(rng);
  }
  using Grad2 = itk::Vector<float, 2>;
  auto g2 = MakeImage<Grad2, 2>(itk::Size<2>{ { 6, 5 } }, [&](const itk::Index<2> & i) {
    Grad2 g;
    g[0] = values[2 * (i[1] * 6 + i[0])];
    g[1] = values[2 * (i[1] * 6 + i[0]) + 1];
    return g;
  });
  auto g3 = MakeImage<Grad3, 3>(itk::Size<3>{ { 6, 5, 1 } }, [&](const itk::Index<3> & i) {
    Grad3 g;
    g[0] = values[2 * (i[1] * 6 + i[0])];
    g[1] = values[2 * (i[1] * 6 + i[0]) + 1];
    g[2] = 0.0f;
    return g;
  });
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    auto d2 = itk::GradientDotOpacityFilter<itk::Image<Grad2, 2>>::New();
    d2->SetInput(g2);
    d2->SetMode(m);
    d2->Update();
    auto d3 = DotFilter3::New();
    d3->SetInput(g3);
    d3->SetMode(m);
    d3->Update();
    for (itk::IndexValueType y = 0; y < 5; ++y)
    {
      for (itk::IndexValueType x = 0; x < 6; ++x)
      {
        EXPECT_EQ(d2->GetOutput()->GetPixel({ { x, y } }), d3->GetOutput()->GetPixel({ { x, y, 0 } })) << m;
      }
    }
  }
}

TEST(GradientDotOpacityFilter, NeverNaNAndInRange)
{
  // Random gradients, zeros, NaN, Inf and huge components: output finite, >= 0, eq. 16 <= 2.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  const float special[] = { 0.0f,
                            std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::denorm_min(),
                            1e-30f };
  auto grad = MakeImage<Grad3, 3>(itk::Size<3>{ { 9, 8, 7 } }, [&](const itk::Index<3> &) {
    Grad3 g;
    for (int c = 0; c < 3; ++c)
    {
      const float r = u(rng);
      g[c] = r > 2.5f ? special[static_cast<int>(r * 100) % 7] : r;
    }
    return g;
  });
  auto dot = DotFilter3::New();
  dot->SetInput(grad);
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    dot->SetMode(m);
    dot->Update();
    const float * o = dot->GetOutput()->GetBufferPointer();
    for (size_t i = 0; i < dot->GetOutput()->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      ASSERT_TRUE(std::isfinite(o[i])) << m << " at " << i;
      ASSERT_GE(o[i], 0.0f);
      if (m == Mode::AngularDifference)
      {
        ASSERT_LE(o[i], 2.0f);
      }
    }
  }
}

TEST(GradientDotOpacityFilter, ObjectBasics)
{
  auto dot = DotFilter3::New();
  EXPECT_STREQ(dot->GetNameOfClass(), "GradientDotOpacityFilter");
  EXPECT_EQ(dot->GetMode(), Mode::WeightedAlignment);
  COLORVOL_EXPECT_MTIME_BUMP(dot, SetMode(Mode::AngularDifference));
  COLORVOL_EXPECT_MTIME_BUMP(dot, SetMode(Mode::WeightedAngularDifference));
  std::ostringstream os;
  dot->Print(os);
  EXPECT_NE(os.str().find("Mode: itk::GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference"),
            std::string::npos)
    << os.str();
}

TEST(GradientDotOpacityFilter, ThreadAndStreamInvariance2D)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  using LuvImage = itk::Image<LuvF, 2>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage>::New();
  gradient->SetInput(luv->GetOutput());
  gradient->Update();
  auto source = ColorVolumeTest::MakeStreamingSource(gradient->GetOutput());
  auto dot = itk::GradientDotOpacityFilter<itk::Image<itk::Vector<float, 2>, 2>>::New();
  dot->SetInput(source->GetOutput());
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    dot->SetMode(m);
    ColorVolumeTest::ExpectThreadAndStreamInvariance(dot.GetPointer());
  }
}

TEST(GradientDotOpacityFilter, ThreadAndStreamInvariance3D)
{
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage3>::New();
  luv->SetInput(image);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage3>::New();
  gradient->SetInput(luv->GetOutput());
  auto dot = DotFilter3::New();
  dot->SetInput(gradient->GetOutput()); // the whole chain streams
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    dot->SetMode(m);
    ColorVolumeTest::ExpectThreadAndStreamInvariance(dot.GetPointer(), 5);
  }
}

TEST(GradientDotOpacityFilter, RequestsOnlyThePaddedRegionAndReportsProgress)
{
  auto grad = MakeImage<Grad3, 3>(itk::Size<3>{ { 12, 9, 7 } }, [](const itk::Index<3> & i) {
    Grad3 g;
    g[0] = float(i[0] % 3);
    g[1] = 1.0f;
    g[2] = float(i[2]);
    return g;
  });
  auto source = ColorVolumeTest::MakeStreamingSource(grad.GetPointer());
  auto dot = DotFilter3::New();
  dot->SetInput(source->GetOutput());
  dot->UpdateOutputInformation();
  dot->GetOutput()->SetRequestedRegion(itk::ImageRegion<3>({ { 0, 3, 6 } }, { { 5, 2, 1 } }));
  dot->Update();
  const itk::ImageRegion<3> expected({ { 0, 2, 5 } }, { { 6, 4, 2 } });
  EXPECT_EQ(source->GetOutput()->GetRequestedRegion(), expected);
  ColorVolumeTest::ExpectProgressReported(dot.GetPointer());
}

namespace
{
/** eq. 16-18 straight from their definition, in double: the face neighbours inside the image,
 * the cosine g.h / (|g| |h|). Whether a gradient has a direction is decided as the numerical
 * policy says, by |g|^2 in the pixel's own (float) type being positive and finite. */
template <unsigned int D>
double
ReferenceDot(const itk::Image<itk::Vector<float, D>, D> * image, const itk::Index<D> & index, Mode mode)
{
  const auto hasDirection = [](const itk::Vector<float, D> & g) {
    float n2 = 0.0f;
    for (unsigned int c = 0; c < D; ++c)
    {
      n2 += g[c] * g[c];
    }
    return n2 > 0.0f && n2 <= std::numeric_limits<float>::max();
  };
  const auto norm = [](const itk::Vector<float, D> & g) {
    double n2 = 0.0;
    for (unsigned int c = 0; c < D; ++c)
    {
      n2 += double(g[c]) * double(g[c]);
    }
    return std::sqrt(n2);
  };
  const auto g = image->GetPixel(index);
  if (!hasDirection(g))
  {
    return 0.0;
  }
  double minCos = 2.0, maxCos = -2.0;
  for (unsigned int k = 0; k < D; ++k)
  {
    for (const int step : { -1, 1 })
    {
      auto q = index;
      q[k] += step;
      if (!image->GetLargestPossibleRegion().IsInside(q) || !hasDirection(image->GetPixel(q)))
      {
        continue;
      }
      const auto h = image->GetPixel(q);
      double d = 0.0;
      for (unsigned int c = 0; c < D; ++c)
      {
        d += double(g[c]) * double(h[c]);
      }
      const double cosine = std::min(1.0, std::max(-1.0, d / (norm(g) * norm(h))));
      minCos = std::min(minCos, cosine);
      maxCos = std::max(maxCos, cosine);
    }
  }
  if (maxCos < -1.0)
  {
    return 0.0;
  }
  switch (mode)
  {
    case Mode::AngularDifference:
      return 1.0 - minCos;
    case Mode::WeightedAngularDifference:
      return (1.0 - minCos) * norm(g);
    case Mode::WeightedAlignment:
      return std::max(0.0, maxCos) * norm(g);
  }
  return 0.0;
}

/** Random gradients over many magnitudes with zeros, NaN, Inf and overflowing components. */
template <unsigned int D>
typename itk::Image<itk::Vector<float, D>, D>::Pointer
RandomGradients(const itk::Size<D> & size, unsigned int seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> exponent(-18, 18);
  std::uniform_int_distribution<int> kind(0, 39);
  const float special[] = { std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::denorm_min() };
  return MakeImage<itk::Vector<float, D>, D>(size, [&](const itk::Index<D> &) {
    itk::Vector<float, D> g;
    const int k = kind(rng);
    const float scale = std::ldexp(1.0f, exponent(rng));
    for (unsigned int c = 0; c < D; ++c)
    {
      g[c] = k == 0 ? 0.0f : u(rng) * scale;
    }
    if (k == 1)
    {
      g[static_cast<unsigned int>(rng() % D)] = special[rng() % 4];
    }
    if (k == 2) // a run of parallel gradients: cosines of exactly 1
    {
      g.Fill(scale);
    }
    return g;
  });
}

template <unsigned int D>
void
ExpectMatchesReference(const itk::Size<D> & size, unsigned int seed)
{
  using Image = itk::Image<itk::Vector<float, D>, D>;
  namespace M = itk::ColorVolumeMath;
  const auto grad = RandomGradients<D>(size, seed);
  for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    std::vector<float> base;
    for (const auto level : { M::InstructionSet::Baseline, M::InstructionSet::AVX2, M::InstructionSet::AVX512 })
    {
      if (static_cast<int>(level) > static_cast<int>(M::GetSupportedInstructionSet()))
      {
        continue;
      }
      M::SetInstructionSetLimit(level);
      auto dot = itk::GradientDotOpacityFilter<Image, itk::Image<float, D>>::New();
      dot->SetInput(grad);
      dot->SetMode(m);
      dot->Update();
      M::SetInstructionSetLimit(M::InstructionSet::AVX512);
      const auto * out = dot->GetOutput();
      const float * o = out->GetBufferPointer();
      const size_t n = out->GetBufferedRegion().GetNumberOfPixels();
      if (base.empty())
      {
        itk::ImageRegionConstIteratorWithIndex<itk::Image<float, D>> it(out, out->GetBufferedRegion());
        size_t nonZero = 0;
        for (; !it.IsAtEnd(); ++it)
        {
          const double expected = ReferenceDot<D>(grad, it.GetIndex(), m);
          const double scale =
            m == Mode::AngularDifference ? 1.0 : std::max(1.0, double(grad->GetPixel(it.GetIndex()).GetNorm()));
          ASSERT_NEAR(expected, double(it.Get()), 2e-6 * scale) << m << " at " << it.GetIndex();
          nonZero += expected != 0.0;
        }
        EXPECT_GT(nonZero, n / 2) << m; // the comparison is not of zeros
        base.assign(o, o + n);
      }
      else
      {
        EXPECT_EQ(0, std::memcmp(base.data(), o, n * sizeof(float))) << m << ", " << M::InstructionSetName(level);
      }
    }
  }
}
} // namespace

TEST(GradientDotOpacityFilter, RequestedRegionsAtEachEdgeMatchTheDefinition)
{
  // A requested region narrower than the image along x, at one edge and then the other: the
  // apron is then one voxel wide on one side only.
  using Image = itk::Image<Grad3, 3>;
  const auto grad = RandomGradients<3>(itk::Size<3>{ { 35, 12, 5 } }, 7);
  for (const itk::IndexValueType x0 : { 10, 0 })
  {
    for (const Mode m : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
    {
      auto dot = itk::GradientDotOpacityFilter<Image, itk::Image<float, 3>>::New();
      dot->SetInput(grad);
      dot->SetMode(m);
      const itk::ImageRegion<3> requested({ { x0, 2, 1 } }, { { 25, 9, 4 } });
      dot->GetOutput()->SetRequestedRegion(requested);
      dot->Update();
      ASSERT_EQ(requested, dot->GetOutput()->GetBufferedRegion());
      itk::ImageRegionConstIteratorWithIndex<itk::Image<float, 3>> it(dot->GetOutput(), requested);
      for (; !it.IsAtEnd(); ++it)
      {
        const double expected = ReferenceDot<3>(grad, it.GetIndex(), m);
        const double scale =
          m == Mode::AngularDifference ? 1.0 : std::max(1.0, double(grad->GetPixel(it.GetIndex()).GetNorm()));
        ASSERT_NEAR(expected, double(it.Get()), 2e-6 * scale) << m << " at " << it.GetIndex();
      }
    }
  }
}

TEST(GradientDotOpacityFilter, MatchesTheDefinitionOnRandomGradientsOnEveryInstructionSet)
{
  // Lines not a multiple of the vector width, lines of one voxel, 1-D to 3-D.
  ExpectMatchesReference<1>(itk::Size<1>{ { 45 } }, 1);
  ExpectMatchesReference<2>(itk::Size<2>{ { 37, 9 } }, 2);
  ExpectMatchesReference<2>(itk::Size<2>{ { 1, 13 } }, 3);
  ExpectMatchesReference<3>(itk::Size<3>{ { 35, 6, 5 } }, 4);
  ExpectMatchesReference<3>(itk::Size<3>{ { 17, 1, 9 } }, 5);
  // Wide lines: the filter walks these in bands of 8 rows along y (3 bands, the last of 5 rows).
  ExpectMatchesReference<3>(itk::Size<3>{ { 2000, 21, 4 } }, 6);
}
