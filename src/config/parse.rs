//! Parsing the options object into a [`Config`](super::Config).
use super::Config;

pub fn parse_config(text: &str) -> crate::Result<Config> {
    let _ = text;
    Ok(Config::default())
}
