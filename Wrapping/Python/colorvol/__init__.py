"""colorvol: volume rendering of photographic color volumes, from NumPy.

The toolkit's C++ filters (Ebert, Morris, Rheingans, Yoo, "Designing Effective Transfer Functions
for Volume Rendering from Photographic Volumes", IEEE TVCG 2002) on NumPy arrays:

- arrays are in ITK's array order, ``[z, y, x, channel]``, as ``itk.array_from_image`` and
  ``SimpleITK.GetArrayFromImage`` give them;
- ``spacing``, ``origin`` and ``direction`` keywords are in ITK's (x, y, z) order (``direction``
  a 3 x 3 matrix, rows first), as ``image.GetSpacing()`` gives them;
- RGB is uint8, uint16 (read as c / 65535) or float32 (0 to 1); any strides: an array is copied
  only when the filter cannot read it in place (not C-contiguous, another byte order);
- results are the C++ filters' own buffers, without a copy; the same bits as the C++ filters and
  the ``colorvol`` tool for the same input;
- every function releases the GIL while the filters run; ``progress`` (a callable taking the
  fraction done) hears their progress, and raising from it (or Ctrl-C) stops them;
- bad input raises ``ValueError`` (``TypeError`` for a dtype) with the C++ side's message.

``Volume`` (what ``phantom`` and ``read_slices`` return) is an array with its geometry; every
function takes one in place of an array and then uses its geometry unless given other keywords.
``colorvol.dask`` maps the same functions over dask arrays.
"""

import numbers

import numpy

from . import _colorvol

__all__ = [
    "Volume",
    "rgb_to_luv",
    "luv_to_rgb",
    "color_distance_gradient",
    "gradient_dot_opacity",
    "opacity",
    "render",
    "phantom",
    "read_slices",
    "write_rendering",
    "write_volume",
    "straight_alpha",
    "transfer_functions",
    "default_scale",
    "set_number_of_threads",
    "get_number_of_threads",
]


class Volume:
    """A volume ``array`` ([z, y, x] or [z, y, x, c]) with its ``spacing``, ``origin`` and
    ``direction`` in ITK's (x, y, z) order. ``numpy.asarray(volume)`` is the array."""

    __slots__ = ("array", "spacing", "origin", "direction")

    def __init__(self, array, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0), direction=None):
        self.array = array
        self.spacing = tuple(float(s) for s in spacing)
        self.origin = tuple(float(o) for o in origin)
        if direction is None:
            direction = numpy.eye(3)
        self.direction = tuple(tuple(float(v) for v in row) for row in numpy.asarray(direction, dtype=float))

    def __array__(self, dtype=None):
        return numpy.asarray(self.array, dtype=dtype)

    @property
    def shape(self):
        return self.array.shape

    @property
    def dtype(self):
        return self.array.dtype

    def __repr__(self):
        return "Volume(shape=%s, dtype=%s, spacing=%s, origin=%s)" % (
            self.array.shape,
            self.array.dtype,
            self.spacing,
            self.origin,
        )


def _split(image, spacing, origin, direction):
    """The array of ``image`` (an array, a Volume, or anything numpy.asarray takes) and the
    geometry keywords, a Volume's own where a keyword is None."""
    if isinstance(image, Volume):
        spacing = image.spacing if spacing is None else spacing
        origin = image.origin if origin is None else origin
        direction = image.direction if direction is None else direction
        image = image.array
    return numpy.asarray(image), spacing, origin, direction


def _as_volume(array, geometry):
    spacing, origin, direction = geometry
    return Volume(array, spacing, origin, direction)


def _pixels(array, what):
    """A (..., 3) array as [z, y, x, 3] (a view when it can be) and its shape to return to."""
    if array.ndim < 1 or array.shape[-1] != 3:
        raise ValueError("%s expects an array whose last axis has 3 channels, got shape %s" % (what, array.shape))
    if array.ndim == 4:
        return array, array.shape
    return array.reshape((1, 1, -1, 3)), array.shape


def _dtype(dtype, what):
    try:
        return numpy.dtype(dtype)
    except TypeError as e:
        raise TypeError("%s: %s" % (what, e)) from None


def rgb_to_luv(rgb, profile="srgb", dtype=numpy.float32, gamma=2.2, progress=None):
    """CIE L*u*v* of RGB (RGBToLuvImageFilter, section 4.1 of the paper).

    rgb: any array whose last axis is (R, G, B): uint8, uint16 (c / 65535) or float32 (0 to 1,
    not clamped). profile: "srgb" (D65, the default), "ntsc1953" (Illuminant C with ``gamma``,
    the paper's) or "ntsc1953-linear". dtype: float32 or float64. Returns (L*, u*, v*) in the
    same shape; black gives (0, 0, 0), never NaN.
    """
    array, _, _, _ = _split(rgb, None, None, None)
    pixels, shape = _pixels(array, "rgb_to_luv")
    out = _colorvol.rgb_to_luv(pixels, profile, float(gamma), _dtype(dtype, "rgb_to_luv's dtype"), progress)
    return out.reshape(shape)


def luv_to_rgb(luv, profile="srgb", dtype=numpy.uint8, gamma=2.2, progress=None):
    """RGB of CIE L*u*v* (LuvToRGBImageFilter), the inverse of rgb_to_luv.

    luv: float32 or float64, last axis (L*, u*, v*). dtype: uint8 or uint16 (clamped and rounded:
    8-bit RGB -> L*u*v* -> 8-bit returns every code) or float32 (not clamped).
    """
    array, _, _, _ = _split(luv, None, None, None)
    pixels, shape = _pixels(array, "luv_to_rgb")
    out = _colorvol.luv_to_rgb(pixels, profile, float(gamma), _dtype(dtype, "luv_to_rgb's dtype"), progress)
    return out.reshape(shape)


def color_distance_gradient(
    image, spacing=None, origin=None, direction=None, weights=(1.0, 1.0, 1.0), use_spacing=False, progress=None
):
    """The color distance gradient (ColorDistanceGradientFilter, eq. 10-12): for each axis the
    color distance between a voxel's two neighbours along it.

    image: [z, y, x, 3], L*u*v* (float32, from rgb_to_luv: eq. 11) or RGB (uint8, uint16,
    float32: eq. 12). weights scale the channels (1, 0, 0 on L*u*v*: the achromatic distance).
    use_spacing divides each axis' distance by twice its spacing (a derivative per mm; off as in
    the paper). Returns float32 [z, y, x, 3] whose last axis is (d/dx, d/dy, d/dz), ITK's order.
    """
    array, spacing, origin, direction = _split(image, spacing, origin, direction)
    return _colorvol.color_distance_gradient(
        array, spacing, origin, direction, [float(w) for w in weights], bool(use_spacing), progress
    )


def gradient_dot_opacity(gradient, mode="eq18", progress=None):
    """The gradient dot products (GradientDotOpacityFilter, section 6.3): mode "eq16"
    (angular-difference), "eq17" (weighted-angular-difference) or "eq18" (weighted-alignment),
    of color_distance_gradient's float32 [z, y, x, 3] output. Returns float32 [z, y, x]."""
    array, spacing, origin, direction = _split(gradient, None, None, None)
    return _colorvol.gradient_dot_opacity(array, str(mode), spacing, origin, direction, progress)


def _background(background):
    if background is None or isinstance(background, str):
        return background
    values = [float(v) for v in background]
    if len(values) != 3:
        raise ValueError("background expects None, a name or (R, G, B) in 0..255, got %r" % (background,))
    return values


def opacity(
    rgb,
    tf="luv-dot18",
    scale=None,
    exponent=1.0,
    background=None,
    background_tolerance=12.0,
    specimen="auto",
    profile="srgb",
    spacing=None,
    origin=None,
    direction=None,
    return_gradient=False,
    progress=None,
):
    """The opacity of a photographic volume (PhotographicOpacityImageFilter): the transfer
    function's feature (eq. 14-18 or an L*, u*, v* component), eq. 13's clamp((f scale)^exponent,
    0, 1), and the background made transparent.

    rgb: [z, y, x, 3] uint8, uint16 or float32. tf: one of transfer_functions() (colorvol's --tf
    names). scale: None for the function's default (default_scale(tf)). background: None (nothing
    suppressed), (R, G, B) in 0..255 (8-bit sRGB: colors within background_tolerance dE*uv of it
    become transparent), "white", "blue", and for uint8 sRGB input also "auto" (the border's
    color), "medium" (the embedding medium model found in the data, with the specimen mask as
    ``specimen`` says: "auto", "on" or "off") or "sample:X,Y,W,H". For uint8 sRGB input this is
    exactly ``colorvol opacity --tf ... --background ...``.

    Returns float32 [z, y, x] in [0, 1]; with return_gradient, (opacity, gradient) where gradient
    is the color distance gradient the opacity was computed from (None for L, u, v).
    """
    array, spacing, origin, direction = _split(rgb, spacing, origin, direction)
    if scale is not None:
        scale = float(scale)
    out, gradient = _colorvol.opacity(
        array,
        str(tf),
        scale,
        float(exponent),
        _background(background),
        float(background_tolerance),
        str(specimen),
        str(profile),
        spacing,
        origin,
        direction,
        bool(return_gradient),
        progress,
    )
    return (out, gradient) if return_gradient else out


def _number(value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError("expected a number, got %r" % (value,))
    return repr(float(value))


def _numbers(value, count, what):
    values = list(numpy.asarray(value, dtype=float).ravel())
    if len(values) != count:
        raise ValueError("%s expects %d numbers, got %r" % (what, count, value))
    return ",".join(repr(float(v)) for v in values)


def _on_off(value):
    return "on" if value else "off"


_RENDER_KEYWORDS = (
    "view",
    "up",
    "size",
    "zoom",
    "perspective",
    "view_angle",
    "camera_distance",
    "sample_distance",
    "shading",
    "shadows",
    "oblique_parts",
    "face_pieces",
    "specular",
    "specular_power",
    "crop",
    "clip",
    "early_termination",
    "memory_budget",
    "brick_size",
)


def _render_options(keywords):
    """render's keywords as the tool's options (name -> values) and the caster's other settings."""
    unknown = set(keywords) - set(_RENDER_KEYWORDS)
    if unknown:
        raise TypeError("render got unexpected keywords %s" % ", ".join(sorted(unknown)))
    get = keywords.get
    view = get("view", "left")
    options = {"--view": [view if isinstance(view, str) else _numbers(view, 3, "view")]}
    if get("up") is not None:
        options["--up"] = [_numbers(get("up"), 3, "up")]
    size = get("size", 512)
    if isinstance(size, numbers.Integral) and not isinstance(size, bool):
        options["--size"] = [str(int(size))]
    else:
        w, h = size
        options["--size"] = ["%dx%d" % (int(w), int(h))]
    if get("zoom") is not None:
        options["--zoom"] = [_number(get("zoom"))]
    if get("perspective"):
        options["--perspective"] = ["1"]
    if get("sample_distance") is not None:
        options["--sample-distance"] = [_number(get("sample_distance"))]
    options["--shading"] = [_on_off(get("shading", True))]
    options["--shadows"] = [_on_off(get("shadows", False))]
    options["--oblique-parts"] = [_on_off(get("oblique_parts", True))]
    pieces = get("face_pieces", "auto")
    options["--face-pieces"] = ["auto" if isinstance(pieces, str) and pieces == "auto" else _on_off(pieces)]
    if get("crop") is not None:
        options["--crop"] = [",".join(str(int(c)) for c in get("crop"))]
    if get("clip"):
        options["--clip"] = [_numbers(c, 6, "clip") for c in get("clip")]
    if get("memory_budget") is not None:
        options["--memory-budget"] = [str(int(get("memory_budget")))]
    if get("brick_size") is not None:
        options["--brick-size"] = [str(int(get("brick_size")))]
    settings = {}
    for name in ("early_termination", "specular", "specular_power", "view_angle", "camera_distance"):
        if get(name) is not None:
            settings[name] = float(get(name))
    return options, settings


def render(
    rgb,
    opacity,
    spacing=None,
    origin=None,
    direction=None,
    view="left",
    up=None,
    size=512,
    zoom=None,
    perspective=False,
    view_angle=None,
    camera_distance=None,
    sample_distance=None,
    shading=True,
    shadows=False,
    oblique_parts=True,
    face_pieces="auto",
    specular=None,
    specular_power=None,
    crop=None,
    clip=(),
    background=(0.0, 0.0, 0.0, 0.0),
    early_termination=None,
    memory_budget=None,
    brick_size=None,
    progress=None,
):
    """Ray-casts ``rgb`` with ``opacity`` (ColorVolumeRayCastImageFilter, sections 6-7).

    rgb: [z, y, x, 3] uint8, uint16 or float32; opacity: float32 [z, y, x] in [0, 1] on the same
    grid (opacity() gives it). view: "left", "right", "anterior", "posterior", "superior",
    "inferior" (also "top", "side") or the direction the camera looks, (x, y, z); up: the view-up
    vector; size: N or (width, height); crop: the index box (x0, y0, z0, x1, y1, z1), inclusive;
    clip: planes (px, py, pz, nx, ny, nz), each keeping the side its normal points away from;
    memory_budget (bytes) and brick_size (a multiple of 8): render in bricks within the budget.
    The rest as ``colorvol render``'s options of the same names, which this gives the same
    image for the same settings.

    Returns float32 (height, width, 4): premultiplied (associated) RGBA, composited over
    ``background`` (premultiplied R, G, B, A), row 0 at the top. straight_alpha() gives the
    straight color a PNG holds; write_rendering() writes any format in its own convention.
    """
    array, spacing, origin, direction = _split(rgb, spacing, origin, direction)
    alpha = numpy.asarray(opacity.array if isinstance(opacity, Volume) else opacity)
    if array.dtype == numpy.uint16:
        array = (array.astype(numpy.float32) / numpy.float32(65535.0)).astype(numpy.float32)
    options, settings = _render_options(
        dict(
            view=view,
            up=up,
            size=size,
            zoom=zoom,
            perspective=perspective,
            view_angle=view_angle,
            camera_distance=camera_distance,
            sample_distance=sample_distance,
            shading=shading,
            shadows=shadows,
            oblique_parts=oblique_parts,
            face_pieces=face_pieces,
            specular=specular,
            specular_power=specular_power,
            crop=crop,
            clip=clip,
            early_termination=early_termination,
            memory_budget=memory_budget,
            brick_size=brick_size,
        )
    )
    back = [float(b) for b in background]
    if len(back) != 4:
        raise ValueError("background expects premultiplied (R, G, B, A), got %r" % (background,))
    return _colorvol.render(array, alpha, spacing, origin, direction, options, back, settings, progress)


def straight_alpha(rgba):
    """render()'s premultiplied RGBA as straight (unassociated) color, as a PNG holds it: color
    divided by alpha where alpha > 0, 0 where it is 0."""
    rgba = numpy.asarray(rgba, dtype=numpy.float32)
    out = rgba.copy()
    a = rgba[..., 3:4]
    numpy.divide(rgba[..., :3], a, out=out[..., :3], where=a > 0)
    out[..., :3][numpy.broadcast_to(a <= 0, out[..., :3].shape)] = 0.0
    return out


def phantom(
    size=(128, 128, 32),
    spacing=(1.0, 1.0, 1.0),
    origin=None,
    seed=1,
    noise=4.0,
    fibre_period=0.0,
    labels=False,
    progress=None,
):
    """The procedural cryosection-like phantom (PhotographicPhantomImageSource): a torso in blue
    embedding medium. size is (x, y, z), ITK's order, as ``colorvol phantom --size``; the array
    is [z, y, x, 3] uint8. Returns a Volume; with labels, (Volume, labels) where labels is uint8
    [z, y, x] (0 medium, 1 skin, 2 fat, 3-5 muscles, 6 bone cortex, 7 marrow, 8 organ)."""
    if len(size) != 3:
        raise ValueError("phantom's size expects (x, y, z), got %r" % (size,))
    rgb, label, geometry = _colorvol.phantom(
        [float(s) for s in size],
        spacing,
        origin,
        int(seed),
        float(noise),
        float(fibre_period),
        bool(labels),
        progress,
    )
    volume = _as_volume(rgb, geometry)
    return (volume, label) if labels else volume


def read_slices(path, spacing=None, slices=None, region=None, direction=None):
    """A color volume as the colorvol tool reads it: a folder, glob or printf pattern of slices
    (any format OpenImageIO or ITK reads), a volume file, or "phantom:WxHxD". spacing (x, y, z)
    overrides the files'; slices=(first, last) keeps the slices of those numbers (a stack's: the
    numbers in the file names; a volume's: z indices), inclusive; region="X,Y,W,H" or
    "center:WxH" crops every slice; direction: three axis signs. Returns a Volume of uint8
    [z, y, x, 3]."""
    options = {}
    if spacing is not None:
        options["--spacing"] = [_numbers(spacing, 3, "spacing")]
    if slices is not None:
        first, last = slices
        options["--slices"] = ["%d-%d" % (int(first), int(last))]
    if region is not None:
        options["--region"] = [str(region)]
    if direction is not None:
        options["--direction"] = [_numbers(direction, 3, "direction")]
    rgb, geometry = _colorvol.read_slices(str(path), options)
    return _as_volume(rgb, geometry)


def write_rendering(image, path):
    """Writes render()'s float32 (height, width, 4) premultiplied RGBA to ``path`` in its
    format's convention (straight 8-bit color in PNG and TIFF, associated float in OpenEXR,
    premultiplied 8-bit in MetaImage and NRRD), atomically: a failed write leaves any earlier
    file as it was."""
    _colorvol.write_rendering(numpy.asarray(image), str(path))


def write_volume(image, path, spacing=None, origin=None, direction=None):
    """Writes a volume (uint8 RGB [z, y, x, 3], uint8 or float32 [z, y, x], float32 [z, y, x, 3])
    to ``path`` (MetaImage, NRRD, NIfTI, ...) with its geometry, atomically."""
    array, spacing, origin, direction = _split(image, spacing, origin, direction)
    _colorvol.write_volume(array, str(path), spacing, origin, direction)


def transfer_functions():
    """The transfer functions' names, as colorvol's --tf spells them."""
    return list(_colorvol.transfer_functions())


def default_scale(tf):
    """eq. 13's default scale of transfer function ``tf``."""
    return _colorvol.default_scale(str(tf))


def set_number_of_threads(threads):
    """The number of threads every filter uses from now on (ITK's global default)."""
    _colorvol.set_number_of_threads(int(threads))


def get_number_of_threads():
    """The number of threads the filters use."""
    return _colorvol.get_number_of_threads()
