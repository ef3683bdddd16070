//! Shared helpers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `sph` binary of this build.
pub fn sph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph"))
}

/// The workspace's `scenes/` folder.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

/// A scene of `scenes/`.
pub fn scene(name: &str) -> PathBuf {
    scenes_dir().join(name)
}

/// Runs a command and returns its output, with stdout and stderr as text.
pub fn output(cmd: &mut Command) -> (Output, String, String) {
    let out = cmd.output().expect("run sph");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, stdout, stderr)
}

/// A small, fast, valid scene: 250 particles in a tank.
pub const SMALL: &str = r#"
description = "small test scene"
seed = 1

[domain]
min = [-0.1, -0.1, -0.1]
max = [0.5, 0.3, 0.5]

[fluid]
spacing = 0.02
speed_of_sound = 20.0

[[fluid.box]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.2]

[[solid.tank]]
min = [0.0, 0.0, 0.0]
max = [0.4, 0.2, 0.4]

[time]
end_time = 0.02
frame_rate = 200
"#;
