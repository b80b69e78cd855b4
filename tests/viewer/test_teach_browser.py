"""The teach panel in real headless Chromium: the #q= page, sliders, loop closure, live jog.

One Chromium for the module (driven over the DevTools protocol), a handful of
page loads; the figures (page size, slider answer time) are printed (-s).
"""

import time
import urllib.parse

import numpy as np
import pytest

import robokin
from robokin.viewer import scene_for, serve
from robokin.viewer.screenshot import find_chromium

pytest.importorskip("websocket", reason="websocket-client (the test extra) drives Chromium")
PIL = pytest.importorskip("PIL.Image")
pytestmark = [
    pytest.mark.skipif(
        find_chromium() is None, reason="chromium not installed (apt-get install -y chromium)"
    ),
    pytest.mark.slow,  # headless Chromium renders every page: seconds per test
]

from robokin.viewer.browser import Browser, slider_timing  # noqa: E402

ARM = "anthropomorphic_6r"


@pytest.fixture(scope="module")
def browser():
    with Browser(size=(1024, 768)) as b:
        yield b


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("teach")
    out = {}
    for name in (ARM, "parallelogram", "stanford"):
        path = tmp / f"{name}.html"
        scene, _ = scene_for(name)
        path.write_text(scene.html(), encoding="utf-8")
        out[name] = path
    return out


def _url(path, q):
    return path.resolve().as_uri() + "#q=" + ",".join(repr(float(v)) for v in q)


def _random_q(robot, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper)


def _pose(browser):
    T = np.array(browser.evaluate("window.robokin.toolPose()"), dtype=float).reshape(4, 4)
    shown = browser.evaluate("document.getElementById('tool-pose').getAttribute('data-T')")
    np.testing.assert_array_equal(np.array([float(v) for v in shown.split(",")]).reshape(4, 4), T)
    return T


def _displayed(browser, node):
    """The three.js matrix of a node of the arm (relative to the arm), 4x4."""
    js = f"window.robokin.displayed({node!r})"
    return np.array(browser.evaluate(js), dtype=float).reshape(4, 4)


def _type_fragment(browser, fragment):
    """Change location.hash (as typing it in the address bar) and wait for hashchange."""
    browser.evaluate(
        "new Promise(function (r) { window.addEventListener('hashchange', function () {"
        " setTimeout(r, 0); }, {once: true}); location.hash = " + repr(fragment) + "; })"
    )


def _fragment_after_write(browser):
    """location.hash once the page has written it (it does so within 200 ms of a move)."""
    return browser.evaluate(
        "new Promise(function (r) { setTimeout(function () { r(location.hash); }, 450); })"
    )


def test_page_size_for_a_six_joint_arm(pages):
    size = pages[ARM].stat().st_size
    print(f"\n{ARM} page: {size / 1e6:.3f} MB")
    assert size < 1.5e6


def test_fragment_opens_that_configuration(browser, pages, tmp_path):
    _, arm = scene_for(ARM)
    robot = arm.robot
    images = []
    for seed in (1, 2):
        q = _random_q(robot, seed)
        browser.open(_url(pages[ARM], q))
        np.testing.assert_allclose(browser.evaluate("window.robokin.q()"), q, rtol=0, atol=0)
        np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)
        # what is drawn: every visual and triad node where Python puts it at q
        for node, T in arm.transforms(q).items():
            np.testing.assert_allclose(_displayed(browser, node), T, atol=1e-9, err_msg=node)
        png = browser.screenshot(tmp_path / f"q{seed}.png")
        images.append(np.asarray(PIL.open(png).convert("RGB"), dtype=int))
    changed = (np.abs(images[0] - images[1]).sum(axis=2) > 40).mean()
    assert changed > 0.005, f"only {changed:.4f} of the pixels differ between two q"
    # a fragment that is not nq numbers is ignored, with a message: the page opens at home
    browser.open(pages[ARM].resolve().as_uri() + "#q=0.1,0.2")
    assert browser.evaluate("window.robokin.message()").startswith("ignored #q=")
    np.testing.assert_array_equal(browser.evaluate("window.robokin.q()"), arm.home())
    # a typed fragment (hashchange) moves the arm; a bad one is ignored
    q = _random_q(robot, 3)
    _type_fragment(browser, "#q=" + ",".join(repr(float(v)) for v in q))
    np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)
    _type_fragment(browser, "#q=0.1,0.2,0.3abc,0,0,0")
    assert browser.evaluate("window.robokin.message()").startswith("ignored #q=")
    np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)


def test_slider_moves_the_arm_and_the_fragment(browser, pages):
    robot = robokin.load(ARM)
    q = _random_q(robot, 3)
    browser.open(_url(pages[ARM], q))
    before = _displayed(browser, "frames/link_4")
    mid = (robot.lower[2] + robot.upper[2]) / 2
    degrees = float(np.degrees(q[2])) + (20.0 if q[2] < mid else -20.0)  # inside the limits
    browser.evaluate(
        f"(function () {{ var s = document.getElementById('rk-slider-2'); s.value = '{degrees}';"
        " s.dispatchEvent(new Event('input')); })()"
    )
    q[2] = np.radians(degrees)
    np.testing.assert_allclose(browser.evaluate("window.robokin.q()"), q, atol=1e-12)
    fragment = urllib.parse.unquote(_fragment_after_write(browser))
    assert fragment.startswith("#q=")
    np.testing.assert_allclose([float(v) for v in fragment[3:].split(",")], q, atol=1e-12)
    np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)
    after = _displayed(browser, "frames/link_4")
    np.testing.assert_allclose(after, robot.frames(q, ["link_4"])["link_4"], atol=1e-9)
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) > 0.01
    # the typed-value box followed the slider, in degrees
    box = float(browser.evaluate("document.getElementById('rk-value-2').value"))
    assert box == pytest.approx(degrees, abs=1e-3)
    # setJoints, then the page's answer time for slider moves (in the browser)
    q2 = _random_q(robot, 4)
    browser.evaluate(f"window.robokin.setJoints({list(map(float, q2))})")
    np.testing.assert_allclose(_pose(browser), robot.fk(q2), atol=1e-9)
    timing = slider_timing(browser, slider=1, n=40)
    times, render_ms = timing["moves"], timing["render"]
    median, worst = float(np.median(times)), float(np.max(times))
    print(
        f"\nslider move (handler + layout, {len(times)} moves): median {median:.2f} ms, "
        f"max {worst:.2f} ms; then one WebGL frame (SwiftShader): {render_ms:.1f} ms"
    )
    assert median < 20.0


def test_prismatic_slider_in_mm_and_typed_values(browser, pages):
    robot = robokin.load("stanford")
    q = (robot.lower + robot.upper) / 2
    browser.open(_url(pages["stanford"], q))
    limits = browser.evaluate(
        "Array.from(document.querySelectorAll('#robokin-teach .rk-joint')).map(function (r) {"
        " var s = r.querySelector('input[type=range]');"
        " return [parseFloat(s.min), parseFloat(s.max), r.querySelector('.rk-unit').textContent];"
        " })"
    )
    assert len(limits) == robot.nq
    for k, (lo, hi, unit) in enumerate(limits):
        scale = 1000.0 if unit == "mm" else 180.0 / np.pi
        assert lo == pytest.approx(robot.lower[k] * scale) and hi == pytest.approx(
            robot.upper[k] * scale
        )
    assert [u for _, _, u in limits].count("mm") == 1 and limits[2][2] == "mm"  # d3 of Stanford
    # typed values: 450 mm into the prismatic joint's box, -20 deg into joint 1's
    browser.evaluate(
        "(function () { var b = document.getElementById('rk-value-2'); b.value = '450';"
        " b.dispatchEvent(new Event('change'));"
        " b = document.getElementById('rk-value-0'); b.value = '-20';"
        " b.dispatchEvent(new Event('change')); })()"
    )
    q[2], q[0] = 0.45, np.radians(-20)
    np.testing.assert_allclose(browser.evaluate("window.robokin.q()"), q, atol=1e-12)
    np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)


def test_parallelogram_stays_closed(browser, pages):
    robot = robokin.load("parallelogram")
    for seed in (5, 6):
        q = _random_q(robot, seed)
        browser.open(_url(pages["parallelogram"], q))
        assert browser.evaluate("window.robokin.message()") == ""
        np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)
        # the drawn frames of the loop (3' and 1'') meet, and the page's joints close it
        a, b = _displayed(browser, "frames/link_3"), _displayed(browser, "frames/link_4")
        assert np.linalg.norm(a[:3, 3] - b[:3, 3]) < 1e-9
        full = np.array(browser.evaluate("window.robokin.jointValues()"))
        assert np.abs(robot.closure_error(full)).max() < 1e-9
        np.testing.assert_allclose(full, robot.full_q(q), atol=1e-9)
    # a slider of an active joint drags the passive ones along
    browser.evaluate(
        "(function () { var s = document.getElementById('rk-slider-1'); s.value = '-30';"
        " s.dispatchEvent(new Event('input')); })()"
    )
    q = np.array(browser.evaluate("window.robokin.q()"))
    assert q[1] == pytest.approx(np.radians(-30), abs=1e-12)
    full = np.array(browser.evaluate("window.robokin.jointValues()"))
    assert np.abs(robot.closure_error(full)).max() < 1e-9
    np.testing.assert_allclose(_pose(browser), robot.fk(q), atol=1e-9)


def test_animation_plays_until_a_slider_moves(browser, tmp_path):
    scene, _ = scene_for("planar_2r", sweep=True, labels=False)
    page = tmp_path / "sweep.html"
    page.write_text(scene.html(), encoding="utf-8")
    browser.open(page.resolve().as_uri())
    assert browser.evaluate("viewer.animator.playing") is True
    browser.evaluate("window.robokin.setJoints([0.4, -0.3])")
    assert browser.evaluate("viewer.animator.playing") is False
    np.testing.assert_allclose(_pose(browser), robokin.load("planar_2r").fk([0.4, -0.3]), atol=1e-9)


def _wait_for_new_q(browser, q):
    """Wait (up to the browser's timeout) until the page's q is no longer q."""
    browser.evaluate(
        "new Promise(function (r) { var old = JSON.stringify(" + repr(list(map(float, q))) + ");"
        " (function wait() { if (JSON.stringify(window.robokin.q()) !== old) r();"
        " else setTimeout(wait, 20); })(); })"
    )


def _well_conditioned_q(robot, seed):
    rng = np.random.default_rng(seed)
    while True:
        q = rng.uniform(robot.lower, robot.upper)
        if np.linalg.svd(robot.jacobian(q), compute_uv=False).min() > 0.05:
            return q


def test_live_viewer_jog(browser):
    robot = robokin.load(ARM)
    q = _well_conditioned_q(robot, 7)
    scene, _ = scene_for(ARM, q=q)
    server = serve(scene, block=False, announce=None)
    try:
        browser.open(server.url)
        T0 = _pose(browser)
        np.testing.assert_allclose(T0, robot.fk(q), atol=1e-9)
        out = browser.evaluate(
            "document.getElementById('rk-step-mm').value = '7'; window.robokin.jog('y', -1)"
        )
        assert out["message"] == ""
        T1 = _pose(browser)
        np.testing.assert_allclose(T1[:3, 3], T0[:3, 3] + [0, -0.007, 0], atol=1e-6)
        np.testing.assert_allclose(T1[:3, :3], T0[:3, :3], atol=1e-6)
        np.testing.assert_allclose(T1, robot.fk(np.array(out["q"])), atol=1e-9)
        np.testing.assert_allclose(scene.arms[0].q, out["q"], atol=0)  # Python follows
        # a key: z in the tool's axes moves along the tool's own z
        browser.evaluate("document.querySelector('input[name=rk-frame][value=tool]').click()")
        browser.send("Input.dispatchKeyEvent", type="keyDown", key="z", code="KeyZ", text="z")
        _wait_for_new_q(browser, out["q"])
        T2 = _pose(browser)
        np.testing.assert_allclose(T2[:3, 3], T1[:3, 3] + 0.007 * T1[:3, 2], atol=1e-6)
        np.testing.assert_allclose(T2[:3, :3], T1[:3, :3], atol=1e-6)
        # a button: -Rx in the tool's axes, 5 deg about the tool's x through its origin
        q2 = browser.evaluate("window.robokin.q()")
        browser.evaluate("document.getElementById('rk-jog-rx-minus').click()")
        _wait_for_new_q(browser, q2)
        T3 = _pose(browser)
        c, s = np.cos(np.radians(-5)), np.sin(np.radians(-5))
        Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        np.testing.assert_allclose(T3[:3, 3], T2[:3, 3], atol=1e-6)
        np.testing.assert_allclose(T3[:3, :3], T2[:3, :3] @ Rx, atol=1e-6)
        # Python shows a configuration: the panel follows; the panel's sliders: arm.q follows
        arm = scene.arms[0]
        q4 = _well_conditioned_q(robot, 8)
        q_before = browser.evaluate("window.robokin.q()")
        arm.display(q4)
        _wait_for_new_q(browser, q_before)
        np.testing.assert_allclose(browser.evaluate("window.robokin.q()"), q4, atol=0)
        np.testing.assert_allclose(_pose(browser), robot.fk(q4), atol=1e-9)
        q5 = _well_conditioned_q(robot, 9)
        browser.evaluate(f"window.robokin.setJoints({list(map(float, q5))})")
        deadline = time.monotonic() + 10
        while not np.array_equal(arm.q, q5) and time.monotonic() < deadline:
            time.sleep(0.05)
        np.testing.assert_array_equal(arm.q, q5)
    finally:
        server.close()
