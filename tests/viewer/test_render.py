"""The standalone pages, rendered in headless Chromium: arms and labels are where they should be."""

import numpy as np
import pytest
from catalog_picture import catalog_picture

from robokin.viewer import scene_for
from robokin.viewer.scene import Scene, catalog_scene
from robokin.viewer.screenshot import find_chromium, pixel_of, screenshot

PIL = pytest.importorskip("PIL.Image")
pytestmark = [
    pytest.mark.skipif(
        find_chromium() is None, reason="chromium not installed (apt-get install -y chromium)"
    ),
    pytest.mark.slow,  # headless Chromium renders every page: seconds per test
]

SIZE = (1024, 768)
QA = [0.0, 1.2, 0.6, 0.0, 0.6, 0.0]
QB = [1.4, 1.2, -1.6, 0.8, -0.9, 0.0]


def _render(scene, camera, tmp_path, name):
    scene.camera = camera
    html = tmp_path / f"{name}.html"
    html.write_text(scene.html(teach=False), encoding="utf-8")
    png = screenshot(html, tmp_path / f"{name}.png", size=SIZE)
    return np.asarray(PIL.open(png).convert("RGB"), dtype=int)


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("render")
    scene_a, arm = scene_for("anthropomorphic_6r", q=QA, labels=False)
    camera = scene_a.camera
    pts_a = {f: arm.origins_in_scene(QA)[k] for k, f in enumerate(arm.frames)}
    scene_b, arm_b = scene_for("anthropomorphic_6r", q=QB, labels=False)
    pts_b = {f: arm_b.origins_in_scene(QB)[k] for k, f in enumerate(arm_b.frames)}
    empty = Scene()  # the same floor, no arm
    empty.draw_floor(scene_a.floor_points)
    return {
        "a": _render(scene_a, camera, tmp, "a"),
        "b": _render(scene_b, camera, tmp, "b"),
        "empty": _render(empty, camera, tmp, "empty"),
        "camera": camera,
        "pts_a": pts_a,
        "pts_b": pts_b,
    }


def _differs(img, ref, xy, half=12, threshold=40):
    x, y = (int(round(v)) for v in xy)
    assert 0 <= x < SIZE[0] and 0 <= y < SIZE[1], f"point projects off-screen at {xy}"
    win = (slice(max(y - half, 0), y + half), slice(max(x - half, 0), x + half))
    return np.abs(img[win] - ref[win]).sum(axis=2).max() > threshold


def test_empty_page_is_background(images):
    e, a = images["empty"][40:], images["a"][40:]  # below meshcat's "Open Controls" bar
    # the background gradient and grid are light: few dark pixels without the arm, many with
    assert (e.sum(axis=2) < 200).mean() < 0.002
    assert (a.sum(axis=2) < 200).mean() > 0.005


def test_arm_drawn_where_its_frames_project(images):
    a, e, cam = images["a"], images["empty"], images["camera"]
    assert np.abs(a - e).sum(axis=2).__gt__(40).mean() > 0.01  # the arm covers > 1 %
    for frame in ("link_1", "link_3", "link_5", "tool0"):
        assert _differs(a, e, pixel_of(images["pts_a"][frame], cam, SIZE)), frame


def test_far_from_the_arm_is_background(images):
    a, e, cam = images["a"], images["empty"], images["camera"]
    xs = [pixel_of(p, cam, SIZE) for p in images["pts_a"].values()]
    # a corner far from every projected frame origin stays as in the empty scene
    corners = [(60, SIZE[1] - 60), (SIZE[0] - 60, SIZE[1] - 60)]
    far = [c for c in corners if min(np.hypot(c[0] - x, c[1] - y) for x, y in xs) > 300]
    assert far, "no corner far enough from the arm to test"
    for c in far:
        assert not _differs(a, e, c), c


def test_two_configurations_give_different_pictures(images):
    a, b, cam = images["a"], images["b"], images["camera"]
    assert (np.abs(a - b).sum(axis=2) > 40).mean() > 0.005
    # tool0 moved on screen, and the second picture shows the arm at its new place
    pa, pb = (pixel_of(images[k]["tool0"], cam, SIZE) for k in ("pts_a", "pts_b"))
    assert np.hypot(pa[0] - pb[0], pa[1] - pb[1]) > 40
    assert _differs(b, images["empty"], pb)


CATALOG = ["planar_2r", "stanford", "ur5", "spherical_wrist"]


@pytest.fixture(scope="module")
def catalog_images(tmp_path_factory):
    """The catalog page of a few arms, and the same floor and view without them."""
    tmp = tmp_path_factory.mktemp("catalog")
    scene = catalog_scene(CATALOG)
    empty = Scene()
    empty.fov = scene.fov
    empty.draw_floor(scene.floor_points)
    return {
        "page": _render(scene, scene.camera, tmp, "page"),
        "empty": _render(empty, scene.camera, tmp, "empty"),
        "boxes": catalog_picture(scene, SIZE),
    }


def test_catalog_draws_only_inside_the_arms_and_labels_boxes(catalog_images):
    page, empty = catalog_images["page"], catalog_images["empty"]
    arms, labels = catalog_images["boxes"]
    changed = np.abs(page - empty).sum(axis=2) > 40
    changed[:30] = changed[-60:] = False  # the "Open Controls" bar, the captions
    inside = np.zeros_like(changed)
    for x0, y0, x1, y1 in [*arms.values(), *labels.values()]:
        inside[max(int(y0) - 3, 0) : int(y1) + 4, max(int(x0) - 3, 0) : int(x1) + 4] = True
    assert changed.sum() > 0.01 * changed.size  # the arms are drawn
    assert (changed & ~inside).sum() < 0.002 * changed.sum()  # nothing outside their boxes


def test_catalog_labels_are_drawn_where_expected(catalog_images):
    page, empty = catalog_images["page"], catalog_images["empty"]
    arms, labels = catalog_images["boxes"]
    dark = page.sum(axis=2) < 150  # the labels' text (arms' links are coloured or grey)
    for name, (x0, y0, x1, y1) in labels.items():
        box = (slice(int(y0) + 1, int(y1)), slice(int(x0) + 1, int(x1)))
        assert dark[box].mean() > 0.02, name  # text in the box
        # the box's rim is the label's white background, brighter than the floor
        rim = page[int(y0) + 2, int(x0) + 4 : int(x1) - 4]
        assert rim.mean() > empty[int(y0) + 2, int(x0) + 4 : int(x1) - 4].mean() - 5, name
    for name, (x0, y0, x1, y1) in arms.items():
        box = (slice(int(y0), int(y1) + 1), slice(int(x0), int(x1) + 1))
        assert (np.abs(page[box] - empty[box]).sum(axis=2) > 40).mean() > 0.02, name
