"""What a lesson's first cell calls after the library is importable: the front end's needs.

On Google Colab, ipywidgets and ipympl (``%matplotlib widget``) need Colab's custom widget
manager, which is off by default; JupyterLab, Jupyter Notebook, Voilà and JupyterHub need
nothing.
"""
from __future__ import annotations

import sys


def on_colab() -> bool:
    """Whether this kernel runs on Google Colab."""
    return "google.colab" in sys.modules


def setup() -> None:
    """Prepare the notebook's front end: on Colab, turn on the custom widget manager that the
    explorer (ipywidgets, ipympl) needs; elsewhere nothing."""
    if on_colab():
        from google.colab import output
        output.enable_custom_widget_manager()


def figure_html(fig, alt: str, tight: bool = True) -> str:
    """The figure as an HTML ``<img>`` with ``alt`` as its text alternative (PNG inline, base64).

    Rendered as the inline backend does (the figure's dpi, the bounding box ``tight``) and
    shown at most as wide as the page.
    """
    import base64
    import html
    import io

    if not alt or not str(alt).strip():
        raise ValueError("a figure needs a text alternative: say in a sentence what it shows")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight" if tight else None)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return (f'<img alt="{html.escape(" ".join(str(alt).split()), quote=True)}" '
            f'src="data:image/png;base64,{data}" style="max-width: 100%; height: auto;">')


def show_figure(fig=None, alt: str | None = None) -> None:
    """Show a figure in the notebook as an image with a text alternative, then close it.

    ``alt`` says what the figure shows (a sentence, not its file name); without it, the one
    a library figure function left on it (:func:`alohamora_lib.viz.plotting.alt_text`).
    JupyterLab, nbconvert, Voilà and the static site show the HTML, alt and all; closing
    the figure stops the inline backend from showing it a second time. ``fig`` defaults to
    the current figure.
    """
    import matplotlib.pyplot as plt
    from IPython.display import display

    from .plotting import alt_text

    fig = plt.gcf() if fig is None else fig
    alt = alt or alt_text(fig)
    display({"text/html": figure_html(fig, alt), "text/plain": f"<Figure: {alt}>"}, raw=True)
    plt.close(fig)


def under_voila() -> bool:
    """Whether this kernel runs a Voilà page (which tells its kernels ``SERVER_SOFTWARE=voila/...``)."""
    import os

    return os.environ.get("SERVER_SOFTWARE", "").startswith("voila/")


def show_live(widget, static_html, plain: str) -> None:
    """Show ``widget`` in a notebook as two outputs: its static view (``static_html()``), then the widget itself.

    A front end that shows a widget view prefers it to any other form of the same output, even when
    the widget's model is gone: a saved notebook reopened without its kernel shows "Error displaying
    widget: model not found" there. Apart, the static view stays, and the CSS it carries
    (:data:`.a11y.STATIC_STYLE`) shows one of the two: the live widget once it is drawn, else the
    static view. The widget's own output carries no other form that a page (the site) would show.
    A Voilà page is never saved: it gets the widget alone (the static view's drawing would only delay
    its first picture).
    """
    from IPython.display import display
    from ipywidgets import Widget

    from . import a11y

    widget.add_class(a11y.LIVE)
    if not under_voila():
        display({"text/html": f'{a11y.STATIC_STYLE}<div class="{a11y.STATIC}">{static_html()}</div>',
                 "text/plain": plain}, raw=True)
    # the widget's view alone: the widget's own _repr_mimebundle_ draws its static view again
    # (for a page that shows no widgets), a second figure that only delays the live one
    view = Widget._repr_mimebundle_(widget)["application/vnd.jupyter.widget-view+json"]
    display({"application/vnd.jupyter.widget-view+json": view, "text/html": "", "text/plain": ""}, raw=True)
