"""Regenerate xacro/ and urdf/ from the catalog (committed; tests fail when stale).

Usage: python scripts/generate_models.py [--check]
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from robokin import catalog
from robokin.description import MACROS_FILE, urdf_from_xacro_file, write_atomic, xacro_from_table

ROOT = Path(__file__).resolve().parents[1]


def expected_files() -> dict[Path, str]:
    """Every generated file and its content."""
    files = {ROOT / "xacro" / MACROS_FILE.name: MACROS_FILE.read_text()}
    for name in catalog.names():
        table = catalog.load_table(name)
        files[ROOT / "xacro" / f"{name}.urdf.xacro"] = xacro_from_table(
            table, include=MACROS_FILE.name
        )
    return files


def urdf_of(xacro_path: Path) -> str:
    """The URDF text for a committed xacro file, processed from its folder."""
    text = urdf_from_xacro_file(xacro_path)
    # the xacro banner names the absolute input path; keep the committed file machine-independent
    return text.replace(str(xacro_path.resolve()), f"xacro/{xacro_path.name}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--check", action="store_true", help="only report stale files")
    args = parser.parse_args(argv)
    stale = []
    files = expected_files()
    for path, text in files.items():
        if not path.exists() or path.read_text() != text:
            stale.append(path)
            if not args.check:
                path.parent.mkdir(parents=True, exist_ok=True)
                write_atomic(path, text)
    for name in catalog.names():
        path = ROOT / "urdf" / f"{name}.urdf"
        xacro_path = ROOT / "xacro" / f"{name}.urdf.xacro"
        if args.check and stale:
            break
        text = urdf_of(xacro_path)
        if not path.exists() or path.read_text() != text:
            stale.append(path)
            if not args.check:
                path.parent.mkdir(parents=True, exist_ok=True)
                write_atomic(path, text)
    known = {p.name for p in files} | {f"{n}.urdf" for n in catalog.names()}
    for folder in (ROOT / "xacro", ROOT / "urdf"):
        for extra in folder.glob("*"):
            if extra.name not in known:
                stale.append(extra)
                if not args.check:
                    extra.unlink() if extra.is_file() else shutil.rmtree(extra)
    for path in stale:
        print(("stale: " if args.check else "wrote: ") + str(path.relative_to(ROOT)))
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
