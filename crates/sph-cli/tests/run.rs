//! `sph run`, `sph check` and `sph inspect` end to end.

use crate::util::{SMALL, output, scene, sph};
use sph_cli::recording::Recording;
use std::process::Stdio;
use std::time::{Duration, Instant};

#[test]
fn run_writes_frames_and_prints_only_the_passes_that_ran() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.toml");
    std::fs::write(&path, SMALL).unwrap();
    let (out, stdout, err) = output(sph().current_dir(dir.path()).arg("run").arg(&path));
    assert!(out.status.success(), "{err}");
    // Default output: the scene's name, here.
    let file = dir.path().join("small.mcap");
    assert!(
        stdout.contains(&*file.canonicalize().unwrap().to_string_lossy()),
        "{stdout}"
    );
    for pass in [
        "neighbour search",
        "density + pressure",
        "pressure + viscosity",
        "integration",
    ] {
        assert!(stdout.contains(pass), "{pass} missing from:\n{stdout}");
    }
    // The list builds: at least the first, at most one per step, of the steps run.
    let words = |prefix: &str| -> Vec<String> {
        let line = stdout.lines().find(|l| l.starts_with(prefix)).unwrap_or("");
        line.split_whitespace().map(str::to_owned).collect()
    };
    let lists = words("neighbour lists: ");
    let wrote = words("wrote ");
    let steps_of = |w: &[String], k: usize| w.get(k).and_then(|s| s.parse::<u64>().ok());
    let (builds, steps) = (steps_of(&lists, 2), steps_of(&lists, 5));
    let run = wrote
        .iter()
        .position(|w| w == "steps,")
        .and_then(|k| steps_of(&wrote, k - 1));
    assert!(
        matches!((builds, steps), (Some(b), Some(s)) if b >= 1 && b <= s && Some(s) == run),
        "{stdout}"
    );
    for absent in ["split/merge", "surface tension", "wavelet"] {
        assert!(!stdout.contains(absent), "{absent} in:\n{stdout}");
    }
    let rec = Recording::read(&file).unwrap();
    // 0.02 s at 200 frames/s: t = 0, 0.005, ..., 0.02.
    assert_eq!(rec.frames.len(), 5);
    assert!(rec.frames.iter().all(|f| f.points == 250));
    let t: Vec<f64> = rec.frames.iter().map(|f| f.time).collect();
    // Frame k is the first state at or after k / frame_rate (within one step).
    let dt_max = rec.stats.iter().map(|s| s.dt).fold(0.0, f64::max);
    for (k, t) in t.iter().enumerate() {
        let due = k as f64 * 0.005;
        assert!(*t >= due - 1e-9 && *t < due + dt_max + 1e-9, "{k}: {t:?}");
    }
    assert_eq!(rec.stats.last().unwrap().particles_large, 250);
}

#[test]
fn inspect_json_reports_what_was_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.toml");
    std::fs::write(&path, SMALL).unwrap();
    let file = dir.path().join("out.mcap");
    let (o, _, err) = output(
        sph()
            .arg("run")
            .arg(&path)
            .args([
                "-q",
                "--set",
                "output.fields=[\"density\",\"velocity\"]",
                "-o",
            ])
            .arg(&file),
    );
    assert!(o.status.success(), "{err}");
    let (o, stdout, err) = output(sph().arg("inspect").arg(&file).arg("--json"));
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["complete"], true);
    assert_eq!(v["frames"], 5);
    assert_eq!(
        v["fields"],
        serde_json::json!(["x", "y", "z", "density", "vx", "vy", "vz"])
    );
    assert!(
        v["particles_per_frame"]
            .as_array()
            .unwrap()
            .iter()
            .all(|n| n == 250)
    );
    assert!(v["scene"].as_str().unwrap().contains("--set output.fields"));
    let (o, text, _) = output(sph().arg("inspect").arg(&file));
    assert!(o.status.success());
    assert!(
        text.contains("/particles")
            && text.contains("foxglove.PointCloud")
            && text.contains("250 in every frame"),
        "{text}"
    );
}

#[test]
fn check_reports_counts_passes_and_dt() {
    let (o, stdout, err) = output(sph().arg("check").arg(scene("paper_table1.toml")));
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("fluid particles: 1694"), "{stdout}");
    assert!(
        stdout.contains("split/merge") && stdout.contains("fixed, first dt = 1.0000e-3"),
        "{stdout}"
    );
    let (o, stdout, _) = output(
        sph()
            .arg("check")
            .arg(scene("hydrostatic.toml"))
            .arg("--json"),
    );
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["particles"]["large"], 2000);
    assert!(v["memory_estimate_bytes"].as_u64().unwrap() > 100_000);
    let built = sph_cli::scene::Scene::load(scene("hydrostatic.toml"))
        .unwrap()
        .build()
        .unwrap()
        .pipeline();
    assert_eq!(v["passes"], serde_json::json!(built));
}

/// `sph check` lists exactly the pipeline of the built simulation: no optional pass
/// without its table, all of them with it.
#[test]
fn check_lists_exactly_the_built_passes() {
    let optional = [
        "surface detection",
        "distance field",
        "wavelet energy",
        "split/merge",
        "colour field",
        "surface tension",
        "air resistance",
    ];
    let passes = |name: &str| -> Vec<String> {
        let (o, stdout, err) = output(sph().arg("check").arg(scene(name)).arg("--json"));
        assert!(o.status.success(), "{name}: {err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let p = v["passes"].as_array().unwrap();
        p.iter().map(|p| p.as_str().unwrap().to_string()).collect()
    };
    let plain = passes("dam_break.toml");
    for o in optional {
        assert!(!plain.iter().any(|p| p.starts_with(o)), "{o} in {plain:?}");
    }
    let adaptive = passes("dam_break_adaptive.toml");
    let at = |p: &str| {
        adaptive
            .iter()
            .position(|q| q == p)
            .unwrap_or_else(|| panic!("{p}: {adaptive:?}"))
    };
    assert!(at("surface detection") < at("distance field"));
    assert!(at("wavelet energy") < at("density + pressure"));
    assert!(
        at("split/merge") > at("pressure + viscosity") && at("split/merge") < at("integration")
    );
    assert!(
        !adaptive.iter().any(|p| p.starts_with("colour")),
        "{adaptive:?}"
    );
    let droplet = passes("droplet.toml");
    for o in ["colour field", "surface tension", "air resistance"] {
        assert!(droplet.iter().any(|p| p.starts_with(o)), "{o}: {droplet:?}");
    }
    assert!(!droplet.iter().any(|p| p == "split/merge"), "{droplet:?}");
}

/// A recording of an adaptive run holds the criteria fields, finite, and both layers.
#[test]
fn adaptive_run_records_criteria_fields() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a.mcap");
    let (o, stdout, err) = output(
        sph()
            .arg("run")
            .arg(scene("dam_break_adaptive.toml"))
            .args([
                "--quiet",
                "--end-time",
                "0.003",
                "--set",
                "time.frame_rate=1000",
            ])
            .arg("-o")
            .arg(&file),
    );
    assert!(o.status.success(), "{err}\n{stdout}");
    let rec = Recording::read(&file).unwrap();
    assert!(rec.frames.len() >= 3, "{} frames", rec.frames.len());
    let last = rec.frames.last().unwrap();
    for f in ["layer", "wavelet_energy", "surface_distance"] {
        let col = last
            .column(f)
            .unwrap_or_else(|| panic!("no {f} in {:?}", last.fields));
        assert_eq!(col.len(), last.points);
        assert!(col.iter().all(|v| v.is_finite()), "{f} not finite");
    }
    let d = last.column("surface_distance").unwrap();
    assert!(
        d.contains(&0.0) && d.iter().any(|&v| v > 0.05),
        "distance field flat"
    );
    let e = last.column("wavelet_energy").unwrap();
    assert!(e.iter().any(|&v| v > 0.0), "no wavelet energy");
    // Surface particles split at once (dist_split), so both layers are there.
    let layer = last.column("layer").unwrap();
    assert!(
        layer.contains(&1.0) && layer.contains(&0.0),
        "one layer only"
    );
    let s = rec.stats.last().unwrap();
    assert!(
        s.particles_small > 0 && s.splits + rec.stats.iter().map(|s| s.splits).sum::<u64>() > 0
    );
}

/// Results do not depend on the thread count (SPEC §1), down to the recorded bits.
#[test]
fn thread_count_does_not_change_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.toml");
    std::fs::write(&path, SMALL).unwrap();
    let frames: Vec<Vec<Vec<f32>>> = ["1", "2"]
        .iter()
        .map(|n| {
            let f = dir.path().join(format!("t{n}.mcap"));
            let (o, _, err) = output(
                sph()
                    .arg("run")
                    .arg(&path)
                    .args(["-q", "--threads", n, "-o"])
                    .arg(&f),
            );
            assert!(o.status.success(), "{err}");
            let rec = Recording::read(&f).unwrap();
            rec.frames.last().unwrap().columns.clone()
        })
        .collect();
    assert_eq!(frames[0], frames[1]);
}

/// `sph` with no arguments runs the built-in dam break into ./dam_break.mcap and says so.
#[test]
fn no_arguments_runs_the_default_scene() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = sph()
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let file = dir.path().join("dam_break.mcap");
    let start = Instant::now();
    while !std::fs::read(&file)
        .is_ok_and(|b| Recording::from_bytes(&b, false).is_ok_and(|r| !r.frames.is_empty()))
    {
        assert!(start.elapsed() < Duration::from_secs(60) && child.try_wait().unwrap().is_none());
        std::thread::sleep(Duration::from_millis(50));
    }
    std::process::Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("dam_break.mcap"), "{stdout}");
    let rec = Recording::read(&file).unwrap();
    assert_eq!(rec.incomplete, None);
    assert_eq!(rec.frames[0].points, 12_000);
}
