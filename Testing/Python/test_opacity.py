"""colorvol.color_distance_gradient, gradient_dot_opacity and opacity: the tool's and the C++
filters' bits, analytic gradients, eq. 13, geometry, progress, threads, the GIL and errors."""

import threading
import time

import numpy
import pytest

import colorvol
import metaimage


@pytest.fixture(scope="module")
def volume():
    return colorvol.phantom((48, 40, 12), spacing=(0.8, 0.8, 1.5), seed=5)


@pytest.mark.parametrize("tf", colorvol.transfer_functions())
def test_every_transfer_function_is_colorvol_opacity(tmp_path, tool, volume, tf):
    metaimage.write(tmp_path / "rgb.mha", volume.array, volume.spacing)
    tool("opacity", tmp_path / "rgb.mha", "-o", tmp_path / "o.mha", "--tf", tf, "--background", "none", "--quiet")
    expected, spacing = metaimage.read(tmp_path / "o.mha")
    assert spacing == volume.spacing
    got = colorvol.opacity(volume, tf=tf)
    assert got.dtype == numpy.float32 and got.shape == volume.shape[:3]
    numpy.testing.assert_array_equal(got, expected)
    assert 0.0 <= got.min() and got.max() <= 1.0 and got.max() > 0.0


@pytest.mark.parametrize(
    "options,keywords",
    [
        (["--background", "medium"], dict(background="medium")),
        (["--background", "medium", "--specimen", "off"], dict(background="medium", specimen="off")),
        (["--background", "40,80,185", "--background-tolerance", "20"], dict(background=(40, 80, 185), background_tolerance=20)),
        (["--background", "blue", "--scale", "0.05", "--exponent", "1.7"], dict(background="blue", scale=0.05, exponent=1.7)),
    ],
)
def test_backgrounds_scale_and_exponent_are_the_tools(tmp_path, tool, volume, options, keywords):
    metaimage.write(tmp_path / "rgb.mha", volume.array, volume.spacing)
    tool("opacity", tmp_path / "rgb.mha", "-o", tmp_path / "o.mha", "--tf", "luv-dot18", "--quiet", *options)
    expected, _ = metaimage.read(tmp_path / "o.mha")
    got = colorvol.opacity(volume, tf="luv-dot18", **keywords)
    numpy.testing.assert_array_equal(got, expected)
    # the medium is suppressed: fewer opaque voxels than without suppression
    assert numpy.count_nonzero(got) < numpy.count_nonzero(colorvol.opacity(volume, tf="luv-dot18", scale=keywords.get("scale")))


@pytest.mark.parametrize("dtype,top", [(numpy.uint16, 65535), (numpy.float32, 1.0)])
@pytest.mark.parametrize("tf", ["L", "luv-grad", "rgb-dot17", "luv-dot18"])
def test_16bit_and_float_input_are_the_cpp_filters(tmp_path, reference, volume, dtype, top, tf):
    rgb = (volume.array.astype(numpy.float64) * (top / 255.0)).astype(dtype)
    if dtype == numpy.uint16:
        rgb += numpy.arange(rgb.size, dtype=numpy.uint16).reshape(rgb.shape) % 200  # below 8 bits
    metaimage.write(tmp_path / "rgb.mha", rgb, volume.spacing)
    reference("opacity", tmp_path / "rgb.mha", tmp_path / "o.mha", tf, "default", "1.0", 40, 80, 185, 15)
    expected, _ = metaimage.read(tmp_path / "o.mha")
    got = colorvol.opacity(rgb, tf=tf, background=(40, 80, 185), background_tolerance=15, spacing=volume.spacing)
    numpy.testing.assert_array_equal(got, expected)
    assert got.max() > 0.0


def test_gradient_and_dot_products_are_the_cpp_filters(tmp_path, reference, volume):
    luv = colorvol.rgb_to_luv(volume)
    metaimage.write(tmp_path / "luv.mha", luv, volume.spacing)
    for use_spacing, weights in ((False, (1, 1, 1)), (True, (1, 0, 0)), (False, (0, 1, 1))):
        reference("gradient", tmp_path / "luv.mha", tmp_path / "g.mha", int(use_spacing), *weights)
        expected, _ = metaimage.read(tmp_path / "g.mha")
        got = colorvol.color_distance_gradient(luv, spacing=volume.spacing, weights=weights, use_spacing=use_spacing)
        numpy.testing.assert_array_equal(got, expected)
    gradient = colorvol.color_distance_gradient(luv)
    metaimage.write(tmp_path / "g.mha", gradient)
    for eq in (16, 17, 18):
        reference("dot", tmp_path / "g.mha", tmp_path / "d.mha", eq)
        expected, _ = metaimage.read(tmp_path / "d.mha")
        numpy.testing.assert_array_equal(colorvol.gradient_dot_opacity(gradient, mode="eq%d" % eq), expected)


def test_gradient_of_a_ramp_is_analytic():
    # L* ramp along x (u* = v* = 0): the distance between a voxel's x neighbours is 2 slope,
    # 0 along y and z; the ends (zero-flux) see one step. With use_spacing: per mm.
    x = numpy.arange(10, dtype=numpy.float32)
    luv = numpy.zeros((3, 4, 10, 3), numpy.float32)
    luv[..., 0] = 3.0 * x
    g = colorvol.color_distance_gradient(luv)
    numpy.testing.assert_array_equal(g[:, :, 1:-1, 0], 6.0)
    numpy.testing.assert_array_equal(g[:, :, [0, -1], 0], 3.0)
    assert numpy.all(g[..., 1:] == 0.0)
    g = colorvol.color_distance_gradient(colorvol.Volume(luv, spacing=(0.5, 1, 1)), use_spacing=True)
    numpy.testing.assert_allclose(g[:, :, 1:-1, 0], 6.0)


def test_opacity_is_eq13_of_the_pieces(volume):
    luv = colorvol.rgb_to_luv(volume)
    feature = colorvol.gradient_dot_opacity(colorvol.color_distance_gradient(luv), mode="eq18")
    scale, exponent = 1.0 / 30.0, 1.5
    got, gradient = colorvol.opacity(volume, tf="luv-dot18", scale=scale, exponent=exponent, return_gradient=True)
    numpy.testing.assert_allclose(got, numpy.clip((feature.astype(float) * scale) ** exponent, 0, 1), rtol=2e-6, atol=1e-7)
    numpy.testing.assert_array_equal(gradient, colorvol.color_distance_gradient(luv))
    magnitude = numpy.linalg.norm(gradient.astype(float), axis=-1)
    numpy.testing.assert_allclose(
        colorvol.opacity(volume, tf="luv-grad"), numpy.clip(magnitude * colorvol.default_scale("luv-grad"), 0, 1), rtol=2e-6, atol=1e-7
    )
    assert colorvol.opacity(volume, tf="L", return_gradient=True)[1] is None


def test_threads_give_the_same_bits(volume):
    before = colorvol.get_number_of_threads()
    try:
        colorvol.set_number_of_threads(1)
        one = colorvol.opacity(volume, tf="luv-dot17", background="medium")
        colorvol.set_number_of_threads(2)
        two = colorvol.opacity(volume, tf="luv-dot17", background="medium")
    finally:
        colorvol.set_number_of_threads(before)
    numpy.testing.assert_array_equal(one, two)


def test_progress_is_reported_and_a_raising_callback_stops_the_filter(volume):
    seen = []
    colorvol.opacity(volume, tf="luv-dot18", progress=seen.append)
    assert seen and seen[-1] == pytest.approx(1.0) and all(0.0 <= f <= 1.0 for f in seen)
    assert seen == sorted(seen)

    def stop(fraction):
        raise RuntimeError("stop at %.2f" % fraction)

    with pytest.raises(RuntimeError, match="stop at"):
        colorvol.opacity(volume, tf="luv-dot18", progress=stop)
    with pytest.raises(RuntimeError, match="stop at"):
        colorvol.opacity(volume.array.astype(numpy.float32) / 255, tf="luv-grad", progress=stop)
    # and the module still works
    assert colorvol.opacity(volume, tf="L").max() > 0


def test_the_gil_is_released_while_a_filter_runs():
    big = colorvol.phantom((512, 512, 64))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    colorvol.opacity(big, tf="luv-dot18")
    end = time.perf_counter()
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < end]
    # Python ran in the other thread while the filter ran (with the GIL held it would not tick).
    assert len(during) >= 3, (len(during), end - start)


def test_bad_input_raises_the_cpp_message(volume):
    with pytest.raises(ValueError, match="--tf expects one of L, u, v, rgb-grad"):
        colorvol.opacity(volume, tf="luv-dot19")
    with pytest.raises(ValueError, match="TransferFunction must be one of"):
        colorvol.opacity(volume.array.astype(numpy.float32), tf="nope")
    with pytest.raises(ValueError, match="spacing expects finite numbers"):
        colorvol.opacity(volume.array, spacing=(1, float("nan"), 1))
    with pytest.raises(ValueError, match="spacing expects numbers > 0"):
        colorvol.color_distance_gradient(numpy.zeros((2, 2, 2, 3), numpy.float32), spacing=(1, 0, 1))
    with pytest.raises(ValueError, match=r"expects an array of shape \(z, y, x, 3\), got shape \(4, 4, 3\)"):
        colorvol.opacity(numpy.zeros((4, 4, 3), numpy.uint8))
    with pytest.raises(TypeError, match="dtype int64"):
        colorvol.opacity(numpy.zeros((2, 2, 2, 3), numpy.int64))
    with pytest.raises(ValueError, match="is for 8-bit sRGB input"):
        colorvol.opacity(volume.array.astype(numpy.uint16), background="medium")
    with pytest.raises(ValueError, match="--scale expects a number >= 0"):
        colorvol.opacity(volume, scale=-1)
    with pytest.raises(ValueError, match="--exponent"):
        colorvol.opacity(volume, exponent=0)
    with pytest.raises(ValueError, match="Scale"):
        colorvol.opacity(volume.array.astype(numpy.float32), scale=float("inf"))
    with pytest.raises(ValueError, match="mode expects one of eq16"):
        colorvol.gradient_dot_opacity(numpy.zeros((2, 2, 2, 3), numpy.float32), mode="eq19")
    with pytest.raises(TypeError, match="expected float32"):
        colorvol.gradient_dot_opacity(numpy.zeros((2, 2, 2, 3), numpy.float64))
