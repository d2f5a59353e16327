/*=========================================================================
 *
 *  The ray caster, speed against error: ms/frame of itk::ColorVolumeRayCastImageFilter against
 *  sample distance, early-ray-termination threshold, empty-space skipping, shading and shadows,
 *  each with its image error (RMSE and max, per RGBA channel, in [0, 1]) against a reference
 *  rendered at 1/64 voxel (1/16 with shadows) with the same lighting and no early termination. Two scenes: the
 *  phantom at 512 x 512 x 64 rendered along z into 512 x 512, and the Visible Human head stack
 *  (vhp-head, when ../shared/data is there) from the side. Where VTK (libvtk9-dev) was found at
 *  configure time and an X display exists (xvfb-run), the same 512 x 512 x 64 RGBA scene is
 *  rendered by vtkFixedPointVolumeRayCastMapper (IndependentComponentsOff) in the same run.
 *
 *=========================================================================*/
#include "ColorVolumeBenchmarkCommon.h"
#include "ColorVolumeHeadStack.h"

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"

#include "itkImageFileWriter.h"
#include "itkRGBAPixel.h"
#include "itkSliceStackImageReader.h"

#ifdef COLORVOL_HAVE_VTK
#  include <vtkCamera.h>
#  include <vtkFixedPointVolumeRayCastMapper.h>
#  include <vtkImageData.h>
#  include <vtkNew.h>
#  include <vtkPiecewiseFunction.h>
#  include <vtkRenderWindow.h>
#  include <vtkRenderer.h>
#  include <vtkUnsignedCharArray.h>
#  include <vtkPointData.h>
#  include <vtkVolume.h>
#  include <vtkVolumeProperty.h>
#  include <vtkWindowToImageFilter.h>
#endif

#include <cmath>
#include <iostream>
#include <map>
#include <sstream>
#include <sys/stat.h>

namespace
{
using namespace ColorVolumeBenchmark;
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using FloatImage = itk::Image<float, 3>;
using RenderImage = itk::Image<itk::RGBAPixel<unsigned char>, 2>;
using FloatRender = itk::Image<itk::RGBAPixel<float>, 2>;
using FloatCaster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, FloatRender>;

/** eq. 15 opacity at scale 1/40, the \a background color transparent. */
FloatImage::Pointer
LuvGradientOpacity(const RGBImage * rgb, const itk::RGBPixel<unsigned char> & background)
{
  auto opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::New();
  opacity->SetInput(rgb);
  opacity->SetScale(1.0 / 40.0);
  opacity->SuppressBackgroundOn();
  opacity->SetBackgroundRGB(background);
  opacity->Update();
  return opacity->GetOutput();
}

struct Scene
{
  RGBImage::Pointer rgb;
  FloatImage::Pointer opacity;
  bool top{ true };
  unsigned int size{ 512 };
};

/** The 512 x 512 x 64 phantom with its L*u*v* gradient opacity (eq. 15, background transparent). */
const Scene &
PhantomScene()
{
  static const Scene scene = [] {
    Scene s;
    auto phantom = itk::PhotographicPhantomImageSource<RGBImage>::New();
    phantom->SetSize(RGBImage::SizeType{ { 512, 512, 64 } });
    phantom->Update();
    s.rgb = phantom->GetOutput();
    s.rgb->DisconnectPipeline();
    s.opacity = LuvGradientOpacity(s.rgb, itk::PhotographicPhantomImageSource<RGBImage>::MediumColor());
    s.top = true;
    return s;
  }();
  return scene;
}

std::string
HeadFolder()
{
  const std::string folder = std::string(COLORVOL_SHARED_DATA_DIR) + "/vhp-head";
  struct stat st
  {};
  return stat((folder + "/1020.jpg").c_str(), &st) == 0 ? folder : std::string();
}

/** vhp-head (1020 ... 1160, every 5th slice) cropped to the head, as the main command renders it. */
const Scene &
HeadScene()
{
  static const Scene scene = [] {
    Scene s;
    s.rgb = ColorVolumeTest::ReadHead(HeadFolder());
    s.opacity = LuvGradientOpacity(s.rgb, itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255)));
    s.top = false;
    return s;
  }();
  return scene;
}

/** The real-tissue scene of the VTK comparison: the whole vhp-head slices (512 x 304, 1.32 mm, in
 * LPS as ReadHead reads them, not cropped) resampled linearly along z from 5 mm to 1.25 mm (113
 * slices, 17.6 Mvoxel), eq. 18 opacity on the L*u*v* gradient at its default scale with the white
 * background transparent: anisotropic spacing, the smallest (1.25 mm, the default sample
 * distance) no divisor of the in-plane 1.32 mm. */
const Scene &
ResampledHeadScene()
{
  static const Scene scene = [] {
    using Reader = itk::SliceStackImageReader<RGBImage>;
    auto reader = Reader::New();
    reader->SetPattern(HeadFolder());
    const double sp[3] = { 1.32, 1.32, 5.0 };
    reader->SetOutputSpacing(Reader::SpacingType(sp));
    RGBImage::DirectionType direction;
    direction.SetIdentity();
    direction(1, 1) = -1.0;
    direction(2, 2) = -1.0;
    reader->SetOutputDirection(direction);
    reader->Update();
    const RGBImage * slices = reader->GetOutput();
    const auto in = slices->GetLargestPossibleRegion().GetSize();
    constexpr double outZ = 1.25;
    const auto planes = static_cast<itk::SizeValueType>(std::floor(double(in[2] - 1) * sp[2] / outZ)) + 1;
    auto rgb = RGBImage::New();
    rgb->SetRegions(RGBImage::SizeType{ { in[0], in[1], planes } });
    RGBImage::SpacingType spacing = slices->GetSpacing();
    spacing[2] = outZ;
    rgb->SetSpacing(spacing);
    rgb->SetOrigin(slices->GetOrigin());
    rgb->SetDirection(slices->GetDirection());
    rgb->Allocate();
    const size_t plane = size_t(in[0]) * in[1];
    for (size_t k = 0; k < planes; ++k)
    {
      // (linear between the two slices around z = k 1.25 mm, rounded to the nearest code)
      const double z = double(k) * outZ / sp[2];
      const size_t z0 = std::min(static_cast<size_t>(z), size_t(in[2]) - 1), z1 = std::min(z0 + 1, size_t(in[2]) - 1);
      const double f = z - double(z0);
      const auto * a = slices->GetBufferPointer() + z0 * plane;
      const auto * b = slices->GetBufferPointer() + z1 * plane;
      auto * out = rgb->GetBufferPointer() + k * plane;
      for (size_t i = 0; i < plane; ++i)
      {
        for (unsigned int c = 0; c < 3; ++c)
        {
          out[i][c] = static_cast<unsigned char>(std::lround((1.0 - f) * a[i][c] + f * b[i][c]));
        }
      }
    }
    auto opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::New();
    opacity->SetInput(rgb);
    opacity->SetTransferFunction(
      itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::TransferFunctionEnum::LuvDot18);
    opacity->SuppressBackgroundOn();
    opacity->SetBackgroundRGB(itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255)));
    opacity->Update();
    Scene s;
    s.rgb = rgb;
    s.opacity = opacity->GetOutput();
    s.opacity->DisconnectPipeline();
    s.top = false;
    return s;
  }();
  return scene;
}

struct Settings
{
  double samplesPerVoxel{ 1.0 }; // sample distance = smallest spacing / samplesPerVoxel
  double ert{ 0.99 };
  bool skipping{ true };
  bool shading{ true };
  bool shadows{ false };
  unsigned int size{ 0 }; // output size; 0: the scene's
  std::string view;       // "" (along the scene's axis), "oblique", "perspective" or "inside"
  bool preset{ false };   // along preset instead of the scene's axis
  FloatCaster::ViewEnum presetView{ FloatCaster::ViewEnum::Left };
  bool parts{ true }; // ObliqueSubSampling
  // CellFacePieces (the default: EyeInside)
  FloatCaster::CellFacePiecesEnum pieces{ FloatCaster::CellFacePiecesEnum::EyeInside };
};

FloatCaster::Pointer
MakeCaster(const Scene & scene, const Settings & s, unsigned int threads)
{
  auto caster = FloatCaster::New();
  caster->SetColorImage(scene.rgb);
  caster->SetOpacityImage(scene.opacity);
  caster->SetView(s.preset ? s.presetView : scene.top ? FloatCaster::ViewEnum::Superior : FloatCaster::ViewEnum::Left);
  if (!s.view.empty())
  {
    // Tilted off the index axes (about 22 degrees): every ray crosses voxel planes of all three
    // axes (the end-sampled march). Perspective: the same direction, a 30 degree view angle from
    // outside; inside: the eye a quarter of the volume's diagonal from its centre, 70 degrees.
    itk::Vector<double, 3> view = caster->GetViewDirection();
    view[0] += 0.3;
    view[1] += 0.2;
    view.Normalize();
    caster->SetViewDirection(view);
    if (s.view != "oblique")
    {
      caster->SetProjection(FloatCaster::ProjectionEnum::Perspective);
    }
    if (s.view == "inside")
    {
      const auto & size = scene.rgb->GetLargestPossibleRegion().GetSize();
      const auto & spacing = scene.rgb->GetSpacing();
      double diagonal = 0.0;
      for (unsigned int a = 0; a < 3; ++a)
      {
        diagonal += std::pow(double(size[a]) * spacing[a], 2);
      }
      caster->SetViewAngle(70.0);
      caster->SetCameraDistance(0.25 * std::sqrt(diagonal));
    }
  }
  const unsigned int size = s.size ? s.size : scene.size;
  caster->SetOutputSize({ { size, size } });
  itk::FixedArray<double, 4> background;
  background.Fill(0.0);
  caster->SetBackground(background);
  const auto & spacing = scene.rgb->GetSpacing();
  const double smallest = std::min({ spacing[0], spacing[1], spacing[2] });
  caster->SetSampleDistance(smallest / s.samplesPerVoxel);
  caster->SetEarlyRayTerminationThreshold(s.ert);
  caster->SetEmptySpaceSkipping(s.skipping);
  caster->SetShading(s.shading);
  caster->SetShadows(s.shadows);
  caster->SetObliqueSubSampling(s.parts);
  caster->SetCellFacePieces(s.pieces);
  UseThreads(caster, threads);
  return caster;
}

/** Writes \a image as an 8-bit RGBA PNG into $COLORVOL_BENCHMARK_IMAGES (when set), so that what
 * a benchmark renders can be looked at. */
void
MaybeWrite(const FloatRender * image, const std::string & name)
{
  const char * folder = std::getenv("COLORVOL_BENCHMARK_IMAGES");
  if (!folder)
  {
    return;
  }
  auto out = RenderImage::New();
  out->SetRegions(image->GetLargestPossibleRegion());
  out->Allocate();
  const size_t n = image->GetBufferedRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      const float v = std::min(1.0f, std::max(0.0f, image->GetBufferPointer()[i][c]));
      out->GetBufferPointer()[i][c] = static_cast<unsigned char>(std::lround(v * 255.0f));
    }
  }
  std::string file = name;
  for (char & ch : file)
  {
    ch = (ch == '/' || ch == ':') ? '_' : ch;
  }
  auto writer = itk::ImageFileWriter<RenderImage>::New();
  writer->SetInput(out);
  writer->SetFileName(std::string(folder) + "/" + file + ".png");
  writer->Update();
}

/** The reference's samples per voxel: converged (against 128, its RMSE changes by at most
 * 0.008/255 on the oblique and inside views of both scenes; at 16, the inside views' error read
 * 0.87 where it is 0.72, and finer renderings than the reference seemed to get worse). */
constexpr double ReferenceSamplesPerVoxel = 64.0;
/** With shadows, whose rays march at the sample distance too (the cost grows with its square). */
constexpr double ShadowReferenceSamplesPerVoxel = 16.0;

/** The reference of a scene, lighting and size: ReferenceSamplesPerVoxel samples per voxel (one at
 * the middle of each segment), no early termination. */
const FloatRender *
Reference(const std::string & sceneName,
          const Scene & scene,
          bool shading,
          bool shadows,
          unsigned int size,
          const std::string & view)
{
  static std::map<std::string, FloatRender::Pointer> cache;
  const std::string key = sceneName + (shading ? "+shading" : "") + (shadows ? "+shadows" : "") +
                          (size ? "+" + std::to_string(size) : "") + (view.empty() ? "" : "+" + view);
  auto & image = cache[key];
  if (!image)
  {
    Settings fine;
    // Shadow rays march at the sample distance too, so their cost grows with its square: the
    // shadow benchmarks render 128 x 128.
    fine.samplesPerVoxel = shadows ? ShadowReferenceSamplesPerVoxel : ReferenceSamplesPerVoxel;
    fine.size = size;
    fine.ert = 1.0;
    fine.shading = shading;
    fine.shadows = shadows;
    fine.view = view;
    fine.parts = false; // one sample at the middle of each 1/64-voxel segment, in every view
    auto caster = MakeCaster(scene, fine, 2);
    caster->Update();
    image = caster->GetOutput();
    image->DisconnectPipeline();
    MaybeWrite(image, "reference_" + key);
  }
  return image.GetPointer();
}

void
SetErrorCounters(benchmark::State & state, const FloatRender * image, const FloatRender * reference)
{
  const size_t n = image->GetBufferedRegion().GetNumberOfPixels();
  const auto * a = image->GetBufferPointer();
  const auto * b = reference->GetBufferPointer();
  double sum[4] = {}, worst[4] = {};
  size_t nonFinite = 0;
  for (size_t i = 0; i < n; ++i)
  {
    for (unsigned int c = 0; c < 4; ++c)
    {
      nonFinite += !std::isfinite(a[i][c]);
      const double d = double(a[i][c]) - double(b[i][c]);
      sum[c] += d * d;
      worst[c] = std::max(worst[c], std::abs(d));
    }
  }
  const char * names = "rgba";
  double rmseMax = 0, maxMax = 0;
  for (unsigned int c = 0; c < 4; ++c)
  {
    const double rmse = std::sqrt(sum[c] / double(n));
    state.counters[std::string("rmse_") + names[c]] = rmse;
    state.counters[std::string("max_") + names[c]] = worst[c];
    rmseMax = std::max(rmseMax, rmse);
    maxMax = std::max(maxMax, worst[c]);
  }
  if (nonFinite > 0)
  {
    state.SkipWithError("the rendering holds NaN or infinite values");
  }
  state.counters["rmse"] = rmseMax; // the worst channel
  state.counters["max_error"] = maxMax;
  state.counters["rmse_x255"] = rmseMax * 255.0;
}

std::string
Label(const Settings & s)
{
  std::ostringstream l;
  l << "spv:" << s.samplesPerVoxel << "/ert:" << s.ert << "/skip:" << s.skipping << "/shade:" << s.shading
    << "/shadows:" << s.shadows;
  return l.str();
}
void
BM_RayCast(benchmark::State & state, std::string sceneName, Settings settings)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  if (sceneName == "vhp-head" && HeadFolder().empty())
  {
    state.SkipWithError("vhp-head not found under COLORVOL_SHARED_DATA_DIR");
    return;
  }
  const Scene & scene = sceneName == "vhp-head" ? HeadScene() : PhantomScene();
  const FloatRender * reference =
    Reference(sceneName, scene, settings.shading, settings.shadows, settings.size, settings.view);
  auto caster = MakeCaster(scene, settings, threads);
  // The first update also builds the caster's voxel records (kept while the inputs do not change,
  // so that a new camera, lighting or sampling only re-renders): reported apart.
  const auto t0 = std::chrono::steady_clock::now();
  caster->Update();
  const double firstUpdate = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (auto _ : state)
  {
    caster->Modified();
    caster->Update();
  }
  state.counters["first_update_ms"] = firstUpdate;
  state.counters["threads"] = threads;
  state.counters["samples_per_voxel"] = settings.samplesPerVoxel;
  state.counters["ert"] = settings.ert;
  state.counters["skipping"] = settings.skipping;
  state.counters["shading"] = settings.shading;
  state.counters["shadows"] = settings.shadows;
  SetErrorCounters(state, caster->GetOutput(), reference);
  // (named by every setting that changes the image, so that the views do not overwrite each other)
  MaybeWrite(caster->GetOutput(),
             sceneName + "_" + Label(settings) + (settings.view.empty() ? "" : "_" + settings.view) +
               (settings.parts ? "" : "_parts0") +
               (settings.pieces == FloatCaster::CellFacePiecesEnum::On    ? "_pieces1"
                : settings.pieces == FloatCaster::CellFacePiecesEnum::Off ? "_pieces0"
                                                                          : "") +
               (settings.size ? "_size" + std::to_string(settings.size) : "") + "_threads" + std::to_string(threads));
}

#ifdef COLORVOL_HAVE_VTK
/** A scene as VTK sees it: RGBA unsigned char, alpha = opacity, the scene's spacing along its index
 * axes (VTK's world is the index grid scaled; the direction's flips do not change what a view along
 * an axis costs). */
vtkSmartPointer<vtkImageData>
SceneAsVTK(const Scene & scene)
{
  const auto size = scene.rgb->GetLargestPossibleRegion().GetSize();
  const auto & spacing = scene.rgb->GetSpacing();
  auto data = vtkSmartPointer<vtkImageData>::New();
  data->SetDimensions(int(size[0]), int(size[1]), int(size[2]));
  data->SetSpacing(spacing[0], spacing[1], spacing[2]);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  auto * out = static_cast<unsigned char *>(data->GetScalarPointer());
  const auto * rgb = scene.rgb->GetBufferPointer();
  const float * alpha = scene.opacity->GetBufferPointer();
  const size_t n = size_t(size[0]) * size[1] * size[2];
  for (size_t i = 0; i < n; ++i)
  {
    out[4 * i] = rgb[i][0];
    out[4 * i + 1] = rgb[i][1];
    out[4 * i + 2] = rgb[i][2];
    out[4 * i + 3] = static_cast<unsigned char>(std::lround(std::min(1.0f, std::max(0.0f, alpha[i])) * 255.0f));
  }
  return data;
}

/** VTK's fixed-point caster on \a data (RGBA, IndependentComponentsOff, alpha as opacity per \a
 * unitDistance mm, linear interpolation, samples \a sampleDistance mm apart, one ray per pixel), our
 * lighting when \a shading (ambient 0.3 + diffuse 0.7, no specular term), in an off-screen 512 x 512
 * window. */
struct VTKRendering
{
  vtkNew<vtkPiecewiseFunction> opacity;
  vtkNew<vtkVolumeProperty> property;
  vtkNew<vtkFixedPointVolumeRayCastMapper> mapper;
  vtkNew<vtkVolume> volume;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;

  VTKRendering(vtkImageData * data, bool shading, double sampleDistance, double unitDistance, unsigned int threads)
  {
    opacity->AddPoint(0, 0.0);
    opacity->AddPoint(255, 1.0);
    property->IndependentComponentsOff();
    property->SetScalarOpacity(opacity);
    property->SetScalarOpacityUnitDistance(unitDistance);
    property->SetInterpolationTypeToLinear();
    if (shading)
    {
      property->ShadeOn();
      property->SetAmbient(0.3);
      property->SetDiffuse(0.7);
      property->SetSpecular(0.0);
    }
    mapper->SetInputData(data);
    mapper->AutoAdjustSampleDistancesOff();
    mapper->LockSampleDistanceToInputSpacingOff();
    mapper->SetSampleDistance(sampleDistance);
    mapper->SetImageSampleDistance(1.0);
    mapper->SetNumberOfThreads(int(threads));
    volume->SetMapper(mapper);
    volume->SetProperty(property);
    renderer->AddVolume(volume);
    renderer->SetBackground(0, 0, 0);
    window->SetOffScreenRendering(1);
    window->SetSize(512, 512);
    window->AddRenderer(renderer);
  }
};

void
BM_VTKFixedPointRayCast(benchmark::State & state, bool shading)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  if (!std::getenv("DISPLAY"))
  {
    state.SkipWithError("no X display: run under xvfb-run (scripts/run-benchmarks.sh does)");
    return;
  }
  VTKRendering vtk(SceneAsVTK(PhantomScene()), shading, 1.0, 1.0, threads);
  vtkRenderer * renderer = vtk.renderer;
  vtkRenderWindow * window = vtk.window;
  vtkVolume * volume = vtk.volume;
  // Our camera for this scene (the superior view, 5% margin), so that VTK's image can be compared
  // pixel by pixel with our reference: the same focal point, view-up, and pixel size.
  Settings ours;
  ours.shading = shading;
  const Scene & scene = PhantomScene();
  auto caster = MakeCaster(scene, ours, 1);
  caster->UpdateOutputInformation();
  const double pixelSize = caster->GetOutput()->GetSpacing()[0];
  const auto size = scene.rgb->GetLargestPossibleRegion().GetSize();
  const double focal[3] = { 0.5 * (double(size[0]) - 1.0),
                            0.5 * (double(size[1]) - 1.0),
                            0.5 * (double(size[2]) - 1.0) };
  vtkCamera * camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(focal[0], focal[1], focal[2]);
  camera->SetPosition(focal[0], focal[1], focal[2] + 1000.0); // looking along -z: from superior
  camera->SetViewUp(0.0, -1.0, 0.0);                          // anterior (LPS -y) up
  camera->SetParallelScale(0.5 * double(scene.size) * pixelSize);
  renderer->ResetCameraClippingRange();
  window->Render();
  // Our caster on the same scene and thread count, one frame after each of VTK's: the ratio of the
  // two sums compares frames rendered seconds apart, which this VM's slow and fast phases (up to
  // 30 % apart, tens of seconds long) cannot split as they can split two benchmarks' medians.
  auto paired = MakeCaster(scene, ours, threads);
  paired->Update(); // builds its voxel records, outside the timing
  double vtkSeconds = 0.0, ourSeconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    volume->Modified();
    window->Render();
    const auto t1 = std::chrono::steady_clock::now();
    state.PauseTiming();
    paired->Modified();
    paired->Update();
    const auto t2 = std::chrono::steady_clock::now();
    state.ResumeTiming();
    vtkSeconds += std::chrono::duration<double>(t1 - t0).count();
    ourSeconds += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["ours_ms"] = 1e3 * ourSeconds / double(state.iterations());
  state.counters["ours_over_vtk"] = vtkSeconds > 0.0 ? ourSeconds / vtkSeconds : 0.0;
  state.counters["threads"] = threads;
  state.counters["samples_per_voxel"] = 1.0;
  state.counters["shading"] = shading;

  // VTK's image against our 1/64-voxel reference (RGB: VTK's alpha is not read back), rows
  // flipped (VTK's first row is the bottom one). Only without shading is the model the same
  // (emission-absorption with the same opacity); VTK's lighting (normals, light, sidedness) is its
  // own, so a shaded difference is no error: the shaded image is written, not scored.
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  const auto * rgb = static_cast<const unsigned char *>(grab->GetOutput()->GetScalarPointer());
  int dims[3];
  grab->GetOutput()->GetDimensions(dims);
  if (dims[0] != int(scene.size) || dims[1] != int(scene.size))
  {
    state.SkipWithError("VTK's window has another size than the scene");
    return;
  }
  auto image = FloatRender::New();
  image->SetRegions(FloatRender::SizeType{ { scene.size, scene.size } });
  image->Allocate();
  const FloatRender * reference = Reference("phantom512x512x64", scene, shading, false, 0, "");
  for (unsigned int j = 0; j < scene.size; ++j)
  {
    for (unsigned int i = 0; i < scene.size; ++i)
    {
      const unsigned char * v = rgb + 3 * (size_t(scene.size - 1 - j) * scene.size + i);
      const size_t o = size_t(j) * scene.size + i;
      auto & out = image->GetBufferPointer()[o];
      for (unsigned int c = 0; c < 3; ++c)
      {
        out[c] = float(v[c]) / 255.0f;
      }
      out[3] = reference->GetBufferPointer()[o][3]; // not compared
    }
  }
  if (!shading)
  {
    SetErrorCounters(state, image, reference);
  }
  MaybeWrite(image,
             std::string("vtk_phantom512x512x64_shade") + (shading ? "1" : "0") + "_threads" + std::to_string(threads));
}

/** Our caster against VTK's on the real-tissue scene (ResampledHeadScene), 512^2 along index axis
 * \a axis (0: from the left, 1: anterior, 2: superior), samples \a sampleDistance mm apart, the same
 * color and opacity, frames interleaved (ours after each of VTK's) as in BM_VTKFixedPointRayCast.
 * Timing only: VTK's images are not scored (its lighting is its own, and without shading it lets
 * the transparent background's color bleed into every rim: 19.6/255 on the phantom). */
void
BM_RealTissueVsVTK(benchmark::State & state, int axis, double sampleDistance, bool shading)
{
  const unsigned int threads = static_cast<unsigned int>(state.range(0));
  if (!std::getenv("DISPLAY"))
  {
    state.SkipWithError("no X display: run under xvfb-run (scripts/run-benchmarks.sh does)");
    return;
  }
  if (HeadFolder().empty())
  {
    state.SkipWithError("vhp-head not found under COLORVOL_SHARED_DATA_DIR");
    return;
  }
  const Scene & scene = ResampledHeadScene();
  const auto & spacing = scene.rgb->GetSpacing();
  const double smallest = std::min({ spacing[0], spacing[1], spacing[2] });
  VTKRendering vtk(SceneAsVTK(scene), shading, sampleDistance, smallest, threads);
  Settings ours;
  ours.shading = shading;
  ours.samplesPerVoxel = smallest / sampleDistance;
  ours.preset = true;
  ours.presetView = axis == 0   ? FloatCaster::ViewEnum::Left
                    : axis == 1 ? FloatCaster::ViewEnum::Anterior
                                : FloatCaster::ViewEnum::Superior;
  auto caster = MakeCaster(scene, ours, threads);
  caster->Update(); // builds its voxel records, outside the timing
  const double pixelSize = caster->GetOutput()->GetSpacing()[0];
  const auto size = scene.rgb->GetLargestPossibleRegion().GetSize();
  double focal[3], position[3];
  for (int a = 0; a < 3; ++a)
  {
    focal[a] = 0.5 * (double(size[a]) - 1.0) * spacing[a];
    position[a] = focal[a] + (a == axis ? 1000.0 : 0.0);
  }
  vtkCamera * camera = vtk.renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(focal);
  camera->SetPosition(position);
  camera->SetViewUp(0.0, axis == 2 ? 1.0 : 0.0, axis == 2 ? 0.0 : 1.0); // (z up, or y looking along z)
  camera->SetParallelScale(0.5 * double(scene.size) * pixelSize);
  vtk.renderer->ResetCameraClippingRange();
  vtk.window->Render();
  double vtkSeconds = 0.0, ourSeconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    vtk.volume->Modified();
    vtk.window->Render();
    const auto t1 = std::chrono::steady_clock::now();
    caster->Modified();
    caster->Update();
    const auto t2 = std::chrono::steady_clock::now();
    vtkSeconds += std::chrono::duration<double>(t1 - t0).count();
    ourSeconds += std::chrono::duration<double>(t2 - t1).count();
  }
  const double frames = double(state.iterations());
  state.counters["ours_ms"] = 1e3 * ourSeconds / frames;
  state.counters["vtk_ms"] = 1e3 * vtkSeconds / frames;
  state.counters["ours_over_vtk"] = vtkSeconds > 0.0 ? ourSeconds / vtkSeconds : 0.0;
  state.counters["threads"] = threads;
  state.counters["shading"] = shading;
  state.counters["sample_distance_mm"] = sampleDistance;
  const size_t n = scene.opacity->GetBufferedRegion().GetNumberOfPixels();
  state.counters["nonzero_opacity"] =
    double(std::count_if(
      scene.opacity->GetBufferPointer(), scene.opacity->GetBufferPointer() + n, [](float a) { return a > 0.0f; })) /
    double(n);
  state.counters["mvoxels"] = double(n) * 1e-6;
  MaybeWrite(caster->GetOutput(),
             "tissue_axis" + std::to_string(axis) + "_d" + std::to_string(int(std::lround(100 * sampleDistance))) +
               "_shade" + (shading ? "1" : "0") + "_threads" + std::to_string(threads));
}
#endif

void
Register(const std::string & scene, const std::string & label, const Settings & s, bool bothThreads = true)
{
  std::ostringstream name;
  name << "RayCast/" << scene << "/" << label;
  auto * b = benchmark::RegisterBenchmark(name.str().c_str(), BM_RayCast, scene, s)
               ->ArgName("threads")
               ->UseRealTime()
               ->Unit(benchmark::kMillisecond);
  b->Arg(1);
  if (bothThreads)
  {
    b->Arg(2);
  }
}

} // namespace

int
main(int argc, char ** argv)
{
  for (const std::string scene : { "phantom512x512x64", "vhp-head" })
  {
    const Settings base;
    // The headline curve: sample distance (0.25 ... 4 samples per voxel), shading on and off.
    for (const bool shading : { true, false })
    {
      for (const double spv : { 0.25, 0.5, 1.0, 2.0, 4.0 })
      {
        Settings s = base;
        s.samplesPerVoxel = spv;
        s.shading = shading;
        Register(scene, Label(s), s, spv == 1.0);
      }
    }
    for (const double ert : { 0.9, 0.95, 0.999, 1.0 })
    {
      Settings s = base;
      s.ert = ert;
      Register(scene, Label(s), s, false);
    }
    {
      Settings s = base;
      s.skipping = false;
      Register(scene, Label(s), s, false);
    }
    for (const char * view : { "oblique", "perspective", "inside" })
    {
      for (const bool shading : { true, false })
      {
        for (const double spv : { 0.5, 1.0, 2.0, 4.0 })
        {
          Settings s = base;
          s.samplesPerVoxel = spv;
          s.shading = shading;
          s.view = view;
          Register(scene, Label(s) + "/view:" + view, s, false);
        }
        // The same view with the parts cut at the faces of cells (CellFacePieces on; by default
        // only from inside), and from inside with whole parts (off).
        Settings s = base;
        s.shading = shading;
        s.view = view;
        s.pieces = FloatCaster::CellFacePiecesEnum::On;
        Register(scene, Label(s) + "/view:" + view + "/pieces:1", s, false);
        if (std::string(view) == "inside")
        {
          s.pieces = FloatCaster::CellFacePiecesEnum::Off;
          Register(scene, Label(s) + "/view:" + view + "/pieces:0", s, false);
        }
        // The same view at the middles of the segments (ObliqueSubSampling off).
        s.pieces = FloatCaster::CellFacePiecesEnum::Off;
        s.parts = false;
        Register(scene, Label(s) + "/view:" + view + "/parts:0", s, false);
      }
    }
    if (scene == "vhp-head")
    {
      // Shadow rays at the reference's 1/16 voxel over the 512 x 512 x 64 phantom would take minutes: the head only.
      Settings s = base;
      s.shadows = true;
      s.size = 128;
      Register(scene, Label(s) + "/size:128", s, false);
      s.shadows = false;
      Register(scene, Label(s) + "/size:128", s, false); // the same size without shadows
      s.samplesPerVoxel = 0.5;
      s.shadows = true;
      Register(scene, Label(s) + "/size:128", s, false);
    }
  }
#ifdef COLORVOL_HAVE_VTK
  for (const bool shading : { false, true })
  {
    benchmark::RegisterBenchmark(
      (std::string("VTKFixedPointRayCast/phantom512x512x64/spv:1/shade:") + (shading ? "1" : "0")).c_str(),
      BM_VTKFixedPointRayCast,
      shading)
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  }
  // Real tissue (the head resampled to 1.32 x 1.32 x 1.25 mm) along each axis, at the default
  // sample distance (the smallest spacing) and at the in-plane spacing.
  for (const int axis : { 0, 1, 2 })
  {
    for (const double d : { 1.25, 1.32 })
    {
      for (const bool shading : { false, true })
      {
        std::ostringstream name;
        name << "RealTissueVsVTK/head1.25mm/axis:" << axis << "/d:" << d << "/shade:" << shading;
        benchmark::RegisterBenchmark(name.str().c_str(), BM_RealTissueVsVTK, axis, d, shading)
          ->ArgName("threads")
          ->Arg(1)
          ->Arg(2)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      }
    }
  }
#else
  std::cerr << "ColorVolumeRenderBenchmark: VTK (libvtk9-dev) was not found at configure time; the "
               "vtkFixedPointVolumeRayCastMapper peer is skipped.\n";
#endif
  return ColorVolumeBenchmark::RunBenchmarks(argc, argv);
}
