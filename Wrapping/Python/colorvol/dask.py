"""colorvol on dask arrays: the opacity chunk by chunk with the halo each transfer function needs,
and renderings of volumes that no single machine holds, one brick per task, composited with the
over operator.

``opacity(darr, ...)`` is the in-memory ``colorvol.opacity`` bit for bit, for any chunking.

``render(darr, ...)`` cuts the volume into the caster's bricks (``brick`` voxels, a multiple of
8); each task computes its brick's opacity (with its halo) and renders the brick alone to a
partial premultiplied image on the camera and sample grid of the whole volume
(ColorVolumeRayCastImageFilter::PartialRegion); the partials are composited front to back in a
tree of over operations. Mathematically that is the whole ray's compositing; in float it rounds
differently (within 1e-5 with ``early_termination=1``), and each brick's rays stop on their own
at ``early_termination`` (default 0.99): within ``1 - early_termination`` per component of the
in-memory ``colorvol.render`` (``Testing/Python/test_dask.py`` checks both bounds).

Works with any dask array of uint8 RGB ``[z, y, x, 3]`` (``dask.array.from_zarr`` of a zarr
store, ``dask.array.from_array`` of a NumPy or memory-mapped array), on the threaded scheduler or
a ``dask.distributed`` cluster. The README has a recipe for several machines.
"""

import numpy

import dask
import dask.array as da

import colorvol

__all__ = ["opacity", "render", "halo", "brick_chunks"]


def halo(tf):
    """The voxels of RGB beyond a voxel that its opacity reads: 0 for L, u, v; 1 for the gradient
    magnitudes (central differences); 2 for the dot products (the neighbours' gradients)."""
    if tf not in colorvol.transfer_functions():
        raise ValueError("--tf expects one of %s, got '%s'" % (", ".join(colorvol.transfer_functions()), tf))
    if tf in ("L", "u", "v"):
        return 0
    return 2 if "dot" in tf else 1


def _check_rgb(darr, what):
    if not isinstance(darr, da.Array):
        darr = da.asarray(darr)
    if darr.ndim != 4 or darr.shape[3] != 3:
        raise ValueError("%s expects a dask array of shape (z, y, x, 3), got shape %s" % (what, darr.shape))
    return darr


def _check_background(background, dtype):
    if isinstance(background, str) and background not in ("none", "white", "blue"):
        raise ValueError(
            "background='%s' needs the whole volume (a model of the medium, a specimen mask): "
            "give a color (R, G, B in 0..255), 'white', 'blue' or None" % background
        )


def opacity(
    darr,
    tf="luv-dot18",
    scale=None,
    exponent=1.0,
    background=None,
    background_tolerance=12.0,
    profile="srgb",
    spacing=None,
    origin=None,
    direction=None,
):
    """colorvol.opacity mapped over the chunks of a dask array of RGB ([z, y, x, 3]; uint8, uint16
    or float32) with halo(tf) voxels of overlap: a lazy float32 [z, y, x] dask array, equal bit for
    bit to colorvol.opacity of the whole array for any chunking. background: None, a color,
    "white" or "blue" (a per-voxel test; the medium models need the whole volume)."""
    darr = _check_rgb(darr, "colorvol.dask.opacity")
    _check_background(background, darr.dtype)
    depth = halo(tf)
    darr = darr.rechunk({3: -1})
    # overlap needs chunks at least as deep as the halo
    small = {k: depth for k in range(3) if depth and min(darr.chunks[k]) < depth and darr.shape[k] > depth}
    if small:
        darr = darr.rechunk({k: max(depth, max(darr.chunks[k])) for k in small})

    def block(rgb):
        return colorvol.opacity(
            rgb,
            tf=tf,
            scale=scale,
            exponent=exponent,
            background=background,
            background_tolerance=background_tolerance,
            profile=profile,
            spacing=spacing,
            origin=origin,
            direction=direction,
        )

    if depth == 0:
        return darr.map_blocks(block, drop_axis=3, dtype=numpy.float32)
    padded = da.overlap.overlap(darr, depth={0: depth, 1: depth, 2: depth, 3: 0}, boundary="none")
    alpha = padded.map_blocks(block, drop_axis=3, dtype=numpy.float32)
    return da.overlap.trim_internal(alpha, {0: depth, 1: depth, 2: depth}, boundary="none")


def _over(front, back):
    """Premultiplied front over back, in float32 as the caster composites."""
    return front + (numpy.float32(1.0) - front[..., 3:4]) * back


def _compose(parts):
    """The parts (front to back) composited with the over operator in a balanced tree."""
    while len(parts) > 1:
        parts = [dask.delayed(_over)(parts[i], parts[i + 1]) if i + 1 < len(parts) else parts[i] for i in range(0, len(parts), 2)]
    return parts[0]


def _window(part, extra_low, extra_high, shape_xyz):
    """The index window (x, y, z start and stop) of a part's box grown by the extra voxels, within the volume."""
    lo = [max(0, part[k] - extra_low) for k in range(3)]
    hi = [min(shape_xyz[k], part[k + 3] + extra_high) for k in range(3)]
    return lo, hi


def _render_part(rgb, alpha, color_start, opacity_start, whole, part, spacing, origin, direction, options, settings):
    from colorvol import _colorvol

    return _colorvol.render_part(
        numpy.ascontiguousarray(rgb),
        numpy.ascontiguousarray(alpha),
        color_start,
        opacity_start,
        whole,
        part,
        spacing,
        origin,
        direction,
        options,
        settings,
    )


def render(
    darr,
    tf="luv-dot18",
    scale=None,
    exponent=1.0,
    background_color=None,
    background_tolerance=12.0,
    spacing=None,
    origin=None,
    direction=None,
    brick=64,
    background=(0.0, 0.0, 0.0, 0.0),
    compute=True,
    **keywords
):
    """Renders a dask array of uint8 RGB ([z, y, x, 3]) with the opacity of ``tf`` (as
    colorvol.dask.opacity: ``scale``, ``exponent``, ``background_color``, ``background_tolerance``),
    one task per brick of ``brick`` voxels (a multiple of 8), the partial images composited front
    to back in a tree of over operations. ``keywords`` are colorvol.render's (view, up, size, zoom,
    perspective, sample_distance, shading, oblique_parts, crop, clip, early_termination, ...; not
    shadows, which read every brick). Returns render's float32 (height, width, 4) premultiplied
    RGBA over ``background`` (with compute=False, a dask.delayed of it)."""
    darr = _check_rgb(darr, "colorvol.dask.render")
    if darr.dtype != numpy.uint8:
        raise TypeError("colorvol.dask.render takes uint8 RGB (float color's scale is the whole volume's), got %s" % darr.dtype)
    if keywords.get("shadows"):
        raise ValueError("colorvol.dask.render cannot render shadows: shadow rays read every brick")
    for name in ("memory_budget", "brick_size", "progress"):
        if name in keywords:
            raise TypeError("colorvol.dask.render takes brick=, not %s=" % name)
    if isinstance(spacing, colorvol.Volume):
        raise TypeError("spacing expects (x, y, z)")
    _check_background(background_color, darr.dtype)
    whole_zyx = darr.shape[:3]
    whole = [int(whole_zyx[2]), int(whole_zyx[1]), int(whole_zyx[0])]  # x, y, z
    options, settings = colorvol._render_options(dict(keywords, brick_size=brick))
    from colorvol import _colorvol

    plan = _colorvol.render_plan(whole, spacing, origin, direction, options, settings)
    alpha = opacity(
        darr,
        tf=tf,
        scale=scale,
        exponent=exponent,
        background=background_color,
        background_tolerance=background_tolerance,
        spacing=spacing,
        origin=origin,
        direction=direction,
    )
    parts = []
    for part in plan:
        # A part reads its color and one voxel more above, its opacity one voxel more below and
        # two above (ColorVolumeRayCastImageFilter::PartialRegion).
        clo, chi = _window(part, 0, 1, whole)
        olo, ohi = _window(part, 1, 2, whole)
        rgb = darr[clo[2] : chi[2], clo[1] : chi[1], clo[0] : chi[0], :]
        a = alpha[olo[2] : ohi[2], olo[1] : ohi[1], olo[0] : ohi[0]]
        parts.append(
            dask.delayed(_render_part)(
                rgb, a, clo, olo, whole, list(part), spacing, origin, direction, options, settings
            )
        )
    image = _compose(parts)
    back = numpy.asarray(background, dtype=numpy.float32)
    if back.shape != (4,):
        raise ValueError("background expects premultiplied (R, G, B, A), got %r" % (background,))
    if numpy.any(back != 0):
        image = dask.delayed(_over)(image, back)
    return image.compute() if compute else image


def brick_chunks(brick=64):
    """The chunks ([z, y, x, 3]) that match render's bricks: pass them to dask.array.from_zarr or
    rechunk, so that each task reads one chunk and its neighbours' faces."""
    if brick % 8 or brick < 8:
        raise ValueError("brick expects a multiple of 8, got %r" % (brick,))
    return (brick, brick, brick, 3)

