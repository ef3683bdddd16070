"""Regenerates foxglove_point_cloud.fds, the protobuf schema of the `/particles` channel.

The file is a serialized google.protobuf.FileDescriptorSet holding foxglove/PointCloud.proto
and its dependencies (Pose, Vector3, Quaternion, PackedElementField, google Timestamp), in
dependency order, as MCAP's "protobuf" schema encoding requires. It was made with
foxglove-schemas-protobuf 0.4.0 and protobuf 7:

    python -m venv /tmp/v && /tmp/v/bin/pip install foxglove-schemas-protobuf
    /tmp/v/bin/python crates/sph-cli/src/recording/gen_descriptor.py
"""

import pathlib

from foxglove_schemas_protobuf.PointCloud_pb2 import PointCloud
from google.protobuf import descriptor_pb2


def main() -> None:
    fds = descriptor_pb2.FileDescriptorSet()
    seen = set()

    def add(fd):
        if fd.name in seen:
            return
        seen.add(fd.name)
        for dep in fd.dependencies:
            add(dep)
        proto = descriptor_pb2.FileDescriptorProto()
        fd.CopyToProto(proto)
        fds.file.append(proto)

    add(PointCloud.DESCRIPTOR.file)
    out = pathlib.Path(__file__).with_name("foxglove_point_cloud.fds")
    out.write_bytes(fds.SerializeToString())
    print(f"wrote {out} ({out.stat().st_size} bytes): {[f.name for f in fds.file]}")


if __name__ == "__main__":
    main()
