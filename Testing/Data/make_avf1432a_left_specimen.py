#!/usr/bin/python3
"""The reference specimen mask of ../shared/data/vhf-gel/avf1432a_left.png, made once without the
toolkit (so that it can judge SpecimenMaskImageFilter): tissue colors (red and yellow dominate
blue: the gel is blue, the frame, card and markers gray), a box around the body and the arm drawn
by eye (the card, the markers, the frost on the gel block and the frame lie outside it), the
components of at least 5000 pixels, the holes the outside cannot reach filled (the right edge cuts
the body and counts as inside). Checked by eye, overlaid on the photograph, at 3x around the whole
outline: it needed no correction. Writes Baseline/avf1432a_left_specimen.png (255 tissue, 0 not).

Usage: /usr/bin/python3 Testing/Data/make_avf1432a_left_specimen.py ../shared/data/vhf-gel/avf1432a_left.png
Needs numpy and oiiotool (openimageio-tools).
"""
import collections
import os
import subprocess
import sys
import tempfile

import numpy as np


def read_rgb(path):
    with tempfile.TemporaryDirectory() as tmp:
        ppm = os.path.join(tmp, "in.ppm")
        subprocess.run(["oiiotool", path, "-o", ppm], check=True)
        data = open(ppm, "rb").read()
    magic, w, h, maxval, rest = data.split(maxsplit=4)
    w, h = int(w), int(h)
    return np.frombuffer(data[-w * h * 3:], np.uint8).reshape(h, w, 3)


def flood(mask, seeds):
    """The pixels of mask 4-connected to seeds (a list of (y, x) in mask)."""
    h, w = mask.shape
    reached = np.zeros_like(mask)
    queue = collections.deque()
    for y, x in seeds:
        if mask[y, x] and not reached[y, x]:
            reached[y, x] = True
            queue.append((y, x))
    while queue:
        y, x = queue.popleft()
        for yy, xx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
            if 0 <= yy < h and 0 <= xx < w and mask[yy, xx] and not reached[yy, xx]:
                reached[yy, xx] = True
                queue.append((yy, xx))
    return reached


def main():
    a = read_rgb(sys.argv[1]).astype(int)
    r, b = a[..., 0], a[..., 2]
    h, w = r.shape
    tissue = (r > b + 12) & (r > 35)
    box = np.zeros_like(tissue)
    box[105:835, 270:] = True
    tissue &= box
    kept = np.zeros_like(tissue)
    left = tissue.copy()
    for y, x in zip(*np.nonzero(tissue)):
        if left[y, x]:
            part = flood(left, [(y, x)])
            left &= ~part
            if part.sum() >= 5000:
                kept |= part
    outside = ~kept
    edge = [(y, 0) for y in range(h)] + [(0, x) for x in range(w)] + [(h - 1, x) for x in range(w)]
    specimen = ~flood(outside, edge)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "Baseline", "avf1432a_left_specimen.png")
    with tempfile.TemporaryDirectory() as tmp:
        pgm = os.path.join(tmp, "mask.pgm")
        img = (specimen * 255).astype(np.uint8)
        open(pgm, "wb").write(b"P5\n%d %d\n255\n" % (w, h) + img.tobytes())
        subprocess.run(["oiiotool", "--nosoftwareattrib", pgm, "--eraseattrib", "Exif:ImageHistory", "-o", out], check=True)
    print(out, int(specimen.sum()), "tissue pixels")


if __name__ == "__main__":
    main()
