//! `[checks]` (issue #6, "a failure is detected and reported, not silently written out"): the
//! defaults, bad values, and a run whose particles leave the domain, reported in the summary
//! or failing the run.

use crate::util::SMALL;
use sph_cli::recording::McapSink;
use sph_cli::runner::{Outcome, run};
use sph_cli::scene::Scene;
use sph_core::{EnergyScale, LeavingDomain, StepError};
use std::io::Cursor;
use std::sync::atomic::AtomicBool;

/// A block thrown upwards at 3 m/s in zero gravity, 2 cm below the top of the domain: its top
/// layer leaves the domain in the first steps.
fn thrown(leaving: &str) -> Scene {
    let text = format!(
        r#"
[domain]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.2]

[fluid]
spacing = 0.02
speed_of_sound = 30.0
gravity = [0.0, 0.0, 0.0]

[[fluid.box]]
min = [0.06, 0.06, 0.1]
max = [0.14, 0.14, 0.18]
velocity = [0.0, 0.0, 3.0]

[time]
end_time = 0.02
frame_rate = 100

[checks]
leaving_domain = "{leaving}"
"#
    );
    Scene::from_toml_str(&text).unwrap()
}

fn run_scene(scene: &Scene) -> sph_cli::runner::RunSummary {
    let mut sim = scene.build().unwrap();
    let mut sink = McapSink::new(Cursor::new(Vec::new()), scene.toml(), &[]).unwrap();
    let stop = AtomicBool::new(false);
    run(&mut sim, scene, &mut sink, &stop, &mut |_, _| {}).unwrap()
}

/// Defaults: the energy check at 5 % of the free energy where it counts every energy, off with
/// surface tension; particles leaving the domain are removed and counted.
#[test]
fn defaults() {
    let c = Scene::from_toml_str(SMALL).unwrap().checks();
    let e = c.energy.expect("on by default");
    assert_eq!((e.tolerance, e.scale), (0.05, EnergyScale::Free));
    assert_eq!(c.leaving_domain, LeavingDomain::Remove);
    let droplet = format!("{SMALL}\n[surface_tension]\nsigma = 0.07\n");
    assert_eq!(
        Scene::from_toml_str(&droplet).unwrap().checks().energy,
        None
    );
    let off = format!("{SMALL}\n[checks]\nenergy_gain = 0\n");
    assert_eq!(Scene::from_toml_str(&off).unwrap().checks().energy, None);
}

/// Bad values name the key, the value and what is allowed.
#[test]
fn bad_values_are_named() {
    let bad = |table: &str| match Scene::from_toml_str(&format!("{SMALL}\n{table}\n")) {
        Ok(_) => panic!("{table}: must be refused"),
        Err(e) => e.to_string(),
    };
    let e = bad("[checks]\nenergy_gain = -0.1");
    assert!(
        e.contains("checks.energy_gain = -0.1") && e.contains("[0, 10]"),
        "{e}"
    );
    let e = bad("[checks]\nleaving_domain = \"ignore\"");
    assert!(
        e.contains("checks.leaving_domain") && e.contains("`remove` or `error`"),
        "{e}"
    );
    let e = bad("[checks]\nenergy_budget = 1");
    assert!(
        e.contains("energy_budget") && e.contains("energy_gain"),
        "{e}"
    );
    let e = bad("[surface_tension]\nsigma = 0.07\n[checks]\nenergy_gain = 0.1");
    assert!(
        e.contains("must be 0 (off)") && e.contains("surface energy"),
        "{e}"
    );
}

/// `"remove"`: the run completes and its summary counts the removed particles and names the
/// first step; `"error"`: the run fails in that step with `LeftDomain`.
#[test]
fn particles_leaving_the_domain_are_reported() {
    let s = run_scene(&thrown("remove"));
    assert_eq!(s.outcome, Outcome::Completed);
    assert!(s.removed > 0);
    let (step, _) = s.first_removal.expect("a first removal");
    let w = s.removal_warning().unwrap();
    assert!(w.contains(&format!("in step {step}")), "{w}");

    let s = run_scene(&thrown("error"));
    match s.outcome {
        Outcome::Failed(StepError::LeftDomain {
            step: failed,
            count,
            ..
        }) => {
            assert_eq!(failed, step, "the step that removed them before");
            assert!(count > 0);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.removed, 0);
}
