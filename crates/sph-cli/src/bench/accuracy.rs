//! `sph bench accuracy`: error against wall time on the reference cases of
//! `sph_core::cases` (issue #6), for a matrix of resolutions, kernels, time-step controls and
//! uniform / adaptive particle sizes.
//!
//! Every error is a relative error (a fraction, not a percentage):
//! - `martin_moyce`: mean `|Z - Z_ref| / Z_ref` of the surge front against Martin & Moyce's
//!   table for `T <= 3` (`sph_core::cases::martin_moyce::surge_error`);
//! - `hydrostatic`: RMS of `(p - p_exact) / (rho0 g H)` after settling 12 sqrt(H/g)
//!   (`sph_core::cases::hydrostatic::pressure_error`);
//! - `taylor_green`: mean `|KE/KE0 - e^{2bt}| / e^{2bt}` over 10 samples to `t_end`
//!   (`sph_core::cases::taylor_green::decay_error`);
//! - `adaptive_dam_break`: mean `|Z - Z_fine| / Z_fine` of the surge front of a coarse or an
//!   adaptive run against the uniform fine run of the same scene, over 30 samples to `T = 3`.
//!
//! Only f64 exists (`sph_core::Real`), so there is no f32 column.

use super::BenchError;
use super::plot::Point;
use sph_core::cases::{Table, hydrostatic, martin_moyce, taylor_green};
use sph_core::{KernelKind, Real, SimParams, Simulation, TimeStepping};
use sph_wavelet::refine::AdaptivityConfig;
use sph_wavelet::scenes::{
    martin_moyce_adaptive, martin_moyce_adaptivity, martin_moyce_coarse_fine, martin_moyce_scene,
};
use std::path::Path;
use std::time::Instant;

/// The reference case a configuration runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Case {
    /// Martin & Moyce (1952) surge front.
    MartinMoyce,
    /// The pysph still tank, pressure error.
    Hydrostatic,
    /// The 2-D Taylor–Green vortex at Re = 100, kinetic-energy decay error.
    TaylorGreen,
    /// Coarse or adaptive dam break against the uniform fine run.
    AdaptiveDamBreak,
}

impl Case {
    /// The name in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Case::MartinMoyce => "martin_moyce",
            Case::Hydrostatic => "hydrostatic",
            Case::TaylorGreen => "taylor_green",
            Case::AdaptiveDamBreak => "adaptive_dam_break",
        }
    }
}

/// Time-step control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stepping {
    /// The default: CFL-adaptive, `lambda = 0.4`.
    Cfl,
    /// A fixed step: the CFL step at the case's reference speed, `0.4 s / (c0 + v_ref)`.
    Fixed,
}

/// Particle sizes of the adaptive dam break.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sizes {
    /// One size everywhere (the other cases).
    Uniform,
    /// Large only, at `s_L`.
    Coarse,
    /// Uniform at the Small spacing `s_L / 2`: the reference of [`Case::AdaptiveDamBreak`].
    Fine,
    /// Split near the surface, merged in the bulk (`sph_wavelet::scenes::martin_moyce_adaptive`).
    Adaptive,
}

/// One run of the matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The case.
    pub case: Case,
    /// Particles across the case's length scale (column width, tank depth or vortex period).
    pub across: usize,
    /// The kernel.
    pub kernel: KernelKind,
    /// Time-step control.
    pub stepping: Stepping,
    /// Particle sizes.
    pub sizes: Sizes,
}

impl Config {
    /// The curve the run belongs to: everything but the resolution.
    pub fn family(&self) -> String {
        let sizes = match self.sizes {
            Sizes::Uniform => "",
            Sizes::Coarse => " coarse",
            Sizes::Fine => " fine",
            Sizes::Adaptive => " adaptive",
        };
        let dt = match self.stepping {
            Stepping::Cfl => "cfl-dt",
            Stepping::Fixed => "fixed-dt",
        };
        format!("{}{sizes} {} {dt}", self.case.name(), self.kernel.name())
    }

    /// The configuration column of the CSV: the family and the resolution.
    pub fn name(&self) -> String {
        format!("{} n{}", self.family(), self.across)
    }
}

/// One measured run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// What ran.
    pub config: Config,
    /// Fluid particles at the start (for the adaptive run: the most at any sample).
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the steps (s), building excluded.
    pub wall_s: f64,
    /// Relative error (see the module docs).
    pub error: Real,
}

/// The reference tables of the cases, read once.
pub struct References {
    martin_moyce: Table,
    hydrostatic: Table,
    taylor_green: Table,
}

impl References {
    /// Reads the tables from `dir` (normally `shared/refdata/`).
    pub fn load(dir: &Path) -> Result<Self, BenchError> {
        let read = |name: &str| -> Result<Table, BenchError> {
            let path = dir.join(name);
            let text = std::fs::read_to_string(&path).map_err(|e| BenchError::Reference {
                path: path.display().to_string(),
                why: e.to_string(),
            })?;
            Table::parse(&text).map_err(|e| BenchError::Reference {
                path: path.display().to_string(),
                why: e.to_string(),
            })
        };
        Ok(Self {
            martin_moyce: read(martin_moyce::REFERENCE)?,
            hydrostatic: read(hydrostatic::REFERENCE)?,
            taylor_green: read(taylor_green::REFERENCE)?,
        })
    }
}

/// The end of the Martin & Moyce comparison, `T = t sqrt(2g/a)` (the sph-core test's).
pub const MM_T_MAX: Real = 3.0;
/// Tank length of the Martin & Moyce case (m), as in sph-core's `dam_break` test.
pub const MM_TANK: Real = 0.3;
/// Depth and width of the hydrostatic tank (m), as in sph-core's `hydrostatic` test.
pub const TANK_DEPTH: Real = 0.9;
/// Width of the hydrostatic tank (m).
pub const TANK_WIDTH: Real = 1.0;
/// Settling time of the tank, `12 sqrt(H/g)` (s).
pub fn tank_settle() -> Real {
    12.0 * TANK_DEPTH.sqrt()
}
/// End of the Taylor–Green comparison (s); the reference's `|u|max` has fallen to 0.45 U.
pub const TG_T_END: Real = 0.5;

/// Particles across each case's length scale, per matrix.
struct Resolutions {
    /// Martin & Moyce: across the column width `a`.
    martin_moyce: &'static [usize],
    /// Hydrostatic tank: over the depth, CFL-adaptive steps.
    tank: &'static [usize],
    /// Hydrostatic tank: over the depth, fixed steps.
    tank_fixed: &'static [usize],
    /// Taylor-Green: over the period `L`.
    taylor_green: &'static [usize],
    /// Adaptive dam break: Large particles across the column.
    adaptive: &'static [usize],
}

/// The CI subset. The tank is coarse: 20 spacings over the depth take ~4 minutes, 30 ~10.
const QUICK: Resolutions = Resolutions {
    martin_moyce: &[10],
    tank: &[10],
    tank_fixed: &[],
    taylor_green: &[20],
    adaptive: &[6],
};

/// The full run (~18 minutes on 2 cores).
const FULL: Resolutions = Resolutions {
    martin_moyce: &[8, 10, 14, 20],
    tank: &[8, 10, 15, 20],
    tank_fixed: &[10, 15],
    taylor_green: &[16, 20, 30, 40],
    adaptive: &[6, 8, 10],
};

/// The matrix: `quick` is the CI subset (a few minutes on 2 cores), otherwise the full run.
pub fn matrix(quick: bool) -> Vec<Config> {
    let c = |case, across, kernel, stepping, sizes| Config {
        case,
        across,
        kernel,
        stepping,
        sizes,
    };
    use Case::*;
    use KernelKind::*;
    use Sizes::*;
    use Stepping::*;
    let mut m = Vec::new();
    let r = if quick { QUICK } else { FULL };
    for &n in r.martin_moyce {
        for k in KernelKind::ALL {
            m.push(c(MartinMoyce, n, k, Cfl, Uniform));
        }
        m.push(c(MartinMoyce, n, CubicSpline, Fixed, Uniform));
    }
    for &n in r.tank {
        m.push(c(Hydrostatic, n, WendlandC2, Cfl, Uniform));
    }
    for &n in r.tank_fixed {
        m.push(c(Hydrostatic, n, WendlandC2, Fixed, Uniform));
    }
    for &n in r.taylor_green {
        m.push(c(TaylorGreen, n, WendlandC2, Cfl, Uniform));
        if !quick {
            m.push(c(TaylorGreen, n, CubicSpline, Cfl, Uniform));
        }
    }
    for &n in r.adaptive {
        for s in [Fine, Coarse, Adaptive] {
            m.push(c(AdaptiveDamBreak, n, CubicSpline, Cfl, s));
        }
    }
    m
}

/// The adaptivity of the adaptive Martin & Moyce row at Large spacing `s_l`: the
/// configuration its numbers have been measured with since issue #4, criteria every step
/// (`interval = 1`) and events beside walls allowed (`near_wall_events = true`), where the
/// library now defaults to 4 and false. Measured in the quick matrix (6 Large across, wall
/// check on, front difference to the fine run for `T <= 3`): this configuration 4.83 % and its
/// walls hold; with the library's near-wall rule 11.46 % (the rule keeps the surge's floor
/// row Large), against 5.89 % for the coarse run.
fn bench_adaptivity(s_l: Real) -> AdaptivityConfig {
    AdaptivityConfig {
        near_wall_events: true,
        ..martin_moyce_adaptivity(s_l, true, 1)
    }
}

/// Applies the kernel and the time-step control; `v_ref` is the case's reference speed.
fn configure(mut p: SimParams, config: &Config, v_ref: Real) -> SimParams {
    p.kernel = config.kernel;
    if config.stepping == Stepping::Fixed {
        let dt = 0.4 * p.spacing / (p.fluid.speed_of_sound + v_ref);
        p.time_stepping = TimeStepping::Fixed(dt);
    }
    p
}

/// Runs `f` on `sim` and times it.
fn timed<T>(
    sim: &mut Simulation,
    f: impl FnOnce(&mut Simulation) -> Result<T, sph_core::StepError>,
) -> Result<(T, f64), sph_core::StepError> {
    let t = Instant::now();
    let out = f(sim)?;
    Ok((out, t.elapsed().as_secs_f64()))
}

/// Surge-front samples of a Martin & Moyce run (30 to `T = 3`), with the largest particle
/// count seen.
fn surge(sim: &mut Simulation) -> Result<(Vec<(Real, Real)>, usize), sph_core::StepError> {
    let mut history = vec![(0.0, 1.0)];
    let mut peak = sim.particles().len();
    for k in 1..=30 {
        let part = martin_moyce::surge_history(sim, MM_T_MAX * k as Real / 30.0, 1)?;
        history.push(part[1]);
        peak = peak.max(sim.particles().len());
    }
    Ok((history, peak))
}

/// Mean relative difference of two surge histories sampled at the same `T`s.
fn front_difference(run: &[(Real, Real)], reference: &[(Real, Real)]) -> Real {
    let pairs: Vec<_> = run.iter().zip(reference).skip(1).collect();
    pairs
        .iter()
        .map(|(a, b)| (a.1 - b.1).abs() / b.1)
        .sum::<Real>()
        / pairs.len() as Real
}

/// Runs one configuration. `fine` holds the fine runs' histories of the adaptive case, by
/// resolution (a fine run records its own).
pub fn run(
    config: &Config,
    refs: &References,
    fine: &mut Vec<(usize, Vec<(Real, Real)>)>,
) -> Result<Row, BenchError> {
    let fail = |e: sph_core::StepError| BenchError::Unstable {
        configuration: config.name(),
        error: e.to_string(),
    };
    let table = |e: sph_core::cases::TableError| BenchError::Reference {
        path: config.case.name().to_string(),
        why: e.to_string(),
    };
    let v_mm = (2.0 * 9.81 * 2.0 * martin_moyce::MM_A).sqrt();
    let (mut sim, particles) = match config.case {
        Case::MartinMoyce => {
            let p = configure(
                martin_moyce::martin_moyce(config.across, MM_TANK),
                config,
                v_mm,
            );
            let sim = martin_moyce::martin_moyce_sim(p, MM_TANK);
            let n = sim.particles().len();
            (sim, n)
        }
        Case::Hydrostatic => {
            let p = hydrostatic::tank_params(
                TANK_DEPTH / config.across as Real,
                TANK_WIDTH,
                TANK_DEPTH,
                false,
            );
            let p = configure(p, config, 0.01 * TANK_DEPTH.sqrt());
            let sim = hydrostatic::tank_with(p, TANK_WIDTH, TANK_DEPTH, false);
            let n = sim.particles().len();
            (sim, n)
        }
        Case::TaylorGreen => {
            let p = configure(taylor_green::params(config.across), config, taylor_green::U);
            let sim = taylor_green::vortex(p);
            let n = sim.particles().len();
            (sim, n)
        }
        Case::AdaptiveDamBreak => {
            let (coarse, fine_p) = martin_moyce_coarse_fine(config.across);
            let (coarse, fine_p) = (
                configure(coarse, config, v_mm),
                configure(fine_p, config, v_mm),
            );
            let sim = match config.sizes {
                Sizes::Fine => {
                    let s = fine_p.spacing;
                    martin_moyce_scene(fine_p, s)
                }
                Sizes::Adaptive => {
                    let adaptivity = bench_adaptivity(coarse.spacing);
                    martin_moyce_adaptive(coarse, adaptivity).map_err(|e| BenchError::Unstable {
                        configuration: config.name(),
                        error: e.to_string(),
                    })?
                }
                _ => {
                    let s = coarse.spacing;
                    martin_moyce_scene(coarse, s)
                }
            };
            let n = sim.particles().len();
            (sim, n)
        }
    };
    let (error, wall_s, particles) = match config.case {
        Case::MartinMoyce => {
            let ((h, _), wall) = timed(&mut sim, surge).map_err(fail)?;
            let e = martin_moyce::surge_error(&h, &refs.martin_moyce, MM_T_MAX).map_err(table)?;
            (e, wall, particles)
        }
        Case::Hydrostatic => {
            let (_, wall) = timed(&mut sim, |s| s.run_until(tank_settle())).map_err(fail)?;
            let e = hydrostatic::pressure_error(&sim, TANK_DEPTH, &refs.hydrostatic, |_| true)
                .map_err(table)?;
            (e.rms_pressure, wall, particles)
        }
        Case::TaylorGreen => {
            let (h, wall) =
                timed(&mut sim, |s| taylor_green::decay_history(s, TG_T_END, 10)).map_err(fail)?;
            let e = taylor_green::decay_error(&h, &refs.taylor_green).map_err(table)?;
            (e, wall, particles)
        }
        Case::AdaptiveDamBreak => {
            let ((h, peak), wall) = timed(&mut sim, surge).map_err(fail)?;
            let e = if config.sizes == Sizes::Fine {
                fine.push((config.across, h));
                0.0
            } else {
                let reference =
                    fine.iter()
                        .find(|(n, _)| *n == config.across)
                        .ok_or_else(|| BenchError::Unstable {
                            configuration: config.name(),
                            error: "the fine reference run must come first".into(),
                        })?;
                front_difference(&h, &reference.1)
            };
            (e, wall, peak.max(particles))
        }
    };
    Ok(Row {
        config: *config,
        particles,
        steps: sim.step_count(),
        wall_s,
        error,
    })
}

/// Runs the matrix in order, calling `each` after every run.
pub fn run_matrix(
    configs: &[Config],
    refs: &References,
    mut each: impl FnMut(&Row),
) -> Result<Vec<Row>, BenchError> {
    let mut fine = Vec::new();
    let mut rows = Vec::new();
    for c in configs {
        let row = run(c, refs, &mut fine)?;
        each(&row);
        rows.push(row);
    }
    Ok(rows)
}

/// The CSV: `case,configuration,family,particles,steps,wall_s,error` and one line per run.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from("case,configuration,family,particles,steps,wall_s,error\n");
    for r in rows {
        out += &format!(
            "{},{},{},{},{},{:.3},{:.6}\n",
            r.config.case.name(),
            r.config.name(),
            r.config.family(),
            r.particles,
            r.steps,
            r.wall_s,
            r.error
        );
    }
    out
}

/// The plot's points of measured rows.
pub fn points(rows: &[Row]) -> Vec<Point> {
    rows.iter()
        .map(|r| Point {
            family: r.config.family(),
            wall_s: r.wall_s,
            error: r.error,
        })
        .collect()
}

/// The plot's points of a CSV written by [`csv`] (columns `family`, `wall_s`, `error`), to
/// redraw a committed result without rerunning it.
pub fn points_from_csv(text: &str) -> Result<Vec<Point>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty CSV")?.split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or(format!(
            "CSV: no column '{name}' (header: {})",
            header.join(",")
        ))
    };
    let (f, w, e) = (col("family")?, col("wall_s")?, col("error")?);
    lines
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            let cells: Vec<&str> = l.split(',').collect();
            let num = |i: usize, what: &str| {
                cells
                    .get(i)
                    .and_then(|c| c.trim().parse::<f64>().ok())
                    .ok_or(format!("CSV line {}: {what} is not a number", k + 2))
            };
            Ok(Point {
                family: cells
                    .get(f)
                    .ok_or(format!("CSV line {}: no family", k + 2))?
                    .to_string(),
                wall_s: num(w, "wall_s")?,
                error: num(e, "error")?,
            })
        })
        .collect()
}
