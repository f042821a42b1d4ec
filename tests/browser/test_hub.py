"""A real JupyterHub with the course on it, driven in Chromium as the instructor and two students would.

The hub runs ``classroom/hub/jupyterhub_config.py`` unchanged (JupyterHub from PyPI, its proxy
configurable-http-proxy from npm in ``.ci/node``, the built-in ``dummy`` login and ``simple``
spawner, each user's folder and nbgrader's exchange in a temporary folder, the course data through
``ALOHAMORA_DATA``: the course data when found, else the default data). One week of lesson 05:

1. the instructor builds the course folder (``assignments build``) and releases the lesson through
   nbgrader's exchange (``nbgrader release_assignment``);
2. two students log in on the hub's login page; each fetches the lesson from JupyterLab's
   Assignments panel (nbgrader's lab extension); alice opens the notebook from the panel and writes
   the graded functions: each solution cell gets the source notebook's solution, set in the open
   notebook's cell model in the page and saved with JupyterLab's save command (not typed key by key);
   bob leaves his untouched; each submits from the panel;
3. the instructor collects (``nbgrader collect``), grades with the library's command
   (``python -m alohamora_lib assignments grade submitted --course . --feedback feedback``), which
   writes the feedback pages where nbgrader expects them, and releases them
   (``nbgrader release_feedback``);
4. each student fetches the feedback from the panel, opens it from the panel's link and the file
   browser in JupyterLab's HTML viewer, and sees their own points: alice 5 of 5 autograded, bob 0.

The instructor's steps are commands, run as in a terminal of the instructor's server (in the
course folder, with the environment the hub gives every server): nbgrader's formgrader does not
run the library's grader, and a terminal's keystrokes are not worth driving. The course data must
be unchanged at the end. Screenshots of the panels and the feedback pages go to the artifacts folder.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from harness import HANG, CHROMIUM, FLAGS, free_port, stop, wait_for_url
from paths import DEFAULT_DATA, REPO, course_data_root

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("hub")]

CONFIG = REPO / "classroom" / "hub" / "jupyterhub_config.py"
PROXY_BIN = REPO / ".ci" / "node" / "node_modules" / ".bin"
LESSON = "05-complementary-filter"
PASSWORD = "alohamora-test"
LAPTOP = {"width": 1366, "height": 768}


def _missing() -> str | None:
    try:
        import jupyterhub  # noqa: F401  (only whether it imports)
    except ImportError:
        return "jupyterhub is not installed: pip install -r requirements.txt"
    if not (PROXY_BIN / "configurable-http-proxy").exists() and not shutil.which("configurable-http-proxy"):
        return "configurable-http-proxy is not installed: npm ci --prefix .ci/node"
    return None


if _missing() and not os.environ.get("ALOHAMORA_REQUIRE_BROWSER"):
    pytest.skip(f"hub test: {_missing()}", allow_module_level=True)


def snapshot(folder: Path) -> dict:
    """Every file under ``folder``: its size and modification time (to show that nothing wrote into it)."""
    return {str(p): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(folder.rglob("*")) if p.is_file()}


def solutions(lesson: str) -> dict:
    """The source notebook's autograded solution cells, ``{grade_id: code}``, without nbgrader's markers."""
    import nbformat

    nb = nbformat.read(REPO / "notebooks" / f"{lesson}.ipynb", as_version=4)
    return {c.metadata["nbgrader"]["grade_id"]: re.sub(r"(?m)^\s*### (BEGIN|END) SOLUTION\n?", "", c.source)
            for c in nb.cells if c.metadata.get("nbgrader", {}).get("solution")
            and not c.metadata["nbgrader"].get("grade")}


class Hub:
    """``jupyterhub -f classroom/hub/jupyterhub_config.py`` over a temporary root, and one Chromium."""

    def __init__(self, data: Path):
        self.data, self.timings = data, []

    def __enter__(self) -> Hub:
        from playwright.sync_api import sync_playwright

        self._tmp = tempfile.TemporaryDirectory(prefix="alohamora-hub-")
        self.root = Path(self._tmp.name)
        self.port, api, hub_port = free_port(), free_port(), free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.env = dict(os.environ, ALOHAMORA_HUB_ROOT=str(self.root), ALOHAMORA_DATA=str(self.data),
                        ALOHAMORA_HUB_PASSWORD=PASSWORD,
                        PATH=os.pathsep.join([str(PROXY_BIN), str(Path(sys.executable).parent), os.environ["PATH"]]))
        self.env.pop("MPLBACKEND", None)
        self.log = open(self.root / "hub.log", "w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "jupyterhub", "-f", str(CONFIG), "--ip=127.0.0.1", f"--port={self.port}",
             f"--JupyterHub.hub_port={hub_port}", f"--ConfigurableHTTPProxy.api_url=http://127.0.0.1:{api}"],
            cwd=self.root, env=self.env, stdout=self.log, stderr=subprocess.STDOUT)
        try:
            self._wait(f"{self.base}/hub/login")
            self._pw = sync_playwright().start()
            self.browser = self._pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        except BaseException:
            self._stop()
            raise
        return self

    def _wait(self, url: str) -> None:
        try:
            wait_for_url(url, self.proc)
        except RuntimeError as exc:
            raise RuntimeError(f"the hub did not answer at {url} ({exc}); its log ends with:\n{self.tail()}") from None

    def tail(self) -> str:
        self.log.flush()
        return (self.root / "hub.log").read_text()[-3000:]

    def home(self, user: str) -> Path:
        """The user's folder (the config's ``home/<user>``), with JupyterLab's news pop-up off and the app
        exposed to the page (``window.jupyterapp``), as :mod:`harness` sets them for a plain JupyterLab."""
        home = self.root / "home" / user
        settings = home / ".jupyter" / "lab" / "user-settings" / "@jupyterlab"
        (settings / "apputils-extension").mkdir(parents=True, exist_ok=True)
        (settings / "apputils-extension" / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False}))
        (home / ".jupyter" / "jupyter_server_config.json").write_text(
            json.dumps({"LabApp": {"expose_app_in_browser": True}}))
        return home

    def run(self, *cmd: str, cwd: Path) -> str:
        """An instructor's command in ``cwd``, with the environment the hub gives a server; its output."""
        env = dict(self.env, HOME=str(self.home("instructor")), JUPYTER_CONFIG_PATH=str(CONFIG.parent),
                   ALOHAMORA_EXCHANGE=str(self.root / "exchange"), ALOHAMORA_STUDENT="")
        start = time.monotonic()
        proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
        self.timings.append((" ".join(Path(c).name if c == sys.executable else c for c in cmd[:4]),
                             time.monotonic() - start))
        out = proc.stdout + proc.stderr
        assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{out[-3000:]}"
        return out

    def login(self, user: str):
        """A browser page of its own, logged in as ``user`` on the hub's login page, on the user's JupyterLab."""
        self.home(user)
        context = self.browser.new_context(viewport=LAPTOP)
        page = context.new_page()
        page.goto(f"{self.base}/hub/login")
        page.fill("#username_input", user)
        page.fill("#password_input", PASSWORD)
        page.click("#login_submit")
        page.wait_for_url(re.compile(rf"/user/{user}/lab"), timeout=HANG * 1000)
        page.wait_for_function("() => window.jupyterapp && window.jupyterapp.started !== undefined",
                               timeout=HANG * 1000)
        page.wait_for_selector("#jp-main-dock-panel .lm-TabBar-tab", timeout=HANG * 1000)
        return page

    def _stop(self) -> None:
        stop(self.proc, grace=30)  # the hub stops the users' servers and its proxy on its way out
        self.log.close()

    def __exit__(self, *exc):
        try:
            if hasattr(self, "browser"):
                self.browser.close()
                self._pw.stop()
        finally:
            self._stop()
            self._tmp.cleanup()


# --- the Assignments panel (nbgrader's lab extension; its element ids) ----------------------------------------

def open_assignments(page) -> None:
    """Nbgrader > Assignments, from JupyterLab's menu bar."""
    page.locator("#jp-menu-panel .lm-MenuBar-itemLabel", has_text="Nbgrader").click()
    page.locator('#jp-mainmenu-nbgrader li[data-command="nbgrader:open-assignment-list"]').click()
    page.wait_for_selector("#released_assignments_list", timeout=HANG * 1000)


def assignment_rows(page, name: str, count: int = 1):
    """The rows of the panel's list ``name`` (released, fetched, submitted) once it shows ``count`` of them."""
    rows = page.locator(f"#{name}_assignments_list > .list_item")
    for _ in range(2):
        try:
            page.wait_for_function("([s, n]) => document.querySelectorAll(s).length === n",
                                   arg=[f"#{name}_assignments_list > .list_item", count], timeout=30_000)
            return rows
        except Exception:
            page.locator("#refresh_assignments_list").click()  # the lists are read when the panel opens
    raise AssertionError(f"the Assignments panel's {name} list does not show {count} assignment(s): "
                         + page.locator("#assignments").inner_text()[:800])


def fetch(page) -> None:
    rows = assignment_rows(page, "released")
    assert LESSON in rows.first.inner_text()
    rows.first.locator(".item_status button", has_text="Fetch").click()
    assignment_rows(page, "fetched")


def submit(page) -> None:
    assignment_rows(page, "fetched").first.locator(".item_status button", has_text="Submit").click()
    assert LESSON in assignment_rows(page, "submitted").first.inner_text()


def write_solutions(page, code: dict) -> None:
    """Open the lesson from the panel (its notebook's row), put ``code`` into its solution cells, save."""
    page.locator("#fetched_assignments_list a", has_text=LESSON).first.click()  # expand: its notebooks
    page.locator("#fetched_assignments_list .list_item .item_name a", has_text=LESSON).last.click()
    page.wait_for_function(f"() => {{ const w = window.jupyterapp.shell.currentWidget;"
                           f" return w && w.context && w.context.path.endsWith('{LESSON}.ipynb') && w.context.isReady"
                           f" && w.content.model && w.content.model.cells.length > 0; }}",
                           timeout=HANG * 1000)
    done = page.evaluate("""(code) => {
      const panel = window.jupyterapp.shell.currentWidget, cells = panel.content.model.cells, done = [];
      for (let i = 0; i < cells.length; i++) {
        const meta = cells.get(i).getMetadata('nbgrader');
        if (meta && code[meta.grade_id] !== undefined) {
          cells.get(i).sharedModel.setSource(code[meta.grade_id]); done.push(meta.grade_id);
        }
      }
      return done;
    }""", code)
    assert sorted(done) == sorted(code), (done, sorted(code))
    page.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
    page.wait_for_function("() => !window.jupyterapp.shell.currentWidget.context.model.dirty", timeout=HANG * 1000)
    page.evaluate("window.jupyterapp.commands.execute('application:close')")  # back to the Assignments tab
    page.locator("#jp-main-dock-panel .lm-TabBar-tab", has_text="Assignments").click()


def open_feedback(page) -> str:
    """Fetch Feedback in the panel, follow its "view feedback" link, open the page: the text it shows."""
    row = assignment_rows(page, "submitted").first
    row.locator(".item_status button", has_text="Fetch Feedback").click()
    page.locator("#submitted_assignments_list a", has_text="view feedback").first.click(timeout=HANG * 1000)
    listing = page.locator(".jp-DirListing-item", has_text=f"{LESSON}.html")
    listing.wait_for(timeout=HANG * 1000)
    listing.dblclick()
    frame = page.frame_locator(".jp-HTMLViewer iframe")
    frame.locator("body", has_text="Autograded").wait_for(timeout=HANG * 1000)
    return frame.locator("body").inner_text()


def test_a_week_of_lesson_05_on_a_real_hub(artifacts):
    started = time.monotonic()
    data = course_data_root() or DEFAULT_DATA
    before = snapshot(data)
    code = solutions(LESSON)
    with Hub(data) as hub:
        course = hub.home("instructor") / "course"
        hub.run(sys.executable, "-m", "alohamora_lib", "assignments", "build", "--out", str(course), cwd=course.parent)
        hub.run(sys.executable, "-m", "nbgrader", "release_assignment", LESSON, cwd=course)

        students = {user: hub.login(user) for user in ("alice", "bob")}
        for user, page in students.items():
            open_assignments(page)
            fetch(page)
            if user == "alice":
                write_solutions(page, code)
            submit(page)
            page.screenshot(path=str(artifacts / f"hub-{user}-submitted.png"))
        submitted = time.monotonic()

        collected = hub.run(sys.executable, "-m", "nbgrader", "collect", LESSON, cwd=course)
        graded = hub.run(sys.executable, "-m", "alohamora_lib", "assignments", "grade", "submitted", "--course", ".",
                         "--json", "scores.json", "--feedback", "feedback", cwd=course)
        released = hub.run(sys.executable, "-m", "nbgrader", "release_feedback", LESSON, cwd=course)
        grading = time.monotonic()
        scores = {r["student"]: r for r in json.loads((course / "scores.json").read_text())}

        pages = {}
        for user, page in students.items():
            pages[user] = open_feedback(page)
            page.screenshot(path=str(artifacts / f"hub-{user}-feedback.png"))
    print(f"hub: up to the submissions {submitted - started:.0f} s, collect + grade + release feedback "
          f"{grading - submitted:.0f} s, in all {time.monotonic() - started:.0f} s (data: {data.name}); the commands: "
          + ", ".join(f"{what} {s:.0f} s" for what, s in hub.timings))

    assert set(scores) == {"alice", "bob"}, (collected, graded)
    assert scores["alice"]["auto_points"] == scores["alice"]["auto_max"] == 5, graded
    assert scores["bob"]["auto_points"] == 0, graded
    assert "Autograded: 5 / 5 points" in pages["alice"] and "Feedback: alice" in pages["alice"], pages["alice"][:600]
    assert "Autograded: 0 / 5 points" in pages["bob"] and "Feedback: bob" in pages["bob"], pages["bob"][:600]
    assert "alice" in released and "bob" in released
    assert snapshot(data) == before, "something wrote into the course data"
