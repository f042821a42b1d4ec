"""axe-core in the browser (axe-playwright-python bundles it): the WCAG 2.1 A and AA rules on a page.

``audit(page, include, exclude)`` runs axe on the parts of the page the project renders and
returns the violations; :data:`EXCEPTIONS` are what the audit leaves out, each with its
reason, and every one is listed in docs/accessibility.md (tests/test_accessibility.py checks).
"""
from __future__ import annotations

TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"]

#: What the audit leaves out, ``{name: reason}``; docs/accessibility.md lists each name with its reason.
EXCEPTIONS: dict[str, str] = {
    "JupyterLab's own interface": "in JupyterLab only the notebook's outputs are audited (the figures, the toy "
                                  "slider, the explorer): the menus, toolbars and editor are JupyterLab's, not ours",
    "code highlighting contrast": "on the site's lesson pages the color-contrast rule skips the code blocks "
                                  "(.highlight) except on the first lesson: they all use the theme's one "
                                  "high-contrast style, and its thousands of spans a page make that rule take "
                                  "half a minute a page",
}


def audit(page, include=None, exclude=(), rules_off=(), rules_only=()) -> list[dict]:
    """The WCAG 2.1 A/AA violations axe finds in ``include`` (CSS selectors; the whole page by default).

    ``rules_off`` leaves rules out, ``rules_only`` runs only those (their WCAG tags still apply).
    Each violation: ``{"id", "impact", "help", "nodes": [target, ...]}``.
    """
    from axe_playwright_python.sync_playwright import Axe

    context = {"include": [[s] for s in include] if include else [["html"]]}
    if exclude:
        context["exclude"] = [[s] for s in exclude]
    options = {"runOnly": {"type": "tag", "values": TAGS}, "resultTypes": ["violations"],
               "rules": {rule: {"enabled": False} for rule in rules_off}}
    if rules_only:
        options["runOnly"] = {"type": "rule", "values": list(rules_only)}
    result = Axe().run(page, context=context, options=options)
    return [{"id": v["id"], "impact": v["impact"], "help": v["help"],
             "nodes": [" ".join(map(str, n["target"])) + ": " + n.get("failureSummary", "")[:200]
                       for n in v["nodes"]][:5]}
            for v in result.response["violations"]]


def report(where: str, violations: list[dict]) -> str:
    """One line per page (the count), then each violation with up to five of its elements."""
    lines = [f"axe, {where}: {len(violations)} WCAG 2.1 A/AA violation(s)"]
    for v in violations:
        lines += [f"  {v['id']} ({v['impact']}): {v['help']}"] + [f"    {n}" for n in v["nodes"]]
    return "\n".join(lines)
