"""No web address that cannot open: every link in the README, the guides and the notebooks is on a list of
known public sites (checked by hand, or in public indexes), or made from ``[project.urls] Repository``."""
import json
import re
import sys

from paths import REPO

#: Known public addresses, by prefix: the libraries' and the hub's docs, the sandbox's repository.
ALLOWED = ("https://nbgrader.readthedocs.io", "https://github.com/containers/bubblewrap",
           # JupyterHub's and Zero to JupyterHub's docs
           "https://jupyterhub.readthedocs.io", "https://z2jh.jupyter.org",
           "https://github.com/OWNER/NAME")  # the last: the README's template for a course's own address
URL = re.compile(r"https?://[^\s)\"'<>`\]\\]+")


def texts():
    for path in [REPO / "README.md", REPO / "INSTRUCTOR.md", *sorted((REPO / "classroom").glob("*.md")),
                 *sorted((REPO / "docs").glob("*.md"))]:
        yield path, path.read_text()
    for path in sorted((REPO / "notebooks").glob("*.ipynb")):
        nb = json.loads(path.read_text())
        yield path, "\n".join("".join(c["source"]) for c in nb["cells"])


def test_every_link_is_known_or_made_from_the_repository():
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import setup_cell
    finally:
        sys.path.pop(0)
    repository = setup_cell.repository()
    allowed = ALLOWED + ((repository, "https://mybinder.org/v2/gh/", "https://colab.research.google.com/github/")
                         if repository else ())
    bad = [(path.name, url) for path, text in texts() for url in URL.findall(text)
           if not url.startswith(allowed)]
    assert not bad, bad
    if repository is None:  # no address we do not own: no install and no Binder or Colab link anywhere
        assert not [p.name for p, text in texts() if "git+http" in text or "mybinder.org/v2" in text]
