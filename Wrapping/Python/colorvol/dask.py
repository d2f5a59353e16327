"""colorvol on dask arrays: the opacity chunk by chunk with the halo each transfer function needs,
and renderings of volumes that no single machine holds, one brick per task, composited with the
over operator.

``opacity(darr, ...)`` is the in-memory ``colorvol.opacity`` bit for bit, for any chunking.

``render(darr, ...)`` cuts the volume into the caster's bricks (``brick`` voxels, a multiple of
8); each task assembles its brick's RGB with the halo it needs from the chunks that hold it,
computes its opacity and renders the brick alone to a partial premultiplied image (the pixels
its rays may color) on the camera and sample grid of the whole volume
(ColorVolumeRayCastImageFilter::PartialRegion); the partials are composited front to back in a
tree of over operations. Mathematically that is the whole ray's compositing; in float it rounds
differently (within 1e-5 with ``early_termination=1``), and each brick's rays stop on their own
at ``early_termination`` (default 0.99): within ``1 - early_termination`` per component of the
in-memory ``colorvol.render`` (``Testing/Python/test_dask.py`` checks both bounds).

Works with any dask array of uint8 RGB ``[z, y, x, 3]`` (``dask.array.from_zarr`` of a zarr
store, ``dask.array.from_array`` of a NumPy or memory-mapped array), on the threaded scheduler or
a ``dask.distributed`` cluster. The README has a recipe for several machines.
"""

import ctypes
import ctypes.util
import os

import numpy

import dask
import dask.array as da

import colorvol

__all__ = ["opacity", "render", "halo", "brick_chunks"]


_TUNED = []


def _keep_buffers():
    """Once per process, where glibc is told to return memory at 64 KiB (a dask.distributed
    nanny's MALLOC_TRIM_THRESHOLD_): raise the trim threshold to 256 MiB and the mmap threshold to
    32 MiB, so that the filters' buffers of a few MiB are reused from the heap instead of mapped
    afresh and faulted in for every task (3 to 6 times slower on this kind of machine)."""
    if _TUNED:
        return
    _TUNED.append(True)
    try:
        if int(os.environ.get("MALLOC_TRIM_THRESHOLD_", "-1")) >= (32 << 20) or "MALLOC_TRIM_THRESHOLD_" not in os.environ:
            return
        libc = ctypes.CDLL(ctypes.util.find_library("c"))
        libc.mallopt(-1, 256 << 20)  # M_TRIM_THRESHOLD
        libc.mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD
    except (OSError, ValueError, AttributeError):
        pass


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


def _check_background(background):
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
    _check_background(background)
    depth = halo(tf)
    darr = darr.rechunk({3: -1})
    # overlap needs chunks at least as deep as the halo
    small = {k: depth for k in range(3) if depth and min(darr.chunks[k]) < depth and darr.shape[k] > depth}
    if small:
        darr = darr.rechunk({k: max(depth, max(darr.chunks[k])) for k in small})

    def block(rgb):
        _keep_buffers()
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


def _over_tiles(front, back):
    """Front over back for partial images (image, row, column) on one canvas, or None (nothing):
    the result covers the union of their rectangles."""
    if front is None or back is None:
        return back if front is None else front
    (f, fy, fx), (b, by, bx) = front, back
    y0, x0 = min(fy, by), min(fx, bx)
    y1, x1 = max(fy + f.shape[0], by + b.shape[0]), max(fx + f.shape[1], bx + b.shape[1])
    if (y0, x0, y1, x1) == (by, bx, by + b.shape[0], bx + b.shape[1]):
        out = b.copy()
    else:
        out = numpy.zeros((y1 - y0, x1 - x0, 4), numpy.float32)
        out[by - y0 : by - y0 + b.shape[0], bx - x0 : bx - x0 + b.shape[1]] = b
    view = out[fy - y0 : fy - y0 + f.shape[0], fx - x0 : fx - x0 + f.shape[1]]
    view[...] = _over(f, view)
    return out, y0, x0


def _compose(parts):
    """The parts (front to back) composited with the over operator in a balanced tree."""
    while len(parts) > 1:
        parts = [
            dask.delayed(_over_tiles)(parts[i], parts[i + 1]) if i + 1 < len(parts) else parts[i]
            for i in range(0, len(parts), 2)
        ]
    return parts[0]


def _canvas(tile, height, width, background):
    """The composited tiles on the whole image, over the premultiplied background."""
    image = numpy.zeros((height, width, 4), numpy.float32)
    if tile is not None:
        t, y, x = tile
        image[y : y + t.shape[0], x : x + t.shape[1]] = t
    if numpy.any(background != 0):
        image = _over(image, background)
    return image


def _bounds(chunks):
    """The first index of each chunk along an axis, and the axis' end."""
    return [0] + list(numpy.cumsum(chunks))


def _brick_task(blocks, window, part, whole, tf_keywords, spacing, origin, direction, options, settings):
    """One brick: its RGB window assembled from the chunks that hold it (blocks: {(z, y, x) start:
    array}), the window's opacity (correct one halo in from its faces, and at the volume's), and
    the brick rendered alone (PartialRegion): its tile (image, row, column), or None."""
    from colorvol import _colorvol

    _keep_buffers()
    (z0, y0, x0), (z1, y1, x1) = window
    rgb = numpy.empty((z1 - z0, y1 - y0, x1 - x0, 3), numpy.uint8)
    for (bz, by, bx), block in blocks.items():
        sz = slice(max(z0, bz), min(z1, bz + block.shape[0]))
        sy = slice(max(y0, by), min(y1, by + block.shape[1]))
        sx = slice(max(x0, bx), min(x1, bx + block.shape[2]))
        rgb[sz.start - z0 : sz.stop - z0, sy.start - y0 : sy.stop - y0, sx.start - x0 : sx.stop - x0] = block[
            sz.start - bz : sz.stop - bz, sy.start - by : sy.stop - by, sx.start - bx : sx.stop - bx
        ]
    alpha = colorvol.opacity(rgb, spacing=spacing, origin=origin, direction=direction, **tf_keywords)
    if not numpy.any(alpha):
        return None  # transparent: a brick of medium or nothing
    start = [x0, y0, z0]
    tile = _colorvol.render_part(
        rgb, alpha, start, start, whole, list(part), spacing, origin, direction, options, settings
    )
    return tile if tile is not None and numpy.any(tile[0]) else None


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
    one task per brick of ``brick`` voxels (a multiple of 8; the array is rechunked to the bricks,
    so chunks of that size avoid it), the partial images composited front to back in a tree of
    over operations. ``keywords`` are colorvol.render's (view, up, size, zoom, perspective,
    sample_distance, shading, oblique_parts, crop, clip, early_termination, ...; not shadows, which
    read every brick). Returns render's float32 (height, width, 4) premultiplied RGBA over
    ``background`` (with compute=False, a dask.delayed of it)."""
    darr = _check_rgb(darr, "colorvol.dask.render")
    if darr.dtype != numpy.uint8:
        raise TypeError("colorvol.dask.render takes uint8 RGB (float color's scale is the whole volume's), got %s" % darr.dtype)
    if keywords.get("shadows"):
        raise ValueError("colorvol.dask.render cannot render shadows: shadow rays read every brick")
    for name in ("memory_budget", "brick_size", "progress"):
        if name in keywords:
            raise TypeError("colorvol.dask.render takes brick=, not %s=" % name)
    _check_background(background_color)
    depth = halo(tf)
    whole = [int(darr.shape[2]), int(darr.shape[1]), int(darr.shape[0])]  # x, y, z
    options, settings = colorvol._render_options(dict(keywords, brick_size=brick))
    from colorvol import _colorvol

    plan = _colorvol.render_plan(whole, spacing, origin, direction, options, settings)
    # Chunks on the bricks' boundaries (they start at the render region's, a crop's, start).
    cuts = [sorted({0, whole[k]} | {p[k] for p in plan} | {p[k + 3] for p in plan}) for k in range(3)]
    darr = darr.rechunk(tuple(tuple(numpy.diff(cuts[k])) for k in (2, 1, 0)) + (3,))
    blocks = darr.to_delayed()
    starts = [_bounds(darr.chunks[a]) for a in range(3)]  # z, y, x
    tf_keywords = dict(
        tf=tf, scale=scale, exponent=exponent, background=background_color, background_tolerance=background_tolerance
    )
    parts = []
    for part in plan:
        # The brick reads color one voxel above it and opacity one voxel below and two above, and
        # that opacity reads halo(tf) voxels of RGB more.
        lo = [max(0, part[k] - 1 - depth) for k in range(3)]
        hi = [min(whole[k], part[k + 3] + 2 + depth) for k in range(3)]
        window = ((lo[2], lo[1], lo[0]), (hi[2], hi[1], hi[0]))
        needed = {}
        ranges = []
        for a, k in ((0, 2), (1, 1), (2, 0)):
            b = starts[a]
            ranges.append([i for i in range(len(b) - 1) if b[i] < hi[k] and b[i + 1] > lo[k]])
        for iz in ranges[0]:
            for iy in ranges[1]:
                for ix in ranges[2]:
                    needed[(starts[0][iz], starts[1][iy], starts[2][ix])] = blocks[iz, iy, ix, 0]
        parts.append(
            dask.delayed(_brick_task)(
                needed, window, list(part), whole, tf_keywords, spacing, origin, direction, options, settings
            )
        )
    back = numpy.asarray(background, dtype=numpy.float32)
    if back.shape != (4,):
        raise ValueError("background expects premultiplied (R, G, B, A), got %r" % (background,))
    width, height = _size(options["--size"][0])
    image = dask.delayed(_canvas)(_compose(parts), height, width, back)
    return image.compute() if compute else image


def _size(text):
    w, _, h = text.partition("x")
    return int(w), int(h or w)


def brick_chunks(brick=64):
    """The chunks ([z, y, x, 3]) that match render's bricks: pass them to dask.array.from_zarr or
    rechunk, so that each task reads one chunk and its neighbours' faces."""
    if brick % 8 or brick < 8:
        raise ValueError("brick expects a multiple of 8, got %r" % (brick,))
    return (brick, brick, brick, 3)

