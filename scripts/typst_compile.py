"""Compiles a Typst document against this checkout's typst/ package, served from a temporary package directory.

    python3 scripts/typst_compile.py DOC.typ -o OUT.{pdf,png,svg} [--root DIR] [--ppi N]

`#import "@preview/maquette:0.2.0": ...` then resolves to a copy of typst/
(the version is read from typst/typst.toml), exactly as an installed package
would. On a compile error the message goes to stderr and the exit code is 1.
Used by scripts/build.sh and by the integration tests in tests/typst/.
"""

import argparse
import pathlib
import shutil
import sys
import tempfile
import tomllib

REPO = pathlib.Path(__file__).resolve().parent.parent


def install_package(package: pathlib.Path, packages_root: pathlib.Path) -> pathlib.Path:
    """Copy the package folder to packages_root/{namespace}/{name}/{version}/."""
    manifest = tomllib.loads((package / "typst.toml").read_text())["package"]
    dest = packages_root / "preview" / manifest["name"] / manifest["version"]
    shutil.copytree(package, dest)
    return dest


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input", type=pathlib.Path)
    parser.add_argument("-o", "--output", type=pathlib.Path, required=True)
    parser.add_argument("--root", type=pathlib.Path, help="the document's root (default: its folder)")
    parser.add_argument("--ppi", type=float, help="pixels per inch of PNG output")
    parser.add_argument("--package", type=pathlib.Path, default=REPO / "typst", help="the package folder")
    args = parser.parse_args()

    import typst

    output_format = args.output.suffix.lstrip(".")
    root = args.root or args.input.resolve().parent
    with tempfile.TemporaryDirectory(prefix="maquette-packages-") as packages:
        install_package(args.package, pathlib.Path(packages))
        try:
            typst.compile(
                str(args.input),
                output=str(args.output),
                format=output_format,
                ppi=args.ppi,
                root=str(root),
                package_path=packages,
            )
        except typst.TypstError as err:
            print(f"error: {err.message}", file=sys.stderr)
            for hint in getattr(err, "hints", None) or []:
                print(f"hint: {hint}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
