"""The static edition (``python -m alohamora_lib site``) and the feedback page of ``assignments grade``,
audited in a real browser: every image with a specific text alternative, nothing fetched from
the network, and axe-core's WCAG 2.1 A/AA rules without a violation on every page.

The site is built once for the session (every lesson executed on the default data)."""
import re
from pathlib import Path

import pytest

from alt_text import Images, specific
from audit import audit, report
from harness import browser
from paths import DEFAULT_DATA

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("site")]  # one build for the module
#: Code highlighting: the theme's one high-contrast style, the same CSS on every page; its colour
#: contrast is audited in full on the first lesson and left out of the contrast rule elsewhere
#: (thousands of code spans per page make that rule take half a minute a page). docs/accessibility.md.
CODE = ".highlight"
FULL_CONTRAST_PAGE = "00-start-here.html"


@pytest.fixture(scope="session")
def site(tmp_path_factory):
    from alohamora_lib.site import build_site

    return build_site(tmp_path_factory.mktemp("site") / "site", DEFAULT_DATA, jobs=2)


@pytest.fixture(scope="module")
def chromium():
    with browser() as b:
        yield b


def pages(site: Path) -> list[Path]:
    return sorted(site.glob("*.html"))


def test_the_site_has_every_lesson_and_every_image_a_specific_alt(site):
    from alohamora_lib.site import lessons

    assert {p.stem for p in lessons()} <= {p.stem for p in pages(site)}
    assert {p.stem for p in lessons()} <= {p.stem for p in (site / "notebooks").glob("*.ipynb")}
    bad, count = [], 0
    for page in pages(site):
        for img in Images(page.read_text(encoding="utf-8")).images:
            count += 1
            if not specific(img.get("alt")):
                bad.append(f"{page.name}: alt={img.get('alt')!r} src={img.get('src', '')[:60]!r}")
    print(f"site: {count} images in {len(pages(site))} pages, {len(bad)} without a specific alt")
    assert count >= 60 and not bad, "\n".join(bad)
    explorer = (site / "05-complementary-filter.html").read_text(encoding="utf-8")
    assert "alohamora-explorer-static" in explorer and "complementary-filter explorer on set" in explorer
    assert 'alt="The toy angle over 30 s' in explorer  # the toy's figure, not its widget's text form


def test_the_site_fetches_nothing_from_the_network(site):
    remote = re.compile(r'<(?:script|link|img|iframe)\b[^>]*(?:src|href)="(?:https?:)?//', re.I)
    found = {p.name: remote.findall(p.read_text(encoding="utf-8"))[:3] for p in pages(site)}
    assert not any(found.values()), found
    assert (site / "_static" / "mathjax" / "tex-chtml.js").is_file()


def test_every_page_of_the_site_passes_axe(site, chromium):
    context = chromium.new_context(viewport={"width": 1366, "height": 768})
    page = context.new_page()
    failed = []
    for path in pages(site):
        page.goto(path.as_uri(), wait_until="load")
        found = audit(page, rules_off=["color-contrast"])
        found += audit(page, rules_only=["color-contrast"], exclude=() if path.name == FULL_CONTRAST_PAGE else (CODE,))
        print(report(path.name, found))
        if found:
            failed.append(path.name)
    context.close()
    assert not failed, f"axe violations on {failed}"


def test_a_feedback_page_passes_axe(site, chromium, tmp_path):
    import nbformat

    from alohamora_lib.assignments.feedback import write_feedback
    from alohamora_lib.assignments.scores import Exercise, Result

    graded = site / "notebooks" / "01-raw-to-physical.ipynb"  # a lesson as run, outputs and all
    nb = nbformat.read(graded, as_version=4)
    ids = [c.metadata["nbgrader"]["grade_id"] for c in nb.cells
           if c.metadata.get("nbgrader", {}).get("grade") or c.metadata.get("nbgrader", {}).get("task")]
    assert ids, "lesson 01 has no graded cells"
    result = Result(student="student-a", lesson="01-raw-to-physical", file=str(graded), auto_points=2, auto_max=3,
                    exercises=[Exercise(i, 1.0, points=1.0 if k else 0.0, status="passed" if k else "failed",
                                        reason="" if k else "accel_to_mps2: |a| at rest is 1.5 g, expected 1 g")
                               for k, i in enumerate(ids)])
    result.graded_notebook = nbformat.writes(nb)
    write_feedback([result], tmp_path)
    feedback = Path(result.feedback)
    assert all(specific(img.get("alt")) for img in Images(feedback.read_text(encoding="utf-8")).images)
    context = chromium.new_context(viewport={"width": 1366, "height": 768})
    page = context.new_page()
    page.goto(feedback.as_uri(), wait_until="load")
    found = audit(page)
    context.close()
    print(report(f"feedback page {feedback.name}", found))
    assert not found
