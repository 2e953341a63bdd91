//! The render passes, one module per pass; each has an `add` that declares it on the graph.
