"""nbgrader configuration of an Alohamora course folder.

A course folder holds ``source/<lesson>/<lesson>.ipynb`` (the lessons 01-05 and 09 as stored in the
repository's ``notebooks/``), and nbgrader writes ``release/``, ``submitted/``, ``autograded/``,
``feedback/`` and ``gradebook.db`` beside them. ``python -m alohamora_lib assignments build``
makes such a folder with this file in it; on a JupyterHub, put it in the course folder that
nbgrader's formgrader uses, and set ``course_id`` to the course's name on the exchange.
"""
c = get_config()  # noqa: F821  (nbgrader provides get_config)

c.CourseDirectory.course_id = "alohamora"
# Students get these stubs in place of the solutions.
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"
# Grading runs every submitted notebook in a fresh kernel; a cell that runs longer than this
# many seconds (an endless loop) is stopped and its tests score 0. `assignments build
# --cell-timeout S` sets this one line; a rebuild keeps the rest of your edits.
c.Execute.timeout = 120
# The lessons print a few lines per cell; keep a runaway print loop from filling the gradebook.
c.LimitOutput.max_lines = 400
c.LimitOutput.max_traceback = 60
# A test cell deleted from a submission is put back (with a note) and run, so it still scores.
c.OverwriteCells.add_missing_cells = True
