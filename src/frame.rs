//! The one wiring file: turns a config and a scene into the pass graph.
