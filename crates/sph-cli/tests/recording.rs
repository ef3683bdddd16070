//! MCAP recordings: write → read round trips, truncated and interrupted files.

use crate::util::{SMALL, output, scene, sph};
use sph_cli::recording::{FrameStats, McapSink, PARTICLES_TOPIC, Recording, STATS_TOPIC};
use sph_cli::scene::{Field, Scene};
use std::io::Cursor;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ALL_FIELDS: [Field; 8] = [
    Field::Speed,
    Field::Velocity,
    Field::Density,
    Field::Pressure,
    Field::Layer,
    Field::Mass,
    Field::Id,
    Field::Material,
];

/// Every field of every particle comes back bit for bit.
#[test]
fn round_trip_is_bit_exact() {
    let scene = Scene::from_toml_str(SMALL).unwrap();
    let mut sim = scene.build().unwrap();
    let mut sink = McapSink::new(Cursor::new(Vec::new()), scene.toml(), &ALL_FIELDS).unwrap();
    let mut expected = Vec::new();
    for frame in 0..3 {
        for _ in 0..frame * 3 {
            sim.step().unwrap();
        }
        let p = sim.particles();
        let cols: Vec<Vec<f32>> = vec![
            p.x.iter().map(|x| x.x as f32).collect(),
            p.x.iter().map(|x| x.y as f32).collect(),
            p.x.iter().map(|x| x.z as f32).collect(),
            p.v.iter().map(|v| v.length() as f32).collect(),
            p.v.iter().map(|v| v.x as f32).collect(),
            p.v.iter().map(|v| v.y as f32).collect(),
            p.v.iter().map(|v| v.z as f32).collect(),
            p.density.iter().map(|&d| d as f32).collect(),
            p.pressure.iter().map(|&d| d as f32).collect(),
            p.layer.iter().map(|l| l.index() as f32).collect(),
            p.mass.iter().map(|&m| m as f32).collect(),
            p.id.iter().map(|i| i.0 as f32).collect(),
            p.material.iter().map(|&m| m as f32).collect(),
        ];
        let stats = FrameStats {
            step: sim.step_count(),
            time: sim.time(),
            max_speed: 0.25 * frame as f64,
            ..Default::default()
        };
        sink.write_frame(sim.time(), p, &stats).unwrap();
        expected.push((sim.time(), cols, stats));
    }
    let names = sink.field_names();
    let bytes = sink.finish().unwrap().into_inner();
    let rec = Recording::from_bytes(&bytes, true).unwrap();
    assert_eq!(rec.incomplete, None);
    assert_eq!(rec.frames.len(), 3);
    assert_eq!(rec.scene_toml(), Some(scene.toml()));
    assert_eq!(rec.version(), Some(sph_cli::VERSION));
    let topics: Vec<&str> = rec.channels.iter().map(|c| c.topic.as_str()).collect();
    assert_eq!(topics, [PARTICLES_TOPIC, STATS_TOPIC]);
    assert_eq!(rec.channels[0].schema, "foxglove.PointCloud");
    for (frame, (time, cols, stats)) in rec.frames.iter().zip(&expected) {
        assert_eq!(frame.fields, names);
        assert_eq!(frame.log_time, (time * 1e9).round() as u64);
        assert!((frame.time - time).abs() < 1e-9);
        assert_eq!(frame.columns.len(), cols.len());
        for (name, (got, want)) in names.iter().zip(frame.columns.iter().zip(cols)) {
            let got: Vec<u32> = got.iter().map(|v| v.to_bits()).collect();
            let want: Vec<u32> = want.iter().map(|v| v.to_bits()).collect();
            assert_eq!(got, want, "field {name}");
        }
        let _ = stats;
    }
    assert_eq!(
        rec.stats,
        expected.iter().map(|e| e.2.clone()).collect::<Vec<_>>()
    );
    // The stored scene loads again.
    Scene::from_toml_str(rec.scene_toml().unwrap()).unwrap();
}

/// A file cut anywhere yields every frame of its complete chunks, and never an error.
#[test]
fn truncated_bytes_keep_complete_frames() {
    let scene = Scene::from_toml_str(SMALL).unwrap();
    let mut sim = scene.build().unwrap();
    let mut sink = McapSink::new(Cursor::new(Vec::new()), scene.toml(), &[Field::Speed]).unwrap();
    let mut ends = Vec::new();
    for _ in 0..4 {
        sim.step().unwrap();
        sink.write_frame(sim.time(), sim.particles(), &FrameStats::default())
            .unwrap();
    }
    let bytes = sink.finish().unwrap().into_inner();
    let mut last = 0;
    for cut in (8..bytes.len()).step_by(97) {
        let rec = Recording::from_bytes(&bytes[..cut], true).unwrap();
        assert!(rec.incomplete.is_some(), "cut at {cut}");
        assert!(
            rec.frames.len() >= last,
            "frames never disappear as the file grows"
        );
        last = rec.frames.len();
        for f in &rec.frames {
            assert_eq!(f.points, sim.particles().len());
        }
        ends.push(rec.frames.len());
    }
    assert_eq!(last, 4, "the last chunk is complete before the summary");
}

fn wait_for_frames(child: &mut Child, path: &Path, frames: usize) {
    let start = Instant::now();
    loop {
        if let Ok(bytes) = std::fs::read(path)
            && Recording::from_bytes(&bytes, false).is_ok_and(|r| r.frames.len() >= frames)
        {
            return;
        }
        assert!(child.try_wait().unwrap().is_none(), "sph exited early");
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no frames after 120 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn long_run(dir: &Path) -> (Child, std::path::PathBuf) {
    let out = dir.join("long.mcap");
    let child = sph()
        .arg("run")
        .arg(scene("hydrostatic.toml"))
        .args([
            "--quiet",
            "--end-time",
            "100",
            "--set",
            "time.frame_rate=400",
            "-o",
        ])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (child, out)
}

/// SIGKILL mid-run: every complete chunk (one per frame) is still readable.
#[test]
fn killed_run_keeps_complete_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, out) = long_run(dir.path());
    wait_for_frames(&mut child, &out, 3);
    child.kill().unwrap();
    child.wait().unwrap();
    let rec = Recording::read(&out).unwrap();
    assert!(rec.incomplete.is_some());
    assert!(rec.frames.len() >= 3);
    assert!(rec.frames.windows(2).all(|w| w[0].log_time < w[1].log_time));
    assert!(
        rec.frames
            .iter()
            .all(|f| f.points == 2000 && f.column("density").is_some())
    );
    assert!(rec.scene_toml().is_some());
}

/// SIGINT (Ctrl-C): exit 130 and a finished recording.
#[test]
fn interrupted_run_finishes_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, out) = long_run(dir.path());
    wait_for_frames(&mut child, &out, 3);
    let status = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(status.success());
    let result = child.wait_with_output().unwrap();
    assert_eq!(
        result.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let rec = Recording::read(&out).unwrap();
    assert_eq!(rec.incomplete, None, "a finished file");
    assert!(rec.frames.len() >= 3);
    assert_eq!(rec.frames.len(), rec.stats.len());
    assert!(rec.frames.last().unwrap().log_time < 100_000_000_000);
}

/// An unstable run exits 1 and leaves a valid recording of the frames before the failure.
#[test]
fn failed_run_exits_1_with_a_valid_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("soft.toml");
    std::fs::write(
        &path,
        SMALL.replace("speed_of_sound = 20.0", "stiffness = 1.0"),
    )
    .unwrap();
    let out = dir.path().join("soft.mcap");
    let (res, _, err) = output(
        sph()
            .arg("run")
            .arg(&path)
            .args(["--quiet", "--end-time", "1", "-o"])
            .arg(&out),
    );
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("warning: fluid.stiffness = 1 Pa"), "{err}");
    assert!(
        err.contains("the run failed") && err.contains("speed of sound"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    let rec = Recording::read(&out).unwrap();
    assert_eq!(rec.incomplete, None);
    assert!(!rec.frames.is_empty());
    assert!(
        rec.frames
            .iter()
            .all(|f| f.columns.iter().flatten().all(|v| v.is_finite()))
    );
}
