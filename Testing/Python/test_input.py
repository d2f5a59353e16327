"""colorvol.phantom, read_slices and write_volume: the tool's volumes, slices read back exactly,
geometry kept, errors."""

import os

import numpy
import pytest

import colorvol
import metaimage


def test_the_phantom_is_colorvol_phantoms(tmp_path, tool):
    tool("phantom", "-o", tmp_path / "p.mha", "--labels", tmp_path / "l.mha", "--size", "37,21,9", "--spacing", "0.5,0.75,2", "--seed", "3")
    expected, spacing = metaimage.read(tmp_path / "p.mha")
    labels_expected, _ = metaimage.read(tmp_path / "l.mha")
    volume, labels = colorvol.phantom((37, 21, 9), spacing=(0.5, 0.75, 2), seed=3, labels=True)
    assert volume.shape == (9, 21, 37, 3) and volume.dtype == numpy.uint8
    assert volume.spacing == spacing == (0.5, 0.75, 2.0)
    numpy.testing.assert_array_equal(volume.array, expected)
    numpy.testing.assert_array_equal(labels, labels_expected)
    assert set(numpy.unique(labels)) >= {0, 1, 2, 3}
    # the medium (label 0) is blue, as documented
    medium = volume.array[labels == 0].mean(axis=0)
    assert medium[2] > medium[0] + 80
    assert not numpy.array_equal(colorvol.phantom((37, 21, 9), seed=4).array, volume.array)  # the seed matters


def test_slices_are_read_as_written(tmp_path):
    from PIL import Image

    rng = numpy.random.default_rng(1)
    slices = rng.integers(0, 256, size=(5, 12, 17, 3), dtype=numpy.uint8)
    folder = tmp_path / "stack"
    folder.mkdir()
    for k, s in enumerate(slices):
        Image.fromarray(s).save(folder / ("slice%03d.png" % (k + 7)))
    volume = colorvol.read_slices(folder)
    numpy.testing.assert_array_equal(volume.array, slices)
    numpy.testing.assert_array_equal(colorvol.read_slices(str(folder / "slice%03d.png")).array, slices)
    numpy.testing.assert_array_equal(colorvol.read_slices(str(folder / "slice*.png")).array, slices)
    part = colorvol.read_slices(folder, slices=(8, 10), region="2,3,10,6", spacing=(0.5, 0.5, 2.0))
    numpy.testing.assert_array_equal(part.array, slices[1:4, 3:9, 2:12])
    assert part.spacing == (0.5, 0.5, 2.0)
    assert numpy.asarray(part).shape == (3, 6, 10, 3)


def test_a_volume_file_and_the_phantom_input(tmp_path):
    volume = colorvol.phantom((16, 12, 6), spacing=(0.5, 1.0, 3.0))
    colorvol.write_volume(volume, tmp_path / "v.mha")
    back, spacing = metaimage.read(tmp_path / "v.mha")
    numpy.testing.assert_array_equal(back, volume.array)
    assert spacing == (0.5, 1.0, 3.0)
    read = colorvol.read_slices(tmp_path / "v.mha")
    numpy.testing.assert_array_equal(read.array, volume.array)
    assert read.spacing == (0.5, 1.0, 3.0)
    streamed = colorvol.read_slices("phantom:16x12x6")
    numpy.testing.assert_array_equal(streamed.array, colorvol.phantom((16, 12, 6)).array)
    alpha = colorvol.opacity(volume, tf="luv-grad")
    colorvol.write_volume(alpha, tmp_path / "o.nrrd", spacing=(1, 2, 3))
    colorvol.write_volume(alpha, tmp_path / "o.mha", spacing=(1, 2, 3))
    back, spacing = metaimage.read(tmp_path / "o.mha")
    numpy.testing.assert_array_equal(back, alpha)
    assert spacing == (1.0, 2.0, 3.0)


def test_the_head_stack(shared_data):
    from PIL import Image

    head = colorvol.read_slices(os.path.join(shared_data, "vhp-head"))
    assert head.shape == (29, 304, 512, 3)
    first = numpy.asarray(Image.open(os.path.join(shared_data, "vhp-head", "1020.jpg")).convert("RGB"))
    # another JPEG decoder (Pillow's) agrees within a code or two
    assert numpy.abs(head.array[0].astype(int) - first).mean() < 1.0


def test_bad_input_raises_the_cpp_message(tmp_path):
    with pytest.raises(ValueError, match="cannot read|no such|does not exist|not found"):
        colorvol.read_slices(tmp_path / "missing.mha")
    with pytest.raises(ValueError, match="--slices expects a range A-B with A <= B"):
        colorvol.read_slices("phantom:8x8x8", slices=(3, 1))
    with pytest.raises(ValueError, match="--spacing expects positive numbers"):
        colorvol.read_slices("phantom:8x8x8", spacing=(1, -1, 1))
    with pytest.raises(ValueError, match="phantom's size expects three whole numbers"):
        colorvol.phantom((0, 4, 4))
    with pytest.raises(ValueError, match="phantom's size expects"):
        colorvol.phantom((4.5, 4, 4))
    with pytest.raises(TypeError, match="write_volume.s array has dtype int16"):
        colorvol.write_volume(numpy.zeros((2, 2, 2), numpy.int16), tmp_path / "x.mha")
    with pytest.raises(ValueError, match=str(tmp_path / "no" / "x.mha").replace("/", ".")):
        colorvol.write_volume(numpy.zeros((2, 2, 2), numpy.float32), tmp_path / "no" / "x.mha")
