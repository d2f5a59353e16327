"""colorvol.rgb_to_luv and luv_to_rgb: the CIE formulas, the C++ filters' bits, shapes, strides
and errors."""

import numpy
import pytest

import colorvol
import metaimage

# CIE 1976 from the formulas (section 4.1; CIE 15:2004), in float64: sRGB primaries and D65 white
# from their xy chromaticities.
EPSILON = 216.0 / 24389.0
KAPPA = 24389.0 / 27.0


def srgb_matrix():
    xy = numpy.array([[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]])
    white = numpy.array([0.3127 / 0.3290, 1.0, (1 - 0.3127 - 0.3290) / 0.3290])
    primaries = numpy.stack([xy[:, 0] / xy[:, 1], numpy.ones(3), (1 - xy[:, 0] - xy[:, 1]) / xy[:, 1]])
    return primaries * numpy.linalg.solve(primaries, white), white


def luv_of(rgb01):
    """L*u*v* of sRGB in [0, 1] (float64)."""
    c = numpy.asarray(rgb01, dtype=float)
    linear = numpy.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    m, white = srgb_matrix()
    xyz = linear @ m.T
    y = xyz[..., 1] / white[1]
    lstar = numpy.where(y > EPSILON, 116.0 * numpy.cbrt(y) - 16.0, KAPPA * y)
    d = xyz[..., 0] + 15 * xyz[..., 1] + 3 * xyz[..., 2]
    dn = white[0] + 15 * white[1] + 3 * white[2]
    with numpy.errstate(invalid="ignore", divide="ignore"):
        u = numpy.where(d > 0, 4 * xyz[..., 0] / d, 0.0)
        v = numpy.where(d > 0, 9 * xyz[..., 1] / d, 0.0)
    us = numpy.where(d > 0, 13 * lstar * (u - 4 * white[0] / dn), 0.0)
    vs = numpy.where(d > 0, 13 * lstar * (v - 9 * white[1] / dn), 0.0)
    return numpy.stack([lstar, us, vs], axis=-1)


def test_named_colors_follow_the_cie_formulas():
    rgb = numpy.array([[255, 255, 255], [0, 0, 0], [255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 20, 30]], numpy.uint8)
    luv = colorvol.rgb_to_luv(rgb)
    assert luv.shape == (6, 3) and luv.dtype == numpy.float32
    numpy.testing.assert_allclose(luv, luv_of(rgb / 255.0), atol=2e-3)
    # Published sRGB red: L* 53.24, u* 175.01, v* 37.76; white exactly (100, 0, 0), black (0, 0, 0).
    numpy.testing.assert_allclose(luv[2], [53.24, 175.01, 37.76], atol=0.01)
    numpy.testing.assert_allclose(luv[0], [100.0, 0.0, 0.0], atol=1e-4)
    assert numpy.all(luv[1] == 0.0)


@pytest.mark.parametrize("dtype,top", [(numpy.uint8, 255), (numpy.uint16, 65535), (numpy.float32, 1.0)])
def test_every_input_type_follows_the_formulas(dtype, top):
    rng = numpy.random.default_rng(7)
    rgb01 = rng.random((4, 5, 6, 3))
    rgb = (numpy.round(rgb01 * top) if top != 1.0 else rgb01).astype(dtype)
    luv = colorvol.rgb_to_luv(rgb, dtype=numpy.float64)
    assert luv.dtype == numpy.float64 and luv.shape == rgb.shape
    numpy.testing.assert_allclose(luv, luv_of(rgb.astype(float) / top), atol=1e-6)


@pytest.mark.parametrize("dtype", [numpy.uint8, numpy.uint16, numpy.float32])
@pytest.mark.parametrize("profile", ["srgb", "ntsc1953", "ntsc1953-linear"])
def test_same_bits_as_the_cpp_filter(tmp_path, reference, dtype, profile):
    rng = numpy.random.default_rng(3)
    rgb = (rng.random((5, 7, 9, 3)) * (255 if dtype == numpy.uint8 else 65535 if dtype == numpy.uint16 else 1.2)).astype(dtype)
    metaimage.write(tmp_path / "rgb.mha", rgb)
    reference("luv", tmp_path / "rgb.mha", tmp_path / "luv.mha", profile)
    expected, _ = metaimage.read(tmp_path / "luv.mha")
    got = colorvol.rgb_to_luv(rgb, profile=profile)
    assert got.dtype == numpy.float32
    numpy.testing.assert_array_equal(got, expected)
    # and back
    for out in ("uint8", "uint16", "float32"):
        reference("rgb", tmp_path / "luv.mha", tmp_path / "back.mha", profile, out)
        expected_rgb, _ = metaimage.read(tmp_path / "back.mha")
        numpy.testing.assert_array_equal(colorvol.luv_to_rgb(got, profile=profile, dtype=out), expected_rgb)


def test_every_8bit_code_round_trips():
    codes = numpy.arange(256, dtype=numpy.uint8)
    rgb = numpy.stack(numpy.meshgrid(codes, codes[::5], codes[::7], indexing="ij"), axis=-1).reshape(-1, 3)
    back = colorvol.luv_to_rgb(colorvol.rgb_to_luv(rgb))
    numpy.testing.assert_array_equal(back, rgb)


def test_any_strides_and_shapes_give_the_same_values():
    rng = numpy.random.default_rng(11)
    big = rng.integers(0, 256, size=(6, 8, 10, 3), dtype=numpy.uint8)
    whole = colorvol.rgb_to_luv(big)
    view = big[1::2, ::-1, 2:9:3]  # not contiguous, reversed
    numpy.testing.assert_array_equal(colorvol.rgb_to_luv(view), whole[1::2, ::-1, 2:9:3])
    channels_last = numpy.moveaxis(numpy.ascontiguousarray(numpy.moveaxis(big, -1, 0)), 0, -1)
    numpy.testing.assert_array_equal(colorvol.rgb_to_luv(channels_last), whole)
    big_endian = big.astype(">u2") * 257
    numpy.testing.assert_array_equal(colorvol.rgb_to_luv(big_endian), colorvol.rgb_to_luv(big.astype(numpy.uint16) * 257))
    numpy.testing.assert_array_equal(colorvol.rgb_to_luv(big[2, 3, 4]), whole[2, 3, 4])
    readonly = big.copy()
    readonly.flags.writeable = False
    numpy.testing.assert_array_equal(colorvol.rgb_to_luv(readonly), whole)


def test_the_result_owns_its_buffer():
    luv = colorvol.rgb_to_luv(numpy.full((2, 2, 2, 3), 128, numpy.uint8))
    assert luv.flags.c_contiguous and luv.base is not None
    luv[...] = 0  # writable, and the filter's buffer is the array's
    assert numpy.all(luv == 0)


def test_non_finite_float_input_gives_finite_output():
    rgb = numpy.array([[numpy.nan, 0.5, 0.5], [numpy.inf, 0, 0], [-numpy.inf, 1, 1], [-0.5, 2.0, 0.1]], numpy.float32)
    assert numpy.all(numpy.isfinite(colorvol.rgb_to_luv(rgb)))


def test_bad_input_raises_the_cpp_message():
    with pytest.raises(ValueError, match="last axis has 3 channels"):
        colorvol.rgb_to_luv(numpy.zeros((4, 4), numpy.uint8))
    with pytest.raises(TypeError, match="dtype int32"):
        colorvol.rgb_to_luv(numpy.zeros((4, 3), numpy.int32))
    with pytest.raises(ValueError, match="profile expects one of srgb"):
        colorvol.rgb_to_luv(numpy.zeros((4, 3), numpy.uint8), profile="adobe")
    with pytest.raises(TypeError, match="float32 or float64"):
        colorvol.rgb_to_luv(numpy.zeros((4, 3), numpy.uint8), dtype=numpy.uint8)
    with pytest.raises(ValueError, match="empty"):
        colorvol.rgb_to_luv(numpy.zeros((0, 3), numpy.uint8))
    with pytest.raises(ValueError, match="gamma"):
        colorvol.rgb_to_luv(numpy.zeros((1, 3), numpy.uint8), profile="ntsc1953", gamma=float("nan"))
