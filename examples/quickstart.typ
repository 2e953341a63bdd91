// The reference's Quickstart: import a render function, read a model, call it.
// `data` is a link to ../shared/models; compile with `bash scripts/build.sh`.
#import "@preview/maquette:0.2.0": render-stl

#let cube = read("data/cube.stl", encoding: none)
#render-stl(cube)
