"""A JupyterLab (or Voilà) server and headless Chromium, driven by Playwright, for the browser tests.

Recipe: Debian's Chromium (``apt-get install chromium``; Playwright never downloads a
browser here), a server with throwaway config/runtime/settings folders, a token, and the
notebooks copied to a temporary folder so that nothing is written into the repository.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TOKEN = "alohamora-test"
#: s: the bound of every wait for a server, a page or a kernel, against a hang only: each wait ends as soon as
#: what it waits for is there, so a busy machine (a CPU-bound process on every core) is slower, not failed.
HANG = 300


def stop(proc: subprocess.Popen, grace: float) -> None:
    """End a server: ask it to stop, and kill it if it is still there after ``grace`` s."""
    proc.terminate()
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)


def missing() -> str | None:
    """Why the browser tests cannot run here, or None."""
    try:
        import playwright  # noqa: F401  (only whether it imports)
    except ImportError:
        return "playwright is not installed"
    if not Path(CHROMIUM).exists():
        return "chromium is not installed"
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_url(url: str, proc: subprocess.Popen, seconds: float = HANG) -> None:
    """Return once ``url`` answers; raise if ``proc`` (its server) exits first or ``seconds`` pass."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError(f"the server exited with code {proc.returncode}")
        try:
            urllib.request.urlopen(url, timeout=2)
            return
        except OSError:
            time.sleep(0.3)
    raise RuntimeError(f"no answer from {url} after {seconds:.0f} s")


class Lab:
    """A JupyterLab server over a copy of ``notebooks/`` and one Chromium; a context manager.

    ``env`` adds environment variables for the kernels (e.g. ``ALOHAMORA_DATA``);
    ``voila`` serves the copy with Voilà instead of JupyterLab.
    """

    def __init__(self, env: dict | None = None, voila: bool = False):
        self.extra_env, self.voila = dict(env or {}), voila
        self.pages = 0

    def __enter__(self) -> Lab:
        from playwright.sync_api import sync_playwright
        self._tmp = tempfile.TemporaryDirectory(prefix="alohamora-browser-")
        tmp = Path(self._tmp.name)
        self.work = tmp / "work"
        shutil.copytree(REPO / "notebooks", self.work)
        if self.voila:  # as `voila notebooks/...` run from the repository: Voilà reads voila.json in its cwd
            shutil.copy(REPO / "voila.json", self.work)
        env = dict(os.environ, **self.extra_env)
        for name in ("JUPYTER_CONFIG_DIR", "JUPYTER_RUNTIME_DIR", "JUPYTERLAB_SETTINGS_DIR",
                     "JUPYTERLAB_WORKSPACES_DIR", "IPYTHONDIR", "MPLCONFIGDIR"):
            env[name] = str(tmp / name.lower())
        env.pop("MPLBACKEND", None)
        settings = Path(env["JUPYTERLAB_SETTINGS_DIR"]) / "@jupyterlab"
        (settings / "apputils-extension").mkdir(parents=True)
        (settings / "apputils-extension" / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False}))
        (settings / "notebook-extension").mkdir(parents=True)  # render every cell, not only those in view
        self._tracker = settings / "notebook-extension" / "tracker.jupyterlab-settings"
        self._tracker.write_text(json.dumps({"windowingMode": "none"}))
        for attempt in range(3):  # a port found free can be taken by another process before the server binds it
            self._start_server(env, tmp)
            try:
                if self.voila:
                    _wait_for_port(self.port, self.server)
                else:
                    wait_for_url(self.ready, self.server)
                break
            except RuntimeError as exc:
                exited = self.server.poll() is not None  # died on its own (a taken port), not slow
                self._stop_server()
                if attempt == 2 or not exited:
                    tail = (tmp / "server.log").read_text()[-1500:]
                    raise RuntimeError(f"{exc}; the server's log ends with:\n{tail}") from None
        try:
            self._pw = sync_playwright().start()
            self.browser = self._pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        except BaseException:
            self._stop_server()
            raise
        return self

    def _start_server(self, env, tmp):
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        if self.voila:
            cmd = [sys.executable, "-m", "voila", "--no-browser", f"--port={self.port}", "--Voila.ip=127.0.0.1",
                   f"--Voila.root_dir={self.work}"]
            self.ready = f"{self.base}/voila/static/voila.js"  # not / (a request for a notebook runs it)
        else:
            cmd = [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--ServerApp.ip=127.0.0.1",
                   f"--ServerApp.port={self.port}", "--allow-root", f"--IdentityProvider.token={TOKEN}",
                   f"--ServerApp.root_dir={self.work}", "--LabApp.expose_app_in_browser=True"]
            self.ready = f"{self.base}/api/status?token={TOKEN}"
        self.log = open(tmp / "server.log", "a")
        self.server = subprocess.Popen(cmd, env=env, cwd=self.work, stdout=self.log, stderr=subprocess.STDOUT)

    def _stop_server(self):
        stop(self.server, grace=15)
        self.log.close()

    def __exit__(self, *exc):
        try:
            self.browser.close()
            self._pw.stop()
        finally:
            self._stop_server()
            self._tmp.cleanup()

    @contextlib.contextmanager
    def default_windowing(self):
        """Pages opened inside render lazily, as JupyterLab does by default (cells out of view are not laid out)."""
        saved = self._tracker.read_text()
        self._tracker.unlink()
        try:
            yield
        finally:
            self._tracker.write_text(saved)

    @contextlib.contextmanager
    def page(self, size=(1366, 768)):
        """A fresh browser page of ``size`` (width, height) px."""
        context = self.browser.new_context(viewport={"width": size[0], "height": size[1]})
        try:
            yield context.new_page()
        finally:
            context.close()

    def shutdown_kernels(self):
        """Stop every kernel of the server (between lessons, to keep memory low)."""
        req = urllib.request.Request(f"{self.base}/api/kernels?token={TOKEN}")
        for kernel in json.load(urllib.request.urlopen(req, timeout=10)):
            urllib.request.urlopen(urllib.request.Request(
                f"{self.base}/api/kernels/{kernel['id']}?token={TOKEN}", method="DELETE"), timeout=10)


@contextlib.contextmanager
def browser():
    """Headless Chromium alone (for static pages: the site, a feedback page); yields the browser."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        try:
            yield chromium
        finally:
            chromium.close()


def _wait_for_port(port: int, proc: subprocess.Popen, seconds: float = HANG) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError(f"the server exited with code {proc.returncode}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.3)
    raise RuntimeError(f"nothing listens on port {port} after {seconds:.0f} s")


IDLE = "document.body.innerText.includes('| Idle')"


def open_notebook(page, lab: Lab, name: str, *, hide_sidebar: bool = False):
    """Open ``name`` alone in JupyterLab and wait until its kernel is idle (the status bar says so).

    Each page gets a workspace of its own, reset: else JupyterLab reopens the previous page's tabs.
    """
    lab.pages += 1
    page.goto(f"{lab.base}/lab/workspaces/page{lab.pages}/tree/{name}?reset&token={TOKEN}")
    page.wait_for_selector(".jp-Notebook", timeout=HANG * 1000)
    # the notebook's own indicator says idle while the kernel still starts; the status bar does not
    page.wait_for_function(IDLE, timeout=HANG * 1000)
    if hide_sidebar:
        page.evaluate("() => { const s = window.jupyterapp.shell; if (!s.leftCollapsed) s.collapseLeft(); }")


CELLS_JS = """() => {
  const cells = window.jupyterapp.shell.currentWidget.content.model.cells;
  const out = [];
  for (let i = 0; i < cells.length; i++) {
    const c = cells.get(i);
    if (c.type !== 'code') continue;
    out.push({index: i, count: c.executionCount, source: c.sharedModel.getSource(),
              outputs: c.outputs.toJSON().map(o => ({type: o.output_type, name: o.name || null,
                text: Array.isArray(o.text) ? o.text.join('') : (o.text || ''), ename: o.ename || null,
                evalue: o.evalue || null}))});
  }
  return out;
}"""


def cells(page) -> list[dict]:
    """Every code cell of the open notebook: index, execution count, source and outputs (type, stream name, text)."""
    return page.evaluate(CELLS_JS)


def run_all(page, timeout: float = 2 * HANG) -> list[dict]:
    """Run All, then wait until every code cell has run (or one failed) and the kernel is idle; the cells."""
    page.evaluate("window.jupyterapp.commands.execute('notebook:run-all-cells')")
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        time.sleep(0.5)
        state = cells(page)
        failed = any(o["type"] == "error" for c in state for o in c["outputs"])
        done = all(c["count"] is not None for c in state)
        if (done or failed) and page.evaluate(IDLE):
            time.sleep(0.3)
            if page.evaluate(IDLE):
                return cells(page)
    raise TimeoutError(f"Run All did not finish in {timeout:.0f} s")


def scroll_to(page, selector: str, nth: int = 0):
    """Scroll the notebook so that the ``nth`` element matching ``selector`` is at the top of the view."""
    page.evaluate("([s, n]) => document.querySelectorAll(s)[n].scrollIntoView({block: 'start'})", [selector, nth])
    time.sleep(0.3)


# Explorer: its box carries this class; its canvas's draws are counted by patching drawImage.
EXPLORER = ".alohamora-explorer"
CANVAS = f"{EXPLORER} .jupyter-matplotlib-canvas-div canvas"
_PATCH_JS = """() => {
  if (window.__draws) return;
  window.__draws = [];
  const orig = CanvasRenderingContext2D.prototype.drawImage;
  CanvasRenderingContext2D.prototype.drawImage = function (...args) {
    if (this.canvas.closest && this.canvas.closest('.alohamora-explorer .jupyter-matplotlib-canvas-div'))
      window.__draws.push(performance.now());
    return orig.apply(this, args);
  };
  window.__keys = [];
  document.addEventListener('keydown', () => window.__keys.push(performance.now()), true);
}"""


def count_draws_from_the_start(page) -> None:
    """Count the explorer canvas's draws (``window.__draws``) from the page's first script on."""
    page.add_init_script(f"({_PATCH_JS})()")


def first_picture_ms(page, timeout: float = HANG) -> float:
    """ms from the page's navigation start to the explorer canvas's first drawn image
    (after :func:`count_draws_from_the_start`): a sized canvas is not yet a picture."""
    page.wait_for_function("() => window.__draws && window.__draws.length > 0", timeout=timeout * 1000)
    return page.evaluate("() => window.__draws[0]")


def wait_for_explorer(page, timeout: float = HANG):
    """Wait until the explorer's canvas has drawn an image and its readout is shown."""
    page.wait_for_function(f"[...document.querySelectorAll('{CANVAS}')].some(c => c.width > 0)",
                           timeout=timeout * 1000)
    page.locator(f"{EXPLORER} .widget-html-content", has_text="alpha =").first.wait_for(timeout=timeout * 1000)
    page.evaluate(_PATCH_JS)


def slider(page, description: str):
    """The explorer's slider whose description contains ``description`` (its box: label, track, readout)."""
    return page.locator(f"{EXPLORER} .widget-slider",
                        has=page.locator(".widget-label", has_text=description)).first


def slider_handle(page, description: str):
    """The noUiSlider handle of :func:`slider`."""
    return slider(page, description).locator(".noUi-handle")


def readout(page) -> str:
    """The explorer's one-line readout."""
    return page.locator(f"{EXPLORER} .widget-html-content", has_text="alpha =").first.inner_text()


def move_alpha(page, key: str, presses: int, settle_ms: int = 1500) -> None:
    """Press ``key`` ``presses`` times on the alpha slider and wait for the readout to change, then settle."""
    before = readout(page)
    handle = slider_handle(page, "alpha")
    handle.focus()
    for _ in range(presses):
        page.keyboard.press(key)
    page.wait_for_function("([s, t]) => ![...document.querySelectorAll(s)].some(e => e.innerText === t)",
                           arg=[f"{EXPLORER} .widget-html-content", before], timeout=HANG * 1000)
    page.wait_for_timeout(settle_ms)


def press_and_time(page, handle, key: str, timeout: float = 60) -> float:
    """Press ``key`` on a focused slider handle; ms from the key press to the canvas drawing the new image.

    The canvas draws the kernel's image when it arrives; the first draw after the key
    counts (then a short quiet period makes sure the next press starts clean).
    """
    handle.focus()
    page.evaluate("() => { window.__draws = []; window.__keys = []; }")
    page.keyboard.press(key)
    page.wait_for_function("() => window.__keys.length > 0 && window.__draws.some(d => d > window.__keys[0])",
                           timeout=timeout * 1000)
    ms = page.evaluate("() => window.__draws.find(d => d > window.__keys[0]) - window.__keys[0]")
    time.sleep(0.25)
    return ms


def explorer_latency(page, steps: int = 10) -> list[float]:
    """ms from an arrow key on the alpha slider to the redraw, ``steps`` times (right and left in turn)."""
    wait_for_explorer(page)
    handle = slider_handle(page, "alpha")
    keys = ["ArrowRight", "ArrowLeft"] * (steps // 2) + ["ArrowRight"] * (steps % 2)
    return [press_and_time(page, handle, key) for key in keys]


FOCUSED_JS = """() => {
  const e = document.activeElement;
  const box = e.closest('.widget-slider, .widget-dropdown, .widget-toggle-button, .jupyter-widgets');
  const label = box && box.querySelector('.widget-label');
  const style = getComputedStyle(e);
  return {tag: e.tagName.toLowerCase(), role: e.getAttribute('role'), explorer: !!e.closest('.alohamora-explorer'),
          name: (e.getAttribute('aria-label') || (e.tagName === 'BUTTON' ? e.textContent : '') ||
                 (label ? label.textContent : '')).trim(),
          value: e.getAttribute('aria-valuetext') || e.value || '',
          outline: style.outlineStyle, outlineWidth: parseFloat(style.outlineWidth)};
}"""


def focused(page) -> dict:
    """The focused element: tag, role, accessible name, value text, whether inside the explorer, its outline."""
    return page.evaluate(FOCUSED_JS)


def tab_through(page, first: str, presses: int) -> list[dict]:
    """Focus ``first`` (a selector), then press Tab ``presses`` times: :func:`focused` at each stop."""
    page.locator(first).first.focus()
    stops = [focused(page)]
    for _ in range(presses):
        page.keyboard.press("Tab")
        page.wait_for_timeout(100)
        stops.append(focused(page))
    return stops
