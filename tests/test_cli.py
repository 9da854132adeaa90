"""The command line: a thin layer, clear errors, exit code 2 for bad input."""

from __future__ import annotations

from typer.testing import CliRunner

from calib.cli import app

runner = CliRunner()


def test_render_writes_decks_and_meshes(tmp_path):
    res = runner.invoke(app, ["render", "smoke/sandbin", "--out", str(tmp_path), "--set", "depth=0.06"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "bed" / "in.fill").is_file() and (tmp_path / "pass" / "meshes" / "tool.stl").is_file()
    assert "bed.restart" in (tmp_path / "pass" / "in.pass").read_text()


def test_missing_case_file(tmp_path):
    res = runner.invoke(app, ["render", str(tmp_path / "nosuch.yaml"), "--out", str(tmp_path)])
    assert res.exit_code == 2 and "nosuch.yaml" in res.output and "not found" in res.output


def test_bad_override_names_the_parameter(tmp_path):
    res = runner.invoke(app, ["render", "smoke/aor", "--out", str(tmp_path), "--set", "mu_rr=0.3"])
    assert res.exit_code == 2 and "mu_rr" in res.output and "did you mean" in res.output


def test_missing_stl_fails_before_liggghts(tmp_path):
    stl = tmp_path / "tool.stl"
    res = runner.invoke(
        app,
        [
            "simulate",
            "smoke/sandbin",
            "--out",
            str(tmp_path / "run"),
            "--set",
            "tool.kind=stl",
            "--set",
            f"tool.file={stl}",
        ],
    )
    assert res.exit_code == 2 and "tool.stl" in res.output
    assert not (tmp_path / "run" / "beds").exists()  # nothing ran


def test_bad_doe_is_refused_before_anything_runs(tmp_path):
    doe = tmp_path / "doe.yaml"
    doe.write_text("case: smoke/aor\nbudgett: 3\n")
    res = runner.invoke(app, ["run", str(doe), "--out", str(tmp_path / "c")])
    assert res.exit_code == 2 and "doe.yaml:2" in res.output and "budgett" in res.output
    assert not (tmp_path / "c").exists()
