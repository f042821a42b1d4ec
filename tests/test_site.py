"""The ``site`` command's failures: a lesson that fails is named with its cell and its own error, in one line."""
import json

import nbformat
import pytest


@pytest.fixture
def named_failures(tmp_path, monkeypatch):
    """myst-nb's executor with the site's hook (``site.FAILURE_HOOK``) around it, as the site's conf.py runs it."""
    import myst_nb.core.execute.direct as direct

    from alohamora_lib.site import FAILURE_HOOK

    monkeypatch.setattr(direct, "single_nb_execution", direct.single_nb_execution)  # undone after the test
    monkeypatch.setenv("ALOHAMORA_SITE_FAILURE", str(tmp_path / "failure.json"))
    exec(compile(FAILURE_HOOK, "conf.py", "exec"), {})
    return direct.single_nb_execution, tmp_path / "failure.json"


def test_a_failing_lesson_is_named_with_its_cell_and_its_own_error(tmp_path, named_failures):
    from alohamora_lib.site import _failure_text

    run, failure = named_failures
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# A lesson"),
                                         nbformat.v4.new_code_cell("x = 1"),
                                         nbformat.v4.new_code_cell(
                                             "\n# the training sets\nassert x == 2, 'no training set'")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    result = run(nb, cwd=str(tmp_path), timeout=120, allow_errors=False, meta_override=True)
    assert result.err is not None
    assert json.loads(failure.read_text())["cell"] == 2
    sphinx_said = ("Extension error (myst_nb.sphinx_):\nHandler <function ...> threw an exception\n"
                   "ExecutionError: /tmp/x/src/00-start-here.ipynb\nPlease also report this if it was a user error, "
                   "so that a better error message can be provided next time.\nA bug report can be filed in the "
                   "tracker at <https://github.com/sphinx-doc/sphinx/issues>. Thanks!")
    text = _failure_text(failure, sphinx_said)
    assert text == ("the site could not be built: lesson 00-start-here failed, cell 2 (# the training sets): "
                    "AssertionError: no training set"), text


def test_without_the_hooks_report_sphinx_crash_text_is_left_out(tmp_path):
    from alohamora_lib.site import _failure_text

    said = "Running Sphinx v8\nconf.py: NameError: name 'x' is not defined\nPlease report this at sphinx-doc\n"
    assert _failure_text(tmp_path / "none.json", said) == ("the site could not be built: conf.py: NameError: name 'x' "
                                                           "is not defined")


def test_site_data_must_be_a_course_data_folder_and_jobs_at_least_1(tmp_path):
    from alohamora_lib.errors import AlohamoraDataError
    from alohamora_lib.site import build_site

    (tmp_path / "data").mkdir()
    with pytest.raises(AlohamoraDataError, match="no data sets in .*data: expected Train/IMU/imuRawN.mat"):
        build_site(tmp_path / "site", tmp_path / "data")
    for jobs in (0, -1, 1.5, True):
        with pytest.raises(AlohamoraDataError, match=r"jobs \(--jobs\) must be a whole number of lessons, at least 1"):
            build_site(tmp_path / "site", jobs=jobs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]  # no site folder left behind
