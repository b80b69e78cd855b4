"""Standalone pages (``view --html``) of hostile or careless URDFs and tables.

Sizes that drive the page's work are bounded (visual geometry, drawn joint
ranges, label text), non-finite visuals are refused with one line, and names
and fragments cannot break the page's script.
"""

import subprocess
import sys
import time

import pytest

from robokin.limits import MAX_LABEL_CHARS

CODE = "import sys; from robokin.cli.main import main; sys.exit(main(sys.argv[1:]))"


def urdf(geometry='<box size="0.1 0.1 0.1"/>', origin="0 0 0", name="a", limits='-1" upper="1'):
    return f"""<robot name="r"><link name="base_link"/>
<link name="{name}"><visual><origin xyz="{origin}"/><geometry>{geometry}</geometry></visual></link>
<link name="tool0"/>
<joint name="j1" type="revolute"><parent link="base_link"/><child link="{name}"/>
  <axis xyz="0 0 1"/><limit lower="{limits}" effort="1" velocity="1"/></joint>
<joint name="j2" type="fixed"><parent link="{name}"/><child link="tool0"/>
  <origin xyz="0.2 0 0"/></joint></robot>"""


def view_html(tmp_path, name, text, timeout=60):
    """``robokin view FILE --html``, in a child process (bounded in time)."""
    source = tmp_path / name
    source.write_text(text)
    page = tmp_path / "page.html"
    start = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, "-c", CODE, "view", str(source), "--html", str(page)],
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"view --html of {name} gave no answer in {timeout} s")
    return done.returncode, done.stderr, page, time.perf_counter() - start


@pytest.mark.parametrize(
    ("geometry", "origin", "what"),
    [
        ('<box size="1e30 1 1"/>', "0 0 0", "box size 1e+30 is larger than"),
        ('<cylinder radius="1e300" length="1"/>', "0 0 0", "cylinder size 1e+300 is larger"),
        ('<box size="1e6 1e6 1e6"/>', "0 0 0", "box size 1e+06 is larger than"),
        ('<sphere radius="0.1"/>', "2e4 0 0", "origin 20000 is larger than"),
        ('<sphere radius="nan"/>', "0 0 0", "radius [nan] is not a valid float"),
        ('<sphere radius="0.1"/>', "nan 0 0", "cannot read a visual"),
    ],
)
@pytest.mark.slow
def test_visual_sizes_are_bounded_and_finite(tmp_path, geometry, origin, what):
    code, err, page, _ = view_html(tmp_path, "r.urdf", urdf(geometry, origin))
    assert code == 2 and err.startswith("robokin: error: ") and err.count("\n") == 1, err
    assert what in err and not page.exists()


@pytest.mark.slow
def test_lower_above_upper_still_draws_a_page(tmp_path):
    code, err, page, _ = view_html(tmp_path, "r.urdf", urdf(limits='1" upper="-1'))
    assert code == 0, err
    assert "internal error" not in err and page.stat().st_size > 10_000


@pytest.mark.slow
def test_a_huge_prismatic_range_is_refused_quickly(tmp_path):
    """The table's 1e9 m stroke makes a 1e9 m rail visual: refused in seconds with one line."""
    from robokin.catalog import path_of

    table = path_of("stanford").read_text().replace("limits: [0.3, 1.0]", "limits: [0.3, 1e9]")
    assert "1e9" in table
    code, err, page, seconds = view_html(tmp_path, "s.yaml", table)
    assert code == 2 and err.count("\n") == 1 and "larger than 10000 m" in err, err
    assert seconds < 30 and not page.exists()


@pytest.mark.slow
def test_a_long_arm_within_the_bounds_draws_quickly(tmp_path):
    """100 joint origins of 1e4 m (MAX_LENGTH) make a 1e6 m arm: the floor grid stays small."""
    links = '<link name="base_link"/>' + "".join(f'<link name="l{k}"/>' for k in range(101))
    joints = '<joint name="j" type="revolute"><parent link="base_link"/><child link="l0"/>'
    joints += '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    joints += "".join(
        f'<joint name="f{k}" type="fixed"><parent link="l{k}"/><child link="l{k + 1}"/>'
        '<origin xyz="1e4 0 0"/></joint>'
        for k in range(100)
    )
    code, err, page, seconds = view_html(
        tmp_path, "r.urdf", f'<robot name="r">{links}{joints}</robot>'
    )
    assert code == 0, err
    assert seconds < 30 and page.stat().st_size < 5e6


def test_label_text_is_bounded():
    from PIL import Image

    from robokin.viewer.labels import label_png, label_text

    assert label_text("link_3") == "link_3"
    assert len(label_text("L" * 100_000)) == MAX_LABEL_CHARS
    assert label_text("two\nlines") == "two ..."
    png, aspect = label_png("L" * 100_000)
    import io

    w, h = Image.open(io.BytesIO(png)).size
    assert w * h < 64 * 64 * MAX_LABEL_CHARS and aspect < MAX_LABEL_CHARS


@pytest.mark.slow
def test_comment_opener_in_a_name_is_escaped(tmp_path):
    name = "x&lt;!--&lt;script&gt;"  # the link is named <!--<script>
    code, err, page, _ = view_html(tmp_path, "r.urdf", urdf(name=name))
    assert code == 0, err
    text = page.read_text()
    assert "<!--" not in text and "<\\u0021--<script>" in text


@pytest.mark.slow
def test_a_fragment_that_is_not_percent_encoding_is_ignored(tmp_path):
    """``#q=%`` made decodeURIComponent throw: the teach panel never opened."""
    pytest.importorskip("websocket", reason="websocket-client drives Chromium")
    from robokin.viewer import scene_for
    from robokin.viewer.screenshot import find_chromium

    if find_chromium() is None:
        pytest.skip("chromium not installed (apt-get install -y chromium)")
    from robokin.viewer.browser import Browser

    scene, arm = scene_for("planar_2r")
    page = tmp_path / "p.html"
    page.write_text(scene.html(), encoding="utf-8")
    with Browser(size=(800, 600)) as browser:
        browser.open(page.resolve().as_uri() + "#q=%")
        assert browser.evaluate("window.robokin.message()").startswith("ignored #q=%")
        assert browser.evaluate("window.robokin.q()") == list(arm.home())
