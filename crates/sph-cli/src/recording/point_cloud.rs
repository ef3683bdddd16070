//! A hand-written protobuf codec for `foxglove.PointCloud` with float32 fields.
//!
//! The message (foxglove/PointCloud.proto): `timestamp = 1` (google.protobuf.Timestamp),
//! `frame_id = 2`, `pose = 3` (foxglove.Pose), `point_stride = 4` (fixed32),
//! `fields = 5` (repeated foxglove.PackedElementField: `name = 1`, `offset = 2` fixed32,
//! `type = 3` enum, FLOAT32 = 7) and `data = 6` (bytes, little-endian, one point after the
//! other). The schema that Foxglove and the Python reader decode it with is
//! [`DESCRIPTOR_SET`].

/// Serialized `google.protobuf.FileDescriptorSet` of foxglove/PointCloud.proto and its
/// dependencies, made by `gen_descriptor.py` beside this file.
pub const DESCRIPTOR_SET: &[u8] = include_bytes!("foxglove_point_cloud.fds");

/// Full name of the message, the MCAP schema name.
pub const SCHEMA_NAME: &str = "foxglove.PointCloud";

/// `PackedElementField.NumericType.FLOAT32`.
const FLOAT32: u64 = 7;

const VARINT: u8 = 0;
const FIXED64: u8 = 1;
const LEN: u8 = 2;
const FIXED32: u8 = 5;

fn put_varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn put_tag(buf: &mut Vec<u8>, field: u32, wire: u8) {
    put_varint(buf, (u64::from(field) << 3) | u64::from(wire));
}

fn put_bytes(buf: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    put_tag(buf, field, LEN);
    put_varint(buf, bytes.len() as u64);
    buf.extend_from_slice(bytes);
}

/// Encodes a point cloud whose points have the float32 `fields` (x, y, z first, by
/// convention), at simulated time `time` (s), into `buf` (cleared first). `write_data` must
/// append exactly `points * 4 * fields.len()` bytes.
pub fn encode(
    buf: &mut Vec<u8>,
    time: f64,
    fields: &[&str],
    points: usize,
    write_data: impl FnOnce(&mut Vec<u8>),
) {
    buf.clear();
    let mut sub = Vec::with_capacity(64);
    // timestamp
    let secs = time.floor();
    let nanos = ((time - secs) * 1e9).round().min(999_999_999.0);
    put_varint(&mut sub, 1 << 3);
    put_varint(&mut sub, secs as i64 as u64);
    put_varint(&mut sub, 2 << 3);
    put_varint(&mut sub, nanos as u64);
    put_bytes(buf, 1, &sub);
    put_bytes(buf, 2, b"world");
    // pose: position 0, orientation (0, 0, 0, 1)
    sub.clear();
    put_bytes(&mut sub, 1, &[]);
    let mut q = Vec::with_capacity(9);
    put_tag(&mut q, 4, FIXED64);
    q.extend_from_slice(&1.0f64.to_le_bytes());
    put_bytes(&mut sub, 2, &q);
    put_bytes(buf, 3, &sub);
    let stride = 4 * fields.len() as u32;
    put_tag(buf, 4, FIXED32);
    buf.extend_from_slice(&stride.to_le_bytes());
    for (k, name) in fields.iter().enumerate() {
        sub.clear();
        put_bytes(&mut sub, 1, name.as_bytes());
        put_tag(&mut sub, 2, FIXED32);
        sub.extend_from_slice(&(4 * k as u32).to_le_bytes());
        put_tag(&mut sub, 3, VARINT);
        put_varint(&mut sub, FLOAT32);
        put_bytes(buf, 5, &sub);
    }
    let len = points * stride as usize;
    put_tag(buf, 6, LEN);
    put_varint(buf, len as u64);
    let start = buf.len();
    buf.reserve(len);
    write_data(buf);
    assert_eq!(buf.len() - start, len, "point data of the announced length");
}

/// A malformed message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("malformed foxglove.PointCloud: {0}")]
pub struct DecodeError(pub &'static str);

/// One field of a protobuf message.
enum Value<'a> {
    Varint(u64),
    Fixed64,
    Bytes(&'a [u8]),
    Fixed32(u32),
}

/// Iterates over `(field number, value)` of one message.
struct Fields<'a> {
    buf: &'a [u8],
}

impl<'a> Fields<'a> {
    fn varint(&mut self) -> Result<u64, DecodeError> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let (&b, rest) = self
                .buf
                .split_first()
                .ok_or(DecodeError("truncated varint"))?;
            self.buf = rest;
            v |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                return Ok(v);
            }
        }
        Err(DecodeError("varint longer than 10 bytes"))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if self.buf.len() < n {
            return Err(DecodeError("field runs past the end"));
        }
        let (a, b) = self.buf.split_at(n);
        self.buf = b;
        Ok(a)
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = Result<(u64, Value<'a>), DecodeError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.buf.is_empty() {
            return None;
        }
        let mut field = || -> Result<(u64, Value<'a>), DecodeError> {
            let tag = self.varint()?;
            let value = match (tag & 7) as u8 {
                VARINT => Value::Varint(self.varint()?),
                FIXED64 => {
                    self.take(8)?;
                    Value::Fixed64
                }
                LEN => {
                    let n = self.varint()? as usize;
                    Value::Bytes(self.take(n)?)
                }
                FIXED32 => Value::Fixed32(u32::from_le_bytes(
                    self.take(4)?.try_into().expect("4 bytes"),
                )),
                _ => return Err(DecodeError("unsupported wire type")),
            };
            Ok((tag >> 3, value))
        };
        Some(field())
    }
}

/// A decoded point cloud, borrowing its point data.
#[derive(Clone, Debug, PartialEq)]
pub struct PointCloud<'a> {
    /// Timestamp (s).
    pub time: f64,
    /// Coordinate frame.
    pub frame_id: String,
    /// Bytes per point.
    pub point_stride: u32,
    /// `(name, byte offset, numeric type)` of each field.
    pub fields: Vec<(String, u32, u32)>,
    /// Point data.
    pub data: &'a [u8],
}

impl<'a> PointCloud<'a> {
    /// Decodes a message.
    pub fn decode(buf: &'a [u8]) -> Result<Self, DecodeError> {
        let mut pc = PointCloud {
            time: 0.0,
            frame_id: String::new(),
            point_stride: 0,
            fields: Vec::new(),
            data: &[],
        };
        for f in (Fields { buf }) {
            match f? {
                (1, Value::Bytes(b)) => {
                    let (mut s, mut n) = (0i64, 0i64);
                    for g in (Fields { buf: b }) {
                        match g? {
                            (1, Value::Varint(v)) => s = v as i64,
                            (2, Value::Varint(v)) => n = v as i64,
                            _ => {}
                        }
                    }
                    pc.time = s as f64 + n as f64 * 1e-9;
                }
                (2, Value::Bytes(b)) => pc.frame_id = String::from_utf8_lossy(b).into_owned(),
                (4, Value::Fixed32(v)) => pc.point_stride = v,
                (5, Value::Bytes(b)) => {
                    let (mut name, mut offset, mut ty) = (String::new(), 0, 0);
                    for g in (Fields { buf: b }) {
                        match g? {
                            (1, Value::Bytes(s)) => name = String::from_utf8_lossy(s).into_owned(),
                            (2, Value::Fixed32(v)) => offset = v,
                            (3, Value::Varint(v)) => ty = v as u32,
                            _ => {}
                        }
                    }
                    pc.fields.push((name, offset, ty));
                }
                (6, Value::Bytes(b)) => pc.data = b,
                _ => {}
            }
        }
        if pc.point_stride == 0 && !pc.data.is_empty() {
            return Err(DecodeError("point_stride is 0"));
        }
        if pc.point_stride > 0 && !pc.data.len().is_multiple_of(pc.point_stride as usize) {
            return Err(DecodeError("data is not a whole number of points"));
        }
        Ok(pc)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        if self.point_stride == 0 {
            0
        } else {
            self.data.len() / self.point_stride as usize
        }
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values of the float32 field `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f32>> {
        let &(_, offset, ty) = self.fields.iter().find(|f| f.0 == name)?;
        if u64::from(ty) != FLOAT32 || offset + 4 > self.point_stride {
            return None;
        }
        Some(
            self.data
                .chunks_exact(self.point_stride as usize)
                .map(|p| {
                    f32::from_le_bytes(
                        p[offset as usize..offset as usize + 4]
                            .try_into()
                            .expect("4 bytes"),
                    )
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let mut buf = Vec::new();
        let pts = [[1.0f32, -2.5, 3.25], [f32::MIN_POSITIVE, 0.0, -0.0]];
        encode(&mut buf, 12.345, &["x", "y", "z"], 2, |b| {
            for p in &pts {
                for v in p {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
        });
        let pc = PointCloud::decode(&buf).unwrap();
        assert_eq!(pc.len(), 2);
        assert_eq!(pc.frame_id, "world");
        assert!((pc.time - 12.345).abs() < 1e-9);
        let y = pc.column("y").unwrap();
        assert_eq!(y[0].to_bits(), (-2.5f32).to_bits());
        assert_eq!(pc.column("z").unwrap()[1].to_bits(), (-0.0f32).to_bits());
        assert!(pc.column("w").is_none());
    }

    #[test]
    fn descriptor_names_the_message() {
        let s = String::from_utf8_lossy(DESCRIPTOR_SET);
        assert!(s.contains("foxglove/PointCloud.proto") && s.contains("PackedElementField"));
    }
}
