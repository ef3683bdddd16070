//! `sph export`, `sph mesh` and `sph render`: files that other tools read, checked by
//! reading them back (the Python readers meshio and plyfile do the same in
//! `.ci/check_export.sh`).

use crate::util::{SMALL, output, sph};
use sph_cli::mesh::{self, MeshSettings, ParticleSizes};
use sph_cli::recording::Recording;
use sph_core::{SimulationBuilder, Vec3};
use std::path::{Path, PathBuf};

/// Runs the small scene with more fields and returns the recording's path.
fn small_recording(dir: &Path) -> PathBuf {
    let scene = dir.join("small.toml");
    std::fs::write(&scene, SMALL).unwrap();
    let file = dir.join("small.mcap");
    let (o, _, err) = output(
        sph()
            .arg("run")
            .arg(&scene)
            .args([
                "--quiet",
                "--set",
                r#"output.fields=["speed","velocity","layer","id"]"#,
            ])
            .arg("-o")
            .arg(&file),
    );
    assert!(o.status.success(), "{err}");
    file
}

/// Reads a binary little-endian PLY of float vertex properties: (names, rows).
fn read_ply(path: &Path) -> (Vec<String>, Vec<Vec<f32>>) {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let at = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    assert!(
        header.starts_with("ply\nformat binary_little_endian 1.0\n"),
        "{header}"
    );
    let mut n = 0;
    let mut names = Vec::new();
    for line in header.lines() {
        if let Some(v) = line.strip_prefix("element vertex ") {
            n = v.parse().unwrap();
        }
        if let Some(p) = line.strip_prefix("property float ") {
            names.push(p.to_string());
        }
    }
    let data = &bytes[at..];
    assert_eq!(data.len(), 4 * n * names.len());
    let rows = data
        .chunks(4 * names.len())
        .map(|r| {
            r.chunks(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                .collect()
        })
        .collect();
    (names, rows)
}

#[test]
fn export_writes_every_field_of_the_selected_frames() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_recording(dir.path());
    let rec = Recording::read(&file).unwrap();
    assert_eq!(rec.frames.len(), 5);
    for format in ["vtk", "ply", "csv"] {
        let out = dir.path().join(format);
        let (o, stdout, err) = output(
            sph()
                .arg("export")
                .arg(&file)
                .args(["--format", format, "--frames", "1:5", "--every", "2", "-o"])
                .arg(&out),
        );
        assert!(o.status.success(), "{format}: {err}");
        assert!(stdout.contains("wrote 2"), "{stdout}");
        for i in [1, 3] {
            assert!(
                out.join(format!("frame_{i:05}.{format}")).exists(),
                "{format} {i}"
            );
        }
        assert!(!out.join(format!("frame_00002.{format}")).exists());
    }
    let series = std::fs::read_to_string(dir.path().join("vtk/frames.vtk.series")).unwrap();
    assert!(series.contains("frame_00003.vtk"), "{series}");

    // PLY and CSV read back bit for bit.
    let frame = &rec.frames[3];
    let (names, rows) = read_ply(&dir.path().join("ply/frame_00003.ply"));
    assert_eq!(names, frame.fields);
    for (k, name) in names.iter().enumerate() {
        let col: Vec<f32> = rows.iter().map(|r| r[k]).collect();
        assert_eq!(col, frame.column(name).unwrap(), "ply {name}");
    }
    let csv = std::fs::read_to_string(dir.path().join("csv/frame_00003.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, frame.fields);
    let vz = header.iter().position(|h| *h == "vz").unwrap();
    let col: Vec<f32> = lines
        .map(|l| l.split(',').nth(vz).unwrap().parse().unwrap())
        .collect();
    assert_eq!(col, frame.column("vz").unwrap());

    // VTK: the header announces every point and field.
    let vtk = std::fs::read(dir.path().join("vtk/frame_00003.vtk")).unwrap();
    let text = String::from_utf8_lossy(&vtk);
    assert!(text.starts_with("# vtk DataFile Version 4.2"));
    assert!(text.contains(&format!("POINTS {} float", frame.points)));
    for f in ["speed", "vx", "layer", "id"] {
        assert!(text.contains(&format!("SCALARS {f} float 1")), "{f}");
    }
}

#[test]
fn export_rejects_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_recording(dir.path());
    let out = dir.path().join("x");
    let cases: [(&[&str], &str); 4] = [
        (&["--format", "stl"], "allowed: vtk, ply, csv"),
        (&["--format", "vtk", "--frames", "9:"], "has 5 frames"),
        (&["--format", "vtk", "--frames", "3:2"], "B must exceed A"),
        (&["--format", "vtk", "--every", "0"], "--every"),
    ];
    for (args, needle) in cases {
        let (o, _, err) = output(
            sph()
                .arg("export")
                .arg(&file)
                .args(args)
                .arg("-o")
                .arg(&out),
        );
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

fn lattice(min: f64, max: f64, s: f64) -> Vec<[f32; 3]> {
    SimulationBuilder::lattice(Vec3::splat(min), Vec3::splat(max), s)
        .into_iter()
        .map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect()
}

/// A still cube of fluid meshes closed, with the cube's volume within 10 %, for one layer
/// and for a cube whose upper half is Small particles.
#[test]
fn mesh_of_a_still_cube_is_closed_with_its_volume() {
    let s = 0.02;
    let one = lattice(0.0, 0.2, s);
    let sizes = ParticleSizes {
        large_spacing: s as f32,
        n: 1,
    };
    let m = mesh::reconstruct(
        &one,
        &vec![true; one.len()],
        sizes,
        &MeshSettings::default(),
    )
    .unwrap();
    assert_eq!(m.open_edges(), 0, "open mesh");
    let v = m.volume();
    assert!((v / 0.008 - 1.0).abs() < 0.1, "volume {v} vs 0.008");

    // Lower half Large, upper half Small (n = 3, spacing s / cbrt 3).
    let n = 3;
    let small_s = s / f64::from(n).cbrt();
    let mut pts: Vec<[f32; 3]> =
        SimulationBuilder::lattice(Vec3::ZERO, Vec3::new(0.2, 0.2, 0.1), s)
            .into_iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
    let large = pts.len();
    pts.extend(
        SimulationBuilder::lattice(Vec3::new(0.0, 0.0, 0.1), Vec3::splat(0.2), small_s)
            .into_iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32]),
    );
    let is_large: Vec<bool> = (0..pts.len()).map(|i| i < large).collect();
    let sizes = ParticleSizes {
        large_spacing: s as f32,
        n,
    };
    let m = mesh::reconstruct(&pts, &is_large, sizes, &MeshSettings::default()).unwrap();
    assert_eq!(m.open_edges(), 0, "open two-layer mesh");
    let v = m.volume();
    assert!(
        (v / 0.008 - 1.0).abs() < 0.1,
        "two-layer volume {v} vs 0.008"
    );
}

#[test]
fn mesh_and_render_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_recording(dir.path());
    let out = dir.path().join("meshes");
    let (o, stdout, err) = output(
        sph()
            .arg("mesh")
            .arg(&file)
            .args(["--frames", "0:2", "-o"])
            .arg(&out),
    );
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("wrote 2 obj meshes"), "{stdout}");
    let obj = std::fs::read_to_string(out.join("frame_00000.obj")).unwrap();
    let faces = obj.lines().filter(|l| l.starts_with("f ")).count();
    assert!(faces > 100, "{faces} faces");
    let (o, _, err) = output(
        sph()
            .arg("mesh")
            .arg(&file)
            .args(["--format", "ply", "--iso", "2", "-o"])
            .arg(&out),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("--iso 2: must be in (0, 1]"), "{err}");

    let png = dir.path().join("f.png");
    let (o, stdout, err) = output(
        sph()
            .arg("render")
            .arg(&file)
            .args([
                "--frame",
                "2",
                "--color-by",
                "vz",
                "--size",
                "320x200",
                "-o",
            ])
            .arg(&png),
    );
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("wrote frame 2"), "{stdout}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (320, 200));
    let coloured = buf
        .chunks(3)
        .filter(|p| p[0] != p[1] || p[1] != p[2])
        .count();
    assert!(coloured > 500, "{coloured} coloured pixels");
    let (o, _, err) = output(
        sph()
            .arg("render")
            .arg(&file)
            .args(["--color-by", "vorticity", "-o"])
            .arg(&png),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("no such field; recorded: speed, vx, vy, vz, layer, id"),
        "{err}"
    );
}
