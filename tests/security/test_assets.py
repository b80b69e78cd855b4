"""Meshes and textures outside the allowed folders never reach the page or the live scene.

A URDF names a secret file four ways (package://.. escape, file:///, a symlink,
a COLLADA texture outside the folders, a COLLADA "texture" that is not an
image); none of its bytes may appear in the ``--html`` page or in the live
server's page and scene messages, while an allowed mesh and texture do.
"""

from __future__ import annotations

import base64
import binascii
import re
import struct
import urllib.request

import pytest

pytest.importorskip("meshcat")

from robokin.cli.main import main  # noqa: E402

MARKER = b"SECRET-7f3a9c-DO-NOT-LEAK"
PNG = b"\x89PNG\r\n\x1a\n"


def stl(header: bytes) -> bytes:
    """A binary STL with one triangle and the given 80-byte header."""
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    return header.ljust(80, b" ")[:80] + struct.pack("<I", 1) + tri


def collada(images: list[str]) -> str:
    """A one-triangle COLLADA file whose library_images names the given paths."""
    imgs = "".join(
        f'<image id="img{k}"><init_from>{p}</init_from></image>' for k, p in enumerate(images)
    )
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_images>{imgs}</library_images>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def link(k: int, filename: str) -> str:
    return (
        f'<link name="l{k}"><visual><geometry><mesh filename="{filename}"/></geometry>'
        "</visual></link>"
        f'<joint name="j{k}" type="fixed"><parent link="l{k - 1}"/><child link="l{k}"/></joint>'
    )


@pytest.fixture()
def hostile(tmp_path):
    """(urdf path, package dir, secrets, allowed payloads)."""
    outside = tmp_path / "outside"
    outside.mkdir()
    secrets = {
        "stl": stl(MARKER + b"-stl"),
        "png": PNG + MARKER + b"-png" + bytes(range(256)),
        "txt": MARKER + b"-txt\n" * 20,
    }
    for kind, data in secrets.items():
        (outside / f"secret.{kind}").write_bytes(data)
    robot = tmp_path / "robot"
    (robot / "pkgs" / "pkg").mkdir(parents=True)
    good_stl = stl(b"ALLOWED-MESH-1234")
    good_png = PNG + b"ALLOWED-TEXTURE-5678" + bytes(range(64))
    (robot / "good.stl").write_bytes(good_stl)
    (robot / "good.png").write_bytes(good_png)
    (robot / "notimage.txt").write_bytes(MARKER + b"-inside-but-not-an-image")
    (robot / "link.stl").symlink_to(outside / "secret.stl")
    (robot / "tex.dae").write_text(
        collada(["good.png", "../outside/secret.png", "notimage.txt", str(outside / "secret.png")])
    )
    meshes = [
        "package://pkg/../../../outside/secret.stl",
        "package://../outside/secret.stl",
        f"file://{outside / 'secret.stl'}",
        str(outside / "secret.stl"),
        "link.stl",
        str(robot / "link.stl"),
        "../outside/secret.stl",
        "good.stl",
        "tex.dae",
    ]
    body = "".join(link(k, m) for k, m in enumerate(meshes, 1))
    urdf = robot / "robot.urdf"
    urdf.write_text(f'<robot name="hostile"><link name="l0"/>{body}</robot>')
    return urdf, robot / "pkgs", secrets, {"stl": good_stl, "png": good_png}


def b64(text) -> bytes:
    try:
        return base64.b64decode(text)
    except binascii.Error:  # a quoted string that is not base64
        return b""


def decoded(page: str) -> bytes:
    """The page, plus every base64 string in it decoded (messages, then data URLs in them)."""
    out = [page.encode()]
    for blob in re.findall(r'"([A-Za-z0-9+/=]{16,})"', page):
        raw = b64(blob)
        out.append(raw)
        out.extend(b64(inner) for inner in re.findall(rb"base64,([A-Za-z0-9+/=]+)", raw))
    return b"\n".join(out)


def assert_no_secret(blob: bytes, secrets: dict, allowed: dict) -> None:
    assert MARKER not in blob
    for data in secrets.values():
        assert base64.b64encode(data)[:40] not in blob
    # positive controls: the allowed mesh and texture did get in
    assert allowed["stl"] in blob
    assert allowed["png"] in blob


@pytest.mark.slow
def test_html_page_gets_no_byte_of_files_outside(hostile, tmp_path, capsys):
    urdf, pkgs, secrets, allowed = hostile
    page = tmp_path / "out.html"
    code = main(["view", str(urdf), "--html", str(page), "--package-dir", str(pkgs)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    lines = captured.err.splitlines()
    warnings = [ln for ln in lines if ln.strip() and not ln.startswith("wrote ")]
    assert len(warnings) == 1 and warnings[0].startswith("robokin: warning: ")
    assert "skipped 10 " in warnings[0]  # 7 meshes + 3 COLLADA textures
    assert_no_secret(decoded(page.read_text()), secrets, allowed)


@pytest.mark.slow
def test_live_scene_gets_no_byte_of_files_outside(hostile, capsys):
    from robokin import viewer
    from robokin.viewer.server import ViewerServer

    urdf, pkgs, secrets, allowed = hostile
    scene, _ = viewer.scene_for(str(urdf), package_dirs=[str(pkgs)])
    messages = b"\n".join(scene.window.messages())
    with ViewerServer(scene) as server:
        with urllib.request.urlopen(server.url, timeout=10) as resp:
            page = resp.read().decode()
    blob = decoded(page) + messages
    for inner in re.findall(rb"base64,([A-Za-z0-9+/=]+)", messages):
        blob += b64(inner)
    assert_no_secret(blob, secrets, allowed)


def test_collada_is_sanitised_before_pinocchio_and_meshcat(hostile):
    """The COLLADA file the viewer loads names only the allowed texture."""
    from robokin.viewer.assets import confine_urdf

    urdf, pkgs, _, _ = hostile
    text = confine_urdf(urdf.read_text(), urdf, [str(pkgs)])
    dae = re.search(r'filename="([^"]+\.dae)"', text).group(1)
    content = open(dae).read()
    assert "secret" not in content and "notimage" not in content
    assert str((urdf.parent / "good.png").resolve()) in content
    for name in re.findall(r'filename="([^"]+)"', text):
        assert "outside" not in name


@pytest.mark.slow
def test_the_check_sees_a_leak_when_confinement_is_off(hostile, tmp_path, capsys, monkeypatch):
    """Control: without confine_urdf, file:///, a symlink and a COLLADA texture do leak."""
    import robokin.viewer.assets as assets

    urdf, pkgs, secrets, allowed = hostile
    outside = urdf.parent.parent / "outside"
    (urdf.parent / "leak.dae").write_text(collada([str(outside / "secret.png")]))
    body = (
        link(1, f"file://{outside / 'secret.stl'}")
        + link(2, str(urdf.parent / "link.stl"))
        + link(3, str(urdf.parent / "leak.dae"))
    )
    urdf.write_text(f'<robot name="leaky"><link name="l0"/>{body}</robot>')
    monkeypatch.setattr(assets, "confine_urdf", lambda text, *a, **k: text)
    page = tmp_path / "leak.html"
    assert main(["view", str(urdf), "--html", str(page)]) == 0
    blob = decoded(page.read_text())
    assert MARKER + b"-stl" in blob and MARKER + b"-png" in blob


def test_mesh_size_limits(tmp_path, capsys, monkeypatch):
    """One file over MAX_MESH_BYTES, and references past MAX_MESH_TOTAL_BYTES, are skipped."""
    import robokin.viewer.assets as assets

    monkeypatch.setattr(assets, "MAX_MESH_BYTES", 400_000)  # small stand-ins for the limits
    monkeypatch.setattr(assets, "MAX_MESH_TOTAL_BYTES", 1_000_000)
    part = tmp_path / "part.stl"
    with open(part, "wb") as handle:
        handle.truncate(340_000)  # 2 fit in the total, 3 do not
    huge = tmp_path / "huge.stl"
    with open(huge, "wb") as handle:
        handle.truncate(400_001)
    body = "".join(link(k, m) for k, m in enumerate(["part.stl"] * 3 + ["huge.stl"], 1))
    urdf = tmp_path / "r.urdf"
    urdf.write_text(f'<robot name="r"><link name="l0"/>{body}</robot>')
    text = assets.confine_urdf(urdf.read_text(), urdf)
    assert text.count(str(part.resolve())) == 2 and "huge" not in text
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "skipped 2 " in err


PACKAGE_XML = "<package><name>{}</name></package>"


def test_a_package_xml_two_folders_up_allows_nothing(tmp_path, capsys):
    """A package.xml above the URDF's parent (planted in /tmp, say) is no package root."""
    from robokin.viewer.assets import confine_urdf

    (tmp_path / "package.xml").write_text(PACKAGE_XML.format("planted"))
    (tmp_path / "secret.stl").write_bytes(stl(MARKER + b"-stl"))
    here = tmp_path / "a" / "b"
    here.mkdir(parents=True)
    urdf = here / "robot.urdf"
    urdf.write_text(f'<robot name="r"><link name="l0"/>{link(1, "../../secret.stl")}</robot>')
    text = confine_urdf(urdf.read_text(), urdf)
    assert "secret" not in text
    assert "skipped 1 " in capsys.readouterr().err


@pytest.mark.slow
def test_package_root_of_a_ros_layout_and_a_world_writable_one(tmp_path, capsys):
    """<pkg>/urdf/robot.urdf with <pkg>/package.xml: meshes in <pkg> are allowed,
    unless <pkg> is writable by anyone (then its package.xml may be anyone's)."""
    from robokin.viewer.assets import confine_urdf

    pkg = tmp_path / "arm_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "package.xml").write_text(PACKAGE_XML.format("arm_description"))
    (pkg / "meshes" / "base.stl").write_bytes(stl(b"BASE"))
    urdf = pkg / "urdf" / "robot.urdf"
    body = link(1, "package://arm_description/meshes/base.stl") + link(2, "../meshes/base.stl")
    urdf.write_text(f'<robot name="r"><link name="l0"/>{body}</robot>')
    text = confine_urdf(urdf.read_text(), urdf)
    assert text.count(str((pkg / "meshes" / "base.stl").resolve())) == 2
    pkg.chmod(0o777)
    try:
        text = confine_urdf(urdf.read_text(), urdf)
    finally:
        pkg.chmod(0o755)
    assert "base.stl" not in text
    assert "skipped 2 " in capsys.readouterr().err
