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
