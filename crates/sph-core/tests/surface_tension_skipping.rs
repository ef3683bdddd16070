//! Issue #5, "Skipping": a scene without a `[surface_tension]` table builds no colour-field
//! pass, force or air-resistance pass (checked on the pipeline list, not on timings); with the
//! table they are built, run and show in the timing report.
mod common;
use common::*;
use sph_core::surface_tension::COLOUR_FIELD;
use sph_core::{AirResistancePass, SurfaceTensionConfig, SurfaceTensionModel};

#[test]
fn no_table_no_colour_field() {
    let mut sim = cube(zero_g_params(1.0, 0.1, 10.0), 3);
    let pipe = sim.pipeline();
    assert!(!pipe.contains(&COLOUR_FIELD), "{pipe:?}");
    assert!(
        !pipe.iter().any(|n| n.starts_with("surface tension")),
        "{pipe:?}"
    );
    assert!(!pipe.contains(&sph_core::air_resistance::AIR_RESISTANCE));
    sim.step().unwrap();
    assert!(sim.particles().find_column("colour").is_none());
}

#[test]
fn table_builds_and_times_every_part() {
    for model in SurfaceTensionModel::ALL {
        let mut sim = cube(zero_g_params(1.0, 0.1, 10.0), 3);
        let cfg = SurfaceTensionConfig {
            sigma: 1.0,
            threshold: 0.5,
            air_resistance: 2.0,
            model,
        };
        cfg.install(&mut sim).unwrap();
        let pipe = sim.pipeline();
        let pos = |n: &str| pipe.iter().position(|p| *p == n).unwrap();
        // Algorithm 2: surface (line 1) before density, air resistance (line 7) before advection.
        assert!(pos(COLOUR_FIELD) < pos("density + pressure"), "{pipe:?}");
        assert!(
            pos(model.force_name()) > pos("pressure + viscosity"),
            "{pipe:?}"
        );
        assert!(pos(sph_core::air_resistance::AIR_RESISTANCE) < pos("integration"));
        sim.step().unwrap();
        for name in [COLOUR_FIELD, model.force_name(), "air resistance"] {
            assert!(
                sim.timings().ran(name),
                "{name} missing from\n{}",
                sim.timings().table()
            );
        }
        let _ = AirResistancePass::delta_v; // public API
    }
    // sigma = 0 and c_air = 0: only the colour field (e.g. for output).
    let mut sim = cube(zero_g_params(1.0, 0.1, 10.0), 3);
    SurfaceTensionConfig {
        sigma: 0.0,
        air_resistance: 0.0,
        ..Default::default()
    }
    .install(&mut sim)
    .unwrap();
    let pipe = sim.pipeline();
    assert!(pipe.contains(&COLOUR_FIELD));
    assert_eq!(pipe.len(), 5, "{pipe:?}");
}
