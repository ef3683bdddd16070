//! Scenes with `[[material]]` tables (issue #8): errors name field, value and what is allowed;
//! one declared material runs exactly as a scene without tables; shapes carry their material
//! into the particle store and the recording fields.

use crate::util::SMALL;
use sph_cli::scene::{Field, Scene, SceneError};

/// Two boxes, water below and oil above, in a small tank.
const TWO: &str = r##"
[domain]
min = [-0.1, -0.1, -0.1]
max = [0.5, 0.3, 0.5]

[[material]]
name = "water"
rest_density = 1000.0
viscosity = 0.001

[[material]]
name = "oil"
rest_density = 800.0
colour = "#ffaa00"

[fluid]
spacing = 0.02
speed_of_sound = 20.0

[[fluid.box]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
material = "water"

[[fluid.box]]
min = [0.0, 0.0, 0.1]
max = [0.1, 0.1, 0.2]
material = "oil"

[[solid.tank]]
min = [0.0, 0.0, 0.0]
max = [0.4, 0.2, 0.4]

[time]
end_time = 0.01
"##;

fn edit(from: &str, to: &str) -> String {
    assert!(TWO.contains(from), "{from}");
    TWO.replacen(from, to, 1)
}

fn error(text: &str) -> String {
    match Scene::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn material_errors_name_field_value_and_allowed() {
    let cases = [
        (
            edit("colour = \"#ffaa00\"", "color = \"#ffaa00\""),
            vec!["unknown key `color`", "material"],
        ),
        (
            edit("material = \"oil\"", "material = \"olive\""),
            vec!["fluid.box[1].material", "\"olive\"", "\"water\", \"oil\""],
        ),
        (
            edit("material = \"oil\"", ""),
            vec!["fluid.box[1].material", "missing", "several materials"],
        ),
        (
            edit("name = \"oil\"", "name = \"water\""),
            vec!["material[1].name", "unique"],
        ),
        (
            edit("rest_density = 800.0", "rest_density = -800.0"),
            vec!["material[1].rest_density = -800", "(0, 1000000]"],
        ),
        (
            edit("colour = \"#ffaa00\"", "colour = \"orange\""),
            vec!["material[1].colour", "\"orange\"", "#rrggbb"],
        ),
        (
            edit("spacing = 0.02", "spacing = 0.02\nrest_density = 900.0"),
            vec!["fluid.rest_density = 900", "per [[material]]"],
        ),
        (
            edit("[time]", "[adaptivity]\ninterface_split = 0.1\n[time]"),
            vec!["adaptivity.interface_split = 0.1", "interface = true"],
        ),
        (
            edit(
                "[time]",
                "[adaptivity]\ninterface = true\ninterface_split = 0.1\ninterface_merge = 0.2\n[time]",
            ),
            vec!["adaptivity.interface_merge", "0.2", "hysteresis"],
        ),
        (
            edit(
                "viscosity = 0.001",
                "viscosity = 0.001\nsurface_tension = 0.07",
            ),
            vec![
                "material[0].surface_tension = 0.07",
                "needs the [surface_tension] table",
            ],
        ),
    ];
    for (text, needles) in cases {
        let e = error(&text);
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }
    // Without tables a shape may not name a material, and there is no interface criterion.
    let single = TWO
        .replace(
            "[[material]]\nname = \"water\"\nrest_density = 1000.0\nviscosity = 0.001\n",
            "",
        )
        .replace(
            "[[material]]\nname = \"oil\"\nrest_density = 800.0\ncolour = \"#ffaa00\"\n",
            "",
        );
    let e = error(&single);
    assert!(
        e.contains("fluid.box[0].material") && e.contains("no [[material]]"),
        "{e}"
    );
    let e = error(
        &single
            .replace("material = \"water\"\n", "")
            .replace("material = \"oil\"\n", "")
            .replace("[time]", "[adaptivity]\ninterface = true\n[time]"),
    );
    assert!(
        e.contains("adaptivity.interface") && e.contains("two [[material]]"),
        "{e}"
    );
    assert!(matches!(
        Scene::from_toml_str(&edit(
            "colour = \"#ffaa00\"",
            "colour = \"#ffaa00\"\nfoo = 1"
        )),
        Err(SceneError::UnknownKey { .. })
    ));
}

#[test]
fn shapes_carry_their_material() {
    let s = Scene::from_toml_str(TWO).unwrap();
    assert_eq!(s.params().materials.len(), 2);
    assert_eq!(s.params().materials[1].colour, [0xff, 0xaa, 0x00]);
    // The reference material is the densest.
    assert_eq!(s.params().fluid.rest_density, 1000.0);
    assert!(s.output().fields.contains(&Field::Material));
    let sim = s.build().unwrap();
    let p = sim.particles();
    for i in 0..p.len() {
        let oil = p.x[i].z > 0.1;
        assert_eq!(p.material[i], u16::from(oil));
        let m = sim.params().particle_mass(p.material[i], p.layer[i]);
        assert_eq!(p.mass[i], m);
    }
    let (m_water, m_oil) = (
        sim.params().particle_mass(0, sph_core::Layer::Large),
        sim.params().particle_mass(1, sph_core::Layer::Large),
    );
    assert!((m_oil / m_water - 0.8).abs() < 1e-12);
}

/// Issue #8: "a scene with no `[[material]]` behaves exactly as now" — one declared material
/// with `[fluid]`'s values gives the same run, bit for bit.
#[test]
fn one_material_runs_bitwise_as_no_material() {
    let fluid = "rest_density = 998.0\nviscosity = 0.001";
    let without = SMALL.replacen(
        "speed_of_sound = 20.0",
        &format!("speed_of_sound = 20.0\n{fluid}"),
        1,
    );
    let with = SMALL.replacen(
        "[fluid]",
        &format!("[[material]]\nname = \"water\"\n{fluid}\n\n[fluid]"),
        1,
    );
    assert!(without.contains(fluid) && with.contains("[[material]]"));
    let run = |text: &str| {
        let mut sim = Scene::from_toml_str(text).unwrap().build().unwrap();
        for _ in 0..30 {
            sim.step().unwrap();
        }
        let p = sim.particles();
        (p.x.clone(), p.v.clone(), p.density.clone())
    };
    assert!(run(&without) == run(&with));
}

/// Issue #8: each `[[material]]` `surface_tension` reaches the solver, which gives each
/// particle its own material's coefficient (`sph_core::surface_tension::Coefficient`; the
/// Laplace pressure of two materials is measured in sph-core's `surface_tension_droplet.rs`):
/// `[surface_tension] sigma` is the default of a material that does not set its own, a table
/// whose `sigma` no material uses is an error, materials with 0 build no force, and without
/// the table a material's coefficient is an error rather than silently ignored.
#[test]
fn material_surface_tension_is_honoured() {
    let tension = |water: &str, oil: &str, table: &str| {
        edit("viscosity = 0.001", &format!("viscosity = 0.001\n{water}"))
            .replacen(
                "colour = \"#ffaa00\"",
                &format!("colour = \"#ffaa00\"\n{oil}"),
                1,
            )
            .replacen("[time]", &format!("{table}\n[time]"), 1)
    };
    let sigmas = |text: &str| {
        let s = Scene::from_toml_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let sim = s.build().unwrap();
        let built = sim
            .pipeline()
            .iter()
            .any(|n| n.starts_with("surface tension"));
        let k: Vec<f64> = sim
            .params()
            .materials
            .iter()
            .map(|m| m.surface_tension)
            .collect();
        (k, built)
    };
    let both = "[surface_tension]\nmodel = \"brackbill1992\"";
    let (water, oil) = ("surface_tension = 0.0728", "surface_tension = 0.0364");
    assert_eq!(
        sigmas(&tension(water, oil, both)),
        (vec![0.0728, 0.0364], true)
    );
    // A material without the key takes the table's sigma (its default 0.0728 without one).
    assert_eq!(
        sigmas(&tension(water, "", &format!("{both}\nsigma = 0.05"))),
        (vec![0.0728, 0.05], true)
    );
    assert_eq!(
        sigmas(&tension("", oil, both)),
        (vec![0.0728, 0.0364], true)
    );
    // Materials with 0 get no force: with every material at 0, none is built.
    let zero = "surface_tension = 0.0";
    assert_eq!(sigmas(&tension(zero, zero, both)), (vec![0.0, 0.0], false));
    assert_eq!(sigmas(&tension(zero, oil, both)), (vec![0.0, 0.0364], true));
    // A table sigma that no material uses, and a coefficient without the table, are errors.
    let e = error(&tension(water, oil, &format!("{both}\nsigma = 0.05")));
    assert!(
        e.contains("surface_tension.sigma = 0.05") && e.contains("every material sets its own"),
        "{e}"
    );
    let e = error(&tension(zero, oil, ""));
    assert!(
        e.contains("material[1].surface_tension = 0.0364")
            && e.contains("needs the [surface_tension] table"),
        "{e}"
    );
    // Without the table, 0 (or nothing) is fine and builds no colour field.
    let (k, built) = sigmas(&tension(zero, "", ""));
    assert_eq!((k, built), (vec![0.0, 0.0], false));
}
