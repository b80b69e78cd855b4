"""The parsers' work budgets: any input within the size limits is refused or read at once.

Times are process CPU seconds (the machine may be shared), each well under the
1 s every reader must stay within.
"""

from __future__ import annotations

import time

import pytest

from robokin import limits
from robokin.calibration.measurements import read_measurements
from robokin.description.model_io import check_urdf_text
from robokin.dh.parse import table_from_file, table_from_yaml
from robokin.errors import DescriptionError, RobokinError, TableError
from robokin.extract.urdf_chain import tree_from_urdf_text
from robokin.robot import Robot

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

BUDGET_S = 1.0  # CPU seconds any reader may take on any input within its size limit


def cpu_time(call) -> tuple[float, BaseException | None]:
    """(CPU seconds, the exception raised or None) of call()."""
    start = time.process_time()
    try:
        call()
    except Exception as err:  # returned for the caller to check
        return time.process_time() - start, err
    return time.process_time() - start, None


# ----------------------------------------------------------------- YAML


def test_a_list_of_480000_items_is_refused_at_once():
    items = ",".join(["0"] * 480_000)
    text = "name: arm\nconvention: dh\nlinks: [" + items[: limits.MAX_TABLE_BYTES - 50] + "]\n"
    assert len(text.encode()) <= limits.MAX_TABLE_BYTES
    seconds, err = cpu_time(lambda: table_from_yaml(text, source="big.yaml"))
    assert isinstance(err, TableError)
    assert f"more than {limits.MAX_YAML_NODES} values" in str(err) and err.where
    assert seconds < 0.5, seconds


@pytest.mark.parametrize(
    "text", ["!!float ", "!!int ", "a: !!float ", "links: [!!float ]", "!!float\n"]
)
def test_empty_tagged_scalars_are_table_errors_with_the_place(text):
    with pytest.raises(TableError, match="not a valid") as caught:
        table_from_yaml(text, source="t.yaml")
    assert caught.value.where.startswith("line 1, column")


def test_block_nesting_on_one_line_is_bounded():
    text = "- " * 100_000 + "1\n"  # no brackets, no indentation: only the events show the depth
    seconds, err = cpu_time(lambda: table_from_yaml(text, source="deep.yaml"))
    assert isinstance(err, TableError) and "nested deeper than" in str(err)
    assert seconds < 0.5


def test_the_largest_valid_table_fits_the_node_budget():
    row = "  - {{alpha: 0, a: 0.1, d: 0, theta: 0, joint: revolute, limits: [-1, 1], name: r{}}}\n"
    text = "name: arm\nconvention: dh\nlinks:\n" + "".join(row.format(k) for k in range(256))
    assert len(table_from_yaml(text).rows) == 256


def test_table_loops_are_bounded():
    loops = "".join(f"  - {{frames: [base, {1 + k % 2}]}}\n" for k in range(limits.MAX_LOOPS + 1))
    text = (
        "name: arm\nconvention: dh\nlinks:\n  - {alpha: 0, a: 1, d: 0, theta: 0}\n"
        "  - {alpha: 0, a: 1, d: 0, theta: 0, passive: true}\nloops:\n" + loops
    )
    with pytest.raises(TableError, match=f"more than {limits.MAX_LOOPS} loops"):
        table_from_yaml(text)


# ----------------------------------------------------------------- URDF XML


def attributes_urdf(n: int) -> str:
    attributes = " ".join(f'a{i}="1"' for i in range(n))
    return f'<robot name="r"><link name="l0" {attributes}/></robot>'


@pytest.mark.slow
def test_700000_attributes_on_one_element_are_refused_at_once():
    text = attributes_urdf(700_000)  # 8.3 MB, under the URDF size limit
    assert len(text) < limits.MAX_URDF_BYTES
    seconds, err = cpu_time(lambda: Robot(text, source="attrs.urdf"))
    assert isinstance(err, DescriptionError), err
    assert f"more than {limits.MAX_XML_ATTRIBUTES} attributes" in str(err)
    assert seconds < 0.5, seconds


def test_attribute_bound_is_exact():
    check_urdf_text(attributes_urdf(limits.MAX_XML_ATTRIBUTES - 1))  # plus name: at the limit
    with pytest.raises(DescriptionError, match="attributes"):
        check_urdf_text(attributes_urdf(limits.MAX_XML_ATTRIBUTES))
    comment = "<!-- " + "x" * 1000 + " -->"  # a filler comment is not an element
    check_urdf_text(f'<robot name="r"><link name="l0"/>{comment}</robot>')


def test_element_count_and_depth_are_bounded():
    many = '<robot name="r">' + "<a/>" * (limits.MAX_XML_ELEMENTS + 1) + "</robot>"
    with pytest.raises(DescriptionError, match="XML elements"):
        check_urdf_text(many)
    depth = limits.MAX_XML_DEPTH
    deep = '<robot name="r"><link name="l0"/>' + "<a>" * depth + "</a>" * depth + "</robot>"
    with pytest.raises(DescriptionError, match="nested deeper"):
        tree_from_urdf_text(deep, "deep.urdf")


def test_50000_loop_records_are_refused_at_load():
    urdf = Robot.load("parallelogram").urdf
    record = '<robokin_loop frame_a="link_3" frame_b="link_4"/>'
    assert record in urdf
    seconds, err = cpu_time(lambda: Robot(urdf.replace(record, record * 50_000), source="l.urdf"))
    assert isinstance(err, DescriptionError), err
    assert f"more than {limits.MAX_LOOPS} <robokin_loop> records" in str(err)
    assert seconds < BUDGET_S


# ----------------------------------------------------------------- any bytes, every reader

FRAGMENTS = [
    b"0,",
    b"- ",
    b"[",
    b"{a: ",
    b"a: b\n",
    b"!!float ",
    b"&a 1\n",
    b"? ",
    b"<a ",
    b'x="1" ',
    b"<a>",
    b"<a/>",
    b"<!--",
    b"<joint>",
    b"\xff",
    b"1e308,",
    b"\n",
    b",",
    b'"',
    b"q1,x,y,z\n",
    b"0,0,0,0\n",
    b"x" * 64,
    b" ",
]


HEADS = [
    b"links: [",
    b"name: a\nlinks:\n",
    b"{",
    b'<robot name="r"><link name="l" ',
    b'<robot name="r">',
    b"q1,x,y,z\n",
]


@st.composite
def hostile_bytes(draw, limit: int) -> bytes:
    """A head (structured or random), one fragment repeated up to the size limit, a tail."""
    head = draw(st.sampled_from(HEADS) | st.binary(max_size=32))
    fragment = draw(st.sampled_from(FRAGMENTS) | st.binary(min_size=1, max_size=8))
    most = (limit - len(head)) // len(fragment)
    count = draw(st.sampled_from([most, most // 2, most // 100]) | st.integers(0, most))
    return (head + fragment * count + draw(st.binary(max_size=32)))[:limit]


def _read_urdf(path):
    Robot.from_urdf(path)
    tree_from_urdf_text(path.read_text(encoding="utf-8", errors="replace"), str(path))


READERS = {
    "table": (table_from_file, limits.MAX_TABLE_BYTES, ".yaml"),
    "urdf": (_read_urdf, limits.MAX_URDF_BYTES, ".urdf"),
    "csv": (read_measurements, limits.MAX_CSV_BYTES, ".csv"),
}


def filled(head: bytes, fragment: bytes, limit: int) -> bytes:
    return (head + fragment * ((limit - len(head)) // len(fragment)))[:limit]


WORST = [  # (reader, head, fragment): the shapes that were slow, filled to the size limit
    ("table", b"links: [", b"0,"),
    ("table", b"links:\n", b"- 0\n"),
    ("table", b"", b"- "),
    ("table", b"a: ", b"["),
    ("urdf", b'<robot name="r"><link name="l" ', b'x="1" '),
    ("urdf", b'<robot name="r">', b"<a/>"),
    ("urdf", b'<robot name="r">', b"<a>"),
    ("urdf", b"<a ", b"b"),
    ("csv", b"q1,x,y,z\n", b"0,0,0,0\n"),
    ("csv", b"q1,x,y,z\n", b"0,"),
]


@pytest.mark.parametrize(("kind", "head", "fragment"), WORST)
@pytest.mark.slow
def test_the_worst_shapes_at_the_size_limit_are_read_within_a_second(
    kind, head, fragment, tmp_path
):
    read, limit, suffix = READERS[kind]
    path = tmp_path / f"input{suffix}"
    path.write_bytes(filled(head, fragment, limit))
    seconds, err = cpu_time(lambda: read(path))
    assert err is None or isinstance(err, RobokinError), repr(err)
    assert seconds < BUDGET_S, seconds


@pytest.mark.parametrize("kind", sorted(READERS))
@pytest.mark.slow
def test_any_bytes_within_the_limit_load_or_fail_cleanly_within_a_second(kind, tmp_path):
    read, limit, suffix = READERS[kind]
    path = tmp_path / f"input{suffix}"

    @settings(
        derandomize=True,
        deadline=None,
        max_examples=40,
        suppress_health_check=list(HealthCheck),
    )
    @given(hostile_bytes(limit))
    def check(data):
        path.write_bytes(data)
        seconds, err = cpu_time(lambda: read(path))
        assert err is None or isinstance(err, RobokinError), repr(err)
        assert seconds < BUDGET_S, (seconds, data[:40], len(data))

    check()
