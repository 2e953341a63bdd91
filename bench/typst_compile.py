"""Times real Typst compiles of documents with Maquette renders, each in a fresh process.

    python3 bench/typst_compile.py [--runs N]

What an author waits for: the PyPI `typst` module (the Typst compiler, which
runs the plugin in wasmi) compiles a one-page PDF that renders the bunny
(PNG, default look), the bunny as SVG, or nothing (the empty page every
figure is measured against). Typst caches plugin calls per process, so
every compile gets a new process; the time is taken inside it, around
`typst.compile` only (Python start-up and the import are excluded). Prints
the median and the spread of N runs (default 7), and the median over the
empty page. A measurement, not a test.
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
}

# Runs in the child: install the package, compile once, print the seconds.
CHILD = r"""
import pathlib, shutil, sys, time, tomllib
import typst
repo, doc, packages = map(pathlib.Path, sys.argv[1:4])
manifest = tomllib.loads((repo / "typst" / "typst.toml").read_text())["package"]
shutil.copytree(repo / "typst", packages / "preview" / manifest["name"] / manifest["version"])
t = time.perf_counter()
typst.compile(str(doc), output=str(doc.with_suffix(".pdf")), format="pdf", root=str(doc.parent), package_path=str(packages))
print(time.perf_counter() - t)
"""


def time_once(body: str) -> float:
    with tempfile.TemporaryDirectory(prefix="maquette-bench-") as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "data").symlink_to(MODELS, target_is_directory=True)
        doc = tmp / "doc.typ"
        doc.write_text('#import "@preview/maquette:0.2.0": *\n' + body)
        packages = tmp / "packages"
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(REPO), str(doc), str(packages)],
            capture_output=True,
            text=True,
            check=True,
        )
        return float(out.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    import typst  # noqa: F401  (fail early if the module is missing)

    times = {name: [] for name in DOCS}
    # Interleaved, so a change in the machine's load touches every row alike.
    for _ in range(args.runs):
        for name, body in DOCS.items():
            times[name].append(time_once(body) * 1000)
    empty = statistics.median(times["empty page"])
    print(f"Typst {getattr(typst, '__version__', '?')}, {args.runs} fresh processes per document\n")
    print("| document | median ms | min–max ms | over the empty page, ms |")
    print("|---|---:|---:|---:|")
    for name, ts in times.items():
        med = statistics.median(ts)
        over = "—" if name == "empty page" else f"{med - empty:+.0f}"
        print(f"| {name} | {med:.0f} | {min(ts):.0f}–{max(ts):.0f} | {over} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
