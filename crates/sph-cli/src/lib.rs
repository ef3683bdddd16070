//! # sph-cli
//!
//! The library behind the `sph` command, for apps that load the same scenes:
//!
//! - [`scene`]: TOML scene files → raw [`scene::SceneFile`] → validated [`scene::Scene`] →
//!   [`sph_core::Simulation`]. Every error names the key, the value and the allowed range.
//! - [`recording`]: MCAP recordings that Foxglove opens: [`recording::McapSink`] streams
//!   `foxglove.PointCloud` frames and JSON stats, [`recording::Recording`] reads them back.
//! - [`runner`]: the step loop that writes one frame every `1/frame_rate` simulated seconds
//!   and stops cleanly on instability or interruption.
//! - [`export`]: recordings → VTK, PLY and CSV files, one per frame (ParaView, Blender).
//! - [`mesh`]: free-surface meshes of recorded frames by `splashsurf_lib`, as OBJ or PLY.
//! - [`render`]: a quick PNG of a frame, coloured by a field, with a legend.
//! - [`bench`](mod@bench): `sph bench`: error against wall time on the reference cases, and the paper's
//!   Table 2 on our code.

#![warn(missing_docs)]

pub mod bench;
pub mod export;
pub mod mesh;
pub mod recording;
pub mod render;
pub mod runner;
pub mod scene;

/// The program version stored in recordings.
pub const VERSION: &str = concat!("sph ", env!("CARGO_PKG_VERSION"));

/// The default scene (`scenes/dam_break.toml`), run by `sph` without arguments.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/dam_break.toml");

/// The output file of the default scene.
pub const DEFAULT_OUTPUT: &str = "dam_break.mcap";
