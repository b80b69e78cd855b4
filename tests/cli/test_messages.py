"""The command line's messages: one error prefix, "did you mean", examples, ``wrote PATH``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robokin.cli.main import _commands, build_parser, main

PREFIX = "robokin: error: "


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(PREFIX) and lines[0].count("robokin: error") == 1, err
    return lines[0]


@pytest.mark.parametrize(
    "argv",
    [
        ["--bogus"],
        ["fk", "stanford", "--q", "0,0,0.5,0,0,0", "--bogus"],
        ["fk", "stanford"],
        ["list", "extra"],
        ["workspace", "planar_2r", "--samples", "x"],
    ],
)
def test_argparse_errors_have_one_prefix(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert "robokin: robokin" not in line and "usage:" not in line


def test_a_subcommand_error_names_the_command(capsys):
    code, _, err = run(capsys, "fk", "stanford")
    assert code == 2
    assert one_error_line(err).startswith(PREFIX + "fk: ")


def test_did_you_mean_a_command(capsys):
    code, _, err = run(capsys, "jacobain", "stanford", "--q", "0,0,0.5,0,0,0")
    assert code == 2
    assert "did you mean jacobian?" in one_error_line(err)


def test_did_you_mean_an_option(capsys):
    code, _, err = run(capsys, "fk", "stanford", "--q", "0,0,0.5,0,0,0", "--framee", "tool0")
    assert code == 2
    assert "did you mean --frame?" in one_error_line(err)


def test_did_you_mean_an_arm(capsys):
    code, _, err = run(capsys, "show", "stanfrod")
    assert code == 2
    line = one_error_line(err)
    assert line.startswith(PREFIX + "stanfrod: ") and "did you mean stanford?" in line


def test_no_suggestion_for_a_word_far_from_every_name(capsys):
    code, _, err = run(capsys, "show", "zzzzqqqq")
    assert code == 2 and "did you mean" not in one_error_line(err)


@pytest.mark.parametrize("mod", _commands(), ids=lambda m: m.NAME)
def test_every_help_ends_with_examples(mod):
    sub = next(a for a in build_parser()._actions if getattr(a, "choices", None))
    text = sub.choices[mod.NAME].format_help().rstrip()
    block = text[text.rindex("examples:") :].splitlines()[1:]
    assert 2 <= len(block) <= 3
    assert all(line.strip().startswith("robokin ") for line in block)
    assert any(line.split()[1] == mod.NAME for line in block)


def test_help_exits_0(capsys):
    code, out, _ = run(capsys, "show", "--help")
    assert code == 0 and "examples:" in out


def test_convert_says_what_it_wrote_on_stderr(capsys, tmp_path):
    urdf, xacro = tmp_path / "a.urdf", tmp_path / "a.urdf.xacro"
    code, out, err = run(capsys, "convert", "planar_2r", "-o", str(urdf), "--xacro", str(xacro))
    assert code == 0 and out == ""
    assert err.splitlines() == [f"wrote {xacro}", f"wrote {urdf}"]


def test_simulate_writes_and_says_so_and_json_stdout_stays_clean(capsys, tmp_path):
    meas = tmp_path / "m.csv"
    code, out, err = run(
        capsys, "simulate", "planar_2r", "--poses", "5", "--noise", "0", "-o", str(meas)
    )
    assert code == 0 and f"wrote {meas}" in err.splitlines() and meas.is_file()
    assert "a perturbed" in out


def test_simulate_perturb_0_does_not_say_perturbed(capsys, tmp_path):
    meas = tmp_path / "m.csv"
    code, out, _ = run(
        capsys,
        "simulate",
        "planar_2r",
        "--poses",
        "5",
        "--noise",
        "0",
        "--perturb",
        "0",
        "-o",
        str(meas),
    )
    assert code == 0 and "a perturbed" not in out and "planar_2r" in out


def test_show_prints_beta(capsys, tmp_path):
    path = tmp_path / "h.yaml"
    path.write_text(
        "name: h\nconvention: dh\nlinks:\n"
        "  - {alpha: 0, a: 0.5, d: 0, theta: 0, beta: 0.01}\n"
        "  - {alpha: 0, a: 0.4, d: 0, theta: 0}\n"
    )
    code, out, _ = run(capsys, "show", str(path))
    assert code == 0
    header, row1, row2 = out.splitlines()[1:4]
    assert header.split()[-4:-2] == ["beta", "[rad]"]  # ... beta [rad] joint limits
    assert float(row1.split()[5]) == pytest.approx(0.01)
    assert float(row2.split()[5]) == 0.0
    code, out, _ = run(capsys, "show", str(path), "--json")
    betas = [link["beta"] for link in json.loads(out)["links"]]
    assert betas == pytest.approx([0.01, 0.0])


@pytest.mark.parametrize(
    ("argv", "option", "what"),
    [
        (["fk", "planar_2r", "--q", "0.1,a"], "--q", "value 2 is not a number"),
        (["fk", "planar_2r", "--q", "0.1"], "--q", "expected 2 joint values"),
        (["jacobian", "planar_2r", "--q", "0.1,0.2,0.3"], "--q", "expected 2 joint values"),
        (["redundancy", "planar_2r", "--task", "planar", "--q", "nan,0"], "--q", "not finite"),
        (["ik", "planar_2r", "--xyz", "0.5,0.1,0", "--q0", "x,0"], "--q0", "not a number"),
        (["view", "planar_2r", "--q", "0,b", "--html", "OUT"], "--q", "not a number"),
        (["redundancy", "planar_2r", "--task", "planar", "--q", "0.1"], "--q", "expected 2"),
        (["view", "planar_2r", "--q", "0.1,0.2,0.3", "--html", "OUT"], "--q", "expected 2"),
        (["fk", "planar_2r", "--q", "0,0", "--frame", "link_9"], "--frame", "no frame 'link_9'"),
        (["jacobian", "planar_2r", "--q", "0,0", "--frame", "tool"], "--frame", "no frame"),
        (["ik", "planar_2r", "--xyz", "0.5,0.1,0", "--frame", "x"], "--frame", "no frame"),
        (["jacobian", "planar_2r", "--q", "0,0", "--reference", "body"], "--reference", "body"),
        (["jacobian", "planar_2r", "--q", "0,0", "--analytic", "xyz"], "--analytic", "xyz"),
        (["fk", "planar_2r", "--q", ""], "--q", "expected 2 joint values"),
    ],
)
def test_bad_joint_values_name_source_and_option(capsys, tmp_path, argv, option, what):
    # contract 3: one line `robokin: error: <source>: <where>: <what>`
    argv = [str(tmp_path / "p.html") if a == "OUT" else a for a in argv]
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert line.startswith(f"{PREFIX}planar_2r: {option}: ") and what in line, line
    assert not (tmp_path / "p.html").exists()


def test_an_arm_of_fixed_rows_takes_an_empty_q(capsys, tmp_path):
    # nq = 0: --q '' is its one configuration (fk: the fixed chain; jacobian 6 x 0)
    path = tmp_path / "fixed.yaml"
    path.write_text(
        "name: fixed\nconvention: dh\nlinks:\n"
        "  - {alpha: 0, a: 0.5, d: 0.1, theta: 0.3, joint: fixed}\n"
    )
    code, out, _ = run(capsys, "fk", str(path), "--q", "", "--json")
    assert code == 0
    fk = json.loads(out)
    c, s = np.cos(0.3), np.sin(0.3)
    assert fk["q"] == [] and np.allclose(np.array(fk["T"])[:3, 3], [0.5 * c, 0.5 * s, 0.1])
    code, out, _ = run(capsys, "jacobian", str(path), "--q", "", "--json")
    assert code == 0 and json.loads(out)["J"] == [[]] * 6
