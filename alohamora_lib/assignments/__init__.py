"""Graded classroom assignments from the lessons: released with nbgrader, graded in a sandbox.

``python -m alohamora_lib assignments build --out DIR`` makes an nbgrader course folder and its
student release (:mod:`.course`). ``python -m alohamora_lib assignments grade SUBMISSION|FOLDER``
grades each submitted notebook in a sandbox of its own (:mod:`.sandbox`), the instructor's tests
running in the grader's process on proxies of the student's functions (:mod:`.autograde`,
:mod:`.worker`, :mod:`.wire`), ``--jobs`` at a time (:mod:`.grading`), and prints a score table
per exercise; ``--json`` writes it for an LMS, merged into a scores file it wrote before
(:mod:`.scores`), ``--feedback DIR`` the graded notebooks as HTML (:mod:`.feedback`), ``--course
DIR`` grades against an instructor's course folder's ``source/``, ``--hand-grades CSV`` adds the
points of the answers graded by hand. Which files are whose, and which one is graded:
:mod:`.submissions`. A notebook that crashes, loops, cheats or is not a notebook gets a score
and a reason, never a traceback.

nbgrader is an optional dependency (``pip install alohamora_lib[classroom]``), imported only
when these commands run.
"""
from ..errors import AlohamoraDataError
from .course import CELL_TIMEOUT, CLASSROOM, LESSONS, NOTEBOOK_TIMEOUT, NOTEBOOKS, build, make_course
from .grading import MEMORY_LIMIT, grade
from .scores import Exercise, Graded, Result, read_hand_grades, table, write_scores
from .defences import library_call
from .submissions import choose, find_submissions, lesson_in_name

__all__ = ["AlohamoraDataError", "CELL_TIMEOUT", "CLASSROOM", "LESSONS", "MEMORY_LIMIT", "NOTEBOOKS",
           "NOTEBOOK_TIMEOUT", "Exercise", "Graded", "Result", "build", "choose", "find_submissions", "grade",
           "lesson_in_name", "library_call", "make_course", "read_hand_grades", "table", "write_scores"]
