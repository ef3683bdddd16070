//! Malformed scenes, as a new user would write them: each is fed to `sph check` and
//! `sph run`, which must exit non-zero with a message naming the problem, never panic, and
//! leave no output file behind.

use crate::util::{SMALL, output, sph};

/// `(what, edit of the small scene, text the error must contain)`.
fn cases() -> Vec<(&'static str, String, &'static str)> {
    let s = SMALL.to_string();
    let r = |from: &str, to: &str| {
        assert!(s.contains(from), "{from}");
        s.replacen(from, to, 1)
    };
    vec![
        ("unclosed table", r("[time]", "[time"), "column"),
        ("missing value", r("spacing = 0.02", "spacing ="), "line"),
        (
            "string for a number",
            r("spacing = 0.02", "spacing = \"fine\""),
            "fluid.spacing",
        ),
        (
            "short vector",
            r("min = [-0.1, -0.1, -0.1]", "min = [-0.1, -0.1]"),
            "domain.min",
        ),
        (
            "unknown top-level key",
            format!("colour = 1\n{s}"),
            "unknown key `colour` in the top level",
        ),
        (
            "misspelt key",
            r("spacing = 0.02", "spacng = 0.02"),
            "unknown key `spacng` in [fluid]",
        ),
        (
            "unknown table",
            format!("{s}\n[surface]\nsigma = 1\n"),
            "unknown key `surface`",
        ),
        (
            "negative spacing",
            r("spacing = 0.02", "spacing = -0.02"),
            "fluid.spacing = -0.02",
        ),
        (
            "negative wall penetration",
            format!("{s}\n[checks]\nwall_penetration = -0.5\n"),
            "checks.wall_penetration = -0.5",
        ),
        (
            "neighbour skin above 1",
            r("spacing = 0.02", "spacing = 0.02\nneighbor_skin = 2.0"),
            "fluid.neighbor_skin = 2",
        ),
        (
            "shifting free-surface threshold at the bulk value",
            r(
                "spacing = 0.02",
                "spacing = 0.02\nshifting = 2.0\nshifting_surface = 3.0",
            ),
            "fluid.shifting_surface = 3",
        ),
        (
            "shifting free-surface threshold without shifting",
            r("spacing = 0.02", "spacing = 0.02\nshifting_surface = 2.5"),
            "fluid.shifting_surface = 2.5: is used only with particle shifting",
        ),
        (
            "zero spacing",
            r("spacing = 0.02", "spacing = 0.0"),
            "fluid.spacing = 0",
        ),
        (
            "NaN spacing",
            r("spacing = 0.02", "spacing = nan"),
            "fluid.spacing = NaN",
        ),
        (
            "zero-size box",
            r("max = [0.1, 0.1, 0.2]", "max = [0.0, 0.1, 0.2]"),
            "fluid.box[0].max",
        ),
        (
            "empty fluid",
            r(
                "[[fluid.box]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.1, 0.2]",
                "",
            ),
            "no fluid",
        ),
        (
            "fluid outside the domain",
            r("max = [0.1, 0.1, 0.2]", "max = [0.1, 0.1, 0.9]"),
            "must lie inside the domain",
        ),
        (
            "fluid in a wall",
            r(
                "min = [0.0, 0.0, 0.0]\nmax = [0.1",
                "min = [-0.06, 0.0, 0.0]\nmax = [0.1",
            ),
            "overlaps solid.tank[0]",
        ),
        (
            "huge count",
            r("spacing = 0.02", "spacing = 0.000001"),
            "bytes",
        ),
        (
            "dt above the stability limit",
            r("end_time = 0.02", "end_time = 0.02\ndt = 0.01"),
            "stability limit",
        ),
        (
            "unknown kernel",
            r("spacing = 0.02", "spacing = 0.02\nkernel = \"gaussian\""),
            "unknown variant `gaussian`",
        ),
        (
            "kernel by number",
            r("spacing = 0.02", "spacing = 0.02\nkernel = 2"),
            "fluid.kernel",
        ),
        (
            "negative end time",
            r("end_time = 0.02", "end_time = -1.0"),
            "time.end_time = -1",
        ),
        (
            "zero frame rate",
            r("frame_rate = 200", "frame_rate = 0"),
            "time.frame_rate = 0",
        ),
        (
            "inverted domain",
            r("max = [0.5, 0.3, 0.5]", "max = [0.5, -0.3, 0.5]"),
            "domain.max",
        ),
        (
            "CFL above the limit",
            r("end_time = 0.02", "end_time = 0.02\ncfl = 1.5"),
            "time.cfl = 1.5",
        ),
        (
            "dt and cfl",
            r("end_time = 0.02", "end_time = 0.02\ncfl = 0.3\ndt = 0.0001"),
            "not both",
        ),
        (
            "infinite gravity",
            r(
                "speed_of_sound = 20.0",
                "speed_of_sound = 20.0\ngravity = [0.0, 0.0, -inf]",
            ),
            "fluid.gravity",
        ),
        ("negative seed", r("seed = 1", "seed = -1"), "seed"),
        (
            "overlapping fluid",
            format!("{s}\n[[fluid.box]]\nmin = [0.05, 0.0, 0.0]\nmax = [0.15, 0.1, 0.1]\n"),
            "overlaps fluid.box[0]",
        ),
        (
            "support factor too large",
            r("spacing = 0.02", "spacing = 0.02\nsupport_factor = 10.0"),
            "fluid.support_factor = 10",
        ),
        (
            "missing domain",
            r(
                "[domain]\nmin = [-0.1, -0.1, -0.1]\nmax = [0.5, 0.3, 0.5]",
                "",
            ),
            "missing field `domain`",
        ),
        (
            "field without its pass",
            format!("{s}\n[output]\nfields = [\"wavelet_energy\"]\n"),
            "needs the [adaptivity] table",
        ),
        (
            "hysteresis reversed",
            format!(
                "{s}\n[adaptivity]\nenergy_split = 1.0\nenergy_merge = 2.0\ndist_split = 0.01\ndist_merge = 0.05\n"
            ),
            "adaptivity.energy_merge = 2",
        ),
        (
            "percentile hysteresis reversed",
            format!(
                "{s}\n[adaptivity]\nenergy_split = {{ percentile = 40.0 }}\nenergy_merge = {{ percentile = 60.0 }}\n"
            ),
            "adaptivity.energy_merge = { percentile = 60, floor = 0 }: must be below energy_split = { percentile = 40, floor = 0 }",
        ),
        (
            "threshold of the wrong type",
            format!("{s}\n[adaptivity]\nenergy_split = \"high\"\n"),
            "a number (J/m) or a table { percentile = P, floor = F }",
        ),
        (
            "percentile out of range",
            format!("{s}\n[adaptivity]\nenergy_split = {{ percentile = 150.0 }}\n"),
            "adaptivity.energy_split = { percentile = 150, floor = 0 }: percentile must be in [0, 100]",
        ),
        (
            "threshold of the implicit detector",
            format!("{s}\n[adaptivity]\nsurface = \"implicit\"\nsurface_threshold = 0.3\n"),
            "adaptivity.surface_threshold = 0.3: is used only by surface = \"offset\"",
        ),
        (
            "split radius out of range",
            format!("{s}\n[adaptivity]\nsplit_radius = 1.5\n"),
            "adaptivity.split_radius = 1.5: must be in (0, 1]",
        ),
        (
            "colour field without surface tension",
            format!("{s}\n[output]\nfields = [\"colour\"]\n"),
            "needs the [surface_tension] table",
        ),
        (
            "surface threshold out of range",
            format!("{s}\n[surface_tension]\nthreshold = 0.0\n"),
            "surface_tension.threshold = 0: must be in (0, 100]",
        ),
        (
            "unknown surface-tension model",
            format!("{s}\n[surface_tension]\nmodel = \"akinci2013\"\n"),
            "unknown variant `akinci2013`",
        ),
        (
            "negative sigma",
            format!("{s}\n[surface_tension]\nsigma = -1.0\nthreshold = 1.0\n"),
            "surface_tension.sigma = -1",
        ),
        (
            "unknown field name",
            format!("{s}\n[output]\nfields = [\"vorticity\"]\n"),
            "unknown variant `vorticity`",
        ),
    ]
}

fn assert_rejected(what: &str, cmd: &str, out: &std::process::Output, stderr: &str, needle: &str) {
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what} ({cmd}): exit {:?}, stderr: {stderr}",
        out.status
    );
    assert!(
        stderr.contains(needle),
        "{what} ({cmd}): expected `{needle}` in: {stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "{what} ({cmd}) panicked: {stderr}"
    );
}

#[test]
fn malformed_scenes_are_rejected_by_check_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases();
    assert!(cases.len() >= 20);
    for (i, (what, text, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad_{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let (out, _, err) = output(sph().arg("check").arg(&path));
        assert_rejected(what, "check", &out, &err, needle);
        let mcap = dir.path().join(format!("bad_{i}.mcap"));
        let (out, _, err) = output(
            sph()
                .current_dir(dir.path())
                .arg("run")
                .arg(&path)
                .arg("-o")
                .arg(&mcap)
                .arg("--quiet"),
        );
        assert_rejected(what, "run", &out, &err, needle);
        assert!(!mcap.exists(), "{what}: run left {} behind", mcap.display());
        // Nor the default output name.
        assert!(!dir.path().join(format!("bad_{i}.mcap")).exists());
    }
}

#[test]
fn bad_arguments_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.toml");
    std::fs::write(&path, SMALL).unwrap();
    let out_file = dir.path().join("x.mcap");
    let runs: [(&[&str], &str); 6] = [
        (&["--set", "fluid.spacing"], "invalid --set `fluid.spacing`"),
        (&["--set", "fluid.spacing=abc"], "fluid.spacing"),
        (&["--set", "fluid.spacng=0.01"], "unknown key `spacng`"),
        (&["--set", "fluid.box.3.min=[0,0,0]"], "index 3"),
        (&["--end-time", "-1"], "time.end_time = -1"),
        (&["--threads", "0"], "--threads"),
    ];
    for (args, needle) in runs {
        let (out, _, err) = output(
            sph()
                .arg("run")
                .arg(&path)
                .arg("-o")
                .arg(&out_file)
                .args(args),
        );
        assert_rejected(needle, "run", &out, &err, needle);
        assert!(!out_file.exists());
    }
    let (out, _, err) = output(sph().arg("check").arg(dir.path().join("nope.toml")));
    assert_rejected(
        "missing file",
        "check",
        &out,
        &err,
        "cannot read scene file",
    );
    let (out, _, err) = output(sph().arg("inspect").arg(&path));
    assert_rejected(
        "not an MCAP",
        "inspect",
        &out,
        &err,
        "not an MCAP recording",
    );
    let (out, _, err) = output(
        sph()
            .arg("run")
            .arg(&path)
            .arg("-o")
            .arg(dir.path().join("no/such/dir/x.mcap")),
    );
    assert_rejected(
        "unwritable output",
        "run",
        &out,
        &err,
        "cannot create the recording",
    );
    let (out, _, _) = output(sph().arg("frobnicate"));
    assert_eq!(out.status.code(), Some(2));
}
