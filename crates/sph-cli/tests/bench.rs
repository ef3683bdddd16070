//! `sph bench accuracy --quick` (issue #6): the quick matrix must stay within the physics
//! bounds of the issues it covers, so an accuracy regression fails CI; and its CSV and plots
//! are written.

use sph_cli::bench::accuracy::{Case, References, Row, Sizes, matrix, run_matrix};
use sph_cli::bench::write_results;
use std::path::Path;

/// RMS pressure error bound of the quick tank (10 spacings over the depth), from the 3.49 %
/// measured there.
const HYDROSTATIC_BOUND_10: f64 = 0.04;

/// What a Taylor-Green decay error must be: 10 % of the energy over `t <= 0.5` (issue #6).
///
/// Measured at 20 particles over the period (the quick matrix: Wendland C2 at a support of 4
/// spacings with particle shifting `A = 4`, `sph_core::cases::taylor_green`): 2.8 %. Without a
/// remedy (support 2 spacings, no shifting) it was 69.3 %: the kinetic energy collapsed into
/// acoustic noise after t = 0.05 (`cargo run --release -p sph-core --example taylor_green --
/// 20 2 0`). With the remedy: 1.65 % at 16, 7.0 % at 30 particles over the period.
const TG_REQUIRED: f64 = 0.10;

// The adaptive dam break against the uniform fine run (issue #4): measured at 6 Large
// particles across, continuity density, mean front difference over T <= 3: adaptive 4.65 %,
// coarse 5.89 % (with summation density the adaptive run was 83.8 % off: every split jolted
// the pressure). Asserted: the adaptive run is closer to the fine one than the coarse run.

fn errors(rows: &[Row], case: Case) -> Vec<(String, f64)> {
    rows.iter()
        .filter(|r| r.config.case == case)
        .map(|r| (r.config.name(), r.error))
        .collect()
}

#[test]
fn quick_matrix_meets_the_physics_bounds() {
    let refs = References::load(Path::new(sph_core::cases::REFDATA_DIR)).unwrap();
    let rows = run_matrix(&matrix(true), &refs, |r| {
        println!(
            "{}: {} particles, {} steps, {:.2} s, error {:.4}",
            r.config.name(),
            r.particles,
            r.steps,
            r.wall_s,
            r.error
        )
    })
    .unwrap();
    // Issue #1: the Martin & Moyce (1952) surge front
    // (refdata martin_moyce_1952_surge_front_n2_2_a2.25in_table.csv) within 10 % for T <= 3,
    // every kernel and both time-step controls.
    for (name, e) in errors(&rows, Case::MartinMoyce) {
        assert!(e < 0.10, "{name}: mean relative front error {e}");
    }
    // Issue #2: hydrostatic pressure (refdata analytic_hydrostatic_pysph_tank.csv). The bound
    // sph-core's hydrostatic test meets is RMS < 2 % of rho0 g H at 30 spacings over the depth
    // (and that test runs in CI); a 30-spacing tank takes ~10 minutes here, so the quick
    // matrix runs 10 spacings (0.09 m), where it measures 3.49 % (20 spacings: 3.21 %). Bound
    // at this resolution: 4 %.
    for (name, e) in errors(&rows, Case::Hydrostatic) {
        assert!(e < HYDROSTATIC_BOUND_10, "{name}: RMS pressure error {e}");
    }
    // Taylor-Green decay (refdata analytic_taylor_green_2d_Re100.csv): see TG_REQUIRED.
    for (name, e) in errors(&rows, Case::TaylorGreen) {
        assert!(e < TG_REQUIRED, "{name}: mean relative KE decay error {e}");
    }
    // Issue #4: the adaptive run's front is closer to the fine run's than the coarse run's.
    let adaptive = |sizes| {
        rows.iter()
            .find(|r| r.config.case == Case::AdaptiveDamBreak && r.config.sizes == sizes)
            .map(|r| r.error)
            .expect("the quick matrix has the adaptive trio")
    };
    let (a, c) = (adaptive(Sizes::Adaptive), adaptive(Sizes::Coarse));
    assert!(
        a < c,
        "front difference to the fine run: adaptive {a}, coarse {c}"
    );
    let dir = tempfile::tempdir().unwrap();
    write_results(dir.path(), &rows, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("accuracy.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1);
    assert!(csv.starts_with("case,configuration,family,particles,steps,wall_s,error"));
    let png = std::fs::read(dir.path().join("accuracy.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.path().join("accuracy.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("wall time (s)"));
}

/// A missing reference folder is invalid input (exit 2), named in the message, before any run.
#[test]
fn missing_refdata_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _, stderr) = crate::util::output(
        crate::util::sph()
            .args(["bench", "accuracy", "--quick", "--refdata"])
            .arg(dir.path().join("nowhere"))
            .arg("--out")
            .arg(dir.path()),
    );
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("reference data") && stderr.contains("nowhere"),
        "{stderr}"
    );
    assert!(!dir.path().join("accuracy.csv").exists());
}
