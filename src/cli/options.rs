//! The inputs of a rendering command: the model file, and the options from `-c` and `--set`.

use serde_json::{Map, Value};

use maquette::geometry::Mesh;
use maquette::{Error, ModelFormat};

use super::args::{usage, Common, Failure};

/// The options object: the `-c` file's, then every `--set` over it, in order.
/// Keys are not checked here: the config parser names unknown ones.
pub fn options(common: &Common) -> Result<Map<String, Value>, Failure> {
    let mut options = match &common.config_file {
        None => Map::new(),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|err| Error::new(format!("cannot read the config file {path}: {err}")))?;
            match serde_json::from_str::<Value>(&text) {
                Ok(Value::Object(map)) => map,
                Ok(other) => {
                    return Err(Error::new(format!(
                        "{path}: the config must be a JSON object of options, got {}",
                        kind(&other)
                    ))
                    .into())
                }
                Err(err) => return Err(Error::new(format!("{path}: invalid JSON: {err}")).into()),
            }
        }
    };
    for set in &common.sets {
        let Some((key, text)) = set.split_once('=') else {
            usage!("--set expects KEY=VALUE, got {set:?}");
        };
        let path: Vec<&str> = key.split('.').collect();
        if path.iter().any(|part| part.trim().is_empty()) {
            usage!("--set {set:?}: the key must be a name or dotted names like ssao.samples");
        }
        set_path(&mut options, &path, parse_value(text));
    }
    Ok(options)
}

/// A `--set` value: JSON when it parses (numbers, booleans, arrays, objects,
/// `null`), otherwise the text as a string (`aces`, `#ff0000`).
pub fn parse_value(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|_| Value::String(text.to_string()))
}

/// Set `path` (`["ssao", "samples"]`) in `map`, making the dictionaries on
/// the way; a non-dictionary value on the way (`ssao: true`) is replaced.
fn set_path(map: &mut Map<String, Value>, path: &[&str], value: Value) {
    match path {
        [] => {}
        [last] => {
            map.insert(last.to_string(), value);
        }
        [first, rest @ ..] => {
            let entry = map
                .entry(first.to_string())
                .or_insert_with(|| Value::Object(Map::new()));
            if !entry.is_object() {
                *entry = Value::Object(Map::new());
            }
            if let Value::Object(inner) = entry {
                set_path(inner, rest, value);
            }
        }
    }
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Read and parse a model; the format comes from the file's extension.
pub fn load_model(path: &str) -> Result<Mesh, Error> {
    let format = ModelFormat::from_path(path).ok_or_else(|| {
        Error::new(format!(
            "{path}: cannot tell the model format from the file name: expected .stl, .obj or .ply"
        ))
    })?;
    let bytes =
        std::fs::read(path).map_err(|err| Error::new(format!("cannot read {path}: {err}")))?;
    maquette::io::load(format, &bytes).map_err(|err| err.context(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_parse_json_or_fall_back_to_strings_and_nest_dotted_keys() {
        let common = Common {
            sets: [
                "width=64",
                "up=[0,1,0]",
                "tone_mapping=aces",
                "ssao=true",
                "ssao.samples=8",
                "background=null",
            ]
            .map(String::from)
            .to_vec(),
            ..Common::default()
        };
        let Ok(map) = options(&common) else {
            panic!("options failed")
        };
        assert_eq!(
            Value::Object(map),
            serde_json::json!({
                "width": 64, "up": [0, 1, 0], "tone_mapping": "aces",
                "ssao": {"samples": 8}, "background": null
            })
        );
    }
}
