"""A reader of Ptex files (Disney's per-face texture format, the `.penv` light probes
of BRDF Explorer: six faces +X -X +Y -Y +Z -Z of one cube map), written from the
format's public definition (ptex's PtexIO.h): no Python library reads Ptex.

    faces = ptex.read("beach.penv")      # list of (v, u, channels) float32 arrays

Layout: a 64-byte little-endian header; the extended header; the face infos (zlib; a
face flagged constant is its value in the next block); the constant values of every
face (zlib); one level info per mip level; then level 0:
its face-data headers (zlib), then each face's block, one after another, as its
header says: constant (one pixel), zipped or diff-zipped (zlib, channel-planar, the
difference encoding for 8- and 16-bit data), or tiled (a tile resolution, the tiles'
headers, then each tile as a face). Only level 0 (full resolution) is read.
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

from ..errors import BrdfxError

MAGIC = b"Ptex"
_HEADER = struct.Struct("<4sIIIiHHIIIIIIQII")      # 64 bytes
_DTYPES = {0: np.uint8, 1: np.uint16, 2: np.float16, 3: np.float32}
_SCALE = {0: 255.0, 1: 65535.0, 2: 1.0, 3: 1.0}
CONSTANT, ZIPPED, DIFFZIPPED, TILED = range(4)


class _Reader:
    def __init__(self, data: bytes, path):
        self.data, self.path = data, path

    def fail(self, why):
        raise BrdfxError(f"not a readable Ptex file: {why}", self.path)

    def take(self, pos: int, size: int) -> bytes:
        if size < 0 or pos + size > len(self.data):
            self.fail("it ends early")
        return self.data[pos:pos + size]

    def unzip(self, pos: int, size: int, want: int) -> bytes:
        try:
            out = zlib.decompress(self.take(pos, size))
        except zlib.error as exc:
            self.fail(f"a damaged block ({exc})")
        if len(out) != want:
            self.fail(f"a block of {len(out)} bytes where {want} belong")
        return out


def read(path, data: bytes) -> list[np.ndarray]:
    """Each face of level 0 as a (vres, ures, nchannels) float32 array (8- and 16-bit
    data scaled to [0, 1])."""
    r = _Reader(data, path)
    if len(data) < _HEADER.size or data[:4] != MAGIC:
        r.fail("no Ptex header")
    (_, version, meshtype, dtype, _alpha, nchan, nlevels, nfaces, extsize, infosize,
     constsize, levelinfosize, _minor, _leveldatasize, _mdzip, _mdmem) = \
        _HEADER.unpack_from(data)
    if version != 1 or dtype not in _DTYPES or not (1 <= nchan <= 64) or nlevels < 1 \
            or not (1 <= nfaces <= 4096) or meshtype not in (0, 1):
        r.fail("an unsupported header")
    elem = np.dtype(_DTYPES[dtype]).itemsize
    pixel = elem * nchan
    pos = _HEADER.size + extsize
    infos = r.unzip(pos, infosize, 20 * nfaces)
    pos += infosize
    consts = np.frombuffer(r.unzip(pos, constsize, pixel * nfaces), _DTYPES[dtype])
    consts = consts.reshape(nfaces, nchan).astype(np.float32) / _SCALE[dtype]
    pos += constsize
    levels = r.take(pos, levelinfosize)
    if len(levels) < 16:
        r.fail("no level info")
    _, headersize, level_faces = struct.unpack_from("<QII", levels)
    if level_faces != nfaces:
        r.fail("level 0 does not hold every face")
    pos += levelinfosize
    headers = np.frombuffer(r.unzip(pos, headersize, 4 * nfaces), "<u4")
    pos += headersize
    faces = []
    for k in range(nfaces):
        ulog2, vlog2, _, flags = struct.unpack_from("<bbBB", infos, 20 * k)
        if not (0 <= ulog2 <= 15 and 0 <= vlog2 <= 15):
            r.fail(f"face {k} has resolution 2^{ulog2} x 2^{vlog2}")
        size = int(headers[k]) & 0x3FFFFFFF
        if flags & 1 or (ulog2, vlog2) == (0, 0):   # a constant face: its value alone
            faces.append(np.broadcast_to(consts[k], (1 << vlog2, 1 << ulog2, nchan)).copy())
        else:
            faces.append(_face(r, pos, int(headers[k]) >> 30, size, 1 << ulog2,
                               1 << vlog2, dtype, nchan, pixel))
        pos += size
    return faces


def _face(r, pos, encoding, size, ures, vres, dtype, nchan, pixel) -> np.ndarray:
    kind = _DTYPES[dtype]
    if encoding == CONSTANT:
        value = np.frombuffer(r.take(pos, pixel), kind).astype(np.float32)
        return np.broadcast_to(value / _SCALE[dtype], (vres, ures, nchan)).copy()
    if encoding == TILED:
        tu, tv = struct.unpack_from("<bb", r.take(pos, 2))
        (tilehead,) = struct.unpack_from("<I", r.take(pos + 2, 4))
        tures, tvres = 1 << tu, 1 << tv
        if not (0 <= tu <= 15 and 0 <= tv <= 15) or ures % tures or vres % tvres:
            r.fail("a tile resolution that does not divide its face")
        nu, nv = ures // tures, vres // tvres
        heads = np.frombuffer(r.unzip(pos + 6, tilehead, 4 * nu * nv), "<u4")
        at = pos + 6 + tilehead
        out = np.zeros((vres, ures, nchan), np.float32)
        for t, h in enumerate(heads):
            tsize = int(h) & 0x3FFFFFFF
            j, i = divmod(t, nu)                 # tiles row by row, u fastest
            out[j * tvres:(j + 1) * tvres, i * tures:(i + 1) * tures] = _face(
                r, at, int(h) >> 30, tsize, tures, tvres, dtype, nchan, pixel)
            at += tsize
        return out
    if encoding in (ZIPPED, DIFFZIPPED):
        raw = r.unzip(pos, size, pixel * ures * vres)
        planes = np.frombuffer(raw, kind).reshape(nchan, vres, ures)
        if encoding == DIFFZIPPED and dtype in (0, 1):   # running sums, wrapping
            planes = np.cumsum(planes.reshape(-1), dtype=kind).reshape(planes.shape)
        return (np.moveaxis(planes, 0, -1).astype(np.float32) / _SCALE[dtype]).copy()
    r.fail(f"an unknown encoding {encoding}")
