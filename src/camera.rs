//! The camera: resolving position, framing and projection from the config.
