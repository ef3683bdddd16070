"""Reads an `sph` recording with independent readers (the Python `mcap` and
`mcap-protobuf-support` packages), decodes `/particles` as foxglove.PointCloud and checks it
against what `sph inspect --json` says.

    python tests/python/check_mcap.py RECORDING.mcap INSPECT.json
"""

import json
import math
import struct
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def main(path: str, inspect_path: str) -> int:
    with open(inspect_path) as f:
        inspect = json.load(f)
    expected = inspect["particles_per_frame"]
    counts = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, cloud in reader.iter_decoded_messages(topics=["/particles"]):
            assert schema.name == "foxglove.PointCloud", schema.name
            assert schema.encoding == "protobuf", schema.encoding
            assert type(cloud).DESCRIPTOR.full_name == "foxglove.PointCloud"
            names = [fld.name for fld in cloud.fields]
            assert names == inspect["fields"], (names, inspect["fields"])
            assert cloud.point_stride == 4 * len(names)
            n = len(cloud.data) // cloud.point_stride
            assert n * cloud.point_stride == len(cloud.data)
            t = cloud.timestamp.seconds + cloud.timestamp.nanos * 1e-9
            assert abs(t - message.log_time * 1e-9) < 1e-6, (t, message.log_time)
            for fld in cloud.fields:
                assert fld.type == 7, f"{fld.name} is not FLOAT32"
            # Every x, y, z is finite.
            for i in range(n):
                x, y, z = struct.unpack_from("<fff", cloud.data, i * cloud.point_stride)
                assert math.isfinite(x) and math.isfinite(y) and math.isfinite(z)
            counts.append(n)
        stats = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/stats"])]
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert counts == expected, (counts, expected)
    assert len(stats) == len(counts), (len(stats), len(counts))
    assert all(s["particles_large"] + s["particles_small"] == c for s, c in zip(stats, counts))
    assert "toml" in meta["scene"] and meta["scene"]["version"].startswith("sph ")
    print(f"ok: {len(counts)} frames of {counts[0] if counts else 0} particles decoded as foxglove.PointCloud")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
