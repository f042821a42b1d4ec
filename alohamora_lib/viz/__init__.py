"""Display: figures (:mod:`.plotting`), rotplot boxes (:mod:`.rotplot`), animations (:mod:`.animation`)
and the complementary-filter explorer (:mod:`.widgets`).

Imported on demand, never by ``import alohamora_lib``: the math runs where matplotlib's
interactive parts, ipywidgets and ipympl are not installed.
"""
