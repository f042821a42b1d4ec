"""JupyterHub for an Alohamora course on one server: what ``tests/browser/test_hub.py`` runs.

    jupyterhub -f classroom/hub/jupyterhub_config.py

Every user's server runs JupyterLab with nbgrader's Assignments panel in the hub's own Python
environment (``pip install -r requirements.txt``: the library, JupyterLab, nbgrader), with
``ALOHAMORA_DATA`` pointing at the one read-only copy of the course data, and nbgrader's users'
config (``nbgrader_config.py`` beside this file: the exchange, the course id) found through
``JUPYTER_CONFIG_PATH``. The folders come from the environment, with a course's defaults:

- ``ALOHAMORA_HUB_ROOT`` (default ``/srv/alohamora``): the hub's state (its database, cookie secret),
  ``home/<user>`` (each user's folder) and ``exchange/`` (nbgrader's exchange), made here if missing;
- ``ALOHAMORA_DATA`` (default ``$ALOHAMORA_HUB_ROOT/course-data``): the course data, read-only;
- ``ALOHAMORA_HUB_PASSWORD``: the one password of the test's login (below);
- ``ALOHAMORA_INSTRUCTORS`` (default ``instructor``): comma-separated hub admins, not students.

The login and the spawner are JupyterHub's built-in ``dummy`` and ``simple``: fit for a test and for
trying the course out, **not for students**: the dummy login takes any user name, and every user's
server runs as the hub's own system user with no isolation. For a class, replace these two lines
with a real login (PAM with system users, or your university's OAuth) and
``jupyterhub.spawner.LocalProcessSpawner`` (each user's server as that user), or Zero to JupyterHub
on Kubernetes (``docs/jupyterhub.md``).
"""
import os
import sys
from pathlib import Path

c = get_config()  # noqa: F821  (JupyterHub provides get_config)

ROOT = Path(os.environ.get("ALOHAMORA_HUB_ROOT", "/srv/alohamora"))
DATA = os.environ.get("ALOHAMORA_DATA", str(ROOT / "course-data"))
EXCHANGE = ROOT / "exchange"
INSTRUCTORS = {name.strip() for name in os.environ.get("ALOHAMORA_INSTRUCTORS", "instructor").split(",")
               if name.strip()}
ROOT.mkdir(parents=True, exist_ok=True)
EXCHANGE.mkdir(exist_ok=True)
EXCHANGE.chmod(0o1777)  # nbgrader's exchange: everyone writes (submits), nobody deletes another's files

# The hub's own state, kept with the course's folders rather than in the folder it was started from.
c.JupyterHub.db_url = f"sqlite:///{ROOT / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(ROOT / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(ROOT / "jupyterhub.pid")
c.ConfigurableHTTPProxy.pid_file = str(ROOT / "jupyterhub-proxy.pid")

# Login and spawner for a test or a try-out (see above): replace both for a class.
c.JupyterHub.authenticator_class = "dummy"
c.DummyAuthenticator.password = os.environ.get("ALOHAMORA_HUB_PASSWORD") or None
c.Authenticator.allow_all = True
c.Authenticator.admin_users = INSTRUCTORS
c.JupyterHub.spawner_class = "simple"
c.SimpleLocalProcessSpawner.home_dir_template = str(ROOT / "home" / "{username}")

# Every user's server: JupyterLab from the hub's environment, the course data and nbgrader's exchange.
c.Spawner.cmd = [sys.executable, "-m", "jupyterhub.singleuser"]
c.Spawner.default_url = "/lab"
c.Spawner.environment = {
    "ALOHAMORA_DATA": DATA,
    "ALOHAMORA_EXCHANGE": str(EXCHANGE),
    "JUPYTER_CONFIG_PATH": str(Path(__file__).resolve().parent),  # the users' nbgrader_config.py
    # nbgrader names a student by the system user; under the simple spawner every server runs as one
    # system user, so the users' nbgrader config takes the student's name from here (empty: not a student)
    "ALOHAMORA_STUDENT": lambda spawner: "" if spawner.user.name in INSTRUCTORS else spawner.user.name,
}
c.Spawner.start_timeout = 120
c.Spawner.http_timeout = 90
if os.geteuid() == 0:  # CI runs as root: Jupyter's server refuses root without this
    c.Spawner.args = ["--allow-root"]
