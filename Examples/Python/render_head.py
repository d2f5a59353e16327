#!/usr/bin/env python3
"""Renders the Visible Human head stack from Python: the slices read, eq. 18 opacity with the
embedding medium made transparent, the side and top views written as PNG.

    PYTHONPATH=build/Wrapping/Python /usr/bin/python3 Examples/Python/render_head.py [STACK [OUTDIR]]

STACK defaults to ../shared/data/vhp-head beside the repository, OUTDIR to ./out-python.
"""

import os
import sys
import time

import numpy

import colorvol


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    stack = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "..", "shared", "data", "vhp-head")
    out = sys.argv[2] if len(sys.argv) > 2 else "out-python"
    os.makedirs(out, exist_ok=True)

    start = time.perf_counter()
    # 512 x 304 slices 5 mm apart, 4x down-sampled from the 2048 x 1216 frames (0.33 mm). In
    # LPS: columns run to the patient's left, rows to anterior, slice numbers to the feet.
    head = colorvol.read_slices(stack, spacing=(1.32, 1.32, 5.0), direction=(1, -1, -1))
    print("read %s: %s, spacing %s" % (stack, head.shape, head.spacing))
    alpha = colorvol.opacity(head, tf="luv-dot18", exponent=1.2, background="medium")
    print("opacity: %.1f%% of the voxels not transparent" % (100.0 * (alpha > 0).mean()))
    # The box around the specimen, in NumPy: the camera frames what is left.
    box = tuple(slice(max(0, k.min() - 2), k.max() + 3) for k in numpy.nonzero(alpha > 0))
    rgb, alpha = head.array[box], alpha[box]
    for view in ("left", "superior"):
        image = colorvol.render(rgb, alpha, spacing=head.spacing, direction=head.direction, view=view, size=512)
        path = os.path.join(out, "head_%s.png" % view)
        colorvol.write_rendering(image, path)  # (512, 512, 4) premultiplied -> straight, as PNG declares
        print(path)
    print("%.2f s" % (time.perf_counter() - start))


if __name__ == "__main__":
    main()
