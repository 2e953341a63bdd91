//! Runs the built Typst plugin in wasmi (the engine Typst uses), counting fuel.
