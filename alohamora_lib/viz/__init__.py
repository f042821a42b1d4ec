"""Display: figures (:mod:`.plotting`), rotplot boxes (:mod:`.rotplot`), animations (:mod:`.animation`),
the complementary-filter explorer (:mod:`.widgets`, with :mod:`.a11y`) and figures shown with a
text alternative (:func:`.notebook.show_figure`).

Imported on demand, never by ``import alohamora_lib``: the math runs where matplotlib's
interactive parts, ipywidgets and ipympl are not installed.
"""
