/*=========================================================================
 *
 *  Tests of ColorVolumeRayCastImageFilter's PartialRegion: the parts of a partition of the
 *  volume, each rendered from buffers that hold only its bricks' inputs and composited front to
 *  back with the over operator, give the whole rendering; the part's requested regions; errors.
 *
 *=========================================================================*/
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkHeldRegionImageSource.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "ColorVolumeTestHelpers.h"
#include "RayCastTestHelpers.h"

#include <cmath>
#include <functional>
#include <string>
#include <vector>

using namespace RayCastTest;

namespace
{
using RGB8 = itk::RGBPixel<unsigned char>;
using Color8Image = itk::Image<RGB8, 3>;
using Caster8 = itk::ColorVolumeRayCastImageFilter<Color8Image, AlphaImage, OutImage>;

struct Phantom8
{
  Color8Image::Pointer color;
  AlphaImage::Pointer alpha;
};

/** A textured ball in empty space with a dense core, 8-bit color; no brick size divides it. */
Phantom8
TexturedBall8()
{
  const itk::Size<3> size = { { 45, 38, 29 } };
  Phantom8 p;
  p.color = Color8Image::New();
  p.alpha = AlphaImage::New();
  const double spacing[3] = { 1.0, 1.25, 1.5 };
  for (auto * image : { static_cast<itk::ImageBase<3> *>(p.color.GetPointer()),
                        static_cast<itk::ImageBase<3> *>(p.alpha.GetPointer()) })
  {
    image->SetRegions(size);
    image->SetSpacing(spacing);
  }
  p.color->Allocate();
  p.alpha->Allocate();
  itk::ImageRegionIteratorWithIndex<Color8Image> c(p.color, p.color->GetLargestPossibleRegion());
  itk::ImageRegionIterator<AlphaImage> a(p.alpha, p.alpha->GetLargestPossibleRegion());
  for (; !c.IsAtEnd(); ++c, ++a)
  {
    const auto i = c.GetIndex();
    const unsigned h = unsigned(i[0] * 73856093u) ^ unsigned(i[1] * 19349663u) ^ unsigned(i[2] * 83492791u);
    const double x = i[0] - 22.0, y = i[1] - 19.0, z = i[2] - 14.0;
    const double r = std::sqrt(x * x + y * y + z * z);
    a.Set(float(std::min(1.0, (r < 15.0 ? 0.12 + 0.1 * double(h % 7) / 7.0 : 0.0) + (r < 7.0 ? 0.5 : 0.0))));
    const unsigned char rgb[3] = { static_cast<unsigned char>(80 + 150 * (h % 11) / 11),
                                   static_cast<unsigned char>(50 + 5 * i[1]),
                                   static_cast<unsigned char>(200 - 5 * i[2]) };
    c.Set(RGB8(rgb));
  }
  return p;
}

/** \a whole's pixels in \a region only, its largest region still the whole volume (as a chunk of a
 * volume that no process holds whole), through HeldRegionImageSource. */
template <typename TImage>
typename itk::HeldRegionImageSource<TImage>::Pointer
OnlyRegion(const TImage * whole, const itk::ImageRegion<3> & region)
{
  auto held = TImage::New();
  held->CopyInformation(whole);
  held->SetRegions(region);
  held->Allocate();
  itk::ImageRegionConstIterator<TImage> in(whole, region);
  itk::ImageRegionIterator<TImage> out(held, region);
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(in.Get());
  }
  auto source = itk::HeldRegionImageSource<TImage>::New();
  source->SetImage(held);
  source->SetLargestRegion(whole->GetLargestPossibleRegion());
  return source; // the caller keeps it: an image holds its source weakly
}

OutImage::Pointer
Update(Caster8 * caster)
{
  caster->Modified();
  caster->Update();
  OutImage::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** The parts of \a p's bricks rendered one by one from their own buffers and composited with the
 * over operator in \a order (the caster's front-to-back order, or reversed). */
OutImage::Pointer
ComposeParts(const Phantom8 & p, const std::function<void(Caster8 *)> & set, unsigned int brick, bool reversed = false)
{
  auto planner = Caster8::New();
  planner->SetColorImage(p.color);
  planner->SetOpacityImage(p.alpha);
  planner->SetBrickSize(brick);
  set(planner);
  planner->UpdateOutputInformation();
  auto order = planner->GetBrickRegionsFrontToBack();
  if (reversed)
  {
    std::reverse(order.begin(), order.end());
  }
  OutImage::Pointer sum;
  for (const auto & region : order)
  {
    // Each part's inputs hold what it reads: its region, one voxel of color above, one of opacity
    // either side (within the volume).
    itk::ImageRegion<3> colorRegion = region, alphaRegion = region;
    for (unsigned int k = 0; k < 3; ++k)
    {
      colorRegion.SetSize(k, region.GetSize(k) + 1);
      alphaRegion.SetIndex(k, region.GetIndex(k) - 1);
      alphaRegion.SetSize(k, region.GetSize(k) + 3);
    }
    colorRegion.Crop(p.color->GetLargestPossibleRegion());
    alphaRegion.Crop(p.alpha->GetLargestPossibleRegion());
    const auto colorSource = OnlyRegion(p.color.GetPointer(), colorRegion);
    const auto alphaSource = OnlyRegion(p.alpha.GetPointer(), alphaRegion);
    auto part = Caster8::New();
    part->SetColorImage(colorSource->GetOutput());
    part->SetOpacityImage(alphaSource->GetOutput());
    part->SetBrickSize(brick);
    set(part);
    part->SetPartialRegion(region);
    const auto image = Update(part);
    if (!sum)
    {
      sum = image;
      continue;
    }
    itk::ImageRegionIterator<OutImage> s(sum, sum->GetLargestPossibleRegion());
    itk::ImageRegionConstIterator<OutImage> b(image, image->GetLargestPossibleRegion());
    for (; !s.IsAtEnd(); ++s, ++b)
    {
      RGBAF front = s.Get();
      const float t = 1.0f - front[3];
      for (unsigned int c = 0; c < 4; ++c)
      {
        front[c] += t * b.Get()[c];
      }
      s.Set(front);
    }
  }
  return sum;
}

double
MaxDifference(const OutImage * a, const OutImage * b)
{
  double worst = 0.0;
  itk::ImageRegionConstIterator<OutImage> i(a, a->GetLargestPossibleRegion());
  itk::ImageRegionConstIterator<OutImage> j(b, b->GetLargestPossibleRegion());
  for (; !i.IsAtEnd(); ++i, ++j)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      worst = std::max(worst, double(std::abs(i.Get()[c] - j.Get()[c])));
    }
  }
  return worst;
}

struct PartScene
{
  std::string name;
  std::function<void(Caster8 *)> set;
};

std::vector<PartScene>
PartScenes()
{
  const auto size = [](Caster8 * c) { c->SetOutputSize({ { 40, 40 } }); };
  return {
    { "anterior", [size](Caster8 * c) { size(c), c->SetView(Caster8::ViewEnum::Anterior); } },
    { "left, two segments per voxel",
      [size](Caster8 * c) { size(c), c->SetView(Caster8::ViewEnum::Left), c->SetSampleDistance(0.5); } },
    { "oblique", [size](Caster8 * c) { size(c), c->SetViewDirection(V(0.35, 0.8, -0.45)); } },
    { "through brick corners", [size](Caster8 * c) { size(c), c->SetViewDirection(V(1, 1, 1)); } },
    { "perspective",
      [size](Caster8 * c) {
        size(c), c->SetViewDirection(V(-0.3, 1, 0.2)), c->SetProjection(Caster8::ProjectionEnum::Perspective);
      } },
    { "perspective inside",
      [size](Caster8 * c) {
        size(c), c->SetViewDirection(V(0.2, 1, -0.1)), c->SetProjection(Caster8::ProjectionEnum::Perspective);
        c->SetViewAngle(80.0), c->SetCameraDistance(4.0);
      } },
  };
}
} // namespace

TEST(ColorVolumeRayCastParts, PartsCompositedFrontToBackGiveTheWholeRendering)
{
  // Mathematically the over operator of the parts is the whole ray's compositing; in float it
  // rounds differently: a few ulps of 1 per part a ray crosses (up to 15 here), so early
  // termination off, within 1e-5 (1/400 of an 8-bit code). With it (0.99) each part stops on its
  // own: within 1 - 0.99 per component. Negative control: the parts back to front differ by far
  // more. Whole parts (CellFacePieces off; see CellFacePiecesAcrossPartsStayClose).
  const Phantom8 p = TexturedBall8();
  for (const auto & scene : PartScenes())
  {
    for (const bool shading : { true, false })
    {
      for (const double threshold : { 1.0, 0.99 })
      {
        const auto set = [&](Caster8 * c) {
          scene.set(c);
          c->SetShading(shading);
          c->SetEarlyRayTerminationThreshold(threshold);
          c->CellFacePiecesOff();
        };
        auto whole = Caster8::New();
        whole->SetColorImage(p.color);
        whole->SetOpacityImage(p.alpha);
        set(whole);
        const auto expected = Update(whole);
        for (const unsigned int brick :
             threshold == 1.0 ? std::vector<unsigned int>{ 8, 16 } : std::vector<unsigned int>{ 16 })
        {
          const auto parts = ComposeParts(p, set, brick);
          const std::string what = scene.name + (shading ? ", shaded" : "") + ", threshold " +
                                   std::to_string(threshold) + ", bricks " + std::to_string(brick);
          EXPECT_LE(MaxDifference(parts, expected), threshold == 1.0 ? 1e-5 : 0.01 + 1e-5) << what;
        }
        if (threshold == 1.0)
        {
          EXPECT_GT(MaxDifference(ComposeParts(p, set, 16, true), expected), 0.05) << scene.name;
        }
      }
    }
  }
}

TEST(ColorVolumeRayCastParts, CellFacePiecesAcrossPartsStayClose)
{
  // With CellFacePieces a sample (a part of a segment) cut by the faces of cells is one sample in
  // one render, its pieces' records weighted by their lengths; cut by the face between two
  // PartialRegions it is two, each region's pieces composited on their own. So the parts
  // composited front to back are close to the whole rendering, not the same: within 0.0125 per
  // component (3.2 codes of 8 bits) on this textured ball seen from inside, early termination off.
  const Phantom8 p = TexturedBall8();
  for (const auto & scene : PartScenes())
  {
    if (scene.name != "perspective inside")
    {
      continue;
    }
    for (const bool shading : { true, false })
    {
      const auto set = [&](Caster8 * c) {
        scene.set(c);
        c->SetShading(shading);
        c->SetEarlyRayTerminationThreshold(1.0);
        c->CellFacePiecesOn();
      };
      auto whole = Caster8::New();
      whole->SetColorImage(p.color);
      whole->SetOpacityImage(p.alpha);
      set(whole);
      const auto expected = Update(whole);
      const double difference = MaxDifference(ComposeParts(p, set, 16), expected);
      std::cout << scene.name << (shading ? ", shaded" : "") << ": parts in pieces within " << difference << "\n";
      EXPECT_LE(difference, 0.0125) << scene.name << (shading ? ", shaded" : "");
      EXPECT_GT(MaxDifference(ComposeParts(p, set, 16, true), expected), 0.05) << "back to front (the control)";
    }
  }
}

TEST(ColorVolumeRayCastParts, APartReadsOnlyItsBricksInputs)
{
  // Buffers that hold the part's region, one voxel of color above and one of opacity either side
  // are enough (the whole volume is only the largest region); one voxel less of opacity below is
  // not, and the caster says so instead of reading outside the buffer.
  const Phantom8 p = TexturedBall8();
  itk::ImageRegion<3> region;
  region.SetIndex({ { 16, 0, 16 } });
  region.SetSize({ { 16, 38, 13 } }); // the last brick along z ends at the volume's end
  itk::ImageRegion<3> color, alpha;
  color.SetIndex({ { 16, 0, 16 } });
  color.SetSize({ { 17, 38, 13 } });
  alpha.SetIndex({ { 15, 0, 15 } });
  alpha.SetSize({ { 19, 38, 14 } });
  const auto render = [&](const itk::ImageRegion<3> & opacityHeld) {
    const auto colorSource = OnlyRegion(p.color.GetPointer(), color);
    const auto alphaSource = OnlyRegion(p.alpha.GetPointer(), opacityHeld);
    auto part = Caster8::New();
    part->SetColorImage(colorSource->GetOutput());
    part->SetOpacityImage(alphaSource->GetOutput());
    part->SetBrickSize(16);
    part->SetView(Caster8::ViewEnum::Anterior);
    part->SetOutputSize({ { 48, 48 } });
    part->SetPartialRegion(region);
    EXPECT_TRUE(part->GetUsePartialRegion());
    return Update(part);
  };
  const auto image = render(alpha);
  float most = 0.0f;
  itk::ImageRegionConstIterator<OutImage> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    most = std::max(most, it.Get()[3]);
  }
  EXPECT_GT(most, 0.3f); // the part holds the ball's core
  itk::ImageRegion<3> less = alpha;
  less.SetIndex(0, 16);
  less.SetSize(0, 18);
  EXPECT_THROW(render(less), itk::ExceptionObject);

  auto c = Caster8::New();
  c->SetPartialRegion(region);
  const auto mtime = c->GetMTime();
  c->RemovePartialRegion();
  EXPECT_GT(c->GetMTime(), mtime);
  EXPECT_FALSE(c->GetUsePartialRegion());
}

TEST(ColorVolumeRayCastParts, RegionsThatAreNoUnionOfBricksAndOtherMisusesThrow)
{
  const Phantom8 p = TexturedBall8();
  const auto attempt = [&](const std::function<void(Caster8 *)> & set) -> std::string {
    auto c = Caster8::New();
    c->SetColorImage(p.color);
    c->SetOpacityImage(p.alpha);
    c->SetOutputSize({ { 16, 16 } });
    c->SetBrickSize(16);
    set(c);
    try
    {
      c->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      return e.GetDescription();
    }
    return "";
  };
  itk::ImageRegion<3> misaligned;
  misaligned.SetIndex({ { 8, 0, 0 } });
  misaligned.SetSize({ { 16, 16, 16 } });
  EXPECT_NE(attempt([&](Caster8 * c) { c->SetPartialRegion(misaligned); }).find("is not a union of the render region"),
            std::string::npos);
  itk::ImageRegion<3> good;
  good.SetSize({ { 16, 16, 16 } });
  EXPECT_NE(attempt([&](Caster8 * c) { c->SetPartialRegion(good), c->SetBrickSize(0); }).find("needs a BrickSize"),
            std::string::npos);
  EXPECT_NE(attempt([&](Caster8 * c) { c->SetPartialRegion(good), c->ShadowsOn(); }).find("cannot render shadows"),
            std::string::npos);
  EXPECT_EQ(attempt([&](Caster8 * c) { c->SetPartialRegion(good); }), "");
  // Float color: its scale is the whole region's.
  const Phantom f = MakePhantom({ { 16, 16, 16 } }, V(1, 1, 1), [](const itk::Index<3> &, ColorF & col, float & a) {
    col = Color(0.5f, 0.5f, 0.5f);
    a = 0.1f;
  });
  auto c = MakeCaster(f, 16);
  c->SetBrickSize(8);
  c->SetPartialRegion(good);
  EXPECT_THROW(c->Update(), itk::ExceptionObject);
}

TEST(ColorVolumeRayCastParts, AllAPartColorsLiesInItsFootprint)
{
  // Every pixel a part colors lies in GetPartialRegionFootprint(), and the footprint requested
  // alone gives those pixels bit for bit (the rest of the image is never computed).
  const Phantom8 p = TexturedBall8();
  for (const auto & scene : PartScenes())
  {
    auto planner = Caster8::New();
    planner->SetColorImage(p.color);
    planner->SetOpacityImage(p.alpha);
    planner->SetBrickSize(16);
    scene.set(planner);
    planner->UpdateOutputInformation();
    for (const auto & region : planner->GetBrickRegionsFrontToBack())
    {
      auto part = Caster8::New();
      part->SetColorImage(p.color);
      part->SetOpacityImage(p.alpha);
      part->SetBrickSize(16);
      scene.set(part);
      part->SetPartialRegion(region);
      const auto whole = Update(part);
      part->UpdateOutputInformation();
      const auto footprint = part->GetPartialRegionFootprint();
      itk::ImageRegionConstIteratorWithIndex<OutImage> it(whole, whole->GetLargestPossibleRegion());
      for (; !it.IsAtEnd(); ++it)
      {
        const bool colored = it.Get()[3] != 0.0f || it.Get()[0] != 0.0f;
        EXPECT_TRUE(!colored || footprint.IsInside(it.GetIndex()))
          << scene.name << " " << region << " " << it.GetIndex();
      }
      if (footprint.GetNumberOfPixels() == 0)
      {
        continue;
      }
      part->GetOutput()->SetRequestedRegion(footprint);
      part->Modified();
      part->Update();
      EXPECT_EQ(part->GetOutput()->GetBufferedRegion(), footprint);
      itk::ImageRegionConstIteratorWithIndex<OutImage> f(part->GetOutput(), footprint);
      for (; !f.IsAtEnd(); ++f)
      {
        ASSERT_EQ(f.Get(), whole->GetPixel(f.GetIndex())) << scene.name;
      }
    }
  }
}
