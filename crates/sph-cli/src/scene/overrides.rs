//! `--set key.path=value`: edits of the TOML tree before it is deserialised, so an override
//! goes through exactly the same checks as the file.

use super::SceneError;

/// Applies one `key.path=value` to `root` (the scene's top-level table).
///
/// The value is read as a TOML value (`0.004`, `true`, `[0, 0, -9.81]`, `"wendland_c2"`); a
/// value that is not valid TOML is taken as a string, so `--set fluid.kernel=wendland_c2`
/// works without quotes. A numeric path segment indexes an array of tables
/// (`fluid.box.0.velocity`). An empty value (`fluid.speed_of_sound=`) removes the key.
/// Missing tables are created; a key the format does not have is
/// then reported by the usual unknown-key check.
pub fn apply(root: &mut toml::Value, arg: &str) -> Result<(), SceneError> {
    let err = |reason: String| SceneError::Override {
        arg: arg.to_string(),
        reason,
    };
    let (path, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected key.path=value".into()))?;
    let path = path.trim();
    let keys: Vec<&str> = path.split('.').map(str::trim).collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(err(format!(
            "`{path}` is not a key path like fluid.spacing"
        )));
    }
    let raw = raw.trim();
    let (last, parents) = keys.split_last().expect("split yields at least one key");
    let mut node: &mut toml::Value = root;
    let mut walked = String::new();
    for key in parents {
        node = step(node, key, &walked).map_err(&err)?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(key);
    }
    match node {
        // An empty value removes the key, so the file's value gives way to the default.
        toml::Value::Table(t) if raw.is_empty() => {
            t.remove(*last);
            Ok(())
        }
        toml::Value::Table(t) => {
            t.insert(last.to_string(), parse_value(raw));
            Ok(())
        }
        toml::Value::Array(a) => {
            let i = index(last, a.len()).map_err(&err)?;
            a[i] = parse_value(raw);
            Ok(())
        }
        other => Err(err(format!(
            "`{walked}` is a {}, not a table",
            other.type_str()
        ))),
    }
}

fn step<'a>(
    node: &'a mut toml::Value,
    key: &str,
    walked: &str,
) -> Result<&'a mut toml::Value, String> {
    match node {
        toml::Value::Table(t) => Ok(t
            .entry(key.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))),
        toml::Value::Array(a) => {
            let i = index(key, a.len())?;
            Ok(&mut a[i])
        }
        other => Err(format!("`{walked}` is a {}, not a table", other.type_str())),
    }
}

fn index(key: &str, len: usize) -> Result<usize, String> {
    match key.parse::<usize>() {
        Ok(i) if i < len => Ok(i),
        Ok(i) => Err(format!("index {i} is past the end of an array of {len}")),
        Err(_) => Err(format!("`{key}` must be an array index (0, 1, ...)")),
    }
}

fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}
