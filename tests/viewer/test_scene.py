"""Scene building without a browser: labels, catalog layout, animation tracks, camera."""

from pathlib import Path

import numpy as np
import pytest
import umsgpack

from robokin import catalog
from robokin.viewer import scene_for
from robokin.viewer.camera import ASPECT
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


def _last_transforms(scene):
    """Node path -> its last (4, 4) set_transform (meshcat matrices are column-major)."""
    out = {}
    for m in _decoded(scene):
        if m["type"] == "set_transform":
            out[m["path"]] = np.array(m["matrix"], dtype=float).reshape(4, 4).T
    return out


def _catalog_picture(scene, size):
    """Pixel boxes of each arm as shown (home q, above the floor) and of its name label.

    Read back from the scene's messages: the arm's and its title's transforms
    and the title sprite's size, which must be in metres (zooming with the arms).
    """
    T = _last_transforms(scene)
    sprites = {
        m["path"]: m["object"]
        for m in _decoded(scene)
        if m["type"] == "set_object" and m["path"].endswith("/title")
    }
    position, target = scene.camera
    f = (target - position) / np.linalg.norm(target - position)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    arms, labels = {}, {}
    for arm in scene.arms:
        offset = T[f"/meshcat/{arm.path}"]
        assert np.allclose(offset, arm.offset)
        P = arm.bounds_in_scene([arm.q])
        P[:, 2] = np.maximum(P[:, 2], 0.0)  # below the floor: hidden by it
        xy = np.array([pixel_of(p, scene.camera, size, scene.fov) for p in P])
        arms[arm.name] = np.r_[xy.min(axis=0), xy.max(axis=0)]
        sprite = sprites[f"/meshcat/{arm.path}/title"]
        matrix = np.array(sprite["object"]["matrix"]).reshape(4, 4)
        w, h = matrix[0, 0], matrix[1, 1]  # [m]: the sprite zooms with the arms
        assert [m["sizeAttenuation"] for m in sprite["materials"]] == [True]
        at = offset @ T[f"/meshcat/{arm.path}/title"][:, 3]
        corners = [at[:3] + i * w / 2 * r + j * h / 2 * u for i in (-1, 1) for j in (-1, 1)]
        xy = np.array([pixel_of(c, scene.camera, size, scene.fov) for c in corners])
        labels[arm.name] = np.r_[xy.min(axis=0), xy.max(axis=0)]
    return arms, labels


def _gap(a, b):
    """Distance between two pixel boxes (x0, y0, x1, y1); 0 if they touch or overlap."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return float(np.hypot(dx, dy))


def _overlap(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _floor_gap(P, Q, angles=360):
    """How far apart two point sets' convex footprints are on the floor [m] (< 0: they overlap).

    The widest gap between their projections over ``angles`` directions: a
    positive value proves the hulls disjoint (a separating direction exists).
    """
    a = np.linspace(0.0, np.pi, angles, endpoint=False)
    D = np.stack([np.cos(a), np.sin(a)])
    p, q = P[:, :2] @ D, Q[:, :2] @ D
    return float(np.max(np.maximum(q.min(axis=0) - p.max(axis=0), p.min(axis=0) - q.max(axis=0))))


def _check_catalog(scene, size):
    arms, labels = _catalog_picture(scene, size)
    names = list(arms)
    W, H = size
    for name in names:  # in the picture, clear of "Open Controls" (top) and the caption (bottom)
        for box in (arms[name], labels[name]):
            assert box[0] >= 0 and box[2] <= W and box[1] >= 25 and box[3] <= H - 48, (name, box)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert not _overlap(arms[a], arms[b]), ("arms overlap", a, b)
            assert not _overlap(labels[a], labels[b]), ("labels overlap", a, b)
        for b in names:
            assert not _overlap(labels[a], arms[b]), ("label covers an arm", a, b)
        own = _gap(labels[a], arms[a])
        other = min(_gap(labels[a], arms[b]) for b in names if b != a) if len(names) > 1 else 1e9
        assert own < 0.5 * other, (a, own, other)  # unambiguously its own arm's
    boxes = np.array(list(arms.values()) + list(labels.values()))
    span = np.r_[boxes[:, 2].max() - boxes[:, 0].min(), boxes[:, 3].max() - boxes[:, 1].min()]
    # the fraction of the 4:3 middle of the picture (what the camera is framed for)
    return arms, labels, span / np.array([min(W, H * ASPECT), H])


@pytest.mark.slow
@pytest.mark.parametrize("size", [(1280, 800), (1024, 768)])
def test_catalog_arms_fill_the_picture_apart_and_named(size):
    scene = catalog_scene(catalog.names())
    arms, labels, span = _check_catalog(scene, size)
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
            assert _floor_gap(P[a], P[b]) > 0.03, (a, b)


@pytest.mark.parametrize(
    "names",
    [["planar_2r", "stanford", "ur5"], ["spherical_wrist"], ["puma560", "panda", "planar_3r"]],
)
def test_small_catalogs_too(names):
    scene = catalog_scene(names)
    arms, _, span = _check_catalog(scene, (1280, 800))
    assert max(span) >= 0.6


def test_floor_gap_and_picture_checks_can_fail():
    """The helpers above see an overlap: two arms on one spot, a label on an arm."""
    scene = catalog_scene(["planar_2r", "planar_3r"])
    a, b = scene.arms
    P, Q = a.bounds_in_scene([a.q]), b.bounds_in_scene([b.q])
    assert _floor_gap(P, Q) > 0
    assert _floor_gap(P, P + [0.05, 0.0, 0.0]) < 0
    b.offset = a.offset.copy()
    scene.vis[b.path].set_transform(b.offset)
    with pytest.raises(AssertionError, match="overlap|covers"):
        _check_catalog(scene, (1280, 800))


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
