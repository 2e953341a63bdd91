"""Times real Typst compiles of documents with Maquette renders, each in a fresh process.

    python3 bench/typst_compile.py [--runs N] [--compare OLD.wasm] [--only TEXT]

What an author waits for: the PyPI `typst` module (the Typst compiler, which
runs the plugin in wasmi) compiles a one-page PDF that renders the bunny
(PNG, default look), the bunny as SVG, or nothing (the empty page every
figure is measured against). Typst caches plugin calls per process, so
every compile gets a new process; the time is taken inside it, around
`typst.compile` only (Python start-up and the import are excluded). Prints
the median and the spread of N runs (default 7), and the median over the
empty page. `--compare` times every document with another build of the
plugin too (say `git show f04c0ed:typst/maquette.wasm > old.wasm`),
interleaved with this one's, and adds its median. `--only` times the
documents whose name contains TEXT (and the empty page). A measurement,
not a test.
"""

import argparse
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parent.parent
MODELS = REPO.parent / "shared" / "models"

DOCS = {
    "empty page": "Empty.\n",
    "bunny PNG 500² (default)": '#render-obj(read("data/bunny.obj"), up: (0, 1, 0))\n',
    "bunny SVG": '#render-obj(read("data/bunny.obj"), up: (0, 1, 0), format: "svg")\n',
    # The reference's slowest examples, verbatim (see tests/typst): strokes,
    # group opacity and 4 × 4 samples; lines over the solid; x-ray.
    "crankshaft per-group (reference)": '#let crankshaft = read("data/crankshaft.obj")\n'
    '#render-obj(crankshaft, camera: (-100, -100, 500), up: (0, -1, 0), zoom: 1.25, pan: (0, 0.08),'
    ' color: "#777777", antialias: 4, highlight: ('
    'Model__Crankshaft: (color: "#cc0000", stroke: "#ffffff", stroke_width: 0.5),'
    ' Model__Piston_A: (color: "#88ccff", opacity: 0.3),'
    ' Model__Piston_C: (color: "#88ccff", opacity: 0.3),'
    ' Model__Piston_D: (color: "#88ccff", opacity: 0.3)))\n',
    "teapot solid+wireframe (reference)": '#let teapot = read("data/teapot.obj")\n'
    '#render-obj(teapot, up: (0, 1, 0), distance: 8, antialias: 4, mode: "solid+wireframe",'
    ' wireframe: (width: 0.3), width: 80%, zoom: 1.2)\n',
    "skull x-ray (reference)": '#let skull-brain = read("data/brain_skull.obj")\n'
    '#render-obj(skull-brain, azimuth: 270, up: (0,1,0), distance: 200,'
    ' highlight: ("Skull": (color: "#e8e8e8"), "Brain": (color: "#ee69b4")),'
    ' xray_opacity: 0.3, mode: "x-ray")\n',
    "bunny close-up, sss (reference)": '#render-obj(read("data/bunny.obj"), up: (0, 1, 0),'
    ' azimuth: 180, distance: 0.25, lights: ((type: "positional", vector: (-0.1, 0.14, -0.04),'
    ' color: "#ff0000", intensity: 3.0),), sss: (intensity: 4, power: 3.5, distortion: 0.2))\n',
    # The reference's "Shading Models" close-up in the other models.
    **{
        f"bunny close-up, shading {m}": '#render-obj(read("data/bunny.obj"), up: (0, 1, 0),'
        f' azimuth: 180, distance: 0.25, shading: "{m}")\n'
        for m in ("gooch", "cel", "normal")
    },
}

# Runs in the child: install the package, compile once, print the seconds.
CHILD = r"""
import pathlib, shutil, sys, time, tomllib
import typst
repo, doc, packages = map(pathlib.Path, sys.argv[1:4])
manifest = tomllib.loads((repo / "typst" / "typst.toml").read_text())["package"]
package = packages / "preview" / manifest["name"] / manifest["version"]
shutil.copytree(repo / "typst", package)
if len(sys.argv) > 4:
    shutil.copyfile(sys.argv[4], package / "maquette.wasm")
t = time.perf_counter()
typst.compile(str(doc), output=str(doc.with_suffix(".pdf")), format="pdf", root=str(doc.parent), package_path=str(packages))
print(time.perf_counter() - t)
"""


def time_once(body: str, plugin: "str | None" = None) -> float:
    with tempfile.TemporaryDirectory(prefix="maquette-bench-") as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "data").symlink_to(MODELS, target_is_directory=True)
        doc = tmp / "doc.typ"
        doc.write_text('#import "@preview/maquette:0.2.0": *\n' + body)
        packages = tmp / "packages"
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(REPO), str(doc), str(packages)] + ([plugin] if plugin else []),
            capture_output=True,
            text=True,
            check=True,
        )
        return float(out.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--compare", metavar="OLD.wasm", help="also time this build of the plugin")
    parser.add_argument("--only", metavar="TEXT", help="only the documents whose name contains TEXT")
    args = parser.parse_args()
    import typst  # noqa: F401  (fail early if the module is missing)

    plugins = [None] + ([str(pathlib.Path(args.compare).resolve())] if args.compare else [])
    docs = {n: b for n, b in DOCS.items() if n == "empty page" or args.only is None or args.only in n}
    times = {(name, p): [] for name in docs for p in plugins}
    # Interleaved, so a change in the machine's load touches every row alike.
    for _ in range(args.runs):
        for name, body in docs.items():
            for p in plugins:
                times[name, p].append(time_once(body, p) * 1000)
    empty = statistics.median(times["empty page", None])
    print(f"Typst {getattr(typst, '__version__', '?')}, {args.runs} fresh processes per document\n")
    head = "| document | median ms | min–max ms | over the empty page, ms |"
    rule = "|---|---:|---:|---:|"
    if args.compare:
        head += f" {pathlib.Path(args.compare).name}: median ms |"
        rule += "---:|"
    print(head)
    print(rule)
    for name in docs:
        ts = times[name, None]
        med = statistics.median(ts)
        over = "—" if name == "empty page" else f"{med - empty:+.0f}"
        row = f"| {name} | {med:.0f} | {min(ts):.0f}–{max(ts):.0f} | {over} |"
        if args.compare:
            row += f" {statistics.median(times[name, plugins[1]]):.0f} |"
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
