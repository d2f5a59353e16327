/*=========================================================================
 *
 *  colorvol render's options onto the ray caster.
 *
 *=========================================================================*/
#include "colorvolRenderOptions.h"

#include <cmath>
#include <map>

namespace colorvol
{
const std::vector<std::string> RenderOptions = { "--tf",
                                                 "--scale",
                                                 "--exponent",
                                                 "--view",
                                                 "--up",
                                                 "--size",
                                                 "--zoom",
                                                 "--view-angle",
                                                 "--camera-distance",
                                                 "--sample-distance",
                                                 "--shading",
                                                 "--shadows",
                                                 "--oblique-parts",
                                                 "--face-pieces",
                                                 "--crop",
                                                 "--clip",
                                                 "--memory-budget",
                                                 "--brick-size",
                                                 "--mask" };
const std::vector<std::string> RenderFlags = { "--perspective", "--quiet" };

/** --view, --up, --size, --zoom, --perspective, --view-angle, --camera-distance, --sample-distance, --shading,
 * --shadows,
 * --oblique-parts, --face-pieces: each one absent sets its default, so that a caster set again for another view
 * (colorvol view) is the caster colorvol render would set up for it. */
template <typename TCaster>
void
SetCamera(const Arguments & a, TCaster * caster)
{
  const std::string view = a.Get("--view", "left");
  const std::map<std::string, typename TCaster::ViewEnum> presets = {
    { "left", TCaster::ViewEnum::Left },         { "right", TCaster::ViewEnum::Right },
    { "anterior", TCaster::ViewEnum::Anterior }, { "posterior", TCaster::ViewEnum::Posterior },
    { "superior", TCaster::ViewEnum::Superior }, { "inferior", TCaster::ViewEnum::Inferior },
    { "top", TCaster::ViewEnum::Superior },      { "side", TCaster::ViewEnum::Left }
  };
  if (presets.count(view))
  {
    caster->SetView(presets.at(view));
  }
  else
  {
    const auto v = Numbers("--view", view, 3);
    caster->SetViewDirection(itk::Vector<double, 3>(v.data()));
    caster->SetViewUp(std::abs(v[2]) > 0.9 * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                        ? typename TCaster::VectorType(itk::Vector<double, 3>(std::vector<double>{ 0, -1, 0 }.data()))
                        : typename TCaster::VectorType(itk::Vector<double, 3>(std::vector<double>{ 0, 0, 1 }.data())));
  }
  if (a.Has("--up"))
  {
    caster->SetViewUp(itk::Vector<double, 3>(Numbers("--up", a.Get("--up"), 3).data()));
  }
  const std::string size = a.Get("--size", "512");
  const auto xpos = size.find('x');
  const double w = Number("--size", xpos == std::string::npos ? size : size.substr(0, xpos));
  const double h = xpos == std::string::npos ? w : Number("--size", size.substr(xpos + 1));
  if (!(w >= 1 && h >= 1 && w <= 16384 && h <= 16384))
  {
    throw UsageError("--size expects N or WxH between 1 and 16384, got '" + size + "'");
  }
  CheckVoxelBudget(w * h, "the rendering (--size " + size + ")");
  caster->SetOutputSize({ { itk::SizeValueType(w), itk::SizeValueType(h) } });
  caster->SetZoom(a.Has("--zoom") ? Number("--zoom", a.Get("--zoom")) : 1.0);
  caster->SetProjection(a.Has("--perspective") ? TCaster::ProjectionEnum::Perspective
                                               : TCaster::ProjectionEnum::Orthographic);
  // (checked by the caster, which names the parameter and the value)
  caster->SetViewAngle(a.Has("--view-angle") ? Number("--view-angle", a.Get("--view-angle")) : 30.0);
  caster->SetCameraDistance(a.Has("--camera-distance") ? Number("--camera-distance", a.Get("--camera-distance")) : 0.0);
  // 0: the smallest spacing.
  caster->SetSampleDistance(a.Has("--sample-distance") ? Number("--sample-distance", a.Get("--sample-distance")) : 0.0);
  caster->SetShading(OnOff("--shading", a.Get("--shading", "on")));
  caster->SetShadows(OnOff("--shadows", a.Get("--shadows", "off")));
  caster->SetObliqueSubSampling(OnOff("--oblique-parts", a.Get("--oblique-parts", "on")));
  const std::string pieces = a.Get("--face-pieces", "auto");
  if (pieces != "auto" && pieces != "on" && pieces != "off")
  {
    throw UsageError("--face-pieces expects on, off or auto, got '" + pieces + "'");
  }
  caster->SetCellFacePieces(pieces == "auto" ? TCaster::CellFacePiecesEnum::EyeInside
                            : pieces == "on" ? TCaster::CellFacePiecesEnum::On
                                             : TCaster::CellFacePiecesEnum::Off);
}

/** --crop and --clip (absent: none). */
template <typename TCaster>
void
SetCutAways(const Arguments & a, TCaster * caster)
{
  caster->RemoveCrop();
  caster->RemoveAllClipPlanes();
  if (a.Has("--crop"))
  {
    const auto c = Indices("--crop", a.Get("--crop"), 6);
    itk::ImageRegion<3> crop;
    for (unsigned int k = 0; k < 3; ++k)
    {
      const long lo = std::min(c[k], c[k + 3]), hi = std::max(c[k], c[k + 3]);
      crop.SetIndex(k, lo);
      crop.SetSize(k, static_cast<itk::SizeValueType>(hi - lo + 1));
    }
    caster->SetCropRegion(crop);
  }
  if (a.values.count("--clip"))
  {
    for (const auto & text : a.values.at("--clip"))
    {
      const auto c = Numbers("--clip", text, 6);
      itk::Point<double, 3> p;
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
      caster->AddClipPlane(p, itk::Vector<double, 3>(std::vector<double>{ c[3], c[4], c[5] }.data()));
    }
  }
}

template <typename TCaster>
void
SetBricking(const Arguments & a, TCaster * caster)
{
  if (a.Has("--memory-budget"))
  {
    caster->SetMemoryBudget(ByteSize("--memory-budget", a.Get("--memory-budget")));
  }
  if (a.Has("--brick-size"))
  {
    const double n = Number("--brick-size", a.Get("--brick-size"));
    if (!(n >= 8.0 && n <= 4096.0 && std::fmod(n, 8.0) == 0.0))
    {
      throw UsageError("--brick-size expects a multiple of 8 in 8..4096, got '" + a.Get("--brick-size") + "'");
    }
    caster->SetBrickSize(static_cast<unsigned int>(n));
  }
}

#define COLORVOL_RENDER_OPTIONS(TCaster)                                                                               \
  template void SetCamera<TCaster>(const Arguments &, TCaster *);                                                      \
  template void SetCutAways<TCaster>(const Arguments &, TCaster *);                                                    \
  template void SetBricking<TCaster>(const Arguments &, TCaster *);
COLORVOL_RENDER_OPTIONS(RenderCaster)
COLORVOL_RENDER_OPTIONS(FloatColorRenderCaster)
#undef COLORVOL_RENDER_OPTIONS
} // namespace colorvol
