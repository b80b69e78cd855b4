"""Fuzz the three readers of user files: only RobokinError may escape.

Hypothesis runs with a fixed seed (derandomize) and a few seconds per test,
over the DH table parser (YAML text), the URDF reader (text handed to
Pinocchio and to the chain extractor) and the measurement CSV reader.
"""

from __future__ import annotations

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from robokin.calibration.measurements import measurements_from_text  # noqa: E402
from robokin.dh.parse import table_from_yaml  # noqa: E402
from robokin.errors import RobokinError  # noqa: E402
from robokin.extract.urdf_chain import tree_from_urdf_text  # noqa: E402
from robokin.robot import Robot  # noqa: E402

FUZZ = settings(
    derandomize=True,
    deadline=None,
    max_examples=400,
    suppress_health_check=list(HealthCheck),
)

# --- tables: YAML text built from fragments that matter, and plain data dumped as YAML
SCALARS = st.sampled_from(
    [
        "0",
        "1",
        "-pi/2",
        "pi",
        "1e308",
        "1e-308",
        "-0",
        ".nan",
        ".inf",
        "-.inf",
        "~",
        "null",
        "true",
        "no",
        "0x1F",
        "0o17",
        "1_000",
        "2001-01-01",
        "!!int x",
        "!!float y",
        "!!timestamp z",
        "!!set {a}",
        "!!binary AAAA",
        "!!omap [a: 1]",
        "!!pairs [a: 1]",
        "!!str 1",
        "!!bool maybe",
        "!!null x",
        "!!python/tuple [1]",
        "'pi*2'",
        "'pi**pi**pi'",
        "'(' * 1",
        "'1/0'",
        "'2**10000'",
        "[1, 2]",
        "{a: 1}",
        "[[[[1]]]]",
        "&a 1",
        "*a",
        "'" + "9" * 5000 + "'",
        "9" * 5000,
        "'" + "(" * 500 + "'",
        "''",
        "'abc'",
        "revolute",
        "prismatic",
        "fixed",
        "[-pi, pi]",
        "[1, 0]",
        "[0, 1, 2]",
        "base",
        "'1'''",
        "1.5e3",
    ]
)
KEYS = st.sampled_from(
    [
        "name",
        "convention",
        "units",
        "links",
        "base",
        "tool",
        "loops",
        "description",
        "alpha",
        "a",
        "d",
        "theta",
        "joint",
        "sigma",
        "limits",
        "parent",
        "passive",
        "frames",
        "xyz",
        "rpy",
        "length",
        "angle",
        "[1]",
        "{a: 1}",
        "? [x]",
        "1",
        "null",
        "beta",
    ]
)


@st.composite
def table_texts(draw):
    rows = []
    for _ in range(draw(st.integers(0, 4))):
        cells = [f"{draw(KEYS)}: {draw(SCALARS)}" for _ in range(draw(st.integers(0, 6)))]
        base = ["alpha: 0", "a: 0.1", "d: 0", "theta: 0"]
        rows.append("  - {" + ", ".join(base[: draw(st.integers(0, 4))] + cells) + "}")
    top = [
        f"name: {draw(st.sampled_from(['arm', '1x', 'a' * 80, '[1]', '!!int q']))}",
        f"convention: {draw(st.sampled_from(['dh', 'mdh', 'zdh', '7', '!!set {a}']))}",
    ]
    extra = [f"{draw(KEYS)}: {draw(SCALARS)}" for _ in range(draw(st.integers(0, 3)))]
    text = "\n".join(top + extra + ["links:"] + rows) + "\n"
    if draw(st.booleans()):  # a random edit of the text
        k = draw(st.integers(0, len(text)))
        text = text[:k] + draw(st.text(max_size=8)) + text[k + draw(st.integers(0, 4)) :]
    return text


@pytest.mark.slow
@FUZZ
@given(table_texts())
def test_table_parser_raises_only_robokin_errors(text):
    try:
        table_from_yaml(text, source="fuzz.yaml")
    except RobokinError:
        pass


@FUZZ
@given(st.text(max_size=300))
@pytest.mark.slow
def test_table_parser_on_arbitrary_text(text):
    try:
        table_from_yaml(text, source="fuzz.yaml")
    except RobokinError:
        pass


# --- URDFs: a small chain with fuzzed attribute values and edits
NUMBERS = st.sampled_from(
    [
        "0 0 1",
        "0 0 0",
        "1 0",
        "nan 0 1",
        "inf 0 0",
        "1e308 0 0",
        "1e-320 0 0",
        "a b c",
        "0 0 1 0",
        "",
        "-1e4 0 0",
        "1e5 0 0",
        "0x10 0 0",
        "1e308 1e308 1e308",
    ]
)
TYPES = st.sampled_from(
    ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "x", ""]
)


@st.composite
def urdf_texts(draw):
    n = draw(st.integers(0, 4))
    parts = ['<robot name="f">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parent = draw(st.sampled_from([f"l{i - 1}", "l0", f"l{i}", "nope"]))
        limit = draw(
            st.sampled_from(
                [
                    '<limit lower="-1" upper="1" effort="1" velocity="1"/>',
                    "",
                    '<limit lower="1" upper="-1"/>',
                    '<limit lower="x"/>',
                ]
            )
        )
        parts.append(
            f'<link name="l{i}"/><joint name="j{i}" type="{draw(TYPES)}">'
            f'<parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{draw(NUMBERS)}" rpy="{draw(NUMBERS)}"/>'
            f'<axis xyz="{draw(NUMBERS)}"/>{limit}</joint>'
        )
    parts.append("</robot>")
    text = "".join(parts)
    if draw(st.booleans()):
        k = draw(st.integers(0, len(text)))
        text = text[:k] + draw(st.text(max_size=6)) + text[k + draw(st.integers(0, 3)) :]
    return text


@pytest.mark.slow
@FUZZ
@given(urdf_texts())
def test_urdf_readers_raise_only_robokin_errors(text):
    for read in (lambda: Robot(text, source="fuzz.urdf"), lambda: tree_from_urdf_text(text, "f")):
        try:
            read()
        except RobokinError:
            pass


# --- measurement CSV
CELLS = st.sampled_from(
    [
        "0",
        "1.5",
        "-2",
        "nan",
        "inf",
        "1e300",
        "1e-300",
        "x",
        "",
        " ",
        '"1"',
        '"',
        "1,2",
        "q1",
        "x",
        "y",
        "z",
        "qx",
        "qw",
        "9" * 500,
        "\x00",
        "1e6",
        "-1e7",
    ]
)


@st.composite
def csv_texts(draw):
    nq = draw(st.integers(0, 3))
    head = [f"q{k}" for k in range(1, nq + 1)] + ["x", "y", "z"]
    if draw(st.booleans()):
        head += ["qx", "qy", "qz", "qw"]
    if draw(st.booleans()):
        head = [draw(CELLS) for _ in head]
    lines = [",".join(head)]
    for _ in range(draw(st.integers(0, 4))):
        lines.append(",".join(draw(CELLS) for _ in range(draw(st.integers(0, len(head) + 1)))))
    text = "\n".join(lines) + "\n"
    if draw(st.booleans()):
        k = draw(st.integers(0, len(text)))
        text = text[:k] + draw(st.text(max_size=6)) + text[k:]
    return text


@pytest.mark.slow
@FUZZ
@given(csv_texts(), st.sampled_from([None, 1, 2, 3]))
def test_csv_reader_raises_only_robokin_errors(text, nq):
    try:
        measurements_from_text(text, source="fuzz.csv", nq=nq)
    except RobokinError:
        pass
