//! Every scene in `scenes/` loads and validates, so none rots.

use crate::util::{scene, scenes_dir};
use sph_cli::scene::{Scene, SceneError};

const SHIPPED: [&str; 7] = [
    "dam_break.toml",
    "dam_break_martin_moyce.toml",
    "hydrostatic.toml",
    "paper_table1.toml",
    "double_dam_break.toml",
    "droplet.toml",
    "taylor_green.toml",
];

#[test]
fn every_scene_file_validates() {
    let mut found: Vec<String> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    found.sort();
    for name in SHIPPED {
        assert!(found.iter().any(|f| f == name), "scenes/{name} is missing");
    }
    for name in &found {
        let s = Scene::load(scene(name)).unwrap_or_else(|e| panic!("scenes/{name}: {e}"));
        assert!(s.estimate().fluid() > 0, "{name}");
        assert!(s.warnings().is_empty(), "{name} warns: {:?}", s.warnings());
    }
}

/// Scenes without optional passes build and take a few steps; the others build their core
/// and refuse the optional passes until those are merged.
#[test]
fn every_scene_builds() {
    for name in SHIPPED {
        let s = Scene::load(scene(name)).unwrap();
        let optional = s.adaptivity().is_some() || s.surface_tension().is_some();
        if optional {
            assert!(
                matches!(s.build(), Err(SceneError::Unavailable(_))),
                "{name}"
            );
            let sim = s.build_core().unwrap();
            assert_eq!(sim.particles().len() as u64, s.estimate().fluid(), "{name}");
            continue;
        }
        let mut sim = s.build().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(sim.particles().len() as u64, s.estimate().fluid(), "{name}");
        for _ in 0..2 {
            sim.step().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        // The memory estimate is the right order of magnitude.
        let (est, real) = (s.estimate().bytes as f64, sim.memory_bytes() as f64);
        assert!(
            est > 0.5 * real && est < 4.0 * real,
            "{name}: estimate {est} vs {real}"
        );
    }
}

#[test]
fn default_scene_is_the_dam_break_file() {
    let file = std::fs::read_to_string(scene("dam_break.toml")).unwrap();
    assert_eq!(sph_cli::DEFAULT_SCENE, file);
    let s = Scene::from_toml_str(sph_cli::DEFAULT_SCENE).unwrap();
    let n = s.estimate().fluid();
    assert!((10_000..=30_000).contains(&n), "{n} particles");
}

#[test]
fn droplet_is_a_sphere_and_taylor_green_has_its_vortex() {
    let s = Scene::load(scene("droplet.toml")).unwrap();
    let sim = s.build_core().unwrap();
    let r = sim
        .particles()
        .x
        .iter()
        .map(|x| x.length())
        .fold(0.0, f64::max);
    assert!(r <= 0.05, "particle at radius {r}");
    let tg = Scene::load(scene("taylor_green.toml"))
        .unwrap()
        .build()
        .unwrap();
    let p = tg.particles();
    let vmax = p.v.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(vmax > 0.9 && vmax <= 1.0 + 1e-12, "{vmax}");
    // Zero net momentum for the periodic vortex.
    assert!(p.total_momentum().length() < 1e-9 * p.total_mass());
}

/// The paper's printed gas constant is flagged, not silently run.
#[test]
fn paper_gas_constant_as_printed_warns() {
    let s = Scene::load_with_overrides(
        scene("paper_table1.toml"),
        &["fluid.speed_of_sound=", "fluid.stiffness=1.0"],
    )
    .unwrap();
    let w = s.warnings().join("\n");
    assert!(
        w.contains("fluid.stiffness = 1 Pa") && w.contains("compress"),
        "{w}"
    );
}

#[test]
fn planned_passes_follow_the_tables() {
    let s = Scene::load(scene("paper_table1.toml")).unwrap();
    let sim = s.build_core().unwrap();
    let p = s.planned_passes(&sim.pipeline());
    assert!(p.contains(&"wavelet energy".to_string()) && p.contains(&"split/merge".to_string()));
    assert!(!p.contains(&"surface tension".to_string()));
    let d = Scene::load(scene("hydrostatic.toml")).unwrap();
    let sim = d.build().unwrap();
    assert_eq!(
        d.planned_passes(&sim.pipeline()).len(),
        sim.pipeline().len()
    );
}
