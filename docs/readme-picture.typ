// The picture at the top of the README: `python3 scripts/typst_compile.py docs/readme-picture.typ -o docs/readme-picture.png`.
#import "@preview/maquette:0.2.0": render-obj, render-ply, render-stl
#set page(width: auto, height: auto, margin: 0pt, fill: none)

#let bunny = read("data/bunny.obj")
#let teapot = read("data/teapot.obj")
#let rubi = read("data/rubi_blender.ply", encoding: none)
#let colored = read("data/colored_cube.stl", encoding: none)
#let cell = (width: 300, height: 300, background: none, antialias: 2)

#stack(dir: ltr,
  render-obj(bunny, cell, up: (0, 1, 0), azimuth: 180, distance: 0.25, specular: 0.4),
  render-obj(teapot, cell, up: (0, 1, 0), azimuth: 30, elevation: 20, color: "#cc6644"),
  render-ply(rubi, cell, azimuth: 45, elevation: 25, distance: 8.7),
  render-stl(colored, cell, projection: "isometric", zoom: 0.8),
)
