"""Scene building without a browser: labels, catalog layout, animation tracks, camera."""

from pathlib import Path

import numpy as np
import pytest
from catalog_picture import check_catalog, decoded, floor_gap

from robokin import catalog
from robokin.viewer import scene_for
from robokin.viewer.scene import catalog_scene
from robokin.viewer.screenshot import pixel_of

SIZE = (1024, 768)


def test_coincident_frames_share_one_label():
    scene, arm = scene_for("stanford")
    groups = {tuple(g) for g in arm.label_groups}
    assert ("link_3", "link_4", "link_5") in groups  # the spherical wrist
    assert ("link_2",) in groups
    paths = {m["path"] for m in decoded(scene) if m["type"] == "set_object"}
    labels = {p.split("/")[-2] for p in paths if p.endswith("/label")}
    assert labels == {g[0] for g in arm.label_groups}
    # every frame is in exactly one group, and frames in a group really coincide
    assert sorted(f for g in arm.label_groups for f in g) == sorted(arm.frames)
    for q in arm.sample_q(4, seed=7):
        P = {name: T[:3, 3] for name, T in arm.robot.frames(q, arm.frames).items()}
        for g in arm.label_groups:
            for f in g[1:]:
                assert np.linalg.norm(P[f] - P[g[0]]) < 0.2 * arm.axis_length


@pytest.mark.slow
@pytest.mark.parametrize("size", [(1280, 800), (1024, 768)])
def test_catalog_arms_fill_the_picture_apart_and_named(size):
    scene = catalog_scene(catalog.names())
    arms, labels, span = check_catalog(scene, size)
    # arms and labels fill 85 % of a 4:3 picture's width or height, and 2/3 of the other
    assert max(span) >= 0.8 and min(span) >= 0.65, span
    # each arm big in the picture: the median arm is a sixth of its height across
    size_of = [max(b[2] - b[0], b[3] - b[1]) for b in arms.values()]
    assert np.median(size_of) >= size[1] / 6, size_of
    # the home-q floor bounds of any two arms are disjoint, with a margin
    P = {a.name: a.bounds_in_scene([a.q]) for a in scene.arms}
    names = list(P)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert floor_gap(P[a], P[b]) > 0.03, (a, b)


@pytest.mark.parametrize(
    "names",
    [["planar_2r", "stanford", "ur5"], ["spherical_wrist"], ["puma560", "panda", "planar_3r"]],
)
def test_small_catalogs_too(names):
    scene = catalog_scene(names)
    arms, _, span = check_catalog(scene, (1280, 800))
    assert max(span) >= 0.6


def test_catalog_rows_of_a_given_length():
    scene = catalog_scene(catalog.names()[:6], columns=2)
    check_catalog(scene, (1280, 800))
    position, target = scene.camera
    ahead = (target - position) * [1.0, 1.0, 0.0]  # into the picture, on the floor
    depth = [a.offset[:3, 3] @ ahead / np.linalg.norm(ahead) for a in scene.arms]
    assert len(np.unique(np.round(depth, 6))) == 3  # three rows of two


def test_floor_gap_and_picture_checks_can_fail():
    """The helpers above see an overlap: two arms on one spot, a label on an arm."""
    scene = catalog_scene(["planar_2r", "planar_3r"])
    a, b = scene.arms
    P, Q = a.bounds_in_scene([a.q]), b.bounds_in_scene([b.q])
    assert floor_gap(P, Q) > 0
    assert floor_gap(P, P + [0.05, 0.0, 0.0]) < 0
    b.offset = a.offset.copy()
    scene.vis[b.path].set_transform(b.offset)
    with pytest.raises(AssertionError, match="overlap|covers"):
        check_catalog(scene, (1280, 800))


def _interp(track, n):
    times = np.frombuffer(track["times"].data, np.float32).astype(float)
    values = np.frombuffer(track["values"].data, np.float32).astype(float).reshape(len(times), -1)
    t = np.arange(n)
    return np.column_stack([np.interp(t, times, values[:, j]) for j in range(values.shape[1])])


@pytest.mark.slow
def test_sweep_tracks_reproduce_every_frame_with_fewer_keys():
    scene, arm = scene_for("stanford", sweep=True)
    Q = arm.sweep_q()
    T = arm.transforms_batch(Q)
    (anim,) = [m for m in decoded(scene) if m["type"] == "set_animation"]
    by_path = {c["path"]: c["clip"] for c in anim["animations"]}
    assert len(by_path) == len(arm.node_paths())
    keys = total = 0
    for k, rel in enumerate(arm.node_paths()):
        tracks = {t["name"]: t for t in by_path[f"/meshcat/{arm.path}/{rel}"]["tracks"]}
        p = _interp(tracks[".position"], len(Q))
        assert np.max(np.abs(p - T[:, k, :3, 3])) < 1e-4, rel
        quat = _interp(tracks[".quaternion"], len(Q))  # nlerp ~ slerp for kept neighbours
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        R = T[:, k, :3, :3] / np.linalg.norm(T[:, k, :3, :3], axis=1, keepdims=True)
        for n in range(0, len(Q), 7):
            x, y, z, w = quat[n]
            Rq = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
            assert np.max(np.abs(Rq - R[n])) < 1e-3, (rel, n)
        keys += sum(len(t["times"].data) // 4 for t in tracks.values())
        total += 2 * len(Q)
    assert keys < 0.7 * total  # nodes at rest keep only the ends of their rest


@pytest.mark.parametrize("name", ["stanford", "anthropomorphic_6r", "planar_2r"])
def test_camera_frames_the_arm(name):
    scene, arm = scene_for(name)
    P = arm.bounds_in_scene([arm.q])
    P = P[P[:, 2] >= 0]
    xy = np.array([pixel_of(p, scene.camera, SIZE) for p in P])
    assert np.all(xy >= -1) and np.all(xy <= np.array(SIZE) + 1)  # all in the picture
    span = (xy.max(axis=0) - xy.min(axis=0)) / np.array(SIZE)
    assert 0.5 <= span.max() <= 0.7  # ~60-65 % of the picture
    lo, hi, _ = scene.floor
    base = arm.offset[:2, 3]
    assert np.all(lo < base) and np.all(base < hi)  # the floor is under the arm


@pytest.mark.slow
def test_example_robot_data_meshes_resolve_by_default(tmp_path):
    """A foreign URDF with package:// meshes (example-robot-data's UR5) gets its visuals."""
    from robokin import viewer
    from robokin.extract.example_robots import urdf_path

    path = urdf_path("ur_description/urdf/ur5_robot.urdf")
    scene, arm = viewer.scene_for(str(path), q=[0.1, -1.2, 1.5, 0.4, 0.5, 0.6])
    meshes = [o for o in arm.visual_model.geometryObjects if o.meshPath]
    assert meshes and all(Path(o.meshPath).exists() for o in meshes)
    page = viewer.write_html(scene, tmp_path / "ur5.html")
    assert Path(page).stat().st_size > 100_000  # the meshes are embedded in the page


def test_a_joint_and_a_link_of_the_same_name_are_viewed(tmp_path):
    """URDFs where a joint and a link share a name (example-robot-data's anymal does) load.

    Pinocchio then has two frames of that name; the viewer takes the robot's
    frame (the first of the name), as ``robot.fk`` does.
    """
    from robokin import viewer

    urdf = tmp_path / "same_name.urdf"
    urdf.write_text(
        """<robot name="same_name">
  <link name="base_link"/>
  <link name="arm"><visual><geometry><box size="0.1 0.1 0.3"/></geometry></visual></link>
  <joint name="arm" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    )
    scene, arm = viewer.scene_for(str(urdf), q=[0.3])
    assert [arm.model.frames[f].name for f in arm.frame_ids] == list(arm.frames)
    page = viewer.write_html(scene, tmp_path / "same_name.html")
    assert Path(page).stat().st_size > 1000
