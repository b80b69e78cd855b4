"""Scene building without a browser: labels, catalog layout, animation tracks, camera."""

from pathlib import Path

import numpy as np
import pytest
import umsgpack

from robokin import catalog
from robokin.viewer import scene_for
from robokin.viewer.scene import catalog_scene
from robokin.viewer.screenshot import pixel_of

SIZE = (1024, 768)


def _decoded(scene):
    return [umsgpack.unpackb(m) for m in scene.window.messages()]


def test_coincident_frames_share_one_label():
    scene, arm = scene_for("stanford")
    groups = {tuple(g) for g in arm.label_groups}
    assert ("link_3", "link_4", "link_5") in groups  # the spherical wrist
    assert ("link_2",) in groups
    paths = {m["path"] for m in _decoded(scene) if m["type"] == "set_object"}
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
def test_catalog_arms_are_spaced_by_their_reach():
    scene = catalog_scene(catalog.names())
    arms, reach = scene.arms, scene.arm_reach
    for i, a in enumerate(arms):
        # the reach really bounds the arm over fresh configurations
        for q in a.valid(a.sample_q(6, seed=3)):
            P = a.bounds_points(q)
            assert np.max(np.linalg.norm(P[:, :2], axis=1)) <= reach[a.name] * 1.05 + 0.05
        for b in arms[i + 1 :]:
            d = np.linalg.norm(a.offset[:2, 3] - b.offset[:2, 3])
            assert d >= reach[a.name] + reach[b.name], (a.name, b.name)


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
    (anim,) = [m for m in _decoded(scene) if m["type"] == "set_animation"]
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
