"""MetaImage (.mha/.mhd) read and written with NumPy alone: the tests' independent view of the
files the C++ side reads and writes (x fastest in the file, so a [z, y, x, c] array as is)."""

import os
import zlib

import numpy

_TYPES = {
    "MET_UCHAR": numpy.uint8,
    "MET_CHAR": numpy.int8,
    "MET_USHORT": numpy.uint16,
    "MET_SHORT": numpy.int16,
    "MET_UINT": numpy.uint32,
    "MET_INT": numpy.int32,
    "MET_FLOAT": numpy.float32,
    "MET_DOUBLE": numpy.float64,
}
_NAMES = {numpy.dtype(v): k for k, v in _TYPES.items()}


def write(path, array, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0)):
    """A [z, y, x] or [z, y, x, c] array as an uncompressed .mha."""
    array = numpy.ascontiguousarray(array)
    channels = array.shape[3] if array.ndim == 4 else 1
    z, y, x = array.shape[:3]
    header = [
        "ObjectType = Image",
        "NDims = 3",
        "BinaryData = True",
        "BinaryDataByteOrderMSB = False",
        "CompressedData = False",
        "TransformMatrix = 1 0 0 0 1 0 0 0 1",
        "Offset = %r %r %r" % tuple(float(o) for o in origin),
        "ElementSpacing = %r %r %r" % tuple(float(s) for s in spacing),
        "DimSize = %d %d %d" % (x, y, z),
        "ElementNumberOfChannels = %d" % channels,
        "ElementType = %s" % _NAMES[array.dtype],
        "ElementDataFile = LOCAL",
    ]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes())


def read(path):
    """(array [z, y, x] or [z, y, x, c], spacing (x, y, z)) of a .mha or .mhd, compressed or not."""
    with open(path, "rb") as f:
        data = f.read()
    fields = {}
    offset = 0
    while True:
        end = data.index(b"\n", offset)
        key, _, value = data[offset:end].decode("ascii").partition("=")
        offset = end + 1
        fields[key.strip()] = value.strip()
        if key.strip() == "ElementDataFile":
            break
    size = [int(v) for v in fields["DimSize"].split()]
    channels = int(fields.get("ElementNumberOfChannels", "1"))
    dtype = numpy.dtype(_TYPES[fields["ElementType"]]).newbyteorder(
        ">" if fields.get("BinaryDataByteOrderMSB", fields.get("ElementByteOrderMSB", "False")) == "True" else "<"
    )
    if fields["ElementDataFile"] == "LOCAL":
        raw = data[offset:]
    else:
        with open(os.path.join(os.path.dirname(path), fields["ElementDataFile"]), "rb") as f:
            raw = f.read()
    if fields.get("CompressedData", "False") == "True":
        raw = zlib.decompress(raw)
    shape = tuple(reversed(size)) + ((channels,) if channels > 1 else ())
    array = numpy.frombuffer(raw, dtype=dtype, count=int(numpy.prod(shape))).reshape(shape)
    spacing = tuple(float(v) for v in fields.get("ElementSpacing", "1 1 1").split())
    return array.astype(dtype.newbyteorder("="), copy=False), spacing
