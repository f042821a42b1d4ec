"""Browser tests: skipped without Chromium or Playwright unless ALOHAMORA_REQUIRE_BROWSER is set
(``.ci/run`` installs both and sets it); screenshots go to ``$ALOHAMORA_ARTIFACTS`` (default: a pytest tmp dir)."""
import os
from pathlib import Path

import pytest

from harness import missing

REASON = missing()


def pytest_collection_modifyitems(config, items):
    if REASON is None or os.environ.get("ALOHAMORA_REQUIRE_BROWSER"):
        return
    here = Path(__file__).parent
    for item in items:
        if here in Path(item.fspath).parents:
            item.add_marker(pytest.mark.skip(reason=f"browser test: {REASON}"))


@pytest.fixture(scope="session")
def artifacts(tmp_path_factory):
    """Folder for screenshots and measurements (``$ALOHAMORA_ARTIFACTS`` or a pytest tmp dir)."""
    path = Path(os.environ.get("ALOHAMORA_ARTIFACTS") or tmp_path_factory.mktemp("artifacts"))
    path.mkdir(parents=True, exist_ok=True)
    return path
