/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeRayCastImageFilter_h
#define itkColorVolumeRayCastImageFilter_h

#include "itkColorVolumeRayCastImageFilterEnums.h"
#include "itkContinuousIndex.h"
#include "itkImage.h"
#include "itkImageToImageFilter.h"
#include "itkPoint.h"
#include "itkRGBAPixel.h"
#include "itkRayCastBrickCache.h"
#include "itkRayCastRay.h"
#include "itkRGBPixel.h"
#include "itkRayCastScene.h"
#include "itkVector.h"

#include <vector>

namespace itk
{
/** \class ColorVolumeRayCastImageFilter
 * \brief Ray-casts a photographic color volume with a derived opacity volume into a 2-D RGBA
 * image (Ebert et al. 2002, sections 6-7: accumulation, attenuation, illumination, shadowing).
 *
 * Inputs: the color volume (input 0, SetInput / SetColorImage; RGBPixel<unsigned char>, read as
 * c/255, or RGBPixel<float>) and the opacity volume (SetOpacityImage; float in [0, 1], values
 * outside are clamped and NaN reads as 0) on the same grid: a size, spacing, origin or direction
 * mismatch throws, naming both values. Output: a 2-D RGBAPixel<unsigned char> or
 * RGBAPixel<float> image; RGB is the ray's color composited over Background, A the accumulated
 * opacity.
 *
 * Camera (physical space, honouring the inputs' spacing, origin and direction): ViewDirection
 * (the direction the camera looks) and ViewUp, or SetView() with an anatomical preset; FocalPoint
 * (default: the centre of the volume); Orthographic (default) or Perspective projection
 * (ViewAngle, degrees, vertical); OutputSize; Zoom. The default framing fits the whole volume into
 * the image with 5% margin (a crop or cut-away keeps the same camera); CameraDistance (default:
 * just outside the volume's bounding sphere) places the eye, which may also lie inside the volume.
 *
 * Sampling: rays are marched at SampleDistance (mm) on a grid anchored at the eye (t_k = k d),
 * each sample standing for the part of its segment inside the volume, so thin ends are weighted
 * by their length. Color and opacity are interpolated trilinearly, color weighted by opacity (so a
 * transparent voxel's color never bleeds). Opacity is given per OpacityUnitDistance d0 (default:
 * the smallest spacing) and corrected for the segment length l: a = 1 - (1 - alpha)^(l / d0),
 * computed as -expm1((l / d0) log1p(-alpha)) (for whole segments of l / d0 = 2^k, |k| <= 4, by
 * k squarings b (2 - b) or square roots b / (1 + sqrt(1 - b)) instead: no exp or log per sample).
 * Compositing is front to back and stops when the accumulated opacity A reaches
 * EarlyRayTerminationThreshold (default 0.99; 1 turns it off). A stopped ray is completed with its
 * last sample's color c: C += (1 - A) c, A = 1 (what the ray gives if the material goes on).
 * Every channel then stays within (1 - A) max(c) <= 1 - threshold of the unstopped ray, and
 * rays that end inside tissue (most of them) land far closer than if the rest were dropped.
 *
 * Illumination (ShadingOn, default on): ambient + Lambert diffuse (+ Blinn-Phong specular when
 * SpecularCoefficient > 0) with normals from the opacity gradient in physical space (pointing to
 * decreasing opacity). Each voxel keeps its unit normal (0 where the gradient vanishes); a sample
 * interpolates them without renormalising, n with m = |n| <= 1, and is lit by
 * max(0, n . l) + (1 - m): the interpolated Lambert term where the voxels' normals agree, full
 * light (as if facing it) where they vanish, and a smooth blend where they disagree, so that the
 * lit term varies along a ray as smoothly as the color (specular: m (n . h / m)^power). One
 * directional light, a headlight by default (SetLightDirection() gives the direction the light
 * travels). ShadowsOn attenuates the light by the opacity between the sample and the light. With
 * shading off the result is plain emission-absorption.
 *
 * Sub-sampled segments: color, opacity and the lit term change from voxel to voxel in textured
 * tissue, and emission-absorption is not linear in them, which one sample per segment at its
 * middle does not resolve. Without shadows or specular light (shaded or not), a ray parallel to
 * an index axis (the anatomical views of an unrotated volume, orthographic; within 1e-9) whose
 * segments span at most 8 voxels along it is marched cell by cell (itkRayCastAxialPartMarch.h):
 * along it the trilinear interpolant is linear inside each cell, so the bilinear records of the
 * cell's two voxel planes give it anywhere between exactly. Each segment is composited as
 * SubSamples (8) samples at the middles of its eighths, their opacity corrected for an eighth of
 * the segment, lit and composited as above: the result of eight times the samples for the cost of
 * two bilinear records per cell. With a whole number of segments per voxel, or 2, 4 or 8 voxels per
 * segment, the sample grid is moved (by less than a step) onto the voxel planes, so that each
 * eighth lies in one cell; at other sample distances (the default, the smallest spacing, along a
 * larger one) the rays take the same march with ObliqueSubSampling (docs/performance.md has the
 * errors against a 1/16-voxel reference, and the times). Other rays without shadows or specular
 * light (oblique, perspective, from inside the volume) whose segments span at most one voxel along
 * each axis (one sample per voxel or more) are marched part by part (ObliqueSubSampling, default
 * on; itkRayCastPartMarch.h): along them the interpolant has kinks where the ray crosses a cell's
 * side and curves between, so each of a segment's SubSamples parts is sampled exactly at its
 * middle, from the eight corner records of its cell read once while the ray stays in the cell;
 * the parts' opacity and lit term are computed as above and the parts composited one by one. That
 * costs 2.5 to 4 times one sample per segment and has about a tenth of its error
 * (docs/performance.md); ObliqueSubSamplingOff (a coarse interactive frame) samples the middles of
 * their segments (and of the axis-parallel ones not on the voxel planes), as do rays with shadows
 * or specular light, oblique rays of fewer samples per voxel and axis-parallel ones of more than 8
 * voxels per segment.
 * A part cut by the edge of the volume or a clip plane is sampled at the middle of what remains of
 * it, its opacity corrected for that length.
 *
 * Cut-aways: a crop box (SetCropRegion in index space or SetCropBox in physical space; only what
 * lies inside is rendered, as if the outside had opacity 0), up to 6 clip planes (each keeps
 * the half-space its normal points into) and CutAway (a plane through the centre facing the camera).
 *
 * Only what the scene needs is computed: the inputs' requested region is the crop region; blocks
 * of 8^3 voxels whose opacity is all 0 are skipped (EmptySpaceSkipping, default on), and so are the
 * part march's segments that lie in transparent groups of 2^3 cells, with output bit-identical to
 * not skipping; rays that miss the box cost one intersection test. Every pixel is
 * computed independently (rays in tiles of 8 x 8 for cache reuse), so the output is bit-identical
 * for any number of threads, and no input produces NaN.
 *
 * Any size, on demand (MemoryBudget, BrickSize): the voxel records (16 bytes per voxel) are held
 * whole when they fit in MemoryBudget (default: a quarter of the machine's physical memory) and in
 * WholeRecordsLimit (512 MiB) and BrickSize is 0; otherwise the render region is cut into bricks
 * of BrickSize^3 voxels (default 64, a multiple of 8) and the filter pulls each brick's color and
 * opacity through the pipeline (the inputs' requested regions: the brick, and one voxel more of
 * opacity) only when a ray reaches it: never for bricks outside the crop region, cut away by the
 * clip planes, behind what stopped the rays, or (beyond their opacity) whose opacity is all 0. The
 * bricks are visited front to back (RayCastBrickCache::VisibilityOrder); each ray marches the
 * samples a brick serves, keeps its premultiplied color and opacity, and continues in the next
 * brick it enters: front-to-back over compositing of the bricks' parts, with the very operations
 * of a march through the whole records, so the image is bit-identical to the one-pass rendering
 * for any budget, brick size and thread count. Built bricks are kept in a cache of at most
 * MemoryBudget bytes (the brick a frame finished last evicted first), so a new camera reuses them;
 * Update() throws when the budget cannot hold one brick. Shadow rays cross the volume toward the
 * light: with ShadowsOn in bricks, every brick's alpha is first gathered into a grid of the whole
 * render region (RayCastShadowAlpha, 4 bytes per voxel, part of the budget) that shadow rays read
 * with the same bits as the whole records; a budget below it and one brick throws. Float color's
 * scale (its largest component) is found first, brick by brick. GetPeakRecordBytes() and
 * GetNumberOfBrickBuilds() tell what a render held and built.
 *
 * Precision: the voxels are first quantised to 16 bits (alpha in 1/65535, so an opacity below
 * 2^-17 reads as 0; 8-bit color exactly as c * 257, float color in 1/65535 of its largest finite
 * component, at least 1, with negatives read as 0; the gradient as the difference of the 16-bit
 * alphas). Without shading they are kept as float alpha and alpha-weighted color (16 bytes per
 * voxel); with shading as eight half floats (16 bytes): alpha in two halves (to 2^-22), the
 * alpha-weighted color to a half's unit roundoff (2^-11 relative, 1/8 of an 8-bit step at full
 * scale) and the gradient. Either interpolates with one multiply-add per corner (and one F16C
 * conversion). Ray set-up and sample positions are double; interpolation, shading and
 * compositing are float, compiled for the CPU's best instruction set (AVX2 or AVX-512 with F16C,
 * or the baseline with the same floats).
 *
 * The parts live in headers of their own (namespace RayCastDetail): the camera
 * (itkRayCastCamera.h), the voxel records and their cache key (itkRayCastVoxelRecords.h), the
 * empty-space map, the half-float codec, the opacity correction, the lighting, the clip planes,
 * and the marches: general (itkRayCastGeneralMarch.h), part (itkRayCastPartMarch.h), axial
 * (itkRayCastAxialPartMarch.h, on itkRayCastFaceRay.h) and shadows (itkRayCastShadowMarch.h). This class keeps the
 * parameters, the pipeline methods and the scheduling of the tiles.
 *
 * \ingroup VolumeRender
 */
template <typename TColorImage,
          typename TOpacityImage = Image<float, 3>,
          typename TOutputImage = Image<RGBAPixel<unsigned char>, 2>>
class ITK_TEMPLATE_EXPORT ColorVolumeRayCastImageFilter : public ImageToImageFilter<TColorImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ColorVolumeRayCastImageFilter);

  using Self = ColorVolumeRayCastImageFilter;
  using Superclass = ImageToImageFilter<TColorImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ColorVolumeRayCastImageFilter, ImageToImageFilter);

  using ColorImageType = TColorImage;
  using OpacityImageType = TOpacityImage;
  using OutputImageType = TOutputImage;
  using ColorPixelType = typename ColorImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using ColorComponentType = typename ColorPixelType::ValueType;
  using OutputComponentType = typename OutputPixelType::ValueType;
  using ProjectionEnum = ColorVolumeRayCastImageFilterEnums::Projection;
  using ViewEnum = ColorVolumeRayCastImageFilterEnums::View;
  using CellFacePiecesEnum = ColorVolumeRayCastImageFilterEnums::CellFacePieces;
  using VectorType = Vector<double, 3>;
  using PointType = Point<double, 3>;
  using RegionType = typename ColorImageType::RegionType;
  using SizeType = Size<2>;
  using BackgroundType = FixedArray<double, 4>;

  static_assert(TColorImage::ImageDimension == 3 && TOpacityImage::ImageDimension == 3, "3-D inputs");
  static_assert(TOutputImage::ImageDimension == 2, "2-D output");
  static constexpr unsigned int MaximumNumberOfClipPlanes = RayCastDetail::RayCastClipPlanes::Maximum - 1;
  /** The finest SampleDistance allowed is the largest spacing divided by this (a finer one only
   * costs time; Update() throws). */
  static constexpr double MaximumSamplesPerVoxel = 1024.0;

  /** The color volume (input 0). */
  void
  SetColorImage(const ColorImageType * image)
  {
    this->SetInput(image);
  }
  const ColorImageType *
  GetColorImage() const
  {
    return this->GetInput();
  }
  /** The opacity volume (required input "OpacityImage"). */
  itkSetInputMacro(OpacityImage, OpacityImageType);
  itkGetInputMacro(OpacityImage, OpacityImageType);

  // Camera.
  itkSetMacro(ViewDirection, VectorType);
  itkGetConstMacro(ViewDirection, VectorType);
  itkSetMacro(ViewUp, VectorType);
  itkGetConstMacro(ViewUp, VectorType);
  /** Sets ViewDirection and ViewUp for an anatomical view (LPS): view-up is superior for the
   * anterior, posterior, left and right views, anterior for the superior and inferior views. */
  void
  SetView(ViewEnum view);
  itkSetEnumMacro(Projection, ProjectionEnum);
  itkGetEnumMacro(Projection, ProjectionEnum);
  void
  SetFocalPoint(const PointType & p)
  {
    if (!m_UseFocalPoint || p != m_FocalPoint)
    {
      m_FocalPoint = p;
      m_UseFocalPoint = true;
      this->Modified();
    }
  }
  itkGetConstMacro(FocalPoint, PointType);
  /** Back to the default focal point, the centre of the volume. */
  void
  SetFocalPointToCenter()
  {
    if (m_UseFocalPoint)
    {
      m_UseFocalPoint = false;
      this->Modified();
    }
  }
  /** Distance from the focal point to the eye (mm); 0 (default) places the eye just outside the
   * volume's bounding sphere (orthographic) or where that sphere fills the view angle (perspective). */
  itkSetMacro(CameraDistance, double);
  itkGetConstMacro(CameraDistance, double);
  itkSetMacro(ViewAngle, double);
  itkGetConstMacro(ViewAngle, double);
  itkSetMacro(Zoom, double);
  itkGetConstMacro(Zoom, double);
  itkSetMacro(OutputSize, SizeType);
  itkGetConstReferenceMacro(OutputSize, SizeType);

  // Sampling and compositing.
  itkSetMacro(SampleDistance, double);
  itkGetConstMacro(SampleDistance, double);
  /** The distance over which the opacity values are defined (mm); 0 (default) = smallest spacing. */
  itkSetMacro(OpacityUnitDistance, double);
  itkGetConstMacro(OpacityUnitDistance, double);
  itkSetMacro(EarlyRayTerminationThreshold, double);
  itkGetConstMacro(EarlyRayTerminationThreshold, double);
  itkSetMacro(EmptySpaceSkipping, bool);
  itkGetConstMacro(EmptySpaceSkipping, bool);
  itkBooleanMacro(EmptySpaceSkipping);
  /** Rays in any direction (without shadows or specular light, one sample per voxel or more)
   * marched as their segments' SubSamples parts, each sampled at its middle (default on); off:
   * one sample at each segment's middle (faster, several times the error). */
  itkSetMacro(ObliqueSubSampling, bool);
  itkGetConstMacro(ObliqueSubSampling, bool);
  itkBooleanMacro(ObliqueSubSampling);
  /** With ObliqueSubSampling, where to cut each part where it crosses the faces of cells and
   * sample each piece at its middle: Off, On, or EyeInside (the default: when a perspective
   * camera's eye lies inside the rendered box, CropRegion's if set). Along a ray the interpolant
   * has a kink at each face, and next to voxels of opacity 1 the extinction -ln(1 - alpha) changes
   * its slope there by much, so a part sampled once across a face misses it: the concentric rings
   * of a perspective view from inside opaque tissue, where the voxels next to the eye cover many
   * pixels each and the error does not average out. Cut, each part stays one sample (its records
   * its pieces' weighted by their lengths, its transmittance the product of theirs): the head seen
   * from inside at one sample per voxel has about half the error, at 1.3 to 1.65 times the cost of
   * whole parts; views from outside are within 0.5/255 without it (docs/performance.md).
   * SetCellFacePieces(bool) and CellFacePiecesOn/Off() set On or Off. */
  itkSetEnumMacro(CellFacePieces, CellFacePiecesEnum);
  itkGetEnumMacro(CellFacePieces, CellFacePiecesEnum);
  void
  SetCellFacePieces(bool on)
  {
    this->SetCellFacePieces(on ? CellFacePiecesEnum::On : CellFacePiecesEnum::Off);
  }
  itkBooleanMacro(CellFacePieces);
  /** RGBA in [0, 1] (for 8-bit output) shown where rays do not reach full opacity. */
  itkSetMacro(Background, BackgroundType);
  itkGetConstReferenceMacro(Background, BackgroundType);

  // Illumination.
  itkSetMacro(Shading, bool);
  itkGetConstMacro(Shading, bool);
  itkBooleanMacro(Shading);
  itkSetMacro(Shadows, bool);
  itkGetConstMacro(Shadows, bool);
  itkBooleanMacro(Shadows);
  itkSetMacro(AmbientCoefficient, double);
  itkGetConstMacro(AmbientCoefficient, double);
  itkSetMacro(DiffuseCoefficient, double);
  itkGetConstMacro(DiffuseCoefficient, double);
  itkSetMacro(SpecularCoefficient, double);
  itkGetConstMacro(SpecularCoefficient, double);
  itkSetMacro(SpecularPower, double);
  itkGetConstMacro(SpecularPower, double);
  /** The direction the light travels (physical space); turns the headlight off. */
  void
  SetLightDirection(const VectorType & d)
  {
    if (m_Headlight || d != m_LightDirection)
    {
      m_LightDirection = d;
      m_Headlight = false;
      this->Modified();
    }
  }
  itkGetConstMacro(LightDirection, VectorType);
  itkSetMacro(Headlight, bool);
  itkGetConstMacro(Headlight, bool);
  itkBooleanMacro(Headlight);

  // Cut-aways.
  /** Crop to an index region of the inputs (intersected with the largest region). */
  void
  SetCropRegion(const RegionType & region)
  {
    if (!m_UseCropRegion || region != m_CropRegion)
    {
      m_CropRegion = region;
      m_UseCropRegion = true;
      this->Modified();
    }
  }
  itkGetConstReferenceMacro(CropRegion, RegionType);
  itkGetConstMacro(UseCropRegion, bool);
  /** Crop to the voxels whose centres lie in the physical box spanned by two corners (converted
   * to an index region with the inputs' geometry at Update()). */
  void
  SetCropBox(const PointType & corner0, const PointType & corner1)
  {
    m_CropBoxCorners[0] = corner0;
    m_CropBoxCorners[1] = corner1;
    m_UseCropBox = true;
    m_UseCropRegion = false;
    this->Modified();
  }
  void
  RemoveCrop()
  {
    if (m_UseCropRegion || m_UseCropBox)
    {
      m_UseCropRegion = false;
      m_UseCropBox = false;
      this->Modified();
    }
  }
  /** Adds a clip plane through \a point keeping the half-space \a normal points into. */
  void
  AddClipPlane(const PointType & point, const VectorType & normal)
  {
    m_ClipPlanes.push_back({ point, normal });
    this->Modified();
  }
  void
  RemoveAllClipPlanes()
  {
    if (!m_ClipPlanes.empty())
    {
      m_ClipPlanes.clear();
      this->Modified();
    }
  }
  unsigned int
  GetNumberOfClipPlanes() const
  {
    return static_cast<unsigned int>(m_ClipPlanes.size());
  }
  /** The paper's cut-away (Fig. 10): one more clip plane, through the centre of the volume's voxel
   * box and facing the camera, removes the half toward it (exposing a section across the view).
   * It follows the view direction. Default off. */
  itkSetMacro(CutAway, bool);
  itkGetConstMacro(CutAway, bool);
  itkBooleanMacro(CutAway);

  /** Where a physical point projects in the output image (continuous pixel index), with the
   * camera of the last UpdateOutputInformation(); false when it lies behind the eye. */
  bool
  TransformPhysicalPointToImage(const PointType & point, ContinuousIndex<double, 2> & pixel) const;

  /** The index region rendered (crop region, or the largest region), after UpdateOutputInformation(). */
  itkGetConstReferenceMacro(RenderRegion, RegionType);

  // Memory.
  /** The most bytes of voxel records held at once, bricks kept for later renders included, each
   * block counted as the memory it occupies (whole 2 MiB huge pages from 2 MiB on) (0:
   * DefaultMemoryBudget()). */
  itkSetMacro(MemoryBudget, SizeValueType);
  itkGetConstMacro(MemoryBudget, SizeValueType);
  /** The bricks' edge in voxels, a multiple of 8 (0, default: the records whole when they fit in
   * the budget and in WholeRecordsLimit, else 64). */
  itkSetMacro(BrickSize, unsigned int);
  itkGetConstMacro(BrickSize, unsigned int);
  /** With BrickSize 0, records of more than this (512 MiB, about 33 Mvoxel) are built in bricks
   * even when the budget would hold them whole: bricks skip the empty ones and fault in less fresh
   * memory, which makes a large volume's first frame faster (2048 x 1216 x 64 JPEG slices: 3.1 s
   * against 6-10 s whole; 1024 x 768 x 48: 1.3 s against 1.8-2.6 s), at the same image. */
  static constexpr SizeValueType WholeRecordsLimit = SizeValueType(512) << 20;
  /** A quarter of the machine's physical memory (1 GiB when it cannot be found). */
  static SizeValueType
  DefaultMemoryBudget();
  /** The brick edge in voxels of the last update (0: the records whole), the number of bricks,
   * the bricks built in it, and the most bytes of records held during it (with shadows in bricks,
   * the whole render region's alpha included). */
  itkGetConstMacro(BrickSizeUsed, unsigned int);
  SizeValueType
  GetNumberOfBricks() const
  {
    return SizeValueType(m_Cache.GetNumberOfBricks());
  }
  SizeValueType
  GetNumberOfBrickBuilds() const
  {
    return SizeValueType(m_Cache.GetNumberOfBuilds());
  }
  SizeValueType
  GetPeakRecordBytes() const
  {
    return SizeValueType(m_Cache.GetPeakBytes() + m_ShadowAlpha.GetBytes());
  }
  /** Drops the records kept for later renders. */
  void
  ReleaseRecords()
  {
    m_Cache.Clear();
    m_Cache.GetPool().Clear();
    m_ShadowAlpha.Release();
  }

  // A part of the scene.
  /** Renders only the part of the scene in the cells of the index region \a region (of the
   * largest region, within the render region): the bricks it covers, which it must cover whole
   * (along each axis it starts at the render region's start plus a multiple of BrickSize and ends
   * at such a boundary or at the render region's end). Every other brick reads as transparent and
   * its inputs are never pulled: only the part's bricks' are (the region, one voxel more of color
   * above, one more of opacity on either side, within the render region), so each input's buffer
   * need hold only that, while its largest region (the whole volume) frames the camera.
   * The output is the part's premultiplied color and opacity over Background (leave it 0 to
   * composite the parts): the parts of a partition, composited front to back with the over
   * operator (GetBrickRegionsFrontToBack), give the whole rendering but for float rounding and
   * each part's own early ray termination (within 1 - EarlyRayTerminationThreshold per component;
   * 1 turns it off); with CellFacePieces, where a sample is cut by the faces between two parts
   * (two samples then, one in each: within 0.0125 per component on the tested ball seen from
   * inside). For a render split across processes or machines (colorvol.dask.render).
   * Needs BrickSize > 0 and integer color (float color's scale is found over the whole render
   * region); not with shadows (they read every brick). */
  void
  SetPartialRegion(const RegionType & region)
  {
    if (!m_UsePartialRegion || region != m_PartialRegion)
    {
      m_PartialRegion = region;
      m_UsePartialRegion = true;
      this->Modified();
    }
  }
  void
  RemovePartialRegion()
  {
    if (m_UsePartialRegion)
    {
      m_UsePartialRegion = false;
      this->Modified();
    }
  }
  itkGetConstReferenceMacro(PartialRegion, RegionType);
  itkGetConstMacro(UsePartialRegion, bool);
  /** The render region's bricks of BrickSize (> 0) in an order in which every ray of the camera
   * meets them front to back, after UpdateOutputInformation(): the parts to render with
   * SetPartialRegion and composite in this order. */
  std::vector<RegionType>
  GetBrickRegionsFrontToBack();
  /** The output pixels whose rays may meet PartialRegion, after UpdateOutputInformation() (the
   * largest region without one, or when the part's box reaches behind the eye): the only ones a
   * part colors, so that a caller may request just these (the output's requested region). */
  OutputImageRegionType
  GetPartialRegionFootprint() const;

protected:
  ColorVolumeRayCastImageFilter();
  ~ColorVolumeRayCastImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override;
  /** Checks that color and opacity share their grid (own message, naming both values). */
  void
  VerifyInputInformation() ITKv5_CONST override;
  void
  GenerateOutputInformation() override;
  void
  GenerateInputRequestedRegion() override;
  /** With bricks the inputs are updated brick by brick in GenerateData (as StreamingImageFilter
   * does): no requested region is propagated to them here. */
  void
  PropagateRequestedRegion(DataObject * output) override;
  /** With bricks: the pipeline's UpdateOutputData without updating the inputs first. */
  void
  UpdateOutputData(DataObject * output) override;
  void
  BeforeThreadedGenerateData() override;
  /** AllocateOutputs, BeforeThreadedGenerateData, then the rows of tiles (8 image rows each) are
   * handed out one at a time to the work units as each finishes the last (an equal split of the
   * image left one thread waiting for the other where the halves differ in work), then
   * AfterThreadedGenerateData. Every pixel is computed alone: the same bits for any split. */
  void
  GenerateData() override;
  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;
  void
  AfterThreadedGenerateData() override
  {
    this->UpdateProgress(1.0f);
  }
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  struct ClipPlane
  {
    PointType point;
    VectorType normal;
  };

  RegionType
  ComputeRenderRegion() const;
  /** Resolves the scene from the parameters and the inputs' geometry: camera, render region,
   * sampling, lighting, clip planes and the tiles' prefetching. */
  void
  UpdateScene();
  /** Chooses between the records whole and bricks (m_BrickSizeUsed) from the budget. */
  void
  ChooseBricks();
  /** The records' layout and key for the inputs and the render region. */
  RayCastDetail::RayCastVoxelRecords
  MakeLayout() const;
  /** The render with the records in bricks, pulled through the pipeline as rays reach them. */
  void
  RenderBricks();
  /** Throws ProcessAborted when the render was aborted. */
  void
  CheckAbort() const;
  /** Checks PartialRegion against the bricks, the color type and shadows (after ChooseBricks). */
  void
  VerifyPartialRegion() const;
  /** The eye (perspective) and the view direction in the records' padded index coordinates. */
  void
  EyeAndDirection(double eye[3], double direction[3]) const;
  /** The pixels of \a region (as offsets in it) whose rays may meet PartialRegion (all without one). */
  std::vector<uint32_t>
  PartialPixels(const OutputImageRegionType & region) const;
  /** Whether brick \a id of the cache lies in PartialRegion (always, without one). */
  bool
  RendersBrick(long id) const;
  /** Brick \a id's records, from the cache or built (its inputs pulled). */
  const RayCastDetail::RayCastVoxelRecords *
  AcquireBrick(long id, const RayCastDetail::RayCastVoxelRecords::Key & key, float colorScale);
  /** Updates \a image (input \a name) for \a region. */
  template <typename TImage>
  void
  PullRegion(const TImage * image, const RegionType & region, const char * name);
  /** Float color's scale over the render region, brick by brick (1 for integer color). */
  float
  ColorScaleByBricks();
  /** A ray's march between bricks: the next segment, and the color and opacity so far. */
  struct RayState
  {
    long next;
    RayCastDetail::RayAccumulation acc;
    RayCastDetail::PartPiecesSoFar piecesSoFar;
  };
  using PausedRays = std::vector<std::pair<uint32_t, long>>; // pixel, the brick it needs next
  /** Marches the rays of \a pixels (offsets in the output's requested region) through the scene's
   * records from \a states; those that stop at the edge of the records go to \a paused. */
  template <bool VF16C>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  MarchRays(const uint32_t * pixels, size_t count, RayState * states, PausedRays * paused) const;
  template <bool VF16C>
  struct MarchKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const Self * self, const uint32_t * pixels, size_t count, RayState * states, PausedRays * paused)
    {
      self->template MarchRays<VF16C>(pixels, count, states, paused);
    }
  };
  /** Every brick's alpha for the shadow rays (in the view rays' \a order of the bricks, so that the
   * cache keeps the first ones they visit), unless already held for \a key; returns the fraction of
   * the progress this took (0.5, or 0 when held). */
  float
  ShadowAlphaByBricks(const RayCastDetail::RayCastVoxelRecords & layout,
                      const std::vector<long> & order,
                      const RayCastDetail::RayCastVoxelRecords::Key & key,
                      float colorScale);
  /** Marches \a rays (sorted here) through brick \a id (transparent outside PartialRegion); those
   * that leave it for another brick they may still meet go to \a paused. */
  void
  MarchThroughBrick(long id,
                    const RayCastDetail::RayCastVoxelRecords::Key & key,
                    float colorScale,
                    std::vector<uint32_t> & rays,
                    RayState * states,
                    PausedRays & paused);
  /** MarchRays for \a count rays on the work units, in chunks. */
  void
  MarchRaysInParallel(const uint32_t * pixels, size_t count, RayState * states, PausedRays & paused);
  /** A ray's premultiplied RGBA over the background, as an output pixel. */
  OutputPixelType
  OverBackground(const float rgba[4]) const;

  /** Renders \a region of \a output in tiles of TileSize x TileSize pixels. */
  template <bool VF16C>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  RenderTiles(const OutputImageRegionType & region, OutputImageType * output) const;
  /** RenderTiles for ColorVolumeMath::DispatchWithVectorKernel: with VF16C on AVX2 and AVX-512,
   * which guarantee F16C, without on the baseline. */
  template <bool VF16C>
  struct RenderKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const Self * self, const OutputImageRegionType * region, OutputImageType * output)
    {
      self->template RenderTiles<VF16C>(*region, output);
    }
  };
  static constexpr unsigned int TileSize = RayCastDetail::RayCastScene::TileSize;

  // Parameters.
  VectorType m_ViewDirection{ MakeVector(0.0, 1.0, 0.0) }; // anterior view
  VectorType m_ViewUp{ MakeVector(0.0, 0.0, 1.0) };
  ProjectionEnum m_Projection{ ProjectionEnum::Orthographic };
  PointType m_FocalPoint{};
  bool m_UseFocalPoint{ false };
  double m_CameraDistance{ 0.0 };
  double m_ViewAngle{ 30.0 };
  double m_Zoom{ 1.0 };
  SizeType m_OutputSize{ { 512, 512 } };
  double m_SampleDistance{ 0.0 }; // 0: the smallest spacing (one sample per voxel)
  double m_OpacityUnitDistance{ 0.0 };
  double m_EarlyRayTerminationThreshold{ 0.99 };
  bool m_EmptySpaceSkipping{ true };
  bool m_ObliqueSubSampling{ true };
  CellFacePiecesEnum m_CellFacePieces{ CellFacePiecesEnum::EyeInside };
  BackgroundType m_Background{ BackgroundType::Filled(0.0) };
  bool m_Shading{ true };
  bool m_Shadows{ false };
  double m_AmbientCoefficient{ 0.3 };
  double m_DiffuseCoefficient{ 0.7 };
  double m_SpecularCoefficient{ 0.0 };
  double m_SpecularPower{ 20.0 };
  VectorType m_LightDirection{ MakeVector(0.0, 1.0, 0.0) };
  bool m_Headlight{ true };
  RegionType m_CropRegion{};
  bool m_UseCropRegion{ false };
  RegionType m_PartialRegion{};
  bool m_UsePartialRegion{ false };
  PointType m_CropBoxCorners[2]{};
  bool m_UseCropBox{ false };
  std::vector<ClipPlane> m_ClipPlanes;
  bool m_CutAway{ false };

  // Derived at GenerateOutputInformation / BeforeThreadedGenerateData; the voxel records and the
  // empty-space map in the scene are kept across updates while the inputs do not change.
  SizeValueType m_MemoryBudget{ 0 };
  unsigned int m_BrickSize{ 0 };
  RegionType m_RenderRegion{};
  RayCastDetail::RayCastScene m_Scene;
  unsigned int m_BrickSizeUsed{ 0 };
  RayCastDetail::RayCastBrickCache m_Cache;
  RayCastDetail::RayCastShadowAlpha m_ShadowAlpha;

  static VectorType
  MakeVector(double x, double y, double z)
  {
    VectorType v;
    v[0] = x;
    v[1] = y;
    v[2] = z;
    return v;
  }
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkColorVolumeRayCastImageFilter.hxx"
#endif

#ifdef COLORVOL_RAYCAST_EXTERN_INSTANCES
// The project's own programs link the two common instances compiled once (the CMake target
// ColorVolRayCastInstances); any other instance is compiled where it is used, as without this.
namespace itk
{
extern template class ColorVolumeRayCastImageFilter<Image<RGBPixel<unsigned char>, 3>,
                                                    Image<float, 3>,
                                                    Image<RGBAPixel<float>, 2>>;
extern template class ColorVolumeRayCastImageFilter<Image<RGBPixel<float>, 3>,
                                                    Image<float, 3>,
                                                    Image<RGBAPixel<float>, 2>>;
} // end namespace itk
#endif

#endif
