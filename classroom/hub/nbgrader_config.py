"""nbgrader's config for every user's server on the course's hub (found through ``JUPYTER_CONFIG_PATH``,
which ``jupyterhub_config.py`` beside this file sets): where the exchange is, which course it is.

The course folder's own ``nbgrader_config.py`` (``assignments build`` writes it) is read after this
one when the instructor runs nbgrader in that folder.
"""
import os

c = get_config()  # noqa: F821  (nbgrader provides get_config)

c.CourseDirectory.course_id = "alohamora"
c.Exchange.root = os.environ.get("ALOHAMORA_EXCHANGE", "/srv/nbgrader/exchange")
# Under JupyterHub's simple spawner every user's server is the same system user, so nbgrader would
# name every student alike: the hub passes the student's name (and nothing for an instructor).
if os.environ.get("ALOHAMORA_STUDENT"):
    c.CourseDirectory.student_id = os.environ["ALOHAMORA_STUDENT"]
