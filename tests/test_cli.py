import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alohamora_lib import COURSE_PARAMS, DEFAULT_PARAMS, EstimatorParams
from alohamora_lib.cli import main


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "alohamora_lib", *args], capture_output=True, text=True, cwd=cwd)


def test_estimate_writes_quaternions_of_every_method(tmp_path, default_root):
    out = tmp_path / "set1.npz"
    assert main(["estimate", "--data", str(default_root), "--set", "1", "--out", str(out), "--alpha", "0.9"]) == 0
    result = np.load(out)
    assert sorted(result.files) == ["accel", "complementary", "complementary_euler", "complementary_offline", "gyro",
                                    "gyro_euler", "inertial", "madgwick", "mahony", "settings", "t", "vicon"]
    # what ran, stored: the course rig's parameters with the time constant of the alpha given (tau = -dt / ln(alpha)
    # = 0.0949 s), which read back as that very instance
    settings = EstimatorParams.from_dict(json.loads(str(result["settings"])))
    assert settings == COURSE_PARAMS.replace(tau=-0.01 / np.log(0.9)) and settings.bias == "none"
    n = result["t"].size
    assert all(result[k].shape == (n, 4) for k in ("accel", "complementary", "gyro", "madgwick", "mahony", "vicon"))
    assert result["t"][0] > 1e9  # the file's own timestamps
    assert np.allclose(np.linalg.norm(result["gyro"], axis=1), 1)
    assert Rotation.from_quat(result["vicon"][:1]).magnitude()[0] < np.pi


def test_estimate_parameters_round_trip_through_the_printed_line_and_the_npz(tmp_path, default_root, capsys):
    out = tmp_path / "set3.npz"
    assert main(["estimate", "--data", str(default_root), "--set", "3", "--out", str(out), "--tau", "0.5",
                 "--bias", "rest", "--params", "tau_acc=2, bias_in_motion=False, gate=None, beta=0.1"]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("settings ("))
    chosen = COURSE_PARAMS.replace(tau=0.5, bias="rest", tau_acc=2.0, bias_in_motion=False, gate=None, beta=0.1)
    assert EstimatorParams.parse(line.split("): ", 1)[1]) == chosen     # what ran, said in one line
    assert EstimatorParams.from_dict(json.loads(str(np.load(out)["settings"]))) == chosen   # and stored
    assert main(["estimate", "--data", str(default_root), "--set", "3", "--out", str(out), "--force",
                 "--params", "alpha=0.9"]) == 2
    assert "EstimatorParams has no alpha; its fields: tau, gate," in capsys.readouterr().err


def test_parameters_refuse_what_is_not_a_tunable_or_not_a_value():
    assert DEFAULT_PARAMS.replace(tau_acc=1.5).tau_acc == 1.5 and DEFAULT_PARAMS.tau_acc == 3.0   # frozen
    with pytest.raises(Exception, match="must be a number > 0"):
        DEFAULT_PARAMS.replace(bias_memory=-1.0)
    with pytest.raises(Exception, match="must be True or False"):
        DEFAULT_PARAMS.replace(bias_at_rest=1)
    with pytest.raises(Exception, match="must be one of 'learn', 'rest', 'none', got None"):
        DEFAULT_PARAMS.replace(bias=None)        # "no bias" is spelled one way
    with pytest.raises(Exception, match=r"tau \(time constant.*must be a number >= 0 \(inf allowed\)"):
        DEFAULT_PARAMS.replace(tau=-1.0)
    with pytest.raises(Exception, match="'x' is not a number"):
        EstimatorParams.parse("tau_acc=x s")
    with pytest.raises(Exception, match="alpha is the gyro weight and must lie in"):
        DEFAULT_PARAMS.with_alpha(1.5)
    assert DEFAULT_PARAMS.with_alpha(0.96).tau == pytest.approx(-0.01 / np.log(0.96))
    for p in (DEFAULT_PARAMS, COURSE_PARAMS, DEFAULT_PARAMS.replace(tau=np.inf, gate=None)):
        assert EstimatorParams.parse(p.describe()) == p
        assert EstimatorParams.from_dict(json.loads(json.dumps(p.as_dict()))) == p


@pytest.mark.slow  # a whole set animated, 6-16 s
def test_report_writes_each_sets_animation(tmp_path, default_root):
    from PIL import Image

    assert main(["report", "--data", str(default_root), "--out", str(tmp_path), "--sets", "3"]) == 0
    movie = [p for p in tmp_path.iterdir() if p.stem == "set3-rotplot"]
    assert len(movie) == 1
    if movie[0].suffix == ".gif":  # the whole 30 s set at twice real time and 10 fps
        assert 148 <= Image.open(movie[0]).n_frames <= 152


def test_estimate_on_a_test_set_has_no_vicon(tmp_path, default_root):
    out = tmp_path / "set3.npz"
    assert main(["estimate", "--data", str(default_root), "--set", "3", "--out", str(out)]) == 0
    assert "vicon" not in np.load(out).files


def test_report_writes_figures_and_tables(tmp_path, default_root):
    out = tmp_path / "report"
    assert main(["report", "--data", str(default_root), "--out", str(out), "--no-animation"]) == 0
    assert {p.name for p in out.glob("*.png")} == {"set1-euler.png", "set2-euler.png", "set3-euler.png"}
    table = json.loads((out / "errors.json").read_text())
    assert set(table["sets"]) == {"1", "2"}
    assert table["sets"]["1"]["errors"]["complementary"]["tilt_mean"] > 0
    assert "| 1 |" in (out / "errors.md").read_text()


def test_python_m_alohamora_lib_lists_its_commands():
    proc = run("--help")
    assert proc.returncode == 0, proc.stderr
    assert all(command in proc.stdout for command in ("estimate", "report", "site", "synthesize", "assignments"))


def test_bad_input_in_a_process_of_its_own_is_one_line_on_stderr_and_exit_code_2(tmp_path, default_root):
    proc = run("estimate", "--data", str(default_root), "--set", "42", "--out", "x.npz", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith("error: no set 42")
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


@pytest.mark.parametrize("args, message", [
    (["estimate", "--set", "42", "--out", "x.npz"], "no set 42"),
    (["estimate", "--data", "no/such/folder", "--set", "1", "--out", "x.npz"], "does not exist"),
    (["report", "--data", "no/such/folder", "--out", "r"], "does not exist"),
    (["report", "--out", "r", "--sets", "7"], "no set(s) [7]"),
])
def test_bad_input_is_one_clear_line_and_exit_code_2(tmp_path, default_root, args, message, cli):
    if "--data" not in args:
        args = args[:1] + ["--data", str(default_root)] + args[1:]
    proc = cli(*args, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ") and message in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def test_bad_alpha_is_an_argument_error(tmp_path, default_root, cli):
    proc = cli("estimate", "--data", str(default_root), "--set", "1", "--out", "x.npz", "--alpha", "2", cwd=tmp_path)
    assert proc.returncode == 2 and "alpha must lie in [0, 1]" in proc.stderr


def test_report_and_synthesize_refuse_a_folder_they_did_not_make(tmp_path, default_root):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["report", "--data", str(default_root), "--out", str(tmp_path), "--no-animation"]) == 2
    assert main(["synthesize", "--out", str(tmp_path)]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_synthesize_regenerates_the_default_data(tmp_path):
    assert main(["synthesize", "--out", str(tmp_path / "d")]) == 0
    assert (tmp_path / "d" / "Train" / "IMU" / "imuRaw1.mat").is_file()
    assert (tmp_path / "d" / "Test" / "IMU" / "imuRaw3.mat").is_file()


def test_a_wrong_data_variable_is_an_error_on_the_command_line_not_a_fallback(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ALOHAMORA_DATA", str(tmp_path / "typo"))
    assert main(["estimate", "--set", "1", "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err
    assert "typo" in err and "does not exist" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.npz").exists()


def test_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as code:
        main(["estimate", "--out", "x.npz"])
    err = capsys.readouterr().err
    assert code.value.code == 2 and len(err.strip().splitlines()) == 1 and "--help" in err


def test_site_refuses_a_folder_it_did_not_make_before_running_any_lesson(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    proc = run("site", "--out", str(tmp_path))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "not made by 'site'" in proc.stderr and (tmp_path / "notes.txt").read_text() == "mine"


def test_site_sources_hide_the_setup_cells_and_list_every_lesson(tmp_path):
    from alohamora_lib.site import CONF, _source, lessons

    _source(tmp_path, "the generated default data")
    index = (tmp_path / "index.md").read_text()
    assert all(p.stem in index for p in lessons()) and "the generated default data" in index
    first = json.loads((tmp_path / lessons()[0].name).read_text())
    setup = [c for c in first["cells"] if "setup" in c["metadata"].get("tags", [])]
    assert setup and all("remove-cell" in c["metadata"]["tags"] for c in setup)
    assert "http" not in CONF and 'nb_execution_mode = "force"' in CONF
