//! `sph bench`: accuracy against wall time on the reference cases ([`accuracy`](mod@accuracy), plotted by
//! [`plot`]) and the paper's Table 2 on our code ([`table2`](mod@table2)). The subcommand's arguments
//! live here; `main.rs` only dispatches.

pub mod accuracy;
pub mod plot;
pub mod table2;

use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Why a benchmark stopped.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A reference table could not be read or lacks a column.
    #[error("reference data {path}: {why} (pass --refdata DIR, the folder of shared/refdata)")]
    Reference {
        /// File or case.
        path: String,
        /// What went wrong.
        why: String,
    },
    /// A run failed: a detected instability, or an invalid adaptivity configuration.
    #[error("configuration '{configuration}' failed: {error}")]
    Unstable {
        /// The configuration's name.
        configuration: String,
        /// The solver's error.
        error: String,
    },
    /// An input file (a CSV to replot) could not be used.
    #[error("{path}: {why}")]
    Input {
        /// The file.
        path: String,
        /// What is wrong with it.
        why: String,
    },
    /// Writing the results failed.
    #[error("writing {path}: {why}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        why: String,
    },
}

/// `sph bench ...`
#[derive(Subcommand)]
pub enum BenchCommand {
    /// Error against wall time on the reference cases: a CSV and a log-log plot (PNG, SVG).
    Accuracy(AccuracyArgs),
    /// The paper's Table 2 (ms per step of each adaptive pass) at 16k and 120k particles.
    Table2(Table2Args),
}

/// `sph bench accuracy`
#[derive(Args)]
pub struct AccuracyArgs {
    /// The CI subset: one resolution per case (a few minutes on 2 cores).
    #[arg(long)]
    pub quick: bool,
    /// Output folder for accuracy.csv, accuracy.svg and accuracy.png.
    #[arg(long, default_value = "bench-results")]
    pub out: PathBuf,
    /// Folder of the reference tables (default: shared/refdata beside the checkout).
    #[arg(long)]
    pub refdata: Option<PathBuf>,
    /// Run nothing: redraw accuracy.svg and accuracy.png in --out from this accuracy.csv.
    #[arg(long, value_name = "CSV", conflicts_with = "quick")]
    pub replot: Option<PathBuf>,
}

/// `sph bench table2`
#[derive(Args)]
pub struct Table2Args {
    /// 16k particles only, 5 timed steps.
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Also 960k particles (slow; report only).
    #[arg(long)]
    pub full: bool,
    /// Timed steps per run (after 3 warm-up steps).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Interleaved repeats of every run; the table shows the fastest of each column.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    pub repeat: u64,
    /// Verlet skin of the neighbour lists, a fraction of the support (default: the solver's,
    /// 0.1; 0 builds the lists every step). In the few steps timed from rest the lists of a
    /// skin are rarely rebuilt.
    #[arg(long)]
    pub neighbor_skin: Option<f64>,
    /// The adaptive step evaluates the criteria and refines every this many steps
    /// (`adaptivity.interval`; default: the library's). The timed steps are rounded up to a
    /// multiple of it, so every column is a mean over whole intervals.
    #[arg(long, default_value_t = sph_wavelet::AdaptivityConfig::default().interval,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub interval: u32,
}

/// Runs `sph bench accuracy`: prints each row as it is measured, then writes the files.
pub fn accuracy(a: &AccuracyArgs) -> Result<(), BenchError> {
    if let Some(csv) = &a.replot {
        let bad = |why: String| BenchError::Input {
            path: csv.display().to_string(),
            why,
        };
        let text = std::fs::read_to_string(csv).map_err(|e| bad(e.to_string()))?;
        let points = accuracy::points_from_csv(&text).map_err(bad)?;
        return write_plots(&a.out, &points, &plot_title(false));
    }
    let dir = a
        .refdata
        .clone()
        .unwrap_or_else(|| PathBuf::from(sph_core::cases::REFDATA_DIR));
    let refs = accuracy::References::load(&dir)?;
    let configs = accuracy::matrix(a.quick);
    println!(
        "{} configurations, {} rayon threads, f64 (the only precision)",
        configs.len(),
        rayon::current_num_threads()
    );
    let rows = accuracy::run_matrix(&configs, &refs, |r| {
        println!(
            "{:<55} {:>7} particles {:>6} steps {:>8.2} s  error {:.4}",
            r.config.name(),
            r.particles,
            r.steps,
            r.wall_s,
            r.error
        )
    })?;
    write_results(&a.out, &rows, a.quick)
}

/// The plot's title.
fn plot_title(quick: bool) -> String {
    format!(
        "sph bench accuracy{}: error against wall time ({} threads, f64)",
        if quick { " --quick" } else { "" },
        rayon::current_num_threads()
    )
}

/// Writes `bytes` to `out/name`, creating `out`.
fn write_file(out: &std::path::Path, name: &str, bytes: &[u8]) -> Result<(), BenchError> {
    let fail = |path: &std::path::Path, e: std::io::Error| BenchError::Write {
        path: path.display().to_string(),
        why: e.to_string(),
    };
    std::fs::create_dir_all(out).map_err(|e| fail(out, e))?;
    let path = out.join(name);
    std::fs::write(&path, bytes).map_err(|e| fail(&path, e))
}

/// Writes accuracy.svg and accuracy.png into `out`.
fn write_plots(
    out: &std::path::Path,
    points: &[plot::Point],
    title: &str,
) -> Result<(), BenchError> {
    let plot_err = |why: String| BenchError::Write {
        path: out.join("accuracy.*").display().to_string(),
        why,
    };
    write_file(
        out,
        "accuracy.svg",
        plot::svg(points, title).map_err(plot_err)?.as_bytes(),
    )?;
    write_file(
        out,
        "accuracy.png",
        &plot::png(points, title).map_err(plot_err)?,
    )?;
    println!("wrote {}/accuracy.{{svg,png}}", out.display());
    Ok(())
}

/// Writes accuracy.csv, accuracy.svg and accuracy.png into `out`.
pub fn write_results(
    out: &std::path::Path,
    rows: &[accuracy::Row],
    quick: bool,
) -> Result<(), BenchError> {
    write_file(out, "accuracy.csv", accuracy::csv(rows).as_bytes())?;
    println!("wrote {}/accuracy.csv", out.display());
    write_plots(out, &accuracy::points(rows), &plot_title(quick))
}

/// Runs `sph bench table2` and prints the markdown table.
pub fn table2(a: &Table2Args) -> Result<(), BenchError> {
    let mut sizes = vec![16_000];
    if !a.quick {
        sizes.push(120_000);
    }
    if a.full {
        sizes.push(960_000);
    }
    let steps = if a.quick { 5 } else { a.steps as usize }.next_multiple_of(a.interval as usize);
    let mut runs: Vec<table2::Timing> = Vec::new();
    // Repeats interleaved, so slow phases of other load hit every configuration alike.
    for _ in 0..a.repeat {
        for &n in &sizes {
            for threads in [1, 2] {
                let t = table2::measure(n, threads, 3, steps, a.neighbor_skin, a.interval)
                    .map_err(|e| BenchError::Unstable {
                        configuration: format!("table2 {n} particles, {threads} threads"),
                        error: e,
                    })?;
                eprintln!("{t:?}");
                runs.push(t);
            }
        }
    }
    let mut rows = Vec::new();
    for &n in &sizes {
        for threads in [1, 2] {
            let same: Vec<_> = runs
                .iter()
                .copied()
                .filter(|t| t.threads == threads && t.particles.abs_diff(n) < n / 10)
                .collect();
            rows.extend(table2::fastest(&same));
        }
    }
    println!("{}", table2::markdown(&rows));
    Ok(())
}
