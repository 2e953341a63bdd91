// Maquette: render STL, OBJ and PLY models in Typst — the wrapper around maquette.wasm.
//
// Every function takes the model (bytes, or a string read without
// `encoding: none`) and options, as named arguments or one positional
// dictionary (both may be given; named arguments win). Option keys are the
// reference's (`auto_fit`, `light_dir`, ...) and reach the plugin unchanged as
// JSON; `none` means "the default". Only `width` and `height` are looked at
// here: an integer is a size in pixels, a length or ratio (`5cm`, `60%`) is
// the size of the image in the document.

#let _plugin = plugin("maquette.wasm")

// The renderer's pixel size when none is given (the reference's default).
#let _default-pixels = 500

// Typst values the JSON encoder does not know, made into what the reference
// expects: a `color` becomes its hex string.
#let _jsonable(value) = {
  if type(value) == color {
    value.to-hex()
  } else if type(value) == dictionary {
    value.pairs().map(((key, v)) => (key, _jsonable(v))).to-dict()
  } else if type(value) == array {
    value.map(_jsonable)
  } else {
    value
  }
}

// The options of a call: the positional dictionary, if any, then the named
// arguments over it.
#let _options(fname, args) = {
  let pos = args.pos()
  assert(
    pos.len() <= 1,
    message: "maquette: " + fname + " takes the model and at most one dictionary of options, got "
      + str(pos.len()) + " positional arguments after the model",
  )
  let options = if pos.len() == 1 { pos.first() } else { (:) }
  assert(
    type(options) == dictionary,
    message: "maquette: " + fname + ": the options after the model must be a dictionary, got "
      + repr(options),
  )
  options + args.named()
}

// Split the document size off the options: a `width` or `height` that is a
// length, ratio or relative length sizes the image; an integer stays an
// option (the pixel size). Returns (options, image arguments).
#let _split-size(options) = {
  let display = (:)
  for key in ("width", "height") {
    let value = options.at(key, default: none)
    if value == auto {
      let _ = options.remove(key)
    } else if type(value) in (length, ratio, relative) {
      display.insert(key, value)
      let _ = options.remove(key)
    }
  }
  if "width" in display and "height" in display {
    let (w, h) = (display.width, display.height)
    // Two absolute lengths fix the aspect ratio: render at that aspect so the
    // image fills the box; keep the pixel size that was given (or the default).
    if type(w) == length and type(h) == length and w.em == 0 and h.em == 0 and w.abs > 0pt and h.abs > 0pt {
      let px-w = options.at("width", default: none)
      let px-h = options.at("height", default: none)
      if type(px-w) != int and type(px-h) != int {
        options.insert("height", calc.max(1, int(calc.round(_default-pixels * (h.abs / w.abs)))))
      } else if type(px-w) == int and type(px-h) != int {
        options.insert("height", calc.max(1, int(calc.round(px-w * (h.abs / w.abs)))))
      } else if type(px-h) == int and type(px-w) != int {
        options.insert("width", calc.max(1, int(calc.round(px-h * (w.abs / h.abs)))))
      }
    }
    // Never crop the model if the box and the render disagree.
    display.insert("fit", "contain")
  }
  (options, display)
}

// Call a plugin function with the model and the options; the model's source
// (bytes or str) lets the plugin's error say to use `encoding: none`.
#let _call(fn, fname, format, data, options) = {
  let (data, source) = if type(data) == bytes {
    (data, "bytes")
  } else if type(data) == str {
    (bytes(data), "str")
  } else {
    panic(
      "maquette: " + fname + " expects the model as bytes (`read(path, encoding: none)`) or a string, got "
        + str(type(data)),
    )
  }
  fn(bytes(format), data, bytes(json.encode(_jsonable(options), pretty: false)), bytes(source))
}

#let _u32(b, at) = int.from-bytes(b.slice(at, at + 4), endian: "little", signed: false)

#let _render(format, fname, data, args) = {
  let (options, display) = _split-size(_options(fname, args))
  let out = _call(_plugin.render, fname, format, data, options)
  // The answer ends with its tag (see src/plugin.rs): the pixels, width,
  // height and "RGBA", or the SVG text and "SVG ".
  let n = out.len()
  let tag = if n >= 4 { out.slice(n - 4) } else { bytes(()) }
  if tag == bytes("RGBA") and n >= 12 {
    let (w, h) = (_u32(out, n - 12), _u32(out, n - 8))
    image(out.slice(0, n - 12), format: (encoding: "rgba8", width: w, height: h), ..display)
  } else if tag == bytes("SVG ") {
    image(out.slice(0, n - 4), format: "svg", ..display)
  } else {
    panic("maquette: the plugin answered in an unknown layout; maquette.wasm and maquette.typ are from different versions")
  }
}

#let _info(format, fname, data, args) = {
  let (options, _) = _split-size(_options(fname, args))
  json(_call(_plugin.info, fname, format, data, options))
}

/// Render an STL model (ASCII or binary; read it with `encoding: none`).
#let render-stl(data, ..args) = _render("stl", "render-stl", data, args)

/// Render an OBJ model (groups, `usemtl` names and vertex colours are kept).
#let render-obj(data, ..args) = _render("obj", "render-obj", data, args)

/// Render a PLY model (ASCII or binary; read it with `encoding: none`).
#let render-ply(data, ..args) = _render("ply", "render-ply", data, args)

/// The STL model's info: counts, bounding box, measurements, resolved camera.
#let get-stl-info(data, ..args) = _info("stl", "get-stl-info", data, args)

/// The OBJ model's info: counts, bounding box, measurements, resolved camera.
#let get-obj-info(data, ..args) = _info("obj", "get-obj-info", data, args)

/// The PLY model's info: counts, bounding box, measurements, resolved camera.
#let get-ply-info(data, ..args) = _info("ply", "get-ply-info", data, args)
