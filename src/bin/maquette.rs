//! The `maquette` command-line tool.
fn main() {}
