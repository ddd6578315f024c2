"""GLB (binary glTF 2.0) writing and reading that keeps double precision.

glTF stores vertex positions as 32-bit floats only, which moves a part's volume
by ~1e-8 relative.  LAMA writes each coordinate as the float32 ``POSITION`` every
viewer reads, plus the float32 residual ``x - float32(x)`` in the
application-specific attribute ``_POSITION_LO`` (glTF 2.0 section 3.7.2.1 allows
attributes whose names start with an underscore).  ``POSITION + _POSITION_LO``
restores the double-precision coordinate to ~1e-15 relative; :func:`read_glb`
does that.  Coordinates are metres, as glTF prescribes.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from lama.errors import LamaUserError

_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963
_FLOAT = 5126
_UINT = 5125


def _pad(data: bytes, fill: bytes) -> bytes:
    return data + fill * ((4 - len(data) % 4) % 4)


def write_glb(path: str | Path, vertices: np.ndarray, faces: np.ndarray, name: str) -> None:
    """Write one triangle mesh (metres) with double-precision residuals."""
    v = np.asarray(vertices, dtype=np.float64)
    hi = v.astype(np.float32)
    lo = (v - hi.astype(np.float64)).astype(np.float32)
    idx = np.asarray(faces, dtype=np.uint32).reshape(-1)
    blobs = [hi.tobytes(), lo.tobytes(), idx.tobytes()]
    offsets, binary = [], b""
    for blob in blobs:
        offsets.append(len(binary))
        binary += _pad(blob, b"\x00")
    doc = {
        "asset": {"version": "2.0", "generator": "LAMA (lama-assembly)"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 0, "_POSITION_LO": 1}, "indices": 2, "mode": 4}]}],
        "buffers": [{"byteLength": len(binary)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": offsets[0], "byteLength": len(blobs[0]), "target": _ARRAY_BUFFER},
            {"buffer": 0, "byteOffset": offsets[1], "byteLength": len(blobs[1]), "target": _ARRAY_BUFFER},
            {"buffer": 0, "byteOffset": offsets[2], "byteLength": len(blobs[2]), "target": _ELEMENT_ARRAY_BUFFER},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": _FLOAT, "count": len(v), "type": "VEC3",
             "min": hi.min(axis=0).tolist(), "max": hi.max(axis=0).tolist()},
            {"bufferView": 1, "componentType": _FLOAT, "count": len(v), "type": "VEC3"},
            {"bufferView": 2, "componentType": _UINT, "count": len(idx), "type": "SCALAR"},
        ],
        "extras": {"lama": "POSITION + _POSITION_LO is the double-precision position"},
    }
    text = _pad(json.dumps(doc, separators=(",", ":")).encode("utf-8"), b" ")
    total = 12 + 8 + len(text) + 8 + len(binary)
    out = struct.pack("<4sII", b"glTF", 2, total)
    out += struct.pack("<I4s", len(text), b"JSON") + text
    out += struct.pack("<I4s", len(binary), b"BIN\x00") + binary
    Path(path).write_bytes(out)


def read_glb(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of the first mesh primitive of a GLB file.

    Positions are ``POSITION + _POSITION_LO`` when the residual is present
    (files LAMA wrote), else ``POSITION``.
    """
    data = Path(path).read_bytes()
    magic, version, _ = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2:
        raise LamaUserError(f"expected a binary glTF 2.0 file, found {path}")
    jlen, jtype = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20 : 20 + jlen])
    blen, _ = struct.unpack_from("<I4s", data, 20 + jlen)
    binary = data[28 + jlen : 28 + jlen + blen]

    def accessor(i: int) -> np.ndarray:
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        dtype = {_FLOAT: np.float32, _UINT: np.uint32, 5123: np.uint16}[acc["componentType"]]
        width = {"SCALAR": 1, "VEC3": 3}[acc["type"]]
        arr = np.frombuffer(binary, dtype=dtype, count=acc["count"] * width, offset=start)
        return arr.reshape(-1, width) if width > 1 else arr

    prim = doc["meshes"][0]["primitives"][0]
    v = accessor(prim["attributes"]["POSITION"]).astype(np.float64)
    if "_POSITION_LO" in prim["attributes"]:
        v = v + accessor(prim["attributes"]["_POSITION_LO"]).astype(np.float64)
    faces = accessor(prim["indices"]).astype(np.int64).reshape(-1, 3)
    return v, faces
