"""The lessons' fallback: :func:`yours_or_library` lets the rest of a lesson run while a student's function is wrong
or not written yet."""
from __future__ import annotations

import functools
import inspect

from .engine import CheckFailed, NotAttempted
from .lesson01 import check_accel_to_mps2, check_gyro_to_rads
from .lesson02 import check_overlap_mask, check_slerp
from .lesson03 import check_gyro_step, check_integrate
from .lesson04 import check_gravity_in_body, check_roll_pitch
from .lesson05 import check_alpha_tau, check_complementary_step
from .lesson09 import check_mahony_step
from .references import REFERENCES, reference_alpha_from_tau, reference_tau_from_alpha
from .skeleton import checked, quietly

#: The check of each exercise by the name of its function (:func:`yours_or_library` re-runs it).
CHECKS = {"accel_to_mps2": check_accel_to_mps2, "gyro_to_rads": check_gyro_to_rads,
          "overlap_mask": check_overlap_mask, "slerp": check_slerp, "gyro_step": check_gyro_step,
          "integrate": check_integrate, "roll_pitch": check_roll_pitch, "gravity_in_body": check_gravity_in_body,
          "complementary_step": check_complementary_step,
          "alpha_from_tau": lambda f: check_alpha_tau(f, reference_tau_from_alpha),
          "tau_from_alpha": lambda f: check_alpha_tau(reference_alpha_from_tau, f),
          "mahony_step": check_mahony_step}

def yours_or_library(func, library=None):
    """``func`` itself if it passes its check, else the library's version, so that the lesson's next cells run.

    A function that still raises ``NotImplementedError`` is used until it does, the library's version
    standing in, said in one line the first time. A function that fails its check (quietly re-run here)
    is replaced by the library's version at once, said in one line: that it failed its check above, or,
    when its check was not run on it, that it was not checked yet, and then what the check says.
    ``library`` defaults to the reference of the exercise of the same name (:data:`REFERENCES`). The
    graded checks always test the student's own function.
    """
    mine = inspect.unwrap(func)
    name = mine.__name__
    if library is None and name not in REFERENCES:
        raise KeyError(f"no library version of {name!r}: the exercises are {sorted(REFERENCES)}; pass library=")
    check = CHECKS.get(name) if library is None else None
    library = REFERENCES[name] if library is None else library
    told = []
    if check is not None:
        was_checked = checked(mine)
        try:
            quietly(check, mine)
        except NotAttempted:
            pass
        except CheckFailed as failed:
            what = {False: "did not pass its check (above)",
                    None: "has not been checked yet (its check cell was not run) and fails its check, run here (below)"
                    }.get(was_checked, "fails its check, run here (below)")
            why = "" if was_checked is False else "\n  " + str(failed).replace("\n", "\n  ")
            print(f"{name} {what}, so the rest of the lesson uses the library's version: "
                  "the cells below run and show what they should. Fix yours, then run its cell, its check and "
                  f"this cell again.{why}")
            return functools.wraps(mine)(lambda *args, **kwargs: library(*args, **kwargs))

    @functools.wraps(mine)
    def yours_first(*args, **kwargs):
        try:
            return mine(*args, **kwargs)
        except NotImplementedError:
            if not told:
                print(f"{name} is not written yet: the rest of the lesson uses the library's version instead.")
                told.append(True)
            return library(*args, **kwargs)
    return yours_first
