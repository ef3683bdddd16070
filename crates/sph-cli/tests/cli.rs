//! Tests of the `sph` binary and the sph-cli library, in one test binary.

// Helpers: the binary, temporary folders, small scenes.
mod util;

// Every file in scenes/ loads and validates; runnable ones build and step.
mod scenes_load;

// Malformed scenes fed to `sph check` and `sph run`, as a new user would write them.
mod bad_input;

// MCAP write → read round trips, truncated and interrupted recordings.
mod recording;

// `sph run`, `sph check`, `sph inspect` end to end.
mod run;

// `sph export`, `sph mesh`, `sph render`: files for ParaView, Blender and image viewers.
mod export;

// `sph bench accuracy --quick`: the physics bounds of the reference cases, and the files.
mod bench;

// `[checks]`: the energy and leaving-domain checks, their defaults and the run summary.
mod checks;

// `[[material]]` tables: validation, the one-material run, material ids in the store.
mod materials;
