//! The frame graph: passes declare the planes they read and write; setup → compile → execute.
