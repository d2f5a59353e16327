/*=========================================================================
 *
 *  colorvol: the pipeline of colorvol render (input, opacity, ray caster), set up once and set
 *  again for other opacity options or views (colorvol view).
 *
 *=========================================================================*/
#ifndef colorvolRenderJob_h
#define colorvolRenderJob_h

#include "colorvolArguments.h"
#include "colorvolInput.h"
#include "colorvolRenderOptions.h"

#include <string>

namespace colorvol
{
/** The input of \a a (a pipeline when it streams: phantom:, slice stacks, uncompressed MetaImage
 * and raw NRRD; else read whole, refused when it cannot fit --memory-budget), its opacity for a's
 * opacity options (PhotographicOpacityImageFilter, masked by the specimen) and the ray caster of
 * them, not updated. colorvol render runs it once; colorvol view sets it again for each frame:
 * SetOpacityOptions builds a new opacity pipeline only when the opacity options differ, so that
 * the caster's voxel records and bricks, keyed on its inputs, are kept across views. */
class RenderJob
{
public:
  /** Reads (or streams) a's input and sets up the pipeline for a's opacity options; no view set. */
  explicit RenderJob(const Arguments & a);

  /** a's opacity options (--tf, --scale, --exponent, --background, --background-tolerance,
   * --specimen): a new opacity pipeline when they differ from the current ones (the medium model
   * and specimen mask of the current or the first options are reused when --background and
   * --specimen are theirs). Returns whether it
   * changed. UsageError or Failure as colorvol render gives them; the job is unchanged then. */
  bool
  SetOpacityOptions(const Arguments & a);

  /** a's camera and cut-away options on the caster (SetCamera, SetCutAways). */
  void
  SetView(const Arguments & a);

  RenderCaster *
  GetCaster() const
  {
    return m_Caster.GetPointer();
  }
  /** The opacity filter (for progress) and the opacity the caster renders (masked). */
  itk::ProcessObject *
  GetOpacityFilter() const
  {
    return m_Opacity.GetPointer();
  }
  itk::ImageSource<FloatImage> *
  GetMaskedOpacity() const
  {
    return m_Masked.GetPointer();
  }
  const RGBImage *
  GetImage() const
  {
    return m_Image.GetPointer();
  }
  const OpacitySettings &
  GetSettings() const
  {
    return m_Settings;
  }
  /** Whether the input is a pipeline pulled region by region (not read whole). */
  bool
  IsStreamed() const
  {
    return m_Streamed;
  }

  /** The opacity options of \a a as one string: equal strings give the same opacity. */
  static std::string
  OpacityKey(const Arguments & a);

private:
  void
  UseSettings(const OpacitySettings & settings);

  RenderCaster::Pointer m_Caster;
  StreamedInput m_Input;
  RGBImage::Pointer m_Image;
  bool m_Streamed{ false };
  itk::SizeValueType m_Budget{ 0 };
  OpacitySettings m_Settings, m_FirstSettings;
  std::string m_OpacityKey, m_MediumKey, m_FirstMediumKey;
  bool m_RegionAuto{ false };
  itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::Pointer m_Opacity;
  itk::ImageSource<FloatImage>::Pointer m_Masked;
};
} // namespace colorvol

#endif
