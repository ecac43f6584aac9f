"""Bad scenes and numerical failures raise the documented exceptions with the
CLI's one-line message (what `pqcontact run` prints after `error: `)."""

import subprocess
import tomllib

import pytest

import pqcontact
from conftest import ROOT

BAR = (ROOT / "scenes" / "bar_impact.toml").read_text()


def cli_error(cli, scene_path, tmp_path):
    """The CLI's error line for `run scene_path`, without "error: "."""
    p = subprocess.run(
        [str(cli), "run", str(scene_path), "--out", str(tmp_path / "out"), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 1, p.stderr
    [line] = p.stderr.splitlines()
    assert line.startswith("error: ")
    return line[len("error: ") :]


@pytest.mark.parametrize(
    "edit",
    [
        ("\ndt = 0.005", "\ndt = -0.005"),  # a value out of range: names field and value
        ("elements = 40", "elements = 0"),
        ("velocity = 0.1", 'velocity = "fast"'),  # a type error: line and column
        ("[time]", "[time"),  # not TOML
        ("t_end = 0.4", "t_end = 0.4\nt_ned = 1.0"),  # an unknown key
    ],
    ids=["negative-dt", "no-elements", "string-velocity", "syntax", "unknown-key"],
)
def test_a_bad_scene_file_raises_scene_error_with_the_cli_message(edit, cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAR.replace(*edit, 1))
    with pytest.raises(pqcontact.SceneError) as e:
        pqcontact.load_scene(path)
    assert isinstance(e.value, ValueError)
    message = str(e.value)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    assert message == cli_error(cli, path, tmp_path)


def test_a_bad_dict_names_the_field_and_the_value():
    scene = tomllib.loads(BAR)
    scene["time"]["dt"] = -0.005
    with pytest.raises(pqcontact.SceneError) as e:
        pqcontact.Scene.from_dict(scene, file="my scene")
    assert str(e.value).startswith("my scene: time.dt = -0.005: "), str(e.value)


def test_a_value_with_no_toml_form_is_a_type_error():
    scene = tomllib.loads(BAR)
    scene["time"]["dt"] = object()
    with pytest.raises(TypeError, match=r"^time\.dt: a object has no TOML form"):
        pqcontact.Scene.from_dict(scene)


def test_a_dict_equals_its_file():
    a = pqcontact.run(pqcontact.Scene.from_dict(tomllib.loads(BAR)))
    b = pqcontact.run(pqcontact.Scene.from_toml(BAR))
    assert a.summary["contacts"] == b.summary["contacts"]
    assert all((a.history[k] == b.history[k]).all() for k in a.history)


def test_a_numerical_failure_raises_numerical_error_with_the_cli_message(cli, tmp_path):
    # Newmark outside its stable range (beta < gamma/2) diverges at step 4
    text = BAR.replace("beta = 0.25", "beta = 0.01").replace("gamma = 0.5", "gamma = 0.9")
    path = tmp_path / "unstable.toml"
    path.write_text(text)
    with pytest.raises(pqcontact.NumericalError) as e:
        pqcontact.run(pqcontact.load_scene(path))
    message = str(e.value)
    assert message.startswith("step 4, t = 0.02: the run diverged"), message
    assert "; try: " in message
    assert message == cli_error(cli, path, tmp_path)
    # the steps done come with the exception, as the failed run's files would
    assert e.value.summary["status"] == "failed"
    assert e.value.summary["steps_completed"] == 3
    assert e.value.history["t"].tolist() == [0.0, 0.005, 0.01, 0.015]
    assert e.value.dir is None


def test_a_failed_run_with_out_writes_the_marked_folder(tmp_path):
    text = BAR.replace("beta = 0.25", "beta = 0.01").replace("gamma = 0.5", "gamma = 0.9")
    with pytest.raises(pqcontact.NumericalError) as e:
        pqcontact.run(pqcontact.Scene.from_toml(text), out=tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert str(e.value.dir) == str(tmp_path / "out.failed")
    assert (tmp_path / "out.failed" / "summary.json").exists()


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError, match="nope.toml"):
        pqcontact.load_scene(tmp_path / "nope.toml")
