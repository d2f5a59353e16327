"""colorvol.render: the tool's and the C++ caster's bits, Beer-Lambert through a slab on every
axis, the anatomical orientation of the views, bricks, threads, files and errors."""

import numpy
import pytest

import colorvol
import metaimage


@pytest.fixture(scope="module")
def scene():
    volume = colorvol.phantom((40, 32, 16), spacing=(1.0, 1.0, 2.0), seed=2)
    return volume, colorvol.opacity(volume, tf="luv-dot18", background="medium")


def to_8bit(rgba):
    """The caster's rounding of its float RGBA to 8-bit premultiplied codes (RoundRGBA)."""
    v = numpy.clip(numpy.nan_to_num(rgba.astype(numpy.float64), nan=0.0, posinf=0.0, neginf=0.0), 0.0, 1.0) * 255.0
    return numpy.where(v - numpy.floor(v) == 0.5, numpy.floor(v) + 1, numpy.round(v)).astype(numpy.uint8)


@pytest.mark.parametrize(
    "options,keywords",
    [
        ([], {}),
        (["--view", "superior", "--shading", "off"], dict(view="superior", shading=False)),
        (["--view", "1,0.6,0.3"], dict(view=(1, 0.6, 0.3))),
        (["--view", "anterior", "--perspective", "--zoom", "1.5"], dict(view="anterior", perspective=True, zoom=1.5)),
        (["--crop", "5,4,2,30,25,12", "--size", "80x48"], dict(crop=(5, 4, 2, 30, 25, 12), size=(80, 48))),
        (["--clip", "20,16,16,-1,0,0", "--sample-distance", "0.5"], dict(clip=[(20, 16, 16, -1, 0, 0)], sample_distance=0.5)),
        (["--brick-size", "8", "--memory-budget", "64K"], dict(brick_size=8, memory_budget=65536)),
        (["--shadows", "on", "--oblique-parts", "off", "--view", "0.3,1,0.2"], dict(shadows=True, oblique_parts=False, view=(0.3, 1, 0.2))),
        (["--face-pieces", "on", "--view", "0.3,1,0.2", "--perspective"], dict(face_pieces=True, view=(0.3, 1, 0.2), perspective=True)),
    ],
)
def test_the_same_image_as_colorvol_render(tmp_path, tool, scene, options, keywords):
    volume, alpha = scene
    metaimage.write(tmp_path / "rgb.mha", volume.array, volume.spacing)
    size = [] if "--size" in options else ["--size", "64"]
    tool("render", tmp_path / "rgb.mha", "-o", tmp_path / "r.mha", "--tf", "luv-dot18", "--quiet", *size, *options)
    expected, _ = metaimage.read(tmp_path / "r.mha")  # 8-bit premultiplied, [1, y, x, 4]
    keywords = dict(keywords)
    keywords.setdefault("size", 64)
    got = colorvol.render(volume, alpha, **keywords)
    assert got.dtype == numpy.float32 and got.ndim == 3 and got.shape[2] == 4
    numpy.testing.assert_array_equal(to_8bit(got), expected.reshape(got.shape))
    assert got[..., 3].max() > 0.5


@pytest.mark.parametrize("color", ["uint8", "float32"])
def test_the_same_bits_as_the_cpp_caster(tmp_path, reference, scene, color):
    volume, alpha = scene
    rgb = volume.array if color == "uint8" else volume.array.astype(numpy.float32) / numpy.float32(255)
    metaimage.write(tmp_path / "rgb.mha", rgb, volume.spacing)
    metaimage.write(tmp_path / "o.mha", alpha, volume.spacing)
    for view, shading in (("left", "on"), ("superior", "off"), ("anterior", "on")):
        reference("render", tmp_path / "rgb.mha", tmp_path / "o.mha", tmp_path / "r.mha", view, 48, shading)
        expected, _ = metaimage.read(tmp_path / "r.mha")
        got = colorvol.render(rgb, alpha, spacing=volume.spacing, view=view, size=48, shading=shading == "on")
        numpy.testing.assert_array_equal(got, expected.reshape(got.shape))


def test_16bit_color_is_the_float_color_it_stands_for(scene):
    volume, alpha = scene
    wide = volume.array.astype(numpy.uint16) * 257
    numpy.testing.assert_array_equal(
        colorvol.render(wide, alpha, spacing=volume.spacing, size=32),
        colorvol.render(volume.array.astype(numpy.float32) / numpy.float32(255), alpha, spacing=volume.spacing, size=32),
    )


@pytest.mark.parametrize("view", ["left", "right", "anterior", "posterior", "superior", "inferior"])
def test_beer_lambert_through_a_slab_on_every_axis(view):
    # A uniform slab 33 x 17 x 9 voxels of spacing (1, 2, 4) mm: 32 mm between its first and last
    # voxel centres along every axis, opacity a per mm (the smallest spacing), so every view's
    # centre ray has alpha 1 - (1 - a)^32 and premultiplied color c alpha. A spacing taken in the
    # wrong order would give path lengths of 8 to 128 mm.
    c = numpy.array([200, 120, 80], numpy.uint8)
    rgb = numpy.broadcast_to(c, (9, 17, 33, 3)).copy()
    a = 0.03
    alpha = numpy.full((9, 17, 33), a, numpy.float32)
    image = colorvol.render(rgb, alpha, spacing=(1, 2, 4), view=view, size=33, shading=False, early_termination=1.0)
    expected_alpha = 1.0 - (1.0 - a) ** 32
    centre = image[16, 16]
    numpy.testing.assert_allclose(centre[3], expected_alpha, atol=2e-5)
    numpy.testing.assert_allclose(centre[:3], c / 255.0 * expected_alpha, atol=2e-5)
    assert numpy.all(colorvol.straight_alpha(image)[16, 16, :3] == pytest.approx(c / 255.0, abs=5e-5))


def test_the_views_show_the_patient_the_right_way_round():
    # LPS: +x is the patient's left, +y posterior, +z superior. A red block on the left (high x)
    # and a green one at the top (high z) in a transparent volume.
    rgb = numpy.zeros((20, 20, 20, 3), numpy.uint8)
    alpha = numpy.zeros((20, 20, 20), numpy.float32)
    rgb[8:12, 8:12, 15:19] = (255, 0, 0)
    alpha[8:12, 8:12, 15:19] = 1.0
    rgb[15:19, 8:12, 8:12] = (0, 255, 0)
    alpha[15:19, 8:12, 8:12] = 1.0

    def where(image, channel):
        mask = image[..., channel] > 0.5
        rows, cols = numpy.nonzero(mask)
        return rows.mean() / image.shape[0], cols.mean() / image.shape[1]

    front = colorvol.render(rgb, alpha, view="anterior", size=64, shading=False)
    red_row, red_col = where(front, 0)
    green_row, green_col = where(front, 1)
    assert red_col > 0.6  # facing the patient, their left is on the viewer's right
    assert green_row < 0.4  # superior at the top: row 0 is the image's top
    assert abs(red_row - 0.5) < 0.1 and abs(green_col - 0.5) < 0.1
    back = colorvol.render(rgb, alpha, view="posterior", size=64, shading=False)
    assert where(back, 0)[1] < 0.4 and where(back, 1)[0] < 0.4


def test_bricks_threads_and_streams_give_the_same_bits(scene):
    volume, alpha = scene
    whole = colorvol.render(volume, alpha, view=(1, 0.4, 0.2), size=64)
    assert numpy.array_equal(colorvol.render(volume, alpha, view=(1, 0.4, 0.2), size=64, brick_size=8, memory_budget=1 << 16), whole)
    before = colorvol.get_number_of_threads()
    try:
        colorvol.set_number_of_threads(1)
        one = colorvol.render(volume, alpha, view=(1, 0.4, 0.2), size=64)
    finally:
        colorvol.set_number_of_threads(before)
    numpy.testing.assert_array_equal(one, whole)
    # negative control: another view differs
    assert not numpy.array_equal(colorvol.render(volume, alpha, view=(1, 0.4, -0.2), size=64), whole)


def test_face_pieces_by_default_only_with_the_eye_inside(scene):
    volume, alpha = scene
    # The eye 4 mm from the centre of the 40 x 32 x 32 mm phantom: inside, so the default (auto)
    # cuts the parts at the faces of cells as face_pieces=True does.
    inside = dict(view=(1, 0.4, 0.2), size=64, perspective=True, camera_distance=4.0, view_angle=70.0)
    auto = colorvol.render(volume, alpha, **inside)
    numpy.testing.assert_array_equal(auto, colorvol.render(volume, alpha, face_pieces=True, **inside))
    assert not numpy.array_equal(auto, colorvol.render(volume, alpha, face_pieces=False, **inside))
    # From outside (the default distance) it keeps whole parts.
    outside = dict(view=(1, 0.4, 0.2), size=64, perspective=True)
    auto = colorvol.render(volume, alpha, **outside)
    numpy.testing.assert_array_equal(auto, colorvol.render(volume, alpha, face_pieces=False, **outside))
    assert not numpy.array_equal(auto, colorvol.render(volume, alpha, face_pieces=True, **outside))


def test_a_written_png_holds_straight_color(tmp_path):
    from PIL import Image

    rgb = numpy.broadcast_to(numpy.array([200, 120, 80], numpy.uint8), (9, 17, 33, 3)).copy()
    alpha = numpy.full((9, 17, 33), 0.03, numpy.float32)
    image = colorvol.render(rgb, alpha, spacing=(1, 2, 4), size=33, shading=False)
    colorvol.write_rendering(image, tmp_path / "slab.png")
    stored = numpy.asarray(Image.open(tmp_path / "slab.png").convert("RGBA"))
    assert stored.shape == (33, 33, 4)
    # PIL reads the file as stored: straight color (200, 120, 80), not its premultiplied value
    numpy.testing.assert_allclose(stored[16, 16, :3], [200, 120, 80], atol=1)
    numpy.testing.assert_allclose(stored[16, 16, 3], (1 - 0.97 ** 32) * 255, atol=1)
    assert numpy.abs(stored[16, 16, :3].astype(int) - numpy.round(image[16, 16, :3] * 255)).max() > 20  # negative control


def test_bad_input_raises_the_cpp_message(scene):
    volume, alpha = scene
    with pytest.raises(ValueError, match=r"opacity has shape \(16, 32, 39\), not the rgb's"):
        colorvol.render(volume, alpha[:, :, 1:])
    with pytest.raises(TypeError, match="expected float32"):
        colorvol.render(volume, alpha.astype(numpy.float64))
    with pytest.raises(ValueError, match="--view expects 3"):
        colorvol.render(volume, alpha, view="sideways")
    with pytest.raises(ValueError, match="--size expects N or WxH between 1 and 16384"):
        colorvol.render(volume, alpha, size=0)
    with pytest.raises(ValueError, match="--brick-size expects a multiple of 8"):
        colorvol.render(volume, alpha, brick_size=12)
    with pytest.raises(ValueError, match="SampleDistance"):
        colorvol.render(volume, alpha, sample_distance=-1)
    with pytest.raises(ValueError, match="spacing expects finite"):
        colorvol.render(volume.array, alpha, spacing=(1, 1, float("inf")))
    with pytest.raises(ValueError, match="direction is singular"):
        colorvol.render(volume.array, alpha, direction=numpy.zeros((3, 3)))
    with pytest.raises(TypeError, match="write_rendering expects"):
        colorvol.write_rendering(numpy.zeros((4, 4, 3), numpy.float32), "x.png")
