//! The `get-*-info` dictionary: model metadata, measurements and the resolved camera.
