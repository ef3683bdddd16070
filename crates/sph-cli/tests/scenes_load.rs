//! Every scene in `scenes/` loads and validates, so none rots.

use crate::util::{scene, scenes_dir};
use sph_cli::scene::Scene;

const SHIPPED: [&str; 9] = [
    "dam_break.toml",
    "dam_break_adaptive.toml",
    "dam_break_martin_moyce.toml",
    "hydrostatic.toml",
    "paper_table1.toml",
    "double_dam_break.toml",
    "droplet.toml",
    "taylor_green.toml",
    "rayleigh_taylor.toml",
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

/// Every scene builds with all its passes and takes a few steps, including those with
/// `[adaptivity]` and `[surface_tension]`.
#[test]
fn every_scene_builds() {
    for name in SHIPPED {
        let s = Scene::load(scene(name)).unwrap();
        let mut sim = s.build().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(sim.particles().len() as u64, s.estimate().fluid(), "{name}");
        let pipeline = sim.pipeline();
        assert_eq!(
            pipeline.contains(&"split/merge"),
            s.adaptivity().is_some(),
            "{name}: {pipeline:?}"
        );
        assert_eq!(
            pipeline.contains(&"colour field"),
            s.surface_tension().is_some(),
            "{name}: {pipeline:?}"
        );
        for _ in 0..2 {
            sim.step().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        for pass in pipeline.iter().filter(|p| **p != "split/merge") {
            assert!(sim.timings().ran(pass), "{name}: {pass} did not run");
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

/// The scene tables reach the passes' configs.
#[test]
fn tables_map_onto_the_pass_configs() {
    use sph_wavelet::EnergyThreshold;
    let s = Scene::load(scene("paper_table1.toml")).unwrap();
    let a = s.adaptivity().unwrap();
    assert_eq!(
        a.config.criterion,
        sph_wavelet::criterion::WaveletForm::Paper
    );
    assert_eq!(
        a.config.energy_split,
        EnergyThreshold::Percentile {
            percentile: 90.0,
            floor: 1e-6
        }
    );
    assert_eq!((a.config.dist_split, a.config.dist_merge), (0.04, 0.08));
    assert_eq!((a.split_count, s.params().split_count), (3, 3));
    assert_eq!(a.config.seed, s.seed());
    let d = Scene::load(scene("droplet.toml")).unwrap();
    let st = d.surface_tension().unwrap();
    assert_eq!(
        (st.sigma, st.threshold, st.air_resistance),
        (0.0728, 0.5, 0.5)
    );
    let pipeline = d.build().unwrap().pipeline();
    let names = ["colour field", "surface tension", "air resistance"];
    assert!(
        names
            .iter()
            .all(|n| pipeline.iter().any(|p| p.starts_with(n))),
        "{pipeline:?}"
    );
}
