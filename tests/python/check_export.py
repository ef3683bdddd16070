"""Reads the files of `sph export` with independent readers (meshio for .vtk, plyfile for
.ply) and compares positions and every field with the recording, decoded by the Python
`mcap` and `mcap-protobuf-support` packages.

    python tests/python/check_export.py RECORDING.mcap VTK_DIR PLY_DIR
"""

import glob
import os
import struct
import sys

import meshio
import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from plyfile import PlyData


def recorded_frames(path):
    """Every /particles frame as {field: float32 array}."""
    frames = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, cloud in reader.iter_decoded_messages(topics=["/particles"]):
            names = [fld.name for fld in cloud.fields]
            data = np.frombuffer(cloud.data, dtype="<f4").reshape(-1, len(names))
            frames.append({n: data[:, k] for k, n in enumerate(names)})
    return frames


def index_of(path):
    return int(os.path.basename(path).split("_")[1].split(".")[0])


def main(mcap_path, vtk_dir, ply_dir):
    frames = recorded_frames(mcap_path)
    vtk_files = sorted(glob.glob(os.path.join(vtk_dir, "frame_*.vtk")))
    ply_files = sorted(glob.glob(os.path.join(ply_dir, "frame_*.ply")))
    assert vtk_files and ply_files, (vtk_files, ply_files)
    for path in vtk_files:
        rec = frames[index_of(path)]
        mesh = meshio.read(path)
        xyz = np.stack([rec["x"], rec["y"], rec["z"]], axis=1)
        assert mesh.points.shape == xyz.shape, (path, mesh.points.shape, xyz.shape)
        assert np.array_equal(mesh.points.astype(np.float32), xyz), path
        assert sum(len(c.data) for c in mesh.cells if c.type == "vertex") == len(xyz), path
        for name, values in rec.items():
            if name in ("x", "y", "z"):
                continue
            got = np.asarray(mesh.point_data[name], dtype=np.float32).reshape(-1)
            assert np.array_equal(got, values), (path, name)
    for path in ply_files:
        rec = frames[index_of(path)]
        vertex = PlyData.read(path)["vertex"]
        names = [p.name for p in vertex.properties]
        assert names == list(rec.keys()), (names, list(rec.keys()))
        for name, values in rec.items():
            assert np.array_equal(np.asarray(vertex[name], dtype=np.float32), values), (path, name)
    fields = [n for n in frames[0] if n not in ("x", "y", "z")]
    print(
        f"ok: {len(vtk_files)} VTK files (meshio) and {len(ply_files)} PLY files (plyfile) "
        f"match the recording: positions and {', '.join(fields)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
