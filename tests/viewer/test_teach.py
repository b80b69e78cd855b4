"""The teach panel without a browser: the embedded tree, the page, show(), jog requests."""

import html
import json
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import robokin
from robokin.cli.main import main
from robokin.viewer import scene_for
from robokin.viewer.catalog import catalog_scene
from robokin.viewer.teach import teach_js, teach_spec
from robokin.viewer.teach_server import answer


def _spec_frames(spec, x):
    """Every frame of the spec at joint values x, from the spec alone (scipy rotations)."""
    oMi = []
    for jt, v in zip(spec["joints"], x, strict=True):
        motion = np.eye(4)
        axis = np.array(jt["axis"])
        if jt["kind"] == "R":
            motion[:3, :3] = Rotation.from_rotvec(axis * v).as_matrix()
        else:
            motion[:3, 3] = axis * v
        local = np.array(jt["M"]).reshape(4, 4) @ motion
        oMi.append(local if jt["parent"] < 0 else oMi[jt["parent"]] @ local)
    out = {}
    for f in spec["frames"]:
        M = np.array(f["M"]).reshape(4, 4)
        out[f["name"]] = M if f["joint"] < 0 else oMi[f["joint"]] @ M
    return out


def _joint_values(spec, q):
    x = np.zeros(len(spec["joints"]))
    for i, jt in enumerate(spec["joints"]):
        x[i] = q[jt["active"]]
    return x


@pytest.mark.parametrize("name", ["anthropomorphic_6r", "stanford", "panda", "planar_3r_mdh"])
def test_spec_reproduces_the_robot(name):
    scene, arm = scene_for(name, labels=False)
    spec = teach_spec(arm)
    robot = arm.robot
    assert [a["name"] for a in spec["active"]] == robot.joint_names
    np.testing.assert_array_equal([a["lower"] for a in spec["active"]], robot.lower)
    np.testing.assert_array_equal([a["upper"] for a in spec["active"]], robot.upper)
    assert spec["frames"][spec["tool"]]["name"] == "tool0"
    assert {n["path"] for n in spec["nodes"]} == set(arm.node_paths())
    assert spec["loops"] == []
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(*arm.limits())
        frames = _spec_frames(spec, _joint_values(spec, q))
        want = robot.frames(q, list(frames))
        for f, T in frames.items():
            np.testing.assert_allclose(T, want[f], atol=1e-12, err_msg=f)


def test_spec_of_a_closed_chain():
    scene, arm = scene_for("parallelogram", labels=False)
    spec = teach_spec(arm)
    robot = arm.robot
    assert [jt["name"] for jt in spec["joints"] if jt["passive"] is not None] == (
        robot.passive_joints
    )
    (a, b), *_ = spec["loops"]
    assert {spec["frames"][a]["name"], spec["frames"][b]["name"]} == {"link_3", "link_4"}
    ref = np.array(spec["reference"])
    assert np.abs(robot.closure_error(ref)).max() < 1e-10
    frames = _spec_frames(spec, robot.full_q(np.array([0.2, -0.3])))
    np.testing.assert_allclose(frames["tool0"], robot.fk([0.2, -0.3]), atol=1e-12)


def test_script_cannot_be_closed_by_names():
    scene, arm = scene_for("planar_2r", labels=False)
    spec = teach_spec(arm)
    spec["name"] = "</script><script>alert(1)</script>"
    js = teach_js(spec)
    assert "</script" not in js.lower()
    assert (
        json.loads(
            re.search(r"robokinTeach\(viewer, (.*), \{\}\);", js).group(1).replace("<\\/", "</")
        )["name"]
        == spec["name"]
    )


def test_pages_with_and_without_the_panel():
    scene, _ = scene_for("planar_2r", q=[0.3, -0.4], labels=False)
    page = scene.html()
    assert "robokinTeach(viewer, {" in page and '"q0":[0.3,-0.4]' in page
    assert "robokinTeach(viewer, {" not in scene.html(teach=False)
    both = catalog_scene(["planar_2r", "planar_3r"])
    assert "robokinTeach(viewer, {" not in both.html()  # one panel per arm: not for a grid


def test_show_returns_the_page_in_an_iframe():
    robot = robokin.load("planar_3r")
    view = robot.show([0.1, 0.2, 0.3], height=400)
    out = view._repr_html_()
    m = re.fullmatch(
        r'<iframe srcdoc="([^"]*)" style="[^"]*height: 400px;[^"]*" (.*)></iframe>', out
    )
    assert m, out[:200]
    page = html.unescape(m.group(1))
    assert page == view.page and page.startswith("<!DOCTYPE html>")
    assert '"q0":[0.1,0.2,0.3]' in page and "MeshCat.Viewer" in page


def test_jog_requests():
    scene, arm = scene_for("anthropomorphic_6r", q=[0.1, -0.5, 0.6, 0.2, 0.3, 0.1], labels=False)
    q = arm.q.copy()
    reply = answer(arm, {"id": 3, "q": q.tolist(), "axis": "x", "step": 0.004, "frame": "base"})
    assert reply["id"] == 3 and reply["message"] is None
    robot = arm.robot
    moved = robot.fk(np.array(reply["q"]))[:3, 3] - robot.fk(q)[:3, 3]
    np.testing.assert_allclose(moved, [0.004, 0, 0], atol=1e-9)
    np.testing.assert_array_equal(arm.q, reply["q"])
    for bad in ({"q": q.tolist()}, {"q": [1, 2], "axis": "x", "step": 1, "frame": "base"}):
        reply = answer(arm, bad)
        assert reply["q"] is None and reply["message"].startswith("bad jog request")


def test_cli_view_html(tmp_path, capsys):
    out = tmp_path / "p.html"
    assert main(["view", "planar_2r", "--html", str(out)]) == 0
    assert "robokinTeach(viewer, {" in out.read_text()
    assert main(["view", "planar_2r", "--html", str(out), "--no-teach"]) == 0
    assert "robokinTeach(viewer, {" not in out.read_text()
    capsys.readouterr()
    missing = tmp_path / "no" / "p.html"
    assert main(["view", "planar_2r", "--html", str(missing)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("robokin: error: ") and err.count("\n") == 1
    assert not missing.parent.exists()


def test_teach_socket_answers_only_its_own_pages():
    websocket = pytest.importorskip("websocket", reason="websocket-client (the test extra)")
    from robokin.viewer import serve

    scene, _ = scene_for("planar_2r", q=[0.3, 0.8], labels=False)
    server = serve(scene, block=False, announce=None)
    url = f"ws://127.0.0.1:{server.port}/teach"
    own = f"http://127.0.0.1:{server.port}"
    try:
        ws = websocket.create_connection(url, origin=own, timeout=10)
        request = {"type": "jog", "id": 1, "q": [0.3, 0.8], "axis": "x", "step": 0.002}
        ws.send(json.dumps({**request, "frame": "base"}))
        reply = json.loads(ws.recv())
        ws.close()
        assert reply["id"] == 1 and reply["message"] is None and len(reply["q"]) == 2
        for bad in ({"origin": "http://evil.example"}, {"origin": own, "host": "evil.example"}):
            with pytest.raises(websocket.WebSocketBadStatusException, match="403"):
                websocket.create_connection(url, timeout=10, **bad)
    finally:
        server.close()


URDF = """<robot name="wheel_arm">
  <link name="base_link"/>
  <link name="a"><visual><geometry><box size="0.1 0.1 0.3"/></geometry></visual></link>
  <link name="b"><visual><geometry><sphere radius="0.05"/></geometry></visual></link>
  <joint name="spin" type="continuous"><parent link="base_link"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0.1 0 0"/><axis xyz="0 0.6 0.8"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0 0.3"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/></joint>
</robot>"""


def test_spec_of_a_foreign_urdf_with_a_continuous_joint(tmp_path):
    path = tmp_path / "wheel_arm.urdf"
    path.write_text(URDF)
    scene, arm = scene_for(str(path), labels=False)
    spec = teach_spec(arm)
    assert [a["kind"] for a in spec["active"]] == ["revolute", "prismatic"]
    assert spec["active"][0]["lower"] == -np.inf and spec["active"][0]["upper"] == np.inf
    assert "-Infinity" in teach_js(spec)  # a JavaScript literal in the page
    robot = arm.robot
    for q in ([0.0, 0.0], [2.5, 0.15], [-3.0, -0.05]):
        frames = _spec_frames(spec, _joint_values(spec, np.array(q)))
        want = robot.frames(np.array(q), list(frames))
        for f, T in frames.items():
            np.testing.assert_allclose(T, want[f], atol=1e-12, err_msg=f)
