"""What the tests call a good text alternative, and the images of an HTML page."""
import html.parser
import re


class Images(html.parser.HTMLParser):
    """Every <img>'s attributes in an HTML text."""

    def __init__(self, text):
        super().__init__()
        self.images = []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs))


def specific(alt) -> bool:
    """An alt that says something: not empty, not a file name, not just 'figure' or 'image'."""
    alt = (alt or "").strip()
    return (len(alt.split()) >= 4 and not re.search(r"\.(png|jpe?g|svg|gif)$", alt, re.I)
            and alt.lower() not in {"figure", "image", "plot"})
