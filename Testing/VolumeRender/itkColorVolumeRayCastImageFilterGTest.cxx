/*=========================================================================
 *
 *  Tests of ColorVolumeRayCastImageFilter: Beer-Lambert, geometry, shading, shadows, cut-aways,
 *  convergence, invariance.
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "ColorVolumeTestHelpers.h"
#include "RayCastTestHelpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

using namespace RayCastTest;

namespace
{
/** A value in [0, 1] that looks random from voxel to voxel: texture for the phantoms below. */
double
VoxelNoise(const itk::Index<3> & i)
{
  uint32_t h = uint32_t(i[0] * 73856093) ^ uint32_t(i[1] * 19349663) ^ uint32_t(i[2] * 83492791);
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return double(h & 0xffffu) / 65535.0;
}

/** Whether \a caster renders the same bits with empty-space skipping as without (left on). */
bool
SkippingChangesNothing(Caster * caster)
{
  caster->EmptySpaceSkippingOff();
  caster->Update();
  OutImage::Pointer unskipped = caster->GetOutput();
  unskipped->DisconnectPipeline();
  caster->EmptySpaceSkippingOn();
  caster->Update();
  return ColorVolumeTest::BitIdentical(unskipped.GetPointer(), caster->GetOutput());
}

/** Renders \a caster in each of \a directions, orthographic and in perspective, at each sample
 * distance of \a steps, with empty-space skipping off and on: the same bits expected. */
void
ExpectObliqueSkippingBitIdentical(Caster * caster,
                                  const std::vector<Vec> & directions,
                                  const std::vector<double> & steps)
{
  for (const bool perspective : { false, true })
  {
    for (const Vec & direction : directions)
    {
      for (const double step : steps)
      {
        caster->SetViewDirection(direction);
        caster->SetProjection(perspective ? Projection::Perspective : Projection::Orthographic);
        caster->SetSampleDistance(step);
        EXPECT_TRUE(SkippingChangesNothing(caster))
          << "direction " << direction << (perspective ? " perspective" : "") << " step " << step
          << " cell-face pieces " << caster->GetCellFacePieces();
      }
    }
  }
}
/** \a caster (skipping on) renders \a rendered again with the same bits without empty-space
 * skipping, on the baseline instruction set, for any number of threads and stream division. */
void
ExpectSameBitsEverywhere(Caster * caster, const OutImage * rendered, const std::string & label)
{
  caster->EmptySpaceSkippingOff();
  caster->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(rendered, caster->GetOutput())) << label;
  caster->EmptySpaceSkippingOn();
  itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::Baseline);
  caster->Modified();
  caster->Update();
  itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::AVX512);
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(rendered, caster->GetOutput())) << label;
  ColorVolumeTest::ExpectThreadAndStreamInvariance(caster, 3);
}
} // namespace

TEST(ColorVolumeRayCastImageFilter, BeerLambertAlongAxesAndObliquely)
{
  // A homogeneous volume of color c and opacity alpha per unit distance d0 = 1 mm: the centre
  // pixel is c (1 - (1 - alpha)^(L / d0)) for the ray's path length L, for any sample distance.
  const Vec spacing = V(0.5, 0.75, 1.0);
  const ColorF c = Color(0.8f, 0.4f, 0.2f);
  const double alpha = 0.05;
  const Phantom p = MakePhantom({ { 41, 33, 25 } }, spacing, [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = c;
    a = float(alpha);
  });
  const double extent[3] = { 40 * 0.5, 32 * 0.75, 24 * 1.0 };
  auto caster = MakeCaster(p);
  caster->ShadingOff();
  caster->SetOpacityUnitDistance(1.0);
  const Vec directions[] = { V(1, 0, 0), V(0, -1, 0), V(0, 0, 1), V(1, 1, 0), V(1, -1, 1), V(0.3, 0.5, -0.8) };
  for (const Vec & raw : directions)
  {
    Vec d = raw;
    d.Normalize();
    const double L = PathThroughBox(extent, d);
    const double expected = 1.0 - std::pow(1.0 - alpha, L / 1.0);
    caster->SetViewDirection(d);
    caster->SetViewUp(std::abs(d[2]) < 0.9 ? V(0, 0, 1) : V(0, 1, 0));
    for (const double step : { 0.3, 1.0, 2.7 })
    {
      caster->SetSampleDistance(step);
      caster->Update();
      const RGBAF px = Center(caster->GetOutput());
      EXPECT_NEAR(px[3], expected, 1e-4) << "direction " << d << " step " << step;
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_NEAR(px[k], c[k] * expected, 1e-4) << "direction " << d << " step " << step;
      }
      ASSERT_TRUE(AllFinite(caster->GetOutput()));
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, FloatColorBeyondOneAndBelowZeroAfterSixteenBitRecords)
{
  // The voxel records are 16-bit: float color is kept in units of its largest finite component
  // (here 4), so colors above 1 keep their value (Beer-Lambert as above, to the records' 1/65535),
  // and negatives read as 0, as documented.
  const ColorF c = Color(4.0f, 0.25f, -0.5f);
  const double alpha = 0.02;
  const Phantom p = MakePhantom({ { 17, 17, 17 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = c;
    a = float(alpha);
  });
  auto caster = MakeCaster(p);
  caster->ShadingOff();
  caster->SetOpacityUnitDistance(1.0);
  caster->SetView(View::Anterior);
  caster->SetEarlyRayTerminationThreshold(1.0);
  caster->Update();
  const double expected = 1.0 - std::pow(1.0 - alpha, 16.0);
  const RGBAF px = Center(caster->GetOutput());
  EXPECT_NEAR(px[3], expected, 1e-4);
  EXPECT_NEAR(px[0], 4.0 * expected, 4e-4);
  EXPECT_NEAR(px[1], 0.25 * expected, 1e-4);
  EXPECT_EQ(px[2], 0.0f);
  // Negative control: the same volume with color 1 gives a quarter of the red.
  const Phantom one = MakePhantom({ { 17, 17, 17 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(1.0f, 0.25f, 0.0f);
    a = float(alpha);
  });
  caster->SetColorImage(one.color);
  caster->SetOpacityImage(one.alpha);
  caster->Update();
  EXPECT_NEAR(Center(caster->GetOutput())[0], expected, 1e-4);
  EXPECT_GT(std::abs(Center(caster->GetOutput())[0] - px[0]), 0.5);
}

TEST(ColorVolumeRayCastImageFilter, MissedRaysGiveTheBackground)
{
  const Phantom p = MakePhantom({ { 9, 9, 9 } }, V(1, 1, 1), [](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(1, 1, 1);
    a = 0.5f;
  });
  auto caster = MakeCaster(p, 21);
  itk::FixedArray<double, 4> background;
  background[0] = 0.2;
  background[1] = 0.3;
  background[2] = 0.4;
  background[3] = 1.0;
  caster->SetBackground(background);
  caster->SetView(View::Anterior);
  caster->Update();
  // The image corner lies outside the projected box (5% margin, and a 45-degree-off corner).
  caster->SetViewDirection(V(1, 1, 1));
  caster->Update();
  const RGBAF corner = caster->GetOutput()->GetPixel({ { 0, 0 } });
  EXPECT_FLOAT_EQ(corner[0], 0.2f);
  EXPECT_FLOAT_EQ(corner[1], 0.3f);
  EXPECT_FLOAT_EQ(corner[2], 0.4f);
  EXPECT_FLOAT_EQ(corner[3], 1.0f);
  // A focal point far to the side, zoomed in on it: the whole image is background.
  itk::Point<double, 3> far;
  far[0] = 1000.0;
  far[1] = -1000.0;
  far[2] = 0.0;
  caster->SetFocalPoint(far);
  caster->SetZoom(100.0);
  caster->Update();
  const RGBAF * px = caster->GetOutput()->GetBufferPointer();
  for (size_t i = 0; i < 21 * 21; ++i)
  {
    ASSERT_FLOAT_EQ(px[i][2], 0.4f);
    ASSERT_FLOAT_EQ(px[i][3], 1.0f);
  }
}

TEST(ColorVolumeRayCastImageFilter, AxisParallelDiagonalAndInsideCamera)
{
  // Rays exactly on voxel planes, along axes and diagonals, and a perspective eye inside the volume:
  // no NaN, and Beer-Lambert with the right path length.
  const double alpha = 0.1;
  const Phantom p = MakePhantom({ { 17, 17, 17 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(0.5f, 1.0f, 0.25f);
    a = float(alpha);
  });
  auto caster = MakeCaster(p, 17); // pixel centres of the odd-sized image fall on voxel planes
  caster->ShadingOn();             // gradients vanish in a homogeneous volume: lit as facing the light
  caster->SetAmbientCoefficient(0.0);
  caster->SetDiffuseCoefficient(1.0);
  for (const Vec & d : { V(1, 0, 0), V(0, 0, -1), V(1, 1, 0), V(1, 1, 1), V(-1, 1, -1) })
  {
    Vec u = d;
    u.Normalize();
    caster->SetViewDirection(u);
    caster->SetViewUp(std::abs(u[2]) < 0.9 ? V(0, 0, 1) : V(0, 1, 0));
    caster->Update();
    ASSERT_TRUE(AllFinite(caster->GetOutput())) << d;
    const double extent[3] = { 16, 16, 16 };
    const double expected = 1.0 - std::pow(1.0 - alpha, PathThroughBox(extent, u));
    EXPECT_NEAR(Center(caster->GetOutput())[3], expected, 1e-4) << d;
  }
  // Eye at the centre of the volume looking along +x: the centre ray crosses half the volume.
  caster->SetProjection(Projection::Perspective);
  caster->SetViewDirection(V(1, 0, 0));
  caster->SetViewUp(V(0, 0, 1));
  caster->SetCameraDistance(1e-3);
  caster->Update();
  ASSERT_TRUE(AllFinite(caster->GetOutput()));
  EXPECT_NEAR(Center(caster->GetOutput())[3], 1.0 - std::pow(1.0 - alpha, 8.0 + 1e-3), 1e-4);
  // Every pixel sees some of the volume from inside.
  const RGBAF * px = caster->GetOutput()->GetBufferPointer();
  for (size_t i = 0; i < 17 * 17; ++i)
  {
    ASSERT_GT(px[i][3], 0.1f);
  }
}

TEST(ColorVolumeRayCastImageFilter, MirrorSymmetricPhantom)
{
  // Symmetric under x -> -x (about the volume centre): the left and right views are mirror images.
  const Phantom p = MakePhantom({ { 21, 19, 17 } }, V(1, 1.5, 2), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double x = std::abs(i[0] - 10.0), y = i[1] - 6.0, z = i[2] - 9.0;
    const double r = std::sqrt(x * x + y * y + z * z);
    a = float(std::max(0.0, std::min(1.0, (6.0 - r) / 2.0)) + (i[1] > 14 && x < 4 ? 0.3 : 0.0));
    a = std::min(a, 1.0f);
    col = Color(float(0.3 + 0.05 * x), float(0.1 * (i[1] % 3)), float(0.05 * i[2]));
  });
  auto left = MakeCaster(p, 31);
  left->SetView(View::Left);
  left->Update();
  auto right = MakeCaster(p, 31);
  right->SetView(View::Right);
  right->Update();
  for (itk::IndexValueType j = 0; j < 31; ++j)
  {
    for (itk::IndexValueType i = 0; i < 31; ++i)
    {
      const RGBAF a = left->GetOutput()->GetPixel({ { i, j } });
      const RGBAF b = right->GetOutput()->GetPixel({ { 30 - i, j } });
      for (int c = 0; c < 4; ++c)
      {
        ASSERT_NEAR(a[c], b[c], 1e-5) << i << " " << j;
      }
    }
  }
  // And the views are not trivially blank.
  EXPECT_GT(Center(left->GetOutput())[3], 0.5f);
}

TEST(ColorVolumeRayCastImageFilter, LambertShadingLitFromPlusX)
{
  // A constant-color sphere lit from +x, seen from the front: its +x half (image right) is brighter.
  const Phantom p = MakePhantom({ { 33, 33, 33 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r = std::sqrt(std::pow(i[0] - 16.0, 2) + std::pow(i[1] - 16.0, 2) + std::pow(i[2] - 16.0, 2));
    a = float(std::max(0.0, std::min(1.0, (12.0 - r) / 1.5)));
    col = Color(0.9f, 0.6f, 0.3f);
  });
  auto caster = MakeCaster(p, 41);
  caster->SetView(View::Anterior); // image right = +x (patient left)
  caster->SetLightDirection(V(-1, 0, 0));
  caster->Update();
  double leftSum = 0, rightSum = 0;
  for (itk::IndexValueType j = 0; j < 41; ++j)
  {
    for (itk::IndexValueType i = 0; i < 20; ++i)
    {
      leftSum += caster->GetOutput()->GetPixel({ { i, j } })[0];
      rightSum += caster->GetOutput()->GetPixel({ { 40 - i, j } })[0];
    }
  }
  EXPECT_GT(rightSum, 1.5 * leftSum);
  // The right limb is lit (diffuse), the left limb gets ambient only.
  const float lit = caster->GetOutput()->GetPixel({ { 31, 20 } })[0];
  const float dark = caster->GetOutput()->GetPixel({ { 9, 20 } })[0];
  EXPECT_GT(lit, dark + 0.2f);
  // Shading off: emission-absorption, symmetric.
  caster->ShadingOff();
  caster->Update();
  EXPECT_NEAR(caster->GetOutput()->GetPixel({ { 31, 20 } })[0], caster->GetOutput()->GetPixel({ { 9, 20 } })[0], 1e-5);
}

TEST(ColorVolumeRayCastImageFilter, LambertTermIsTheCosineAndFullLightWhereTheGradientVanishes)
{
  // Opacity rising along x (normal -x everywhere) or constant (no normal), seen along y through
  // clip planes at y = 8 and 24 so that the ray never meets the volume's faces (whose zero padding
  // gives a normal of its own). Against the same render unshaded, every channel is scaled by
  // ambient + diffuse max(0, n . l): the cosine of the light's angle to the normal on the ramp,
  // and 1 where the gradient vanishes, from whatever side the light comes.
  const double ambient = 0.25, diffuse = 0.75;
  for (const bool ramp : { true, false })
  {
    const Phantom p =
      MakePhantom({ { 33, 33, 33 } }, V(1, 1, 1), [&](const itk::Index<3> & i, ColorF & col, float & a) {
        a = ramp ? float(0.02 + 0.01 * double(i[0])) : 0.15f;
        col = Color(0.9f, 0.5f, 0.2f);
      });
    auto caster = MakeCaster(p, 33);
    caster->SetViewDirection(V(0, 1, 0));
    caster->AddClipPlane(itk::Point<double, 3>(8.0), V(0, 1, 0));
    caster->AddClipPlane(itk::Point<double, 3>(24.0), V(0, -1, 0));
    caster->SetAmbientCoefficient(ambient);
    caster->SetDiffuseCoefficient(diffuse);
    caster->ShadingOff();
    caster->Update();
    const RGBAF unshaded = Center(caster->GetOutput());
    ASSERT_GT(unshaded[3], 0.5f);
    caster->ShadingOn();
    for (const double degrees : { 0.0, 60.0, 120.0, 180.0 })
    {
      // The light travels along (cos, 0, sin): toward the light is -(cos, 0, sin), and n = -x.
      const double phi = degrees * itk::Math::pi / 180.0;
      caster->SetLightDirection(V(std::cos(phi), 0.0, std::sin(phi)));
      caster->Update();
      const RGBAF shaded = Center(caster->GetOutput());
      const double lit = ambient + diffuse * (ramp ? std::max(0.0, std::cos(phi)) : 1.0);
      EXPECT_NEAR(shaded[3], unshaded[3], 1e-5) << "ramp " << ramp << ", light at " << degrees;
      for (int c = 0; c < 3; ++c)
      {
        // The color is one half float in the shading records: 2^-11 of the value.
        EXPECT_NEAR(shaded[c], lit * unshaded[c], 2e-3 * unshaded[c])
          << "ramp " << ramp << ", light at " << degrees << ", channel " << c;
      }
    }
  }
}

/** RMSE over the RGBA channels of two renders of the same size. */
double
RenderRMSE(const OutImage * a, const OutImage * b)
{
  const size_t n = a->GetBufferedRegion().GetNumberOfPixels();
  double sq = 0.0;
  for (size_t i = 0; i < n; ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      sq += std::pow(double(a->GetBufferPointer()[i][c]) - double(b->GetBufferPointer()[i][c]), 2);
    }
  }
  return std::sqrt(sq / double(4 * n));
}

TEST(ColorVolumeRayCastImageFilter, SubSampledSegmentsAlongAnAxisMatchTheFineReference)
{
  // Voxel-scale texture (opacity and color from a hash of the index) in a ball: the opacity, the
  // color and the normals, hence the lit term, change from voxel to voxel, which one sample per
  // voxel at the segments' middles does not resolve. Along an index axis (no shadows or specular,
  // shaded or not) the caster composites each segment as eight samples, their records
  // interpolated between the segment's ends (exact there: the trilinear interpolant is linear
  // along an axis-parallel ray inside a cell), at any sample distance up to 8 voxels. Against the
  // 1/16-voxel reference that is several
  // times closer than the same render through the general path (taken here by a specular
  // coefficient too small to add light, or without shading by a view 1e-7 off the axis with
  // ObliqueSubSampling off).
  const Phantom p = MakePhantom({ { 28, 26, 24 } }, V(1, 1, 1), [&](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r = std::sqrt(std::pow(i[0] - 13.5, 2) + std::pow(i[1] - 12.5, 2) + std::pow(i[2] - 11.5, 2));
    const double t = VoxelNoise(i);
    a = r < 10.0 ? float(0.05 + 0.3 * t) : 0.0f;
    col = Color(float(0.3 + 0.6 * t), 0.6f, float(0.9 - 0.5 * t));
  });
  struct Case
  {
    View view;
    double step;
    bool clip;
    bool shading;
  };
  for (const Case & k : { Case{ View::Superior, 1.0, false, true },
                          Case{ View::Left, 1.0, false, true },
                          Case{ View::Anterior, 1.0, true, true },
                          Case{ View::Inferior, 0.5, false, true },
                          Case{ View::Superior, 1.0, false, false },
                          Case{ View::Anterior, 1.0, true, false },
                          Case{ View::Inferior, 0.5, false, false },
                          Case{ View::Superior, 2.0, false, true },
                          Case{ View::Left, 4.0, true, true },
                          Case{ View::Anterior, 2.0, false, false },
                          Case{ View::Inferior, 8.0, true, false },
                          // segments of no whole number of voxels (off the voxel planes): the same march
                          Case{ View::Left, 1.37, false, true },
                          Case{ View::Posterior, 2.6, true, false },
                          Case{ View::Superior, 0.77, true, true } })
  {
    auto caster = MakeCaster(p, 40);
    caster->SetView(k.view);
    caster->SetShading(k.shading);
    caster->SetLightDirection(V(0.4, -0.5, 0.6));
    if (k.clip)
    {
      // A cut 0.3 voxel off the planes: the segments at the cut are clipped.
      caster->AddClipPlane(itk::Point<double, 3>(11.8), caster->GetViewDirection());
    }
    caster->SetSampleDistance(1.0 / 16);
    caster->Update();
    auto fine = ColorVolumeTest::DeepCopy(caster->GetOutput());
    caster->SetSampleDistance(k.step);
    caster->Update();
    auto subSampled = ColorVolumeTest::DeepCopy(caster->GetOutput());
    const double subSampledError = RenderRMSE(subSampled.GetPointer(), fine.GetPointer());
    if (k.shading)
    {
      caster->SetSpecularCoefficient(1e-30);
    }
    else
    {
      Vec off = caster->GetViewDirection();
      off[off[0] == 0.0 ? 0 : 1] += 1e-7;
      off.Normalize();
      caster->SetViewDirection(off);
    }
    caster->ObliqueSubSamplingOff(); // (the tilted ray at the middles of its segments)
    caster->SetSampleDistance(1.0 / 16);
    caster->Update();
    auto fineGeneral = ColorVolumeTest::DeepCopy(caster->GetOutput());
    caster->SetSampleDistance(k.step);
    caster->Update();
    const double generalError = RenderRMSE(caster->GetOutput(), fineGeneral.GetPointer());
    caster->ObliqueSubSamplingOn();
    caster->SetView(k.view);
    // The two references are the same model: they agree to far less than the general error (the
    // axial one is near the fine references' own).
    std::cout << "view " << k.view << " step " << k.step << (k.shading ? " shaded" : " unshaded") << ": RMSE "
              << subSampledError << " axial, " << generalError << " general\n";
    EXPECT_LT(RenderRMSE(fine.GetPointer(), fineGeneral.GetPointer()), 0.25 * generalError)
      << "view " << k.view << " step " << k.step;
    EXPECT_LT(subSampledError, 0.1 * generalError) << "view " << k.view << " step " << k.step;
    // A hard case for the general path (the lit term's changes make it harder with shading).
    const double scale = (k.shading ? 1e-3 : 1e-4) * k.step * k.step;
    EXPECT_LT(subSampledError, scale) << "view " << k.view << " step " << k.step;
    EXPECT_GT(generalError, 2.0 * scale) << "view " << k.view << " step " << k.step;
    EXPECT_GT(Center(subSampled.GetPointer())[3], 0.8f);

    // The same bits with and without empty-space skipping, on every instruction set, for any
    // number of threads, and with early termination the ray completed as before.
    caster->SetSpecularCoefficient(0.0);
    caster->EmptySpaceSkippingOff();
    caster->Update();
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(subSampled.GetPointer(), caster->GetOutput())) << "view " << k.view;
    caster->EmptySpaceSkippingOn();
    itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::Baseline);
    caster->Modified();
    caster->Update();
    itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::AVX512);
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(subSampled.GetPointer(), caster->GetOutput())) << "view " << k.view;
    ColorVolumeTest::ExpectThreadAndStreamInvariance(caster.GetPointer(), 3);
    // Stopped at 0.95, the ray is completed (alpha 1; one that never gets there is unchanged) and
    // its color differs from the whole ray's by at most what was left, 0.05 of a lit color <= 1
    // (ambient + diffuse (1 - |n| + n . l) <= 1).
    caster->SetEarlyRayTerminationThreshold(0.95);
    caster->UpdateLargestPossibleRegion();
    const RGBAF stopped = Center(caster->GetOutput());
    EXPECT_EQ(stopped[3], Center(subSampled.GetPointer())[3] >= 0.95f ? 1.0f : Center(subSampled.GetPointer())[3])
      << "view " << k.view;
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(stopped[c], Center(subSampled.GetPointer())[c], 0.05) << "view " << k.view;
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, ObliqueRaysMarchedInPartsMatchTheFineReference)
{
  // The textured ball of the test above, seen obliquely, in perspective and from inside: along
  // such rays the interpolant has kinks where the ray crosses a cell's side, and one sample per
  // segment at its middle (ObliqueSubSampling off) is far from the 1/16-voxel reference. Marched
  // as its segments' eighths, each sampled exactly at its middle, a ray lands several times closer
  // to it, with the same bits with and without empty-space skipping, on every instruction set and
  // for any number of threads.
  const Phantom p = MakePhantom({ { 28, 26, 24 } }, V(1, 1, 1), [&](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r = std::sqrt(std::pow(i[0] - 13.5, 2) + std::pow(i[1] - 12.5, 2) + std::pow(i[2] - 11.5, 2));
    const double t = VoxelNoise(i);
    a = r < 10.0 ? float(0.05 + 0.3 * t) : 0.0f;
    col = Color(float(0.3 + 0.6 * t), 0.6f, float(0.9 - 0.5 * t));
  });
  struct Case
  {
    const char * name;
    Vec direction;
    bool perspective;
    double cameraDistance;
    double step;
  };
  for (const bool shading : { true, false })
  {
    for (const Case & k : { Case{ "oblique", V(0.3, 1, -0.4), false, 0.0, 1.0 },
                            Case{ "diagonal", V(1, 1, 1), false, 0.0, 1.0 },
                            Case{ "oblique, 0.7 voxel", V(0.3, 1, -0.4), false, 0.0, 0.7 },
                            Case{ "perspective", V(-0.5, 1, 0.2), true, 0.0, 1.0 },
                            Case{ "inside", V(0.2, 1, -0.1), true, 6.0, 1.0 } })
    {
      const std::string label = std::string(k.name) + (shading ? ", shaded" : ", unshaded");
      auto caster = MakeCaster(p, 40);
      caster->SetShading(shading);
      caster->SetLightDirection(V(0.4, -0.5, 0.6));
      caster->SetViewDirection(k.direction);
      if (k.perspective)
      {
        caster->SetProjection(Projection::Perspective);
        caster->SetViewAngle(k.cameraDistance > 0.0 ? 80.0 : 30.0);
        caster->SetCameraDistance(k.cameraDistance);
      }
      caster->ObliqueSubSamplingOff();
      caster->SetSampleDistance(1.0 / 16);
      caster->Update();
      auto fine = ColorVolumeTest::DeepCopy(caster->GetOutput());
      caster->SetSampleDistance(k.step);
      caster->Update();
      const double middleError = RenderRMSE(caster->GetOutput(), fine.GetPointer());
      caster->ObliqueSubSamplingOn();
      caster->Update();
      auto parts = ColorVolumeTest::DeepCopy(caster->GetOutput());
      const double partsError = RenderRMSE(parts.GetPointer(), fine.GetPointer());
      std::cout << label << ": RMSE " << partsError << " in parts, " << middleError << " at the middles\n";
      EXPECT_GT(Center(parts.GetPointer())[3], 0.5f) << label;
      EXPECT_GT(middleError, 1e-4) << label << ": a hard case for one sample per segment";
      EXPECT_LT(partsError, 0.25 * middleError) << label;

      ExpectSameBitsEverywhere(caster, parts.GetPointer(), label);
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, CellFacePiecesFollowTheKinksNextToOpaqueVoxels)
{
  // Opacity alternating between 0.97 and 0.02 from voxel to voxel (a checkerboard): along a ray
  // the extinction -ln(1 - alpha) of the interpolant changes its slope by much at every face of a
  // cell, and parts sampled once across a face miss the kink. Cut at the faces (CellFacePieces),
  // each piece sampled at its middle in its own cell, they land closer to the 1/128-voxel
  // reference (seen from inside, where the first voxels decide the image, at about half the
  // error), with the same bits for any number of threads, on every instruction set and with and
  // without empty-space skipping.
  const Phantom p = MakePhantom({ { 24, 22, 20 } }, V(1, 1, 1), [&](const itk::Index<3> & i, ColorF & col, float & a) {
    const double t = VoxelNoise(i);
    a = (i[0] + i[1] + i[2]) % 2 == 0 ? 0.97f : 0.02f;
    col = Color(float(0.2 + 0.7 * t), float(0.8 - 0.5 * t), 0.4f);
  });
  for (const bool shading : { false, true })
  {
    for (const bool inside : { true, false })
    {
      const std::string label = std::string(inside ? "inside" : "oblique") + (shading ? ", shaded" : ", unshaded");
      auto caster = MakeCaster(p, 40);
      caster->SetShading(shading);
      caster->SetLightDirection(V(0.4, -0.5, 0.6));
      caster->SetViewDirection(V(0.35, 1, -0.2));
      caster->SetEarlyRayTerminationThreshold(1.0);
      if (inside)
      {
        caster->SetProjection(Projection::Perspective);
        caster->SetViewAngle(70.0);
        caster->SetCameraDistance(5.0);
      }
      caster->ObliqueSubSamplingOff();
      caster->SetSampleDistance(1.0 / 128);
      caster->Update();
      auto fine = ColorVolumeTest::DeepCopy(caster->GetOutput());
      caster->ObliqueSubSamplingOn();
      caster->SetSampleDistance(1.0);
      caster->CellFacePiecesOff();
      caster->Update();
      auto whole = ColorVolumeTest::DeepCopy(caster->GetOutput());
      const double partsError = RenderRMSE(whole.GetPointer(), fine.GetPointer());
      caster->CellFacePiecesOn();
      caster->Update();
      auto pieces = ColorVolumeTest::DeepCopy(caster->GetOutput());
      const double piecesError = RenderRMSE(pieces.GetPointer(), fine.GetPointer());
      std::cout << label << ": RMSE " << piecesError << " in pieces, " << partsError << " in whole parts\n";
      EXPECT_GT(partsError, 1e-4) << label << ": a hard case for whole parts";
      EXPECT_LT(piecesError, (inside ? 0.7 : 0.9) * partsError) << label;
      // The default cuts the parts only where the eye lies inside the volume (here 5 mm from the
      // centre of a 24 x 22 x 20 mm box); the same view from the default distance, outside, keeps
      // whole parts.
      caster->SetCellFacePieces(CellFacePieces::EyeInside);
      caster->Update();
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(caster->GetOutput(), (inside ? pieces : whole).GetPointer())) << label;
      if (inside)
      {
        caster->SetCameraDistance(0.0); // (just outside the bounding sphere)
        caster->Update();
        auto outside = ColorVolumeTest::DeepCopy(caster->GetOutput());
        caster->CellFacePiecesOff();
        caster->Update();
        EXPECT_TRUE(ColorVolumeTest::BitIdentical(caster->GetOutput(), outside.GetPointer())) << label;
        caster->CellFacePiecesOn();
        caster->Update();
        EXPECT_FALSE(ColorVolumeTest::BitIdentical(caster->GetOutput(), outside.GetPointer()))
          << label << ": pieces seen from outside (the control)";
        caster->SetCameraDistance(5.0);
      }
      caster->CellFacePiecesOn();

      ExpectSameBitsEverywhere(caster, pieces.GetPointer(), label);
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, ShadowsOfAnOccluder)
{
  // An opaque box above a plate, lit from above. Seen obliquely, the plate under the box is in its
  // shadow: with shadows on it gets ambient light only (the box lets no light through), with
  // shadows off it is as bright as the rest of the plate.
  const Phantom p = MakePhantom({ { 40, 32, 20 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    a = 0.0f;
    col = Color(0.8f, 0.8f, 0.8f);
    if (i[2] <= 2)
    {
      a = 1.0f; // plate
    }
    if (i[0] >= 24 && i[0] <= 32 && i[1] >= 12 && i[1] <= 20 && i[2] >= 14 && i[2] <= 16)
    {
      a = 1.0f; // occluder above (28, 16, 2)
    }
  });
  auto caster = MakeCaster(p, 81);
  Vec d = V(-1, 0, -1);
  d.Normalize();
  caster->SetViewDirection(d); // from the +x, +z side: the line of sight to the shadow misses the box
  caster->SetViewUp(V(0, 1, 0));
  caster->SetLightDirection(V(0, 0, -1)); // the light travels down
  caster->SetAmbientCoefficient(0.3);
  caster->SetDiffuseCoefficient(0.7);
  caster->UpdateOutputInformation();
  itk::ContinuousIndex<double, 2> spot, away;
  itk::Point<double, 3> spotPoint, awayPoint;
  spotPoint[0] = 28;
  spotPoint[1] = 16;
  spotPoint[2] = 2;
  awayPoint = spotPoint;
  awayPoint[0] = 8;
  ASSERT_TRUE(caster->TransformPhysicalPointToImage(spotPoint, spot));
  ASSERT_TRUE(caster->TransformPhysicalPointToImage(awayPoint, away));
  const itk::Index<2> s = { { itk::IndexValueType(std::lround(spot[0])), itk::IndexValueType(std::lround(spot[1])) } };
  const itk::Index<2> w = { { itk::IndexValueType(std::lround(away[0])), itk::IndexValueType(std::lround(away[1])) } };

  caster->ShadowsOff();
  caster->Update();
  const float offSpot = caster->GetOutput()->GetPixel(s)[0];
  const float offAway = caster->GetOutput()->GetPixel(w)[0];
  // (the two pixels' rays meet the plate's surface, where the normals change, up to half a pixel
  // apart in their phase on the voxel grid)
  EXPECT_NEAR(offSpot, offAway, 2e-4) << "without shadows the plate is uniform";
  caster->ShadowsOn();
  caster->Update();
  const float onSpot = caster->GetOutput()->GetPixel(s)[0];
  const float onAway = caster->GetOutput()->GetPixel(w)[0];
  EXPECT_NEAR(offSpot, 0.8 * (0.3 + 0.7), 1e-3) << "without shadows: ambient + full diffuse";
  EXPECT_NEAR(onSpot, 0.8 * 0.3, 1e-3) << "in the box's shadow only ambient light is left";
  // Away from the box only the plate's own top layer shadows its deeper samples: a little darker.
  EXPECT_LE(onAway, offAway + 1e-6);
  EXPECT_GT(onAway, offAway - 0.1f);
  EXPECT_GT(onAway - onSpot, 0.4f) << "the box's shadow darkens the plate by a measured amount";
}

TEST(ColorVolumeRayCastImageFilter, CropBoxEqualsZeroOutsideAndRequestsOnlyIt)
{
  const auto texture = [](const itk::Index<3> & i, ColorF & col, float & a) {
    a = float(0.05 + 0.04 * ((i[0] * 7 + i[1] * 3 + i[2] * 5) % 11) / 10.0);
    col = Color(float(i[0] % 5) / 4.0f, float(i[1] % 7) / 6.0f, float(i[2] % 3) / 2.0f);
  };
  const itk::Size<3> size = { { 24, 20, 16 } };
  const Phantom full = MakePhantom(size, V(1, 1.25, 1.5), texture);
  const itk::ImageRegion<3> crop({ { 5, 3, 4 } }, { { 12, 10, 9 } });
  const Phantom zeroed = MakePhantom(size, V(1, 1.25, 1.5), [&](const itk::Index<3> & i, ColorF & col, float & a) {
    texture(i, col, a);
    if (!crop.IsInside(i))
    {
      a = 0.0f;
    }
  });
  auto colorSource = ColorVolumeTest::MakeStreamingSource(full.color.GetPointer());
  auto alphaSource = ColorVolumeTest::MakeStreamingSource(full.alpha.GetPointer());
  auto cropped = Caster::New();
  cropped->SetColorImage(colorSource->GetOutput());
  cropped->SetOpacityImage(alphaSource->GetOutput());
  cropped->SetCropRegion(crop);
  auto reference = MakeCaster(zeroed, 48);
  for (auto * c : { cropped.GetPointer(), reference.GetPointer() })
  {
    c->SetOutputSize({ { 48, 48 } });
    c->SetViewDirection(V(0.4, 0.7, -0.6));
    c->SetViewUp(V(0, 0, 1));
    c->SetFocalPoint(itk::Point<double, 3>(10.0));
    c->SetZoom(0.5);
    c->SetEarlyRayTerminationThreshold(1.0);
  }
  cropped->Update();
  reference->Update();
  EXPECT_EQ(colorSource->GetOutput()->GetRequestedRegion(), crop);
  EXPECT_EQ(alphaSource->GetOutput()->GetRequestedRegion(), crop);
  EXPECT_EQ(alphaSource->GetOutput()->GetBufferedRegion(), crop);
  double worst = 0, sum = 0;
  for (size_t i = 0; i < 48 * 48; ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      worst = std::max(worst,
                       double(std::abs(cropped->GetOutput()->GetBufferPointer()[i][c] -
                                       reference->GetOutput()->GetBufferPointer()[i][c])));
      sum += reference->GetOutput()->GetBufferPointer()[i][3];
    }
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(sum, 100.0) << "the crop region must be in view";
  // The physical crop box gives the same region.
  auto boxed = MakeCaster(full, 48);
  itk::Point<double, 3> a, b;
  full.color->TransformIndexToPhysicalPoint(crop.GetIndex(), a);
  full.color->TransformIndexToPhysicalPoint(crop.GetUpperIndex(), b);
  boxed->SetCropBox(b, a);
  boxed->UpdateOutputInformation();
  EXPECT_EQ(boxed->GetRenderRegion(), crop);
}

TEST(ColorVolumeRayCastImageFilter, EmptySpaceMapMarksExactlyTheBlocksAndGroupsTouchingOpacity)
{
  // A region of 21 x 13 x 18 voxels (no axis a multiple of the 8-cell blocks or the 2-cell groups)
  // with sparse opacity, some of it on the last voxel of a group's support (voxel 2 g + 2, shared
  // with group g + 1) and of the region: every block and every group must be marked occupied
  // exactly when a voxel of its support (cells [8 b, 8 b + 8) or [2 g, 2 g + 2) and the next voxel
  // along each axis) has opacity, on 1 and 2 threads.
  using Map = itk::RayCastDetail::RayCastEmptySpaceMap;
  constexpr long PadLow = itk::RayCastDetail::RayCastVoxelRecords::PadLow;
  constexpr long PadHigh = itk::RayCastDetail::RayCastVoxelRecords::PadHigh;
  const long size[3] = { 21, 13, 18 };
  const long padded[3] = { size[0] + PadLow + PadHigh, size[1] + PadLow + PadHigh, size[2] + PadLow + PadHigh };
  constexpr unsigned int RecordSize = 8;
  std::vector<uint16_t> records(size_t(padded[0] * padded[1] * padded[2]) * RecordSize, 0);
  std::vector<uint8_t> alpha(size_t(size[0] * size[1] * size[2]), 0);
  const auto set = [&](long x, long y, long z) {
    alpha[size_t((z * size[1] + y) * size[0] + x)] = 1;
    records[size_t(((z + PadLow) * padded[1] + y + PadLow) * padded[0] + x + PadLow) * RecordSize] = 0x3c00;
  };
  std::mt19937 random(5);
  for (int i = 0; i < 40; ++i)
  {
    set(long(random() % size[0]), long(random() % size[1]), long(random() % size[2]));
  }
  set(4, 4, 4);    // the last voxel of group (1, 1, 1)'s support, the first of group (2, 2, 2)'s
  set(20, 12, 17); // the region's last voxel
  set(8, 0, 9);    // a block's first voxel along x: blocks 0 and 1 touch it
  const long stageLo[3] = { 0, 0, 0 };
  const long cellLo[3] = { 0, 0, 0 };
  const long cellHi[3] = { padded[0] - 1, padded[1] - 1, padded[2] - 1 };
  const auto any = [&](const long lo[3], const long hi[3]) { // voxels [lo, hi] within the region
    for (long z = lo[2]; z <= std::min(hi[2], size[2] - 1); ++z)
    {
      for (long y = lo[1]; y <= std::min(hi[1], size[1] - 1); ++y)
      {
        for (long x = lo[0]; x <= std::min(hi[0], size[0] - 1); ++x)
        {
          if (alpha[size_t((z * size[1] + y) * size[0] + x)] != 0)
          {
            return true;
          }
        }
      }
    }
    return false;
  };
  for (const int threads : { 1, 2 })
  {
    auto threader = itk::MultiThreaderBase::New();
    threader->SetNumberOfWorkUnits(threads);
    threader->SetMaximumNumberOfThreads(threads);
    Map map;
    map.Reset(size);
    map.Build(records.data(), stageLo, padded, PadLow, RecordSize, cellLo, cellHi, threader);
    long occupiedGroups = 0, groups = 0;
    for (long gz = 0; 2 * gz < size[2]; ++gz)
    {
      for (long gy = 0; 2 * gy < size[1]; ++gy)
      {
        for (long gx = 0; 2 * gx < size[0]; ++gx)
        {
          const long lo[3] = { 2 * gx, 2 * gy, 2 * gz }, hi[3] = { 2 * gx + 2, 2 * gy + 2, 2 * gz + 2 };
          const bool expected = any(lo, hi);
          ASSERT_EQ(map.IsGroupOccupied(gx, gy, gz), expected)
            << "group " << gx << " " << gy << " " << gz << ", " << threads << " threads";
          occupiedGroups += expected;
          ++groups;
        }
      }
    }
    for (long bz = 0; bz < map.GetCount(2); ++bz)
    {
      for (long by = 0; by < map.GetCount(1); ++by)
      {
        for (long bx = 0; bx < map.GetCount(0); ++bx)
        {
          const long b[3] = { bx, by, bz };
          const long lo[3] = { 8 * bx, 8 * by, 8 * bz }, hi[3] = { 8 * bx + 8, 8 * by + 8, 8 * bz + 8 };
          ASSERT_EQ(map.IsOccupied(b), any(lo, hi)) << "block " << bx << " " << by << " " << bz;
        }
      }
    }
    // Both kinds of group occur (the comparison above can fail either way).
    EXPECT_GT(occupiedGroups, 40);
    EXPECT_LT(occupiedGroups, groups / 2);
    EXPECT_TRUE(map.IsGroupOccupied(1, 1, 1)); // voxel (4, 4, 4) in both supports
    EXPECT_TRUE(map.IsGroupOccupied(2, 2, 2));
  }
}

TEST(ColorVolumeRayCastImageFilter, EmptySpaceSkippingAndThreadsAreBitIdentical)
{
  // A sparse scene: two blobs in a large empty volume, shading and shadows on.
  const Phantom p = MakePhantom({ { 64, 48, 40 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r1 = std::sqrt(std::pow(i[0] - 15.0, 2) + std::pow(i[1] - 20.0, 2) + std::pow(i[2] - 12.0, 2));
    const double r2 = std::sqrt(std::pow(i[0] - 45.0, 2) + std::pow(i[1] - 30.0, 2) + std::pow(i[2] - 25.0, 2));
    a = float(std::max(0.0, std::min(1.0, (6.0 - std::min(r1, r2)) / 3.0)));
    col = Color(0.2f + 0.01f * i[0], 0.5f, 0.9f - 0.01f * i[2]);
  });
  auto caster = MakeCaster(p, 64);
  caster->SetViewDirection(V(0.3, 1, -0.4));
  caster->ShadowsOn();
  caster->SetLightDirection(V(1, 0.5, -1));
  caster->SetSpecularCoefficient(0.2);
  caster->EmptySpaceSkippingOff();
  auto reference = ColorVolumeTest::ExpectThreadAndStreamInvariance(caster.GetPointer(), 3);
  caster->EmptySpaceSkippingOn();
  caster->UpdateLargestPossibleRegion();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(reference.GetPointer(), caster->GetOutput()));
  caster->SetEarlyRayTerminationThreshold(0.95);
  ColorVolumeTest::ExpectThreadAndStreamInvariance(caster.GetPointer(), 4);
  ColorVolumeTest::ExpectProgressReported(caster.GetPointer());

  // Axis-parallel rays whose samples fall on (or a rounding away from) the 8-voxel block faces:
  // a skip that ends one sample late or early shows here.
  caster->ShadowsOff();
  caster->SetEarlyRayTerminationThreshold(1.0);
  for (const View view : { View::Left, View::Anterior, View::Superior, View::Inferior })
  {
    for (const double step : { 0.25, 0.5, 1.0, 2.0, 8.0 / 3.0 })
    {
      caster->SetView(view);
      caster->SetSampleDistance(step);
      EXPECT_TRUE(SkippingChangesNothing(caster)) << "view " << view << " step " << step;
    }
  }
  // Rays marched part by part (ObliqueSubSampling): a segment skipped while a part of it lies
  // beyond the empty block shows here.
  ExpectObliqueSkippingBitIdentical(caster, { V(0.3, 1, -0.4), V(1, 1, 1), V(-1, 0.05, 0.02) }, { 0.3, 0.5, 1.0 });
}

TEST(ColorVolumeRayCastImageFilter, PartMarchSkipsNoPieceBeyondAnEmptyBlocksFace)
{
  // Opacity only in the voxels x = 9 ... 15: the 8^3-cell blocks of cells 0-7 and 16-23 are empty,
  // and the cells just across their faces (8 and 15) have one opaque corner, so that a part
  // straddling the face has a piece of opacity beyond it (CellFacePieces). Oblique rays in +x and
  // -x, orthographic and perspective, cross the faces at every phase of their parts: a skip to the
  // last segment whose last part's middle (rather than its end) lies in the empty block misses that
  // piece.
  const Phantom p = MakePhantom({ { 32, 20, 20 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    a = (i[0] >= 9 && i[0] <= 15) ? 0.4f : 0.0f;
    col = Color(0.3f + 0.02f * float(i[0]), 0.6f, 0.2f + 0.01f * float(i[1]));
  });
  auto caster = MakeCaster(p, 48);
  caster->SetEarlyRayTerminationThreshold(1.0);
  for (const bool pieces : { true, false })
  {
    caster->SetCellFacePieces(pieces);
    ExpectObliqueSkippingBitIdentical(
      caster, { V(1, 0.23, 0.11), V(-1, 0.17, -0.13), V(1, -0.05, 0.31) }, { 0.37, 0.5, 1.0 });
  }
}

TEST(ColorVolumeRayCastImageFilter, OpacityCorrectionForPowerOfTwoStepsMatchesTheFormula)
{
  // 1 - (1 - alpha)^(2^k) by squarings and square roots against the double formula, from tiny
  // opacities (where 1 - sqrt(1 - alpha) would cancel) to 1.
  namespace D = itk::RayCastDetail;
  for (int k = -4; k <= 4; ++k)
  {
    int found = 99;
    EXPECT_TRUE(D::PowerOfTwoExponent(std::ldexp(1.0, k), found));
    EXPECT_EQ(found, k);
    for (const double requested : { 0.0, 1e-9, 3e-7, 1e-4, 0.01, 0.3, 0.5, 0.9, 0.999, 0.9999999, 1.0 })
    {
      const double alpha = double(float(requested)); // the float the caster holds
      const double exact = alpha >= 1.0 ? 1.0 : -std::expm1(std::ldexp(1.0, k) * std::log1p(-alpha));
      const float a = D::CorrectOpacityPowerOfTwo(float(alpha), k);
      // Relative 2e-6; within 1e-3 of alpha = 1 the square roots amplify the rounding of 1 - b
      // (conditioning, not cancellation): 1e-5 absolute there, below the records' 1/65535.
      const double tolerance = 2e-6 * exact + 1e-7 * alpha + (k < 0 && 1.0 - alpha < 1e-3 ? 1e-5 : 0.0);
      EXPECT_NEAR(a, exact, tolerance) << "alpha " << alpha << " k " << k;
      EXPECT_TRUE(a >= 0.0f && a <= 1.0f);
    }
  }
  int k = 0;
  EXPECT_FALSE(D::PowerOfTwoExponent(0.75, k));
  EXPECT_FALSE(D::PowerOfTwoExponent(32.0, k));
  EXPECT_FALSE(D::PowerOfTwoExponent(1.0 + 1e-9, k));
}

TEST(ColorVolumeRayCastImageFilter, AxialPartMarchSamplesWhatThePartMarchSamples)
{
  // Rays parallel to an axis whose sample distance is no whole fraction or multiple of the voxel
  // along it (1.32 mm voxels, the default 1.25 mm samples, the smallest spacing) take the axial
  // part march: the same points as the part march, from the cell's two voxel planes. The part
  // march takes the same view turned 1e-7 rad off the axis (beyond the axial test's 1e-9), which
  // moves every sample by less than 1e-5 voxel: the two images agree to float rounding.
  const Phantom p =
    MakePhantom({ { 31, 27, 23 } }, V(1.32, 1.32, 1.25), [](const itk::Index<3> & i, ColorF & c, float & a) {
      const unsigned h = unsigned(i[0] * 73856093u) ^ unsigned(i[1] * 19349663u) ^ unsigned(i[2] * 83492791u);
      const double x = i[0] - 15.0, y = i[1] - 13.0, z = i[2] - 11.0;
      const double r = std::sqrt(x * x + y * y + z * z);
      // a shell of textured tissue around a dense core (below 1: next to an opacity of 1 a part's
      // opacity, 1 - (1 - alpha)^(1/8), turns on the last bits of the interpolated alpha, and two
      // roundings of the same interpolant then differ by up to 4e-4 in the end)
      a = float(r < 10.0 ? (r < 4.0 ? 0.95 : 0.1 + 0.3 * double(h % 7) / 7.0) : 0.0);
      c = Color(0.3f + 0.6f * float(h % 11) / 11.0f, 0.2f + 0.02f * float(i[1]), 0.8f - 0.02f * float(i[2]));
    });
  auto caster = MakeCaster(p, 40);
  // (no early termination: the axial march stops at the end of a set of four parts where the part
  // march stops at the part)
  caster->SetEarlyRayTerminationThreshold(1.0);
  for (const bool shading : { true, false })
  {
    caster->SetShading(shading);
    for (const View view : { View::Left, View::Anterior, View::Posterior })
    {
      caster->SetView(view);
      caster->SetSampleDistance(0.0);
      caster->Update();
      OutImage::Pointer axial = caster->GetOutput();
      axial->DisconnectPipeline();
      Vec d = caster->GetViewDirection();
      d[2] += 1e-7;
      caster->SetViewDirection(d);
      caster->Update();
      OutImage::Pointer tilted = caster->GetOutput();
      tilted->DisconnectPipeline();
      double largest = 0.0, sum = 0.0;
      for (itk::ImageRegionConstIterator<OutImage> a(axial, axial->GetBufferedRegion()),
           b(tilted, axial->GetBufferedRegion());
           !a.IsAtEnd();
           ++a, ++b)
      {
        for (unsigned int ch = 0; ch < 4; ++ch)
        {
          largest = std::max(largest, std::abs(double(a.Get()[ch]) - double(b.Get()[ch])));
          sum += a.Get()[ch];
        }
      }
      EXPECT_GT(sum, 50.0) << "the view shows the ball";
      EXPECT_LT(largest, 2e-5) << (shading ? "shaded" : "unshaded") << ", view " << int(view);
      EXPECT_TRUE(AllFinite(axial));
      // Negative control: the segments' middles alone (ObliqueSubSampling off) differ by far more.
      caster->SetView(view);
      caster->ObliqueSubSamplingOff();
      caster->Update();
      double middles = 0.0;
      for (itk::ImageRegionConstIterator<OutImage> a(axial, axial->GetBufferedRegion()),
           b(caster->GetOutput(), axial->GetBufferedRegion());
           !a.IsAtEnd();
           ++a, ++b)
      {
        for (unsigned int ch = 0; ch < 4; ++ch)
        {
          middles = std::max(middles, std::abs(double(a.Get()[ch]) - double(b.Get()[ch])));
        }
      }
      EXPECT_GT(middles, 100 * 2e-5) << (shading ? "shaded" : "unshaded") << ", view " << int(view);
      caster->ObliqueSubSamplingOn();
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, FastOpacityCorrectionIsTheNearestFloat)
{
  // CorrectOpacityFast (FastLog2 and FastExp2) against the double formula with expm1 and log1p, for
  // the lengths clipped and non-power-of-two segments have: the float nearest the exact value (at
  // most one ulp off, where the exact value lies within 2e-15 of a tie), from tiny opacities
  // (where 1 - 2^y would cancel) to 1, never outside [0, 1].
  namespace D = itk::RayCastDetail;
  size_t checked = 0, ulpOff = 0;
  for (const double length : { 1e-6, 0.013, 0.125, 0.3, 0.5, 0.947, 1.056, 1.32, 2.0, 3.7, 15.9 })
  {
    for (int i = 0; i <= 20000; ++i)
    {
      // Opacities spread over every binade from 2^-40 to 1, and the last floats below 1.
      const float alpha = i < 19000 ? float(std::exp2(-40.0 * double(i) / 19000.0))
                                    : std::nextafter(1.0f, 0.0f) - float(i - 19000) * 0x1p-24f;
      const double exact = -std::expm1(length * std::log1p(-double(alpha)));
      const float a = D::CorrectOpacityFast(alpha, length);
      const float nearest = static_cast<float>(exact);
      ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << "alpha " << alpha << " length " << length;
      ASSERT_LE(std::abs(a - nearest), std::nextafter(nearest, 2.0f) - nearest)
        << "alpha " << alpha << " length " << length;
      // within 4e-15 of the exact value (relative) before rounding: off by one only next to a tie
      ASSERT_LE(std::abs(double(a) - exact), 0.5 * double(std::nextafter(nearest, 2.0f) - nearest) + 4e-15 * exact)
        << "alpha " << alpha << " length " << length;
      ulpOff += a != nearest;
      ++checked;
    }
  }
  EXPECT_LE(ulpOff, checked / 1000) << ulpOff << " of " << checked << " one ulp off";
  EXPECT_EQ(D::CorrectOpacityFast(0.0f, 1.3), 0.0f);
  EXPECT_EQ(D::CorrectOpacityFast(1.0f, 1.3), 1.0f);
  EXPECT_EQ(D::CorrectOpacityFast(1.5f, 0.5), 1.0f);
}

TEST(ColorVolumeRayCastImageFilter, FourPartsOpacityCorrectionIsWithinAFewUlps)
{
  // CorrectOpacity4 (float, four lanes: the parts of non-power-of-two and cut lengths) against the
  // double formula with expm1 and log1p, on CorrectOpacityFast's cases: relative error below 2^-20
  // everywhere, small opacities included (where 1 - alpha rounds to 1 in float and 1 - 2^y would
  // cancel), never outside [0, 1]; the worst case found and the median error reported.
  namespace D = itk::RayCastDetail;
  double worst = 0.0;
  std::vector<double> errors;
  for (const double length : { 1e-6, 0.013, 0.125, 0.132, 0.3, 0.5, 0.947, 1.056, 1.32, 2.0, 3.7, 15.9 })
  {
    for (int i = 0; i <= 20000; i += 4)
    {
      D::Float4 alpha;
      for (int j = 0; j < 4; ++j)
      {
        const int c = i + j;
        alpha[j] = c < 19000 ? float(std::exp2(-40.0 * double(c) / 19000.0))
                             : std::nextafter(1.0f, 0.0f) - float(c - 19000) * 0x1p-24f;
      }
      const D::Float4 a = D::CorrectOpacity4(alpha, float(length));
      for (int j = 0; j < 4; ++j)
      {
        const double e = -std::expm1(double(float(length)) * std::log1p(-double(alpha[j])));
        ASSERT_TRUE(a[j] >= 0.0f && a[j] <= 1.0f) << "alpha " << alpha[j] << " length " << length;
        const double relative = std::abs(double(a[j]) - e) / e;
        ASSERT_LE(relative, 0x1p-20) << "alpha " << alpha[j] << " length " << length << ": " << a[j] << " for " << e;
        worst = std::max(worst, relative);
        errors.push_back(relative);
      }
    }
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  std::cout << "CorrectOpacity4: worst relative error " << worst << ", median " << errors[errors.size() / 2] << " over "
            << errors.size() << " cases\n";
  const D::Float4 ends = D::CorrectOpacity4(D::Float4{ 0.0f, 1.0f, 1.5f, 0.5f }, 1.3f);
  EXPECT_EQ(ends[0], 0.0f);
  EXPECT_EQ(ends[1], 1.0f);
  EXPECT_EQ(ends[2], 1.0f);
  EXPECT_NEAR(ends[3], 1.0 - std::pow(0.5, double(1.3f)), 1e-7);
}

namespace
{
/** Converts \a n (a multiple of 8) halves with HalvesToFloats<VF16C>, for the dispatch. */
template <bool VF16C>
struct HalvesKernel
{
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const uint16_t * in, float * out, size_t n)
  {
    for (size_t i = 0; i < n; i += 8)
    {
      itk::RayCastDetail::Float8 v;
      itk::RayCastDetail::HalvesToFloats<VF16C>(in + i, v);
      std::memcpy(out + i, &v, sizeof(v));
    }
  }
};

/** The value of the finite binary16 \a h from its fields. */
double
HalfValue(uint16_t h)
{
  const int exponent = (h >> 10) & 0x1f;
  const double significand = double(h & 0x3ff) / 1024.0;
  const double magnitude = exponent == 0 ? std::ldexp(significand, -14) : std::ldexp(1.0 + significand, exponent - 15);
  return (h & 0x8000) ? -magnitude : magnitude;
}
} // namespace

TEST(ColorVolumeRayCastImageFilter, ShadingRecordsAreHalfFloatsRoundedToNearestEven)
{
  namespace D = itk::RayCastDetail;
  // Every finite half, subnormals and both zeros: decoded exactly, encoded back to itself.
  std::vector<uint16_t> halves;
  for (uint32_t h = 0; h < 65536; ++h)
  {
    if (((h >> 10) & 0x1f) != 0x1f)
    {
      halves.push_back(uint16_t(h));
    }
  }
  int wrong = 0;
  for (const uint16_t h : halves)
  {
    const float f = D::HalfToFloat(h);
    wrong += (double(f) != HalfValue(h)) + (D::FloatToHalf(f) != h);
    wrong += std::signbit(f) != bool(h & 0x8000);
  }
  EXPECT_EQ(wrong, 0);
  // Between two neighbours: below the midpoint to the lower, above to the upper, on it to the even
  // one (a truncating or round-half-up conversion fails here).
  int misrounded = 0;
  for (uint16_t h = 0; h < 0x7bff; ++h)
  {
    const float lo = D::HalfToFloat(h), hi = D::HalfToFloat(uint16_t(h + 1));
    const float mid = 0.5f * (lo + hi); // exact in float
    const uint16_t even = (h & 1) ? uint16_t(h + 1) : h;
    misrounded += D::FloatToHalf(std::nextafter(mid, 0.0f)) != h;
    misrounded += D::FloatToHalf(std::nextafter(mid, std::numeric_limits<float>::infinity())) != uint16_t(h + 1);
    misrounded += D::FloatToHalf(mid) != even;
    misrounded += D::FloatToHalf(-mid) != uint16_t(even | 0x8000);
  }
  EXPECT_EQ(misrounded, 0);
  // The portable vector decoding, and F16C's where this CPU has it, give the same floats.
  std::vector<float> portable(halves.size() - halves.size() % 8), f16c(portable.size());
  HalvesKernel<false>::Run(halves.data(), portable.data(), portable.size());
  for (size_t i = 0; i < portable.size(); ++i)
  {
    ASSERT_EQ(double(portable[i]), HalfValue(halves[i])) << "half " << halves[i];
  }
#if ITK_COLORVOLUME_DISPATCH
  if (itk::ColorVolumeMath::GetSupportedInstructionSet() != itk::ColorVolumeMath::InstructionSet::Baseline)
  {
    itk::ColorVolumeMath::Detail::RunAVX2<HalvesKernel<true>>(halves.data(), f16c.data(), f16c.size());
    EXPECT_EQ(std::memcmp(portable.data(), f16c.data(), portable.size() * sizeof(float)), 0);
  }
#endif

  // A shaded, specular, oblique render is the same on every instruction set (F16C or portable).
  {
    const Phantom p =
      MakePhantom({ { 21, 19, 17 } }, V(1, 1.5, 2), [](const itk::Index<3> & i, ColorF & col, float & a) {
        const double r = std::sqrt(std::pow(i[0] - 10.0, 2) + std::pow(i[1] - 9.0, 2) + std::pow(i[2] - 8.0, 2));
        a = float(std::max(0.0, std::min(0.8, (8.0 - r) / 3.0)));
        col = Color(float(i[0]) / 20.0f, float(i[1]) / 18.0f, 0.5f);
      });
    auto caster = MakeCaster(p, 33);
    caster->ShadingOn();
    caster->SetSpecularCoefficient(0.3);
    caster->SetViewDirection(V(0.3, 1.0, -0.4));
    caster->SetSampleDistance(0.7);
    caster->Update();
    const std::vector<RGBAF> best(caster->GetOutput()->GetBufferPointer(),
                                  caster->GetOutput()->GetBufferPointer() + 33 * 33);
    itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::Baseline);
    caster->Modified();
    caster->Update();
    itk::ColorVolumeMath::SetInstructionSetLimit(itk::ColorVolumeMath::InstructionSet::AVX512);
    EXPECT_EQ(std::memcmp(best.data(), caster->GetOutput()->GetBufferPointer(), best.size() * sizeof(RGBAF)), 0);
    EXPECT_GT(Center(caster->GetOutput())[3], 0.5f);
  }

  // In a render: a homogeneous shaded volume (ambient light only, so that the lit term is 1 on the
  // faces too) keeps Beer-Lambert to 1e-4 (alpha is held by two halves) and the color to 1e-5
  // plus the half's unit roundoff, 2^-11 of the value (the alpha-weighted color is one half).
  // Float color from 0.001 to 1 and opacities from 0.002 to 0.5.
  for (const double alpha : { 0.002, 0.1, 0.5 })
  {
    const ColorF c = Color(1.0f, 0.3337f, 0.001f);
    const Phantom p = MakePhantom({ { 17, 17, 17 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
      col = c;
      a = float(alpha);
    });
    auto caster = MakeCaster(p, 17);
    caster->ShadingOn();
    caster->SetAmbientCoefficient(1.0);
    caster->SetDiffuseCoefficient(0.0);
    caster->SetOpacityUnitDistance(1.0);
    caster->SetEarlyRayTerminationThreshold(1.0);
    caster->SetView(View::Anterior);
    caster->Update();
    const double expected = 1.0 - std::pow(1.0 - double(float(alpha)), 16.0);
    const RGBAF px = Center(caster->GetOutput());
    EXPECT_NEAR(px[3], expected, 1e-4) << "alpha " << alpha;
    for (int k = 0; k < 3; ++k)
    {
      const double value = double(c[k]) * expected;
      EXPECT_NEAR(px[k], value, 1e-5 + std::ldexp(value, -11)) << "alpha " << alpha << " channel " << k;
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, ShadingIsTheSameAtAnyUniformSpacing)
{
  // The records keep the physical normal as half floats: at a spacing of 1 micrometre it would be
  // 5e5 per unit of opacity, beyond the half range (65504), unless scaled. Scaling the spacing
  // uniformly scales the camera and the unit distance with it, so the image must not change.
  const auto render = [](double spacing) {
    const Phantom p = MakePhantom(
      { { 21, 19, 17 } }, V(spacing, spacing, spacing), [](const itk::Index<3> & i, ColorF & col, float & a) {
        const double r = std::sqrt(std::pow(i[0] - 10.0, 2) + std::pow(i[1] - 9.0, 2) + std::pow(i[2] - 8.0, 2));
        a = float(std::max(0.0, std::min(0.9, (8.0 - r) / 2.0)));
        col = Color(0.8f, float(i[1]) / 18.0f, 0.3f);
      });
    auto caster = MakeCaster(p, 33);
    caster->ShadingOn();
    caster->SetSpecularCoefficient(0.4);
    caster->SetViewDirection(V(0.3, 1.0, -0.4));
    caster->Update();
    return std::vector<RGBAF>(caster->GetOutput()->GetBufferPointer(),
                              caster->GetOutput()->GetBufferPointer() + 33 * 33);
  };
  const std::vector<RGBAF> unit = render(1.0);
  for (const double spacing : { 1e-3, 1e3 })
  {
    const std::vector<RGBAF> scaled = render(spacing);
    double worst = 0.0;
    for (size_t i = 0; i < unit.size(); ++i)
    {
      for (int c = 0; c < 4; ++c)
      {
        ASSERT_TRUE(std::isfinite(scaled[i][c])) << "spacing " << spacing;
        worst = std::max(worst, std::abs(double(scaled[i][c]) - double(unit[i][c])));
      }
    }
    EXPECT_LT(worst, 5e-4) << "spacing " << spacing; // the halves' rounding (1.8e-4 seen)
  }
  EXPECT_GT(unit[16 * 33 + 16][3], 0.5f);
}

TEST(ColorVolumeRayCastImageFilter, EarlyTerminationCompletesTheRayWithItsLastColor)
{
  // A slab of constant color and opacity 0.5 per voxel seen along z: a stopped ray ends with
  // A = 1 and exactly the slab's color (dropping the rest would give C = A c < c).
  const ColorF slabColor = Color(0.2f, 0.6f, 0.9f);
  const Phantom slab = MakePhantom({ { 9, 9, 16 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = slabColor;
    a = 0.5f;
  });
  auto caster = MakeCaster(slab, 9);
  caster->SetView(View::Superior);
  caster->ShadingOff();
  caster->SetEarlyRayTerminationThreshold(0.9);
  caster->Update();
  const RGBAF c = Center(caster->GetOutput());
  EXPECT_EQ(c[3], 1.0f);
  for (unsigned int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(c[k], slabColor[k], 2e-5) << k; // 16-bit color records: 1/65535
  }

  // Varied color and opacity, shading and specular on, an oblique view: where the unstopped ray
  // reaches the threshold the stopped one has A = 1 and every channel within 1 - threshold (the
  // lit color stays <= 1 here), everywhere else both are bit-identical.
  const Phantom p = MakePhantom({ { 40, 36, 30 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r = std::sqrt(std::pow(i[0] - 20.0, 2) + std::pow(i[1] - 18.0, 2) + std::pow(i[2] - 15.0, 2));
    a = float(std::max(0.0, std::min(1.0, (13.0 - r) / 8.0))) * (0.4f + 0.05f * float(i[0] % 5));
    col = Color(0.1f + 0.02f * float(i[0]), 0.7f - 0.015f * float(i[1]), 0.3f + 0.02f * float(i[2]));
  });
  constexpr double threshold = 0.95;
  for (const bool shading : { false, true })
  {
    auto full = MakeCaster(p, 48);
    full->SetViewDirection(V(0.4, 1, -0.3));
    full->SetShading(shading);
    full->SetAmbientCoefficient(0.3);
    full->SetDiffuseCoefficient(0.5);
    full->SetSpecularCoefficient(0.2);
    full->Update();
    OutImage::Pointer unstopped = full->GetOutput();
    unstopped->DisconnectPipeline();
    full->SetEarlyRayTerminationThreshold(threshold);
    full->Update();
    const RGBAF * a = unstopped->GetBufferPointer();
    const RGBAF * b = full->GetOutput()->GetBufferPointer();
    size_t stopped = 0, bad = 0;
    for (size_t i = 0; i < unstopped->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      if (a[i][3] >= float(threshold))
      {
        ++stopped;
        bad += b[i][3] != 1.0f;
        for (unsigned int k = 0; k < 3; ++k)
        {
          bad += !(std::abs(b[i][k] - a[i][k]) <= float(1.0 - threshold) + 1e-6f);
        }
      }
      else
      {
        bad += std::memcmp(&a[i], &b[i], sizeof(RGBAF)) != 0;
      }
    }
    EXPECT_GT(stopped, 200u) << "shading " << shading;
    EXPECT_EQ(bad, 0u) << "shading " << shading;
  }
}

TEST(ColorVolumeRayCastImageFilter, VoxelRecordsAreReusedOnlyWhileTheInputsAreUnchanged)
{
  // The caster keeps its voxel records between updates. A new camera must give what a fresh
  // caster gives; changed input voxels, a new crop region or shading switched on must rebuild.
  const auto blob = [](float shift) {
    return [shift](const itk::Index<3> & i, ColorF & col, float & a) {
      const double r = std::sqrt(std::pow(i[0] - 10.0 - shift, 2) + std::pow(i[1] - 12.0, 2) + std::pow(i[2] - 9.0, 2));
      a = float(std::max(0.0, std::min(1.0, (7.0 - r) / 3.0)));
      col = Color(0.3f + 0.02f * i[0], 0.6f, 0.8f - 0.02f * i[2]);
    };
  };
  const Phantom p = MakePhantom({ { 24, 24, 20 } }, V(1, 1, 1), blob(0.0f));
  const auto fresh = [&p](const std::function<void(Caster *)> & configure) {
    auto caster = MakeCaster(p, 40);
    configure(caster.GetPointer());
    caster->Update();
    OutImage::Pointer out = caster->GetOutput();
    out->DisconnectPipeline();
    return out;
  };
  auto caster = MakeCaster(p, 40);
  caster->Update();
  // New camera: same as a fresh caster with that camera.
  caster->SetViewDirection(V(1, 0.2, -0.3));
  caster->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(
    caster->GetOutput(), fresh([](Caster * c) { c->SetViewDirection(V(1, 0.2, -0.3)); }).GetPointer()));
  // Shading off and on again, a crop region: rebuilt records, same as fresh.
  caster->ShadingOff();
  caster->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(caster->GetOutput(), fresh([](Caster * c) {
                                                                   c->SetViewDirection(V(1, 0.2, -0.3));
                                                                   c->ShadingOff();
                                                                 }).GetPointer()));
  caster->ShadingOn();
  ColorImage::RegionType crop({ { 2, 3, 1 } }, { { 15, 18, 17 } });
  caster->SetCropRegion(crop);
  caster->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(caster->GetOutput(), fresh([&crop](Caster * c) {
                                                                   c->SetViewDirection(V(1, 0.2, -0.3));
                                                                   c->SetCropRegion(crop);
                                                                 }).GetPointer()));
  // Changed voxels (same buffers, Modified()): the rendering follows them.
  const OutImage::Pointer before = fresh([&crop](Caster * c) {
    c->SetViewDirection(V(1, 0.2, -0.3));
    c->SetCropRegion(crop);
  });
  const Phantom moved = MakePhantom({ { 24, 24, 20 } }, V(1, 1, 1), blob(3.0f));
  std::copy_n(
    moved.alpha->GetBufferPointer(), moved.alpha->GetBufferedRegion().GetNumberOfPixels(), p.alpha->GetBufferPointer());
  p.alpha->Modified();
  caster->Update();
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(caster->GetOutput(), before.GetPointer())); // negative control
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(caster->GetOutput(), fresh([&crop](Caster * c) {
                                                                   c->SetViewDirection(V(1, 0.2, -0.3));
                                                                   c->SetCropRegion(crop);
                                                                 }).GetPointer()));
}

TEST(ColorVolumeRayCastImageFilter, ConvergesAsTheStepShrinks)
{
  // A smooth blob with a color ramp; the error against a 1/16-voxel reference falls with the step.
  const Phantom p = MakePhantom({ { 24, 24, 24 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r2 = std::pow(i[0] - 11.5, 2) + std::pow(i[1] - 11.5, 2) + std::pow(i[2] - 11.5, 2);
    a = float(0.35 * std::exp(-r2 / 30.0));
    col = Color(float(i[0]) / 23.0f, float(i[1]) / 23.0f, 1.0f - float(i[2]) / 23.0f);
  });
  auto caster = MakeCaster(p, 32);
  caster->SetViewDirection(V(0.2, 1, 0.3));
  caster->SetSampleDistance(1.0 / 16);
  caster->Update();
  auto fine = ColorVolumeTest::DeepCopy(caster->GetOutput());
  double previous = std::numeric_limits<double>::max();
  for (const double step : { 2.0, 1.0, 0.5, 0.25 })
  {
    caster->SetSampleDistance(step);
    caster->Update();
    double sq = 0;
    for (size_t i = 0; i < 32 * 32; ++i)
    {
      for (int c = 0; c < 4; ++c)
      {
        sq += std::pow(double(caster->GetOutput()->GetBufferPointer()[i][c] - fine->GetBufferPointer()[i][c]), 2);
      }
    }
    const double rmse = std::sqrt(sq / (32 * 32 * 4));
    EXPECT_LT(rmse, previous) << "step " << step;
    previous = rmse;
  }
  EXPECT_LT(previous, 2e-3);
}

TEST(ColorVolumeRayCastImageFilter, ClipPlanesCutAway)
{
  // A clip plane keeps the half its normal points into: cutting the front half of a homogeneous
  // cube halves the path length of the centre ray.
  const double alpha = 0.1;
  const Phantom p = MakePhantom({ { 17, 17, 17 } }, V(1, 1, 1), [&](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(1, 1, 1);
    a = float(alpha);
  });
  auto caster = MakeCaster(p, 17);
  caster->ShadingOff();
  caster->SetViewDirection(V(0, 1, 0));
  caster->AddClipPlane(itk::Point<double, 3>(8.0), V(0, 1, 0)); // keep y >= 8
  caster->Update();
  EXPECT_NEAR(Center(caster->GetOutput())[3], 1.0 - std::pow(1.0 - alpha, 8.0), 1e-4);
  EXPECT_EQ(caster->GetNumberOfClipPlanes(), 1u);
  caster->RemoveAllClipPlanes();
  caster->Update();
  EXPECT_NEAR(Center(caster->GetOutput())[3], 1.0 - std::pow(1.0 - alpha, 16.0), 1e-4);
}

TEST(ColorVolumeRayCastImageFilter, BadInputAndParameters)
{
  const Phantom p = MakePhantom({ { 5, 5, 5 } }, V(1, 1, 1), [](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(1, 1, 1);
    a = 0.5f;
  });
  auto caster = MakeCaster(p, 8);
  EXPECT_STREQ(caster->GetNameOfClass(), "ColorVolumeRayCastImageFilter");
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetSampleDistance(0.5));
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetView(View::Superior));
  COLORVOL_EXPECT_MTIME_BUMP(caster, ShadowsOn());
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetLightDirection(V(1, 0, 0)));
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetZoom(2.0));
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetProjection(Projection::Perspective));
  COLORVOL_EXPECT_MTIME_BUMP(caster, SetCropRegion(itk::ImageRegion<3>({ { 1, 1, 1 } }, { { 2, 2, 2 } })));
  COLORVOL_EXPECT_MTIME_BUMP(caster, RemoveCrop());
  std::ostringstream os;
  caster->Print(os);
  EXPECT_NE(os.str().find("Shadows: On"), std::string::npos);
  EXPECT_NE(os.str().find("Projection: itk::ColorVolumeRayCastImageFilterEnums::Projection::Perspective"),
            std::string::npos);
  COLORVOL_EXPECT_MTIME_BUMP(caster, ObliqueSubSamplingOff());
  caster->Print(os);
  EXPECT_NE(os.str().find("ObliqueSubSampling: Off"), std::string::npos);

  caster->SetViewDirection(V(0, 0, 0));
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "ColorVolumeRayCastImageFilter", "ViewDirection");
  caster->SetViewDirection(V(0, 0, 1));
  caster->SetViewUp(V(0, 0, 2));
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "ViewUp", "parallel");
  caster->SetViewUp(V(0, 1, 0));
  caster->SetSampleDistance(-1.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "SampleDistance", "-1");
  caster->SetSampleDistance(0.5);
  caster->SetCropRegion(itk::ImageRegion<3>({ { 10, 10, 10 } }, { { 2, 2, 2 } }));
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "CropRegion", "does not overlap");
  caster->RemoveCrop();
  // Mismatched grids name both values.
  auto other = AlphaImage::New();
  other->SetRegions(itk::Size<3>{ { 5, 5, 5 } });
  double spacing[3] = { 1, 1, 2 };
  other->SetSpacing(spacing);
  other->Allocate();
  other->FillBuffer(0.5f);
  caster->SetOpacityImage(other);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "spacing [1, 1, 1]", "OpacityImage spacing [1, 1, 2]");
  auto smaller = AlphaImage::New();
  smaller->SetRegions(itk::Size<3>{ { 5, 4, 5 } });
  smaller->Allocate();
  caster->SetOpacityImage(smaller);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "size [5, 5, 5]", "OpacityImage size [5, 4, 5]");
  // NaN and out-of-range opacity, NaN color: no NaN out.
  auto weird = ColorVolumeTest::DeepCopy(p.alpha.GetPointer());
  weird->SetPixel({ { 2, 2, 2 } }, std::numeric_limits<float>::quiet_NaN());
  weird->SetPixel({ { 1, 2, 2 } }, 7.0f);
  weird->SetPixel({ { 3, 2, 2 } }, -3.0f);
  auto weirdColor = ColorVolumeTest::DeepCopy(p.color.GetPointer());
  weirdColor->SetPixel({ { 2, 3, 2 } }, Color(std::numeric_limits<float>::quiet_NaN(), 1, 1));
  caster->SetOpacityImage(weird);
  caster->SetColorImage(weirdColor);
  caster->SetProjection(Projection::Orthographic);
  caster->Update();
  EXPECT_TRUE(AllFinite(caster->GetOutput()));
}

TEST(ColorVolumeRayCastImageFilter, AVolumeWhoseIndexStartsAwayFromZeroRendersAsTheSameVolume)
{
  // The same voxels with the largest region starting at index 0 and at (4, -3, 6), the origin
  // moved so that every voxel keeps its physical position (as ExtractImageFilter leaves a
  // sub-volume): the renders are the same bits, shaded or not, whole or cropped.
  const itk::Size<3> size = { { 15, 13, 11 } };
  const Phantom zero = MakePhantom(size, V(1.0, 1.25, 1.5), [](const itk::Index<3> & i, ColorF & col, float & a) {
    const double r = std::sqrt(std::pow(i[0] - 7.0, 2) + std::pow(i[1] - 6.0, 2) + std::pow(i[2] - 5.0, 2));
    a = float(std::max(0.0, std::min(0.7, (5.5 - r) / 2.0)) * (1.0 + 0.3 * ((i[0] * 7 + i[1] * 3 + i[2]) % 5) / 4.0));
    col = Color(float(i[0]) / 14.0f, float(i[1]) / 12.0f, float((i[2] * 5) % 11) / 10.0f);
  });
  const itk::Index<3> start = { { 4, -3, 6 } };
  Phantom shifted;
  shifted.color = ColorVolumeTest::DeepCopy(zero.color.GetPointer());
  shifted.alpha = ColorVolumeTest::DeepCopy(zero.alpha.GetPointer());
  for (auto * image : { static_cast<itk::ImageBase<3> *>(shifted.color.GetPointer()),
                        static_cast<itk::ImageBase<3> *>(shifted.alpha.GetPointer()) })
  {
    itk::ImageRegion<3> region = image->GetLargestPossibleRegion();
    region.SetIndex(start);
    image->SetRegions(region);
    double origin[3];
    for (unsigned int k = 0; k < 3; ++k)
    {
      origin[k] = -double(start[k]) * image->GetSpacing()[k];
    }
    image->SetOrigin(origin);
  }
  ASSERT_EQ(shifted.color->GetBufferedRegion().GetIndex(), start);
  for (const bool shading : { false, true })
  {
    for (const bool crop : { false, true })
    {
      auto a = MakeCaster(zero, 21);
      auto b = MakeCaster(shifted, 21);
      for (auto * c : { a.GetPointer(), b.GetPointer() })
      {
        c->SetShading(shading);
        c->SetViewDirection(V(0.4, 1.0, -0.3));
      }
      if (crop)
      {
        itk::ImageRegion<3> box({ { 3, 2, 1 } }, { { 9, 8, 7 } });
        a->SetCropRegion(box);
        box.SetIndex({ { 3 + start[0], 2 + start[1], 1 + start[2] } });
        b->SetCropRegion(box);
      }
      a->Update();
      b->Update();
      EXPECT_GT(Center(a->GetOutput())[3], 0.3f) << "shading " << shading << " crop " << crop;
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(a->GetOutput(), b->GetOutput()))
        << "shading " << shading << " crop " << crop;
    }
  }
}

TEST(ColorVolumeRayCastImageFilter, HonoursImageDirectionAndOrigin)
{
  // The same physical object stored two ways: identity direction, and flipped y and z axes with
  // the origin moved accordingly. Both render the same image.
  const itk::Size<3> size = { { 14, 12, 10 } };
  const auto f = [](const itk::Index<3> & i, ColorF & col, float & a) {
    a = float(std::max(0.0, 0.6 - 0.03 * (std::abs(i[0] - 5.0) + std::abs(i[1] - 4.0) + std::abs(i[2] - 6.0))));
    col = Color(float(i[0]) / 13.0f, float(i[1]) / 11.0f, float(i[2]) / 9.0f);
  };
  const Vec spacing = V(1.0, 1.5, 2.0);
  const Phantom plain = MakePhantom(size, spacing, f);
  const Phantom flipped = MakePhantom(size, spacing, [&](const itk::Index<3> & i, ColorF & col, float & a) {
    f({ { i[0], 11 - i[1], 9 - i[2] } }, col, a);
  });
  ColorImage::DirectionType direction;
  direction.SetIdentity();
  direction(1, 1) = -1.0;
  direction(2, 2) = -1.0;
  const double origin[3] = { 0.0, 11 * 1.5, 9 * 2.0 };
  for (auto * image : { static_cast<itk::ImageBase<3> *>(flipped.color.GetPointer()),
                        static_cast<itk::ImageBase<3> *>(flipped.alpha.GetPointer()) })
  {
    image->SetDirection(direction);
    image->SetOrigin(origin);
  }
  auto a = MakeCaster(plain, 25);
  auto b = MakeCaster(flipped, 25);
  for (auto * c : { a.GetPointer(), b.GetPointer() })
  {
    c->SetViewDirection(V(0.5, 1, -0.3));
    c->SetViewUp(V(0, 0, 1));
    c->Update();
  }
  double worst = 0;
  for (size_t i = 0; i < 25 * 25; ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      worst = std::max(
        worst, double(std::abs(a->GetOutput()->GetBufferPointer()[i][c] - b->GetOutput()->GetBufferPointer()[i][c])));
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(Center(a->GetOutput())[3], 0.3f);
  // At most six clip planes.
  for (int k = 0; k < 7; ++k)
  {
    a->AddClipPlane(itk::Point<double, 3>(0.0), V(1, 0, 0));
  }
  COLORVOL_EXPECT_ITK_EXCEPTION(a->Update(), "at most 6 clip planes", "7");
}
