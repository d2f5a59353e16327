"""Examples/Python/render_head.py on the head stack: it runs, and its pictures show a head."""

import os
import subprocess
import sys

import numpy

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "Examples", "Python", "render_head.py")


def test_the_head_example_renders_a_head(tmp_path, shared_data):
    from PIL import Image

    result = subprocess.run(
        [sys.executable, EXAMPLE, os.path.join(shared_data, "vhp-head"), str(tmp_path)], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    side = numpy.asarray(Image.open(tmp_path / "head_left.png"))
    top = numpy.asarray(Image.open(tmp_path / "head_superior.png"))
    assert side.shape == top.shape == (512, 512, 4)
    for image in (side, top):
        covered = (image[..., 3] > 128).mean()
        assert 0.2 < covered < 0.9, covered  # the specimen fills the frame, the background stays clear
        assert image[0, 0, 3] == 0 and image[-1, -1, 3] == 0
    # The side view from the patient's left: the face to the left, the nose (the leftmost
    # tissue) in the lower half of the head (the stack runs from the top of the skull down to the
    # nose; a slice order taken the wrong way round puts it in the upper half).
    opaque = side[..., 3] > 128
    rows = numpy.nonzero(opaque.any(axis=1))[0]
    columns = numpy.nonzero(opaque.any(axis=0))[0]
    nose_row = numpy.nonzero(opaque[:, columns.min()])[0].mean()
    assert nose_row > (rows.min() + rows.max()) / 2, (nose_row, rows.min(), rows.max())
    assert not numpy.array_equal(side, top)
