"""Generated parts of a Markdown file live between ``<!-- name:start -->`` and ``<!-- name:end -->``."""
import re


def splice(text: str, name: str, content: str, document: str = "the file") -> str:
    """``text`` with what lies between the ``name`` markers replaced by ``content``; exits if they are missing."""
    pattern = re.compile(rf"(<!-- {name}:start -->\n).*?(<!-- {name}:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"{document} has no <!-- {name}:start --> ... <!-- {name}:end --> markers")
    return pattern.sub(lambda m: m.group(1) + content + m.group(2), text)
