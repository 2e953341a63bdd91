//! Readers from JSON values to typed option values, with errors that name the key path, the value and what was expected.

use serde_json::{Map, Value};

use super::suggest::did_you_mean;
use super::Rgb;
use crate::{Error, Result};

/// `"<path>: expected <what>, got <value>"`.
pub(super) fn expected(path: &str, what: &str, got: &Value) -> Error {
    Error::new(format!("{path}: expected {what}, got {}", show(got)))
}

/// A value as the user wrote it (compact JSON), cut short if long.
pub(super) fn show(v: &Value) -> String {
    const MAX: usize = 60;
    let s = v.to_string();
    if s.chars().count() <= MAX {
        s
    } else {
        let cut: String = s.chars().take(MAX).collect();
        format!("{cut}…")
    }
}

/// One level of options: a JSON object whose keys were checked against the
/// valid keys of that level.
pub(super) struct Dict<'a> {
    /// Key path of this level: "" at the top, "ssao", "lights[0]", …
    path: String,
    map: &'a Map<String, Value>,
}

impl<'a> Dict<'a> {
    /// Check every key of `map` against `keys`; an unknown key is an error
    /// with a "did you mean" from `keys`.
    pub fn new(path: &str, map: &'a Map<String, Value>, keys: &[&str]) -> Result<Dict<'a>> {
        let dict = Dict {
            path: path.to_string(),
            map,
        };
        for key in map.keys() {
            if keys.contains(&key.as_str()) {
                continue;
            }
            let full = dict.key_path(key);
            return Err(Error::new(match did_you_mean(key, keys) {
                Some(good) => {
                    format!(
                        "unknown option `{full}`; did you mean `{}`?",
                        dict.key_path(good)
                    )
                }
                None if path.is_empty() => {
                    format!(
                        "unknown option `{full}` (the Config Reference lists the valid options)"
                    )
                }
                None => format!(
                    "unknown option `{full}`; `{path}` takes {}",
                    keys.join(", ")
                ),
            }));
        }
        Ok(dict)
    }

    /// The value of `key`, or `None` when it is absent or null (the default).
    pub fn get(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key).filter(|v| !v.is_null())
    }

    /// The value of `key` even when it is null (absent: `None`).
    pub fn raw(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key)
    }

    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    /// "ssao.samples" for key "samples" of "ssao"; "azimuth" at the top.
    pub fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// If `key` is given (not null), read it into `slot`.
    ///
    /// The reading is called through a pointer wasm-opt cannot see through
    /// (it inlines a function of one caller): inlined, every option's
    /// reader was in one 72 KB function (`Config::parse_json`, 14 KB so)
    /// that wasmi translated on the first call, option given or not, at 7
    /// fuel a byte: bunny first call 29.49 → 29.07 M fuel (render of a
    /// cached model unchanged, 17.84 M).
    pub fn set<T, F: FnOnce(&str, &'a Value) -> Result<T>>(
        &self,
        key: &str,
        slot: &mut T,
        read: F,
    ) -> Result<()> {
        if let Some(v) = self.get(key) {
            let apart: fn(&Self, &str, &mut T, &'a Value, F) -> Result<()> =
                std::hint::black_box(Self::read_into::<T, F>);
            apart(self, key, slot, v, read)?;
        }
        Ok(())
    }

    fn read_into<T, F: FnOnce(&str, &'a Value) -> Result<T>>(
        &self,
        key: &str,
        slot: &mut T,
        v: &'a Value,
        read: F,
    ) -> Result<()> {
        *slot = read(&self.key_path(key), v)?;
        Ok(())
    }
}

pub(super) fn boolean(path: &str, v: &Value) -> Result<bool> {
    v.as_bool()
        .ok_or_else(|| expected(path, "true or false", v))
}

/// The accepted range of a number.
#[derive(Clone, Copy)]
pub(super) enum Num {
    Any,
    /// > 0
    Positive,
    /// >= 0
    NonNegative,
    /// lo..=hi
    Closed(f64, f64),
    /// strictly between lo and hi
    Open(f64, f64),
}

impl Num {
    fn contains(self, x: f64) -> bool {
        match self {
            Num::Any => true,
            Num::Positive => x > 0.0,
            Num::NonNegative => x >= 0.0,
            Num::Closed(lo, hi) => (lo..=hi).contains(&x),
            Num::Open(lo, hi) => x > lo && x < hi,
        }
    }

    fn describe(self) -> String {
        match self {
            Num::Any => "a number".into(),
            Num::Positive => "a number greater than 0".into(),
            Num::NonNegative => "a number of 0 or more".into(),
            Num::Closed(lo, hi) => format!("a number from {lo} to {hi}"),
            Num::Open(lo, hi) => format!("a number greater than {lo} and less than {hi}"),
        }
    }
}

/// A finite number in `range` (JSON integers and floats alike).
pub(super) fn number(path: &str, v: &Value, range: Num) -> Result<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() && range.contains(x) => Ok(x),
        _ => Err(expected(path, &range.describe(), v)),
    }
}

/// [`number`] stored as f32 (shading parameters); must stay finite as f32.
pub(super) fn number32(path: &str, v: &Value, range: Num) -> Result<f32> {
    let x = number(path, v, range)? as f32;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(expected(path, &range.describe(), v))
    }
}

/// An integer in lo..=hi (a float with no fractional part counts: Typst `4.0`).
pub(super) fn integer(path: &str, v: &Value, lo: u32, hi: u32) -> Result<u32> {
    let what = match (lo, hi) {
        (0, u32::MAX) => "a non-negative integer".to_string(),
        (1, u32::MAX) => "a positive integer".to_string(),
        (lo, u32::MAX) => format!("an integer of {lo} or more"),
        (lo, hi) => format!("an integer from {lo} to {hi}"),
    };
    let whole = match v {
        Value::Number(n) => n.as_i64().map(|i| i as f64).or_else(|| n.as_f64()),
        _ => None,
    };
    match whole {
        Some(x) if x.fract() == 0.0 && x >= f64::from(lo) && x <= f64::from(hi) => Ok(x as u32),
        _ => Err(expected(path, &what, v)),
    }
}

/// `[x, y, z]` (or any length N) of finite numbers.
pub(super) fn numbers<const N: usize>(path: &str, v: &Value, what: &str) -> Result<[f64; N]> {
    let items = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| expected(path, what, v))?;
    let mut out = [0.0; N];
    for (k, item) in items.iter().enumerate() {
        out[k] = number(&format!("{path}[{k}]"), item, Num::Any)?;
    }
    Ok(out)
}

pub(super) fn vec3(path: &str, v: &Value) -> Result<[f64; 3]> {
    numbers(path, v, "an array of 3 numbers [x, y, z]")
}

/// A vector that must not be zero (a direction).
pub(super) fn direction(path: &str, v: &Value) -> Result<[f64; 3]> {
    let d = vec3(path, v)?;
    if d.iter().all(|c| *c == 0.0) {
        return Err(expected(path, "a non-zero direction [x, y, z]", v));
    }
    Ok(d)
}

/// A plane [a, b, c, d] whose normal (a, b, c) is not zero.
pub(super) fn plane(path: &str, v: &Value) -> Result<[f64; 4]> {
    let what = "a plane [a, b, c, d] with (a, b, c) not all zero";
    let p = numbers::<4>(path, v, what)?;
    if p[..3].iter().all(|c| *c == 0.0) {
        return Err(expected(path, what, v));
    }
    Ok(p)
}

const COLOR: &str = "a hex colour like \"#f0f0f0\"";

/// A hex colour `#rrggbb` / `#rgb`.
pub(super) fn color(path: &str, v: &Value) -> Result<Rgb> {
    v.as_str()
        .and_then(Rgb::from_hex)
        .ok_or_else(|| expected(path, COLOR, v))
}

/// A hex colour, or `"none"` / `""` for "no colour" (`None`).
pub(super) fn color_or_none(path: &str, v: &Value) -> Result<Option<Rgb>> {
    match v.as_str() {
        Some("" | "none") => Ok(None),
        Some(s) => match Rgb::from_hex(s) {
            Some(c) => Ok(Some(c)),
            None => Err(expected(path, &format!("{COLOR} or none"), v)),
        },
        None => Err(expected(path, &format!("{COLOR} or none"), v)),
    }
}

pub(super) fn string<'a>(path: &str, v: &'a Value) -> Result<&'a str> {
    v.as_str().ok_or_else(|| expected(path, "a string", v))
}

/// One of a fixed set of keywords, with a "did you mean" when misspelt.
pub(super) fn choice<T: Copy>(path: &str, v: &Value, table: &[(&str, T)]) -> Result<T> {
    let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
    let mut listed: Vec<String> = Vec::new();
    for n in &names {
        let quoted = format!("{n:?}");
        if !listed.contains(&quoted) {
            listed.push(quoted);
        }
    }
    let what = format!("one of {}", listed.join(", "));
    let Some(s) = v.as_str() else {
        return Err(expected(path, &what, v));
    };
    if let Some((_, t)) = table.iter().find(|(n, _)| *n == s) {
        return Ok(*t);
    }
    let mut err = expected(path, &what, v);
    if let Some(good) = did_you_mean(s, &names) {
        err = Error::new(format!("{err}; did you mean {good:?}?"));
    }
    Err(err)
}

/// An array of values (a single non-array value counts as a list of one,
/// which is what Typst's `("front")` — no trailing comma — sends).
pub(super) fn list(v: &Value) -> &[Value] {
    match v {
        Value::Array(items) => items,
        one => std::slice::from_ref(one),
    }
}

/// An object, or an error saying what the option takes.
pub(super) fn object<'a>(path: &str, v: &'a Value, what: &str) -> Result<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| expected(path, what, v))
}

/// "a dictionary (samples, radius, bias, strength)"
pub(super) fn dict_of(keys: &[&str]) -> String {
    format!("a dictionary ({})", keys.join(", "))
}

/// The toggle-or-dictionary form: `false` → `None`, `true` → the defaults,
/// `{…}` → the defaults with the given keys read by `read`.
pub(super) fn toggle<'a, T: Default>(
    path: &str,
    v: &'a Value,
    keys: &[&str],
    read: impl FnOnce(&Dict<'a>, &mut T) -> Result<()>,
) -> Result<Option<T>> {
    match v {
        Value::Bool(false) => Ok(None),
        Value::Bool(true) => Ok(Some(T::default())),
        Value::Object(map) => {
            let dict = Dict::new(path, map, keys)?;
            let mut params = T::default();
            read(&dict, &mut params)?;
            Ok(Some(params))
        }
        _ => Err(expected(
            path,
            &format!("true, false or {}", dict_of(keys)),
            v,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn numbers_and_ranges() {
        assert_eq!(number("k", &json!(3), Num::Any), Ok(3.0));
        assert_eq!(number("k", &json!(0.5), Num::Closed(0.0, 1.0)), Ok(0.5));
        assert_eq!(
            number("k", &json!(1.5), Num::Closed(0.0, 1.0))
                .expect_err("must fail")
                .0,
            "k: expected a number from 0 to 1, got 1.5"
        );
        assert_eq!(
            number("k", &json!("3"), Num::Positive)
                .expect_err("must fail")
                .0,
            "k: expected a number greater than 0, got \"3\""
        );
        assert!(
            number32("k", &json!(1e300), Num::Any).is_err(),
            "overflows f32"
        );
    }

    #[test]
    fn integers() {
        assert_eq!(integer("k", &json!(4), 0, 4), Ok(4));
        assert_eq!(integer("k", &json!(4.0), 0, 4), Ok(4));
        assert_eq!(
            integer("k", &json!(2.5), 0, 4).expect_err("must fail").0,
            "k: expected an integer from 0 to 4, got 2.5"
        );
        assert_eq!(
            integer("k", &json!(-3), 1, u32::MAX)
                .expect_err("must fail")
                .0,
            "k: expected a positive integer, got -3"
        );
        assert!(integer("k", &json!(u64::MAX), 0, u32::MAX).is_err());
    }

    #[test]
    fn colours() {
        assert_eq!(color("k", &json!("#fff")), Ok(Rgb::WHITE));
        assert_eq!(color_or_none("k", &json!("none")), Ok(None));
        assert_eq!(color_or_none("k", &json!("")), Ok(None));
        assert_eq!(
            color("k", &json!("#12345")).expect_err("must fail").0,
            "k: expected a hex colour like \"#f0f0f0\", got \"#12345\""
        );
    }

    #[test]
    fn long_values_are_cut() {
        let long = json!(vec![1; 100]);
        assert!(show(&long).ends_with('…'));
        assert!(show(&long).chars().count() <= 61);
    }

    #[test]
    fn choices() {
        let table = [("lines", 1), ("cross", 2)];
        assert_eq!(choice("k", &json!("cross"), &table), Ok(2));
        assert_eq!(
            choice("k", &json!("line"), &table)
                .expect_err("must fail")
                .0,
            "k: expected one of \"lines\", \"cross\", got \"line\"; did you mean \"lines\"?"
        );
    }
}
