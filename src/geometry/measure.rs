//! Measurements of a mesh: bounding box, surface area, volume, centroid.
