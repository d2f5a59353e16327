/*=========================================================================
 *
 *  Tests of ColorVolumeRayCastImageFilter in bricks: bit-identical to the whole records for any
 *  budget, brick size, view, cut and thread count; only the bricks rays reach are pulled; the
 *  bricks' visibility order; the budget's errors.
 *
 *=========================================================================*/
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSource.h"
#include "itkImageToImageFilter.h"
#include "itkRayCastBrickCache.h"

#include "ColorVolumeTestHelpers.h"
#include "RayCastTestHelpers.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace RayCastTest;

namespace
{
/** A pass-through filter that records the regions it was asked for (what the caster pulls). */
template <typename TImage>
class RegionRecorder : public itk::ImageToImageFilter<TImage, TImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RegionRecorder);
  using Self = RegionRecorder;
  using Superclass = itk::ImageToImageFilter<TImage, TImage>;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(RegionRecorder, ImageToImageFilter);

  std::vector<typename TImage::RegionType> regions;

protected:
  RegionRecorder() = default;
  void
  GenerateData() override
  {
    this->AllocateOutputs();
    const auto region = this->GetOutput()->GetRequestedRegion();
    regions.push_back(region);
    itk::ImageRegionConstIterator<TImage> in(this->GetInput(), region);
    itk::ImageRegionIterator<TImage> out(this->GetOutput(), region);
    for (; !in.IsAtEnd(); ++in, ++out)
    {
      out.Set(in.Get());
    }
  }
};

/** A source of a constant image of any size that makes only the requested region (as a reader of
 * a large file would): volumes too large to hold whole in a test. */
template <typename TImage>
class ConstantSource : public itk::ImageSource<TImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ConstantSource);
  using Self = ConstantSource;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(ConstantSource, ImageSource);

  typename TImage::SizeType size{};
  typename TImage::PixelType value{};

protected:
  ConstantSource() = default;
  void
  GenerateOutputInformation() override
  {
    this->GetOutput()->SetLargestPossibleRegion(typename TImage::RegionType(size));
  }
  void
  GenerateData() override
  {
    this->AllocateOutputs();
    this->GetOutput()->FillBuffer(value);
  }
};

/** A textured volume whose size no brick size divides: noisy color, opacity with empty space,
 * a dense core and fine structure (normals that change from voxel to voxel). */
Phantom
TexturedPhantom(const itk::Size<3> & size = { { 45, 38, 29 } }, const Vec & spacing = V(1.0, 1.25, 1.5))
{
  return MakePhantom(size, spacing, [](const itk::Index<3> & i, ColorF & col, float & a) {
    const unsigned h = unsigned(i[0] * 73856093u) ^ unsigned(i[1] * 19349663u) ^ unsigned(i[2] * 83492791u);
    const double x = i[0] - 22.0, y = i[1] - 19.0, z = i[2] - 14.0;
    const double r = std::sqrt(x * x + y * y + z * z);
    const double shell = r < 15.0 ? 0.15 + 0.1 * double(h % 7) / 7.0 : 0.0;
    const double core = r < 7.0 ? 0.5 : 0.0;
    a = float(std::min(1.0, shell + core));
    col = Color(0.3f + 0.6f * float(h % 11) / 11.0f, 0.2f + 0.02f * float(i[1]), 0.8f - 0.02f * float(i[2]));
  });
}

OutImage::Pointer
Render(Caster * caster)
{
  caster->Modified();
  caster->Update();
  OutImage::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** The scenes the bricks must reproduce: anatomical views (the axial march, on the voxel planes at
 * one and at two segments per voxel, and off them), oblique, perspective outside and inside the volume, crops and clip
 * planes that cut bricks, with and without shading. */
struct Scene
{
  std::string name;
  std::function<void(Caster *)> set;
};

std::vector<Scene>
Scenes()
{
  std::vector<Scene> scenes;
  for (const View view : { View::Left, View::Anterior, View::Superior, View::Inferior, View::Posterior, View::Right })
  {
    scenes.push_back({ "view " + std::to_string(int(view)), [view](Caster * c) { c->SetView(view); } });
  }
  // Along an axis at other sample distances (spacing 1, 1.25, 1.5): two segments per voxel of x;
  // two voxels of y, eight of x per segment.
  const auto along = [&scenes](const char * name, View view, double distance) {
    scenes.push_back({ name, [view, distance](Caster * c) {
                        c->SetView(view);
                        c->SetSampleDistance(distance);
                      } });
  };
  along("two segments per voxel", View::Left, 0.5);
  along("two voxels per segment", View::Anterior, 2.5);
  along("eight voxels per segment", View::Left, 8.0);
  // No whole fraction or multiple of the voxel along the ray (the axial march off the voxel
  // planes), and with a clip plane.
  along("0.9 voxel per segment", View::Left, 0.9);
  along("2.7 voxels per segment", View::Superior, 2.7 * 1.5);
  scenes.push_back({ "0.7 voxel per segment, clipped", [](Caster * c) {
                      c->SetView(View::Posterior);
                      c->SetSampleDistance(0.875);
                      itk::Point<double, 3> point;
                      point[0] = 20.0, point[1] = 17.0, point[2] = 13.3;
                      c->AddClipPlane(point, V(0.2, -1.0, 0.0));
                    } });
  scenes.push_back({ "four voxels per segment, clipped", [](Caster * c) {
                      c->SetView(View::Inferior);
                      c->SetSampleDistance(6.0);
                      itk::Point<double, 3> point;
                      point[0] = 20.0, point[1] = 17.0, point[2] = 13.3;
                      c->AddClipPlane(point, V(0.0, 0.0, -1.0));
                    } });
  scenes.push_back({ "oblique", [](Caster * c) { c->SetViewDirection(V(0.35, 0.8, -0.45)); } });
  scenes.push_back({ "oblique through brick corners", [](Caster * c) { c->SetViewDirection(V(1, 1, 1)); } });
  scenes.push_back({ "perspective outside", [](Caster * c) {
                      c->SetViewDirection(V(-0.3, 1, 0.2));
                      c->SetProjection(Projection::Perspective);
                    } });
  scenes.push_back({ "perspective inside", [](Caster * c) {
                      c->SetViewDirection(V(0.2, 1, -0.1));
                      c->SetProjection(Projection::Perspective);
                      c->SetViewAngle(80.0);
                      c->SetCameraDistance(4.0);
                    } });
  scenes.push_back({ "crop cutting bricks", [](Caster * c) {
                      c->SetViewDirection(V(0.2, 1, 0.3));
                      itk::ImageRegion<3> crop;
                      crop.SetIndex({ { 5, 3, 9 } });
                      crop.SetSize({ { 30, 27, 13 } });
                      c->SetCropRegion(crop);
                    } });
  scenes.push_back({ "clip planes and cut-away", [](Caster * c) {
                      c->SetViewDirection(V(-0.6, 0.7, 0.25));
                      itk::Point<double, 3> point;
                      point[0] = 20.0, point[1] = 17.0, point[2] = 20.0;
                      c->AddClipPlane(point, V(0.3, -0.2, 1.0));
                      c->CutAwayOn();
                    } });
  scenes.push_back({ "early termination", [](Caster * c) {
                      c->SetView(View::Superior);
                      c->SetEarlyRayTerminationThreshold(0.95);
                    } });
  return scenes;
}

void
Reset(Caster * c)
{
  c->SetView(View::Anterior);
  c->SetProjection(Projection::Orthographic);
  c->SetViewAngle(30.0);
  c->SetCameraDistance(0.0);
  c->SetSampleDistance(0.0);
  c->RemoveCrop();
  c->RemoveAllClipPlanes();
  c->CutAwayOff();
  c->SetEarlyRayTerminationThreshold(1.0);
}
} // namespace

TEST(ColorVolumeRayCastBricks, BitIdenticalToTheWholeRecordsForAnyBrickSizeViewCutAndThreads)
{
  const Phantom p = TexturedPhantom();
  auto caster = MakeCaster(p, 40);
  // (CellFacePieces: a part of a ray cut at a brick's face pauses between its pieces)
  for (const bool pieces : { false, true })
  {
    caster->SetCellFacePieces(pieces);
    for (const bool shading : { true, false })
    {
      caster->SetShading(shading);
      for (const Scene & scene : Scenes())
      {
        Reset(caster);
        scene.set(caster);
        caster->SetBrickSize(0);
        caster->SetNumberOfWorkUnits(2);
        const OutImage::Pointer whole = Render(caster);
        ASSERT_EQ(caster->GetBrickSizeUsed(), 0u);
        for (const unsigned int brick : { 8u, 16u, 24u, 64u })
        {
          for (const unsigned int units : { 1u, 2u })
          {
            caster->SetBrickSize(brick);
            caster->SetNumberOfWorkUnits(units);
            const OutImage::Pointer bricked = Render(caster);
            ASSERT_EQ(caster->GetBrickSizeUsed(), brick);
            EXPECT_TRUE(ColorVolumeTest::BitIdentical(whole.GetPointer(), bricked.GetPointer()))
              << scene.name << (shading ? ", shaded" : ", unshaded") << (pieces ? ", cell-face pieces" : "")
              << ", bricks of " << brick << ", " << units << " work units";
          }
        }
      }
    }
  }
  caster->SetCellFacePieces(false);
  // Negative control: the same comparison sees one voxel's change.
  Reset(caster);
  caster->SetBrickSize(0);
  const OutImage::Pointer whole = Render(caster);
  Phantom changed = TexturedPhantom();
  changed.alpha->SetPixel({ { 22, 5, 14 } }, 0.9f);
  auto other = MakeCaster(changed, 40);
  other->SetBrickSize(16);
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(whole.GetPointer(), Render(other).GetPointer()));
}

TEST(ColorVolumeRayCastBricks, ABudgetOfOneBrickHoldsOneAndBuildsEachBrickOnce)
{
  const Phantom p = TexturedPhantom();
  auto caster = MakeCaster(p, 48);
  caster->SetViewDirection(V(0.4, 0.9, -0.3));
  const OutImage::Pointer whole = Render(caster);
  // 16^3 bricks: the largest (with the padding) is 19 x 19 x 19 records of 16 bytes, 109,760 bytes
  // in whole 64-byte lines; the budget holds one of them, far below a slab of the volume.
  caster->SetBrickSize(16);
  caster->SetMemoryBudget((19 * 19 * 19 * 16 + 63) / 64 * 64);
  const OutImage::Pointer bricked = Render(caster);
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(whole.GetPointer(), bricked.GetPointer()));
  EXPECT_EQ(caster->GetNumberOfBricks(), 3u * 3u * 2u);
  EXPECT_LE(caster->GetPeakRecordBytes(), caster->GetMemoryBudget());
  EXPECT_GT(caster->GetPeakRecordBytes(), 0u);
  // Front to back, each brick is built at most once per render.
  EXPECT_LE(caster->GetNumberOfBrickBuilds(), caster->GetNumberOfBricks());
  // A budget for everything keeps the bricks: a new camera builds none.
  caster->SetMemoryBudget(64u << 20);
  Render(caster);
  caster->SetViewDirection(V(-0.4, 0.9, 0.3));
  Render(caster);
  EXPECT_EQ(caster->GetNumberOfBrickBuilds(), 0u);
}

TEST(ColorVolumeRayCastBricks, ABudgetForHalfTheBricksRebuildsOnlyWhatItCannotHold)
{
  // 18 bricks of 16^3, the largest 109,760 bytes of records: a budget of 9 of them. Every frame
  // visits the bricks once, front to back; evicting the least recently used would evict the very
  // bricks the next frame needs first, and rebuild all 18 at every frame.
  const Phantom p = TexturedPhantom();
  auto caster = MakeCaster(p, 48);
  caster->SetViewDirection(V(0.4, 0.9, -0.3));
  caster->SetBrickSize(16);
  caster->SetMemoryBudget(9 * ((19 * 19 * 19 * 16 + 63) / 64 * 64));
  const OutImage::Pointer first = Render(caster);
  const itk::SizeValueType built = caster->GetNumberOfBrickBuilds();
  ASSERT_EQ(caster->GetNumberOfBricks(), 18u);
  ASSERT_GT(built, 12u); // the view reaches most bricks
  for (int frame = 0; frame < 3; ++frame)
  {
    const OutImage::Pointer again = Render(caster);
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(first.GetPointer(), again.GetPointer()));
    EXPECT_LE(caster->GetNumberOfBrickBuilds(), built - 6) << "frame " << frame << " rebuilt what the budget held";
    EXPECT_GT(caster->GetNumberOfBrickBuilds(), 0u) << "more bricks kept than the budget holds";
    EXPECT_LE(caster->GetPeakRecordBytes(), caster->GetMemoryBudget());
  }
}

TEST(ColorVolumeRayCastBricks, ABudgetBelowOneBrickOrBelowShadowRecordsIsAClearError)
{
  const Phantom p = TexturedPhantom();
  auto caster = MakeCaster(p, 16);
  caster->SetBrickSize(16);
  caster->SetMemoryBudget(4096);
  try
  {
    caster->Update();
    ADD_FAILURE() << "a budget below one brick rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    EXPECT_NE(what.find("MemoryBudget"), std::string::npos) << what;
    EXPECT_NE(what.find("16^3"), std::string::npos) << what;
  }
  caster->SetBrickSize(12);
  EXPECT_THROW(caster->Update(), itk::ExceptionObject); // not a multiple of 8
  // Shadows in bricks hold the render region's alpha whole beside the bricks (4 bytes per padded
  // record, 21 x 21 x 21 here): a budget for one brick alone is not enough, and says so.
  caster->SetBrickSize(16);
  caster->ShadowsOn();
  caster->SetLightDirection(V(1, 0.5, -1));
  caster->SetMemoryBudget((19 * 19 * 19 * 16 + 63) / 64 * 64);
  try
  {
    caster->Update();
    ADD_FAILURE() << "a budget below the shadows' alpha and one brick rendered";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    EXPECT_NE(what.find("with shadows the render region's alpha is held whole"), std::string::npos) << what;
    EXPECT_NE(what.find("MemoryBudget"), std::string::npos) << what;
  }
}

TEST(ColorVolumeRayCastBricks, ShadowsInBricksAreTheWholeRecordsShadowsBitForBit)
{
  // Shadow rays leave the brick their sample is in: in bricks they read the whole render region's
  // alpha (RayCastShadowAlpha), gathered from every brick first, with the same bits as the whole
  // records. Every scene of the bricks' test with shadows from two lights, bricks of 8 and 16
  // voxels (the latter on a budget of the alpha and two bricks), 1 and 2 work units.
  const Phantom p = TexturedPhantom();
  auto caster = MakeCaster(p, 40);
  caster->SetShading(true);
  caster->ShadowsOn();
  const auto padded = [&p] {
    const auto size = p.color->GetLargestPossibleRegion().GetSize();
    return size_t(size[0] + 5) * size_t(size[1] + 5) * size_t(size[2] + 5) * 4;
  }();
  size_t differFromUnshadowed = 0, scenes = 0;
  for (const auto & light : { V(1, 0.5, -1), V(-0.2, -1, 0.4) })
  {
    caster->SetLightDirection(light);
    for (const Scene & scene : Scenes())
    {
      Reset(caster);
      scene.set(caster);
      caster->SetBrickSize(0);
      caster->SetMemoryBudget(0);
      caster->SetNumberOfWorkUnits(2);
      const OutImage::Pointer whole = Render(caster);
      ASSERT_EQ(caster->GetBrickSizeUsed(), 0u);
      for (const unsigned int brick : { 8u, 16u })
      {
        for (const unsigned int units : { 1u, 2u })
        {
          caster->SetBrickSize(brick);
          caster->SetMemoryBudget(brick == 16 ? padded + 2 * ((19 * 19 * 19 * 16 + 63) / 64 * 64) : 0);
          caster->SetNumberOfWorkUnits(units);
          const OutImage::Pointer bricked = Render(caster);
          ASSERT_EQ(caster->GetBrickSizeUsed(), brick);
          EXPECT_TRUE(ColorVolumeTest::BitIdentical(whole.GetPointer(), bricked.GetPointer()))
            << scene.name << ", bricks of " << brick << ", " << units << " work units";
          if (brick == 16)
          {
            EXPECT_LE(caster->GetPeakRecordBytes(), caster->GetMemoryBudget()) << scene.name;
          }
        }
      }
      // Negative control: the shadows darken these scenes (so a bricked render that lost them,
      // reading only its own brick's alpha or none, would be caught above).
      caster->ShadowsOff();
      caster->SetBrickSize(0);
      caster->SetMemoryBudget(0);
      differFromUnshadowed += ColorVolumeTest::BitIdentical(whole.GetPointer(), Render(caster).GetPointer()) ? 0 : 1;
      caster->ShadowsOn();
      ++scenes;
    }
  }
  EXPECT_EQ(differFromUnshadowed, scenes);
}

TEST(ColorVolumeRayCastBricks, FloatColorScaleFoundBrickByBrick)
{
  // Float color beyond 1 in one far corner: the scale is the region's largest component, whichever
  // brick holds it.
  Phantom p = TexturedPhantom();
  p.color->SetPixel({ { 44, 37, 28 } }, Color(7.5f, 0.0f, 0.0f));
  p.alpha->SetPixel({ { 44, 37, 28 } }, 0.5f);
  auto caster = MakeCaster(p, 40);
  caster->SetViewDirection(V(0.3, 1.0, 0.2));
  const OutImage::Pointer whole = Render(caster);
  caster->SetBrickSize(8);
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(whole.GetPointer(), Render(caster).GetPointer()));
}

TEST(ColorVolumeRayCastBricks, OnlyTheBricksRaysReachArePulledThroughThePipeline)
{
  using Color8Image = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  using Caster8 = itk::ColorVolumeRayCastImageFilter<Color8Image, AlphaImage, OutImage>;
  using ColorRecorder = RegionRecorder<Color8Image>;
  using AlphaRecorder = RegionRecorder<AlphaImage>;
  // An opaque slab in front (low y, seen from the anterior: the camera looks along +y), an empty
  // back half; 8-bit color (no color scale to find first).
  const Phantom p = MakePhantom({ { 64, 64, 64 } }, V(1, 1, 1), [](const itk::Index<3> & i, ColorF & col, float & a) {
    a = i[1] < 20 ? 0.6f : 0.0f;
    col = Color(0.8f, 0.4f, 0.2f);
  });
  auto color8 = Color8Image::New();
  color8->SetRegions(p.color->GetLargestPossibleRegion());
  color8->Allocate();
  color8->FillBuffer(itk::RGBPixel<unsigned char>(static_cast<unsigned char>(150)));
  struct Pipeline
  {
    ColorRecorder::Pointer color;
    AlphaRecorder::Pointer alpha;
    Caster8::Pointer caster;
  };
  const auto pipeline = [&](double threshold) {
    Pipeline line{ ColorRecorder::New(), AlphaRecorder::New(), Caster8::New() };
    line.color->SetInput(color8);
    line.alpha->SetInput(p.alpha);
    line.caster->SetColorImage(line.color->GetOutput());
    line.caster->SetOpacityImage(line.alpha->GetOutput());
    line.caster->SetOutputSize({ { 32, 32 } });
    line.caster->SetView(View::Anterior);
    line.caster->SetBrickSize(16);
    line.caster->SetEarlyRayTerminationThreshold(threshold);
    return line;
  };
  // Rays stop within the slab (0.4^5 < 0.01): only the front layer of 4 x 4 bricks is pulled, each
  // once: opacity over the brick's 17 records and one voxel around (at most 19^3), color over
  // its records.
  {
    Pipeline line = pipeline(0.99);
    line.caster->Update();
    EXPECT_EQ(line.caster->GetNumberOfBricks(), 64u);
    EXPECT_EQ(line.alpha->regions.size(), 16u);
    EXPECT_EQ(line.color->regions.size(), 16u);
    for (const auto & region : line.alpha->regions)
    {
      EXPECT_EQ(region.GetIndex(1), 0) << region;
      EXPECT_LE(region.GetNumberOfPixels(), 19u * 19u * 19u) << region;
    }
  }
  // Without early termination every brick is reached: the opacity of all is pulled, the color
  // only of those with opacity (y bricks 0 and 1: the second's one-voxel apron reaches the slab).
  {
    Pipeline line = pipeline(1.0);
    line.caster->Update();
    EXPECT_EQ(line.alpha->regions.size(), 64u);
    EXPECT_EQ(line.color->regions.size(), 32u);
    for (const auto & region : line.color->regions)
    {
      EXPECT_LT(region.GetIndex(1), 32) << "color of an empty brick pulled: " << region;
    }
  }
  // A crop: every pull lies within the crop and its one-voxel apron, and the image is the one of
  // the records whole.
  {
    Pipeline line = pipeline(1.0);
    itk::ImageRegion<3> crop;
    crop.SetIndex({ { 10, 4, 30 } });
    crop.SetSize({ { 20, 12, 9 } });
    line.caster->SetCropRegion(crop);
    line.caster->Update();
    itk::ImageRegion<3> apron = crop;
    apron.PadByRadius(1);
    ASSERT_FALSE(line.alpha->regions.empty());
    for (const auto & region : line.alpha->regions)
    {
      EXPECT_TRUE(apron.IsInside(region)) << region;
    }
    for (const auto & region : line.color->regions)
    {
      EXPECT_TRUE(crop.IsInside(region)) << region;
    }
    OutImage::Pointer bricked = line.caster->GetOutput();
    bricked->DisconnectPipeline();
    line.caster->SetBrickSize(0);
    line.caster->Update();
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(bricked.GetPointer(), line.caster->GetOutput()));
  }
}

TEST(ColorVolumeRayCastBricks, ANewViewOfAPipelineReusesItsBricksAnUpstreamChangeRebuildsThem)
{
  // Two filters between the opacity image and the caster: each brick pulled re-runs both, and
  // modifies the first one's output (the second's input), which must not count as a change.
  using Recorder = RegionRecorder<AlphaImage>;
  const Phantom p = TexturedPhantom();
  auto first = Recorder::New();
  first->SetInput(p.alpha);
  auto second = Recorder::New();
  second->SetInput(first->GetOutput());
  auto caster = MakeCaster(p, 40);
  caster->SetOpacityImage(second->GetOutput());
  caster->SetBrickSize(16);
  caster->SetMemoryBudget(64u << 20);
  caster->SetViewDirection(V(0.4, 0.9, -0.3));
  Render(caster);
  const itk::SizeValueType built = caster->GetNumberOfBrickBuilds();
  const size_t pulls = second->regions.size();
  ASSERT_GT(built, 0u);
  caster->SetViewDirection(V(-0.4, 0.9, 0.3));
  const OutImage::Pointer turned = Render(caster);
  EXPECT_EQ(caster->GetNumberOfBrickBuilds(), 0u) << "a new camera rebuilt bricks of an unchanged pipeline";
  EXPECT_EQ(second->regions.size(), pulls) << "a new camera pulled the pipeline again";
  // The bricks kept give the image of bricks built afresh.
  auto fresh = MakeCaster(p, 40);
  fresh->SetOpacityImage(p.alpha);
  fresh->SetBrickSize(16);
  fresh->SetViewDirection(V(-0.4, 0.9, 0.3));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(turned.GetPointer(), Render(fresh).GetPointer()));
  // A change upstream rebuilds: a filter's parameters, and a user's image two filters up.
  first->Modified();
  Render(caster);
  EXPECT_EQ(caster->GetNumberOfBrickBuilds(), built);
  p.alpha->SetPixel({ { 22, 5, 14 } }, 0.9f);
  p.alpha->Modified();
  const OutImage::Pointer changed = Render(caster);
  EXPECT_EQ(caster->GetNumberOfBrickBuilds(), built);
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(turned.GetPointer(), changed.GetPointer()));
}

TEST(ColorVolumeRayCastBricks, RecordsBeyondTheWholeRecordsLimitAreBrickedByDefault)
{
  // 400 x 330 x 260 voxels: their records (16 bytes each, 549 MB with the padding) would exceed
  // WholeRecordsLimit though the budget holds them. Transparent everywhere: every brick is empty
  // and holds no records of its own.
  auto color = ConstantSource<ColorImage>::New();
  auto alpha = ConstantSource<AlphaImage>::New();
  color->size = alpha->size = { { 400, 330, 260 } };
  color->value = Color(0.5f, 0.4f, 0.3f);
  alpha->value = 0.0f;
  auto caster = Caster::New();
  caster->SetColorImage(color->GetOutput());
  caster->SetOpacityImage(alpha->GetOutput());
  caster->SetOutputSize({ { 16, 16 } });
  caster->SetMemoryBudget(itk::SizeValueType(4) << 30);
  caster->Update();
  EXPECT_EQ(caster->GetBrickSizeUsed(), 64u);
  EXPECT_LT(caster->GetPeakRecordBytes(), Caster::WholeRecordsLimit / 64);
  for (itk::ImageRegionConstIterator<OutImage> it(caster->GetOutput(), caster->GetOutput()->GetBufferedRegion());
       !it.IsAtEnd();
       ++it)
  {
    ASSERT_EQ(it.Get()[3], 0.0f);
  }
  // Below the limit (a crop of the volume) the records are whole, as before.
  itk::ImageRegion<3> crop({ { 100, 100, 100 } }, { { 200, 150, 100 } });
  caster->SetCropRegion(crop);
  caster->Update();
  EXPECT_EQ(caster->GetBrickSizeUsed(), 0u);
}

TEST(ColorVolumeRayCastBricks, VisibilityOrderMeetsEveryRaysBricksFrontToBack)
{
  // Bricks of 8 over a 37 x 21 x 30 region; rays in random directions from eyes inside and
  // outside (perspective) and at infinity (orthographic): along each, the bricks it passes through
  // must come in increasing order.
  itk::RayCastDetail::RayCastVoxelRecords layout;
  const long lo[3] = { 0, 0, 0 }, hi[3] = { 36, 20, 29 };
  layout.SetLayout({ { 0, 0, 0 } }, lo, hi, false);
  itk::RayCastDetail::RayCastBrickCache cache;
  itk::RayCastDetail::RayCastEmptySpaceMap map;
  cache.Configure(layout, itk::RayCastDetail::RayCastVoxelRecords::Key{}, 8, 1u << 30, map);
  ASSERT_EQ(cache.GetNumberOfBricks(), 5 * 3 * 4);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto rank = [](const std::vector<long> & order) {
    std::vector<size_t> r(order.size());
    for (size_t i = 0; i < order.size(); ++i)
    {
      r[size_t(order[i])] = i;
    }
    return r;
  };
  const auto walk = [&](const std::vector<size_t> & r, const double o[3], const double d[3]) {
    // Steps of 0.05 cell along the ray through the padded grid [0, padded - 1)^3.
    long previous = -1;
    for (double t = 0.0; t < 200.0; t += 0.05)
    {
      long cell[3];
      bool inside = true;
      for (int k = 0; k < 3; ++k)
      {
        const double q = o[k] + t * d[k];
        inside = inside && q >= 0.0 && q < double(layout.GetPadded()[k] - 1);
        cell[k] = long(std::floor(q));
      }
      if (!inside)
      {
        continue;
      }
      const long b = cache.BrickOf(cell);
      if (previous >= 0 && r[size_t(b)] < r[size_t(previous)])
      {
        return false;
      }
      previous = b;
    }
    return true;
  };
  int violationsReversed = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    double d[3] = { unit(random), unit(random), unit(random) };
    const bool perspective = trial % 2 == 0;
    // Perspective: the eye anywhere from inside the grid to far outside; orthographic: the ray's
    // origin far behind the volume.
    double eye[3];
    for (int k = 0; k < 3; ++k)
    {
      eye[k] = perspective ? 20.0 + 40.0 * unit(random) : 20.0 - 150.0 * d[k];
    }
    std::vector<long> order = cache.VisibilityOrder(perspective, eye, d);
    const std::vector<size_t> r = rank(order);
    double o[3];
    for (int k = 0; k < 3; ++k)
    {
      o[k] = perspective ? eye[k] : eye[k] + 5.0 * unit(random);
    }
    // A perspective camera's rays leave the eye in every direction; an orthographic one's share d.
    EXPECT_TRUE(walk(r, o, d)) << "trial " << trial;
    std::reverse(order.begin(), order.end());
    violationsReversed += walk(rank(order), o, d) ? 0 : 1;
  }
  // Negative control: the reversed order is wrong for most rays that cross bricks.
  EXPECT_GT(violationsReversed, 200);
}
