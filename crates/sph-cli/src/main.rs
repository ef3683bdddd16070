//! The `sph` command: `run`, `check` and `inspect` scenes and recordings; `export`, `mesh`
//! and `render` recordings for ParaView, Blender and PNG viewers; `bench` the solver.
//!
//! Exit codes: 0 success, 1 a run that failed (instability; the recording is still valid),
//! 2 invalid input, 130 interrupted by Ctrl-C (the recording is finished).

use anyhow::{Context, anyhow};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sph_cli::export::{Format, FrameSelection};
use sph_cli::mesh::{MeshFormat, MeshSettings};
use sph_cli::recording::{McapSink, Recording};
use sph_cli::runner::{self, Outcome};
use sph_cli::scene::{Scene, human_bytes};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Adaptive SPH fluid simulator: run TOML scenes and record them to MCAP for Foxglove.
///
/// Without a command, runs the built-in dam break and writes dam_break.mcap here.
#[derive(Parser)]
#[command(name = "sph", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and stream its frames to an MCAP file.
    Run(RunArgs),
    /// Validate a scene and print what a run would do.
    Check(CheckArgs),
    /// Describe an MCAP recording.
    Inspect(InspectArgs),
    /// Write the frames of a recording as VTK, PLY or CSV files, one per frame.
    Export(ExportArgs),
    /// Reconstruct the free surface of recorded frames (splashsurf) as OBJ or PLY meshes.
    Mesh(MeshArgs),
    /// Draw one recorded frame as a PNG, coloured by a field.
    Render(RenderArgs),
    /// Benchmarks: error against wall time (`accuracy`), the paper's Table 2 (`table2`).
    #[command(subcommand)]
    Bench(sph_cli::bench::BenchCommand),
}

/// `--frames A:B` and `--every K`, shared by export and mesh.
#[derive(Args)]
struct FramesArgs {
    /// Frames A..B-1 (`A:B`, `A:`, `:B` or one index `N`; default all).
    #[arg(long, value_name = "A:B")]
    frames: Option<FrameSelection>,
    /// Keep every K-th selected frame.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
}

impl FramesArgs {
    fn selection(&self) -> FrameSelection {
        self.frames.unwrap_or_default().every(self.every as usize)
    }
}

#[derive(Args)]
struct ExportArgs {
    /// Recording (MCAP).
    file: PathBuf,
    /// vtk (legacy VTK, ParaView), ply (binary PLY, Blender) or csv.
    #[arg(long, value_name = "FORMAT")]
    format: Format,
    /// Output folder (created if needed).
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    #[command(flatten)]
    frames: FramesArgs,
}

#[derive(Args)]
struct MeshArgs {
    /// Recording (MCAP).
    file: PathBuf,
    /// Output folder (created if needed).
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// obj or ply.
    #[arg(long, value_name = "FORMAT", default_value = "obj")]
    format: MeshFormat,
    #[command(flatten)]
    frames: FramesArgs,
    /// Marching-cubes cell edge, in particle radii.
    #[arg(long, value_name = "R", default_value_t = MeshSettings::default().cube_size)]
    cube_size: f32,
    /// Iso value of the density map, relative to the rest density.
    #[arg(long, value_name = "RHO", default_value_t = MeshSettings::default().iso)]
    iso: f32,
    /// Kernel compact support, in Large particle spacings.
    #[arg(long, value_name = "S", default_value_t = MeshSettings::default().support)]
    support: f32,
}

#[derive(Args)]
struct RenderArgs {
    /// Recording (MCAP).
    file: PathBuf,
    /// Output image.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
    /// Frame index (default: the last frame).
    #[arg(long, value_name = "N")]
    frame: Option<usize>,
    /// Field to colour by (default: speed when recorded).
    #[arg(long, value_name = "FIELD")]
    color_by: Option<String>,
    /// Image size.
    #[arg(long, value_name = "WxH", default_value = "960x540", value_parser = parse_size)]
    size: (u32, u32),
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}`: write the size as WIDTHxHEIGHT in pixels, e.g. 960x540");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    Ok((w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?))
}

#[derive(Args)]
struct RunArgs {
    /// Scene file (TOML).
    scene: PathBuf,
    /// Output file (default: output.path of the scene, else SCENE_NAME.mcap here).
    #[arg(short, long, value_name = "OUT.mcap")]
    output: Option<PathBuf>,
    /// Simulated time to run (s), instead of time.end_time.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    end_time: Option<f64>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar and no timing table.
    #[arg(short, long)]
    quiet: bool,
    /// Override a scene key, e.g. --set fluid.spacing=0.004 (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    set: Vec<String>,
}

#[derive(Args)]
struct CheckArgs {
    /// Scene file (TOML).
    scene: PathBuf,
    /// Override a scene key (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    set: Vec<String>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct InspectArgs {
    /// Recording (MCAP).
    file: PathBuf,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

/// Why the program stops, mapped to an exit code.
enum Failure {
    /// Bad scene, bad arguments, unreadable file: exit 2.
    Invalid(anyhow::Error),
    /// The run failed (instability or a write error): exit 1.
    Run(anyhow::Error),
    /// Ctrl-C: exit 130.
    Interrupted,
}

fn invalid(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Invalid(e.into())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run_default(),
        Some(Command::Run(a)) => run(a),
        Some(Command::Check(a)) => check(a),
        Some(Command::Inspect(a)) => inspect(a),
        Some(Command::Export(a)) => export(a),
        Some(Command::Mesh(a)) => mesh(a),
        Some(Command::Render(a)) => render(a),
        Some(Command::Bench(b)) => bench(b),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Invalid(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
        Err(Failure::Interrupted) => ExitCode::from(130),
    }
}

fn bench(b: sph_cli::bench::BenchCommand) -> Result<(), Failure> {
    use sph_cli::bench::{BenchCommand, BenchError, accuracy, table2};
    match b {
        BenchCommand::Accuracy(a) => accuracy(&a),
        BenchCommand::Table2(a) => table2(&a),
    }
    .map_err(|e| match e {
        BenchError::Reference { .. } | BenchError::Input { .. } => invalid(e),
        _ => Failure::Run(e.into()),
    })
}

fn run_default() -> Result<(), Failure> {
    let scene = Scene::from_toml_str(sph_cli::DEFAULT_SCENE)
        .context("the built-in dam break scene")
        .map_err(invalid)?;
    println!(
        "running the built-in dam break (scenes/dam_break.toml); `sph --help` shows the commands"
    );
    execute(&scene, Path::new(sph_cli::DEFAULT_OUTPUT), false)
}

fn load(path: &Path, set: &[String]) -> Result<Scene, Failure> {
    Scene::load_with_overrides(path, set)
        .with_context(|| format!("scene {}", path.display()))
        .map_err(invalid)
}

fn run(a: RunArgs) -> Result<(), Failure> {
    let mut set = a.set.clone();
    if let Some(t) = a.end_time {
        set.push(format!("time.end_time={t:?}"));
    }
    if let Some(n) = a.threads {
        if n == 0 {
            return Err(invalid(anyhow!("--threads 0: must be at least 1")));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("--threads")
            .map_err(invalid)?;
    }
    let scene = load(&a.scene, &set)?;
    let output = a
        .output
        .or_else(|| scene.output().path.clone())
        .unwrap_or_else(|| {
            let stem = a
                .scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from(format!("{stem}.mcap"))
        });
    execute(&scene, &output, a.quiet)
}

/// Builds, runs and records a validated scene.
fn execute(scene: &Scene, output: &Path, quiet: bool) -> Result<(), Failure> {
    for w in scene.warnings() {
        eprintln!("warning: {w}");
    }
    // Everything that can reject the input happens before the file is created.
    let mut sim = scene.build().map_err(invalid)?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        if let Err(e) = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)) {
            eprintln!("warning: Ctrl-C will not finish the recording cleanly: {e}");
        }
    }
    let mut sink = McapSink::create(output, scene.toml(), &scene.output().fields)
        .context("cannot create the recording")
        .map_err(invalid)?;

    let bar = progress_bar(scene, quiet);
    let particles = sim.particles().len();
    let t0 = Instant::now();
    let end = scene.end_time();
    let result = runner::run(&mut sim, scene, &mut sink, &stop, &mut |r, frames| {
        bar.set_position((r.time * 1e3) as u64);
        let rate = r.step as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!(
            "t = {:.3}/{end} s | {rate:.0} steps/s | {} particles | {frames} frames",
            r.time,
            r.per_layer[0] + r.per_layer[1]
        ));
    });
    bar.finish_and_clear();
    // Finish the file whatever happened, so it is valid.
    let finished = sink.finish();
    let summary = result
        .context("writing the recording")
        .map_err(Failure::Run)?;
    finished
        .context("finishing the recording")
        .map_err(Failure::Run)?;

    let shown = std::fs::canonicalize(output).unwrap_or_else(|_| output.to_path_buf());
    if !quiet {
        println!("{}", sim.timings().table().trim_end());
        println!("{}", list_builds(&sim, summary.steps));
    }
    println!(
        "wrote {} frames (t = 0 .. {:.4} s, {} steps, {particles} particles at start, {:.1} s wall) to {}",
        summary.frames,
        summary.time,
        summary.steps,
        summary.wall.as_secs_f64(),
        shown.display()
    );
    if let Some(w) = summary.removal_warning() {
        eprintln!("warning: {w}");
    }
    if let (Some(g), Some(c)) = (summary.largest_energy_gain, scene.checks().energy) {
        let tol = 100.0 * c.tolerance;
        if g > 0.0 {
            println!(
                "energy check: the energy rose at most {:.3} % of the start's free energy above its start (tolerance {tol} %)",
                100.0 * g
            );
        } else {
            println!("energy check: the energy never rose above its start (tolerance {tol} %)");
        }
    }
    match summary.outcome {
        Outcome::Completed => Ok(()),
        Outcome::Interrupted => {
            eprintln!(
                "interrupted at t = {:.4} s; the recording is finished and holds every frame so far",
                summary.time
            );
            Err(Failure::Interrupted)
        }
        Outcome::Failed(e) => Err(Failure::Run(anyhow!(
            "the run failed: {e}; the recording holds the {} frames before the failure",
            summary.frames
        ))),
    }
}

/// How often the run built its neighbour lists: a high neighbour-search share in the pass
/// table with many builds points at fast particles against the skin.
fn list_builds(sim: &sph_core::Simulation, steps: u64) -> String {
    let skin = sim.params().neighbor_skin;
    if skin == 0.0 {
        return "neighbour lists: built every step (fluid.neighbor_skin = 0)".into();
    }
    let builds = sim.neighbor_rebuilds();
    let plural = if builds == 1 { "" } else { "s" };
    let per = steps as f64 / builds.max(1) as f64;
    format!(
        "neighbour lists: {builds} build{plural} in {steps} steps, one per {per:.1} steps (Verlet skin {skin} of the support, fluid.neighbor_skin)"
    )
}

fn progress_bar(scene: &Scene, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stdout().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(
        Some((scene.end_time() * 1e3).ceil() as u64),
        ProgressDrawTarget::stdout(),
    );
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{bar:30}] {msg} | ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

fn check(a: CheckArgs) -> Result<(), Failure> {
    let scene = load(&a.scene, &a.set)?;
    let sim = scene.build().map_err(invalid)?;
    let est = scene.estimate();
    let p = scene.params();
    let per_layer = sim.particles().count_per_layer();
    // Exactly what a run executes, from the built simulation.
    let passes = sim.pipeline();
    let layers = sim.layers();
    let min_s = if per_layer[1] > 0 || scene.adaptivity().is_some() {
        layers.spacing[1]
    } else {
        layers.spacing[0]
    };
    let (dt_kind, dt) = match p.time_stepping {
        sph_core::TimeStepping::Fixed(dt) => ("fixed", dt),
        sph_core::TimeStepping::Adaptive { cfl, max_dt } => {
            ("adaptive", p.stable_dt(cfl, min_s, 0.0, 0.0).min(max_dt))
        }
    };
    let cfl_at_rest = dt * p.fluid.speed_of_sound / min_s;
    if a.json {
        let v = serde_json::json!({
            "scene": a.scene,
            "description": scene.description(),
            "particles": { "large": per_layer[0], "small": per_layer[1], "boundary": sim.boundary().len() },
            "regions": scene.fluid().iter().zip(&est.per_region).map(|(r, n)| serde_json::json!({"name": r.name, "estimated": n})).collect::<Vec<_>>(),
            "memory_estimate_bytes": est.bytes,
            "memory_built_bytes": sim.memory_bytes(),
            "dt": { "kind": dt_kind, "first": dt, "cfl_at_rest": cfl_at_rest },
            "speed_of_sound": p.fluid.speed_of_sound,
            "end_time": scene.end_time(),
            "frames": scene.frame_count(),
            "passes": passes,
            "warnings": scene.warnings(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
        return Ok(());
    }
    println!("scene: {}", a.scene.display());
    if let Some(d) = scene.description() {
        println!("  {d}");
    }
    println!(
        "fluid particles: {} (large {}, small {}); boundary particles: {}",
        per_layer[0] + per_layer[1],
        per_layer[0],
        per_layer[1],
        sim.boundary().len()
    );
    for (r, n) in scene.fluid().iter().zip(&est.per_region) {
        println!("  {}: {n}", r.name);
    }
    println!(
        "memory: about {} (estimate {}, after building {})",
        human_bytes(est.bytes.max(sim.memory_bytes() as u64)),
        human_bytes(est.bytes),
        human_bytes(sim.memory_bytes() as u64)
    );
    println!(
        "kernel: {}, support {:.4} m ({} x spacing {} m); speed of sound {:.3} m/s (stiffness {:.4e} Pa)",
        p.kernel,
        layers.support[0],
        p.support_factor,
        p.spacing,
        p.fluid.speed_of_sound,
        p.fluid.stiffness()
    );
    println!(
        "time step: {dt_kind}, first dt = {dt:.4e} s (CFL number at rest {cfl_at_rest:.3}, limit {})",
        p.cfl_limit
    );
    println!(
        "end time {} s at {} frames/s: {} frames",
        scene.end_time(),
        scene.frame_rate(),
        scene.frame_count()
    );
    println!("passes: {}", passes.join(" -> "));
    for w in scene.warnings() {
        println!("warning: {w}");
    }
    println!("ok");
    Ok(())
}

fn inspect(a: InspectArgs) -> Result<(), Failure> {
    let rec = Recording::read_with(&a.file, false)
        .with_context(|| format!("recording {}", a.file.display()))
        .map_err(invalid)?;
    let counts: Vec<usize> = rec.frames.iter().map(|f| f.points).collect();
    let times: Vec<f64> = rec
        .frames
        .iter()
        .map(|f| f.log_time as f64 * 1e-9)
        .collect();
    let range = times.first().zip(times.last());
    let fields = rec
        .frames
        .first()
        .map(|f| f.fields.clone())
        .unwrap_or_default();
    if a.json {
        let v = serde_json::json!({
            "file": a.file,
            "complete": rec.incomplete.is_none(),
            "incomplete": rec.incomplete,
            "version": rec.version(),
            "channels": rec.channels,
            "frames": rec.frames.len(),
            "time_range": range.map(|(a, b)| [*a, *b]),
            "fields": fields,
            "particles_per_frame": counts,
            "scene": rec.scene_toml(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
        return Ok(());
    }
    let size = std::fs::metadata(&a.file).map(|m| m.len()).unwrap_or(0);
    println!(
        "file: {} ({}), written by {}",
        a.file.display(),
        human_bytes(size),
        rec.version().unwrap_or("an unknown program")
    );
    match &rec.incomplete {
        None => println!("status: complete"),
        Some(why) => println!("status: incomplete ({why})"),
    }
    println!("channels:");
    for c in &rec.channels {
        println!(
            "  {:<12} {} ({}), {} messages",
            c.topic, c.schema, c.encoding, c.messages
        );
    }
    match range {
        Some((t0, t1)) => println!("frames: {}, t = {t0} .. {t1} s", rec.frames.len()),
        None => println!("frames: 0"),
    }
    println!("fields: {}", fields.join(", "));
    match (counts.iter().min(), counts.iter().max()) {
        (Some(lo), Some(hi)) if lo == hi => println!("particles per frame: {lo} in every frame"),
        (Some(lo), Some(hi)) => println!(
            "particles per frame: {lo} .. {hi}: {}",
            counts
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        ),
        _ => {}
    }
    if let Some(toml) = rec.scene_toml() {
        println!("scene:");
        for line in toml.lines() {
            println!("  {line}");
        }
    }
    Ok(())
}

fn read_recording(path: &Path) -> Result<Recording, Failure> {
    let rec = Recording::read(path)
        .with_context(|| format!("recording {}", path.display()))
        .map_err(invalid)?;
    if let Some(why) = &rec.incomplete {
        eprintln!(
            "warning: {} is incomplete ({why}); using its {} complete frames",
            path.display(),
            rec.frames.len()
        );
    }
    Ok(rec)
}

fn export(a: ExportArgs) -> Result<(), Failure> {
    let rec = read_recording(&a.file)?;
    let files = sph_cli::export::export(&rec, a.format, &a.output, &a.frames.selection())
        .map_err(invalid)?;
    let frames = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == a.format.name()))
        .count();
    println!(
        "wrote {frames} {} files to {}{}",
        a.format,
        a.output.display(),
        if a.format == Format::Vtk {
            " (and frames.vtk.series, the times for ParaView)"
        } else {
            ""
        }
    );
    Ok(())
}

fn mesh(a: MeshArgs) -> Result<(), Failure> {
    let rec = read_recording(&a.file)?;
    let settings = MeshSettings {
        cube_size: a.cube_size,
        iso: a.iso,
        support: a.support,
    };
    let out =
        sph_cli::mesh::mesh_recording(&rec, &a.frames.selection(), &a.output, a.format, &settings)
            .map_err(invalid)?;
    let triangles: usize = out.iter().map(|(_, t)| t).sum();
    println!(
        "wrote {} {} meshes ({triangles} triangles) to {}",
        out.len(),
        a.format.name(),
        a.output.display()
    );
    Ok(())
}

fn render(a: RenderArgs) -> Result<(), Failure> {
    let rec = read_recording(&a.file)?;
    let scene = sph_cli::mesh::recorded_scene(&rec).map_err(invalid)?;
    let n = rec.frames.len();
    let index = a.frame.unwrap_or(n.saturating_sub(1));
    let frame = rec
        .frames
        .get(index)
        .and_then(sph_cli::export::PointFrame::of)
        .ok_or_else(|| {
            invalid(anyhow!(
                "--frame {index}: the recording has {n} frames (0..{})",
                n.saturating_sub(1)
            ))
        })?;
    let settings = sph_cli::render::RenderSettings {
        width: a.size.0,
        height: a.size.1,
        color_by: a.color_by,
        ..Default::default()
    };
    let img =
        sph_cli::render::render(&frame, &scene, &settings).map_err(|e| invalid(anyhow!(e)))?;
    let file = std::fs::File::create(&a.output)
        .with_context(|| format!("cannot create {}", a.output.display()))
        .map_err(invalid)?;
    img.write_png(std::io::BufWriter::new(file))
        .with_context(|| format!("writing {}", a.output.display()))
        .map_err(Failure::Run)?;
    println!(
        "wrote frame {index} (t = {:.4} s) to {}",
        frame.time,
        a.output.display()
    );
    Ok(())
}
