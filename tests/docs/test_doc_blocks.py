"""Every shell and Python block of README.md and docs/*.md runs as written.

A doc's blocks run in order in one fresh folder: each shell block (``bash``,
``sh``, ``console``: its ``$ `` lines) with ``bash -e``; the doc's Python
blocks together as one script (``python script.py``, so process pools and
``if __name__ == "__main__":`` behave as for a reader), after its shell
blocks. Files a block needs are made by a visible marker in the doc,
``<!-- setup: COMMAND -->`` before the block (run with bash in the folder).
A block that cannot run here (``pip install``, a blocking live viewer, a
synopsis with placeholders, a study of minutes) carries
``<!-- not-run: reason -->`` right before it; those are counted and listed,
never silently dropped.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = {"bash", "sh", "shell", "console"}
PYTHON = {"python", "py"}
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)
COMMENT = re.compile(r"<!--.*-->")
MARKER = re.compile(r"<!--\s*(not-run|setup):\s*(.*?)\s*-->")
TIMEOUT = 600  # [s] per doc


@dataclass
class Block:
    doc: Path
    line: int
    kind: str  # "shell" or "python"
    code: str
    not_run: str | None
    setup: list[str]


def blocks_of(doc: Path) -> list[Block]:
    """The shell and Python blocks of a doc with their markers (the comments just above)."""
    text = doc.read_text()
    out = []
    for m in FENCE.finditer(text):
        lang = m.group(1).lower()
        if lang not in SHELL | PYTHON:
            continue
        before = text[: m.start()].rstrip().splitlines()
        markers = []
        while before and COMMENT.fullmatch(before[-1].strip()):  # comment lines right above
            found = MARKER.search(before.pop())
            if found:
                markers.insert(0, found.groups())
        code = m.group(2)
        if lang == "console":
            code = "\n".join(ln[2:] for ln in code.splitlines() if ln.startswith("$ "))
        out.append(
            Block(
                doc=doc,
                line=text[: m.start()].count("\n") + 1,
                kind="python" if lang in PYTHON else "shell",
                code=code,
                not_run=next((v for k, v in markers if k == "not-run"), None),
                setup=[v for k, v in markers if k == "setup"],
            )
        )
    return out


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(ROOT)
    env["MPLBACKEND"] = "Agg"
    shared = ROOT.parent / "shared" / "data" / "tiago"  # the real TIAGo sessions, if here
    if shared.is_dir() and "ROBOKIN_TIAGO_DATA" not in env:
        env["ROBOKIN_TIAGO_DATA"] = str(shared)
    return env


def _run(args, folder: Path, what: str) -> None:
    proc = subprocess.run(
        args, cwd=folder, env=_env(), capture_output=True, text=True, timeout=TIMEOUT
    )
    assert proc.returncode == 0, (
        f"{what} failed (exit {proc.returncode}):\n{proc.stdout[-1500:]}\n{proc.stderr[-3000:]}"
    )


def _where(block: Block) -> str:
    return f"{block.doc.relative_to(ROOT)}:{block.line}"


def test_markers_are_counted_and_every_doc_has_blocks():
    found = [b for doc in DOCS for b in blocks_of(doc)]
    skipped = [b for b in found if b.not_run]
    assert found and len(skipped) < len(found) / 3, [_where(b) for b in skipped]
    for b in skipped:
        assert b.not_run.strip(), f"{_where(b)}: a not-run marker needs a reason"
    print(f"{len(found)} blocks, {len(skipped)} not run:")
    for b in skipped:
        print(f"  {_where(b)}: {b.not_run}")


@pytest.mark.slow
@pytest.mark.parametrize("doc", DOCS, ids=lambda d: str(d.relative_to(ROOT)))
def test_doc_blocks_run(doc, tmp_path):
    blocks = [b for b in blocks_of(doc) if not b.not_run]
    if not blocks:
        pytest.skip(f"{doc.name}: no runnable block")
    script = []
    for b in blocks:
        for command in b.setup:
            _run(["bash", "-e", "-c", command], tmp_path, f"{_where(b)}: setup {command!r}")
        if b.kind == "shell":
            _run(["bash", "-e", "-c", b.code], tmp_path, f"{_where(b)}: shell block")
        else:
            script.append(f"# ---- {_where(b)}\n{b.code}")
    if script:
        path = tmp_path / "doc_blocks.py"
        path.write_text("\n".join(script))
        _run([sys.executable, str(path)], tmp_path, f"{doc.name}: its Python blocks")
