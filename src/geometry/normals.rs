//! Vertex normals: angle-weighted, split at a crease angle.
