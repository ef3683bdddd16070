//! Passes the salva3d-f64 version resolved in Cargo.lock to the program as
//! `SALVA_VERSION`, so the output line names the version actually built.

fn main() {
    println!("cargo:rerun-if-changed=Cargo.lock");
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    let mut version = "unknown".to_string();
    let mut in_salva = false;
    for line in lock.lines() {
        let line = line.trim();
        if line == "[[package]]" {
            in_salva = false;
        } else if line == "name = \"salva3d-f64\"" {
            in_salva = true;
        } else if in_salva {
            if let Some(v) = line.strip_prefix("version = \"") {
                version = v.trim_end_matches('"').to_string();
                break;
            }
        }
    }
    println!("cargo:rustc-env=SALVA_VERSION={version}");
}
