"""Self-checks for the lessons' graded exercises, with hints for the usual mistakes.

Each ``check_<exercise>(student_function)`` runs the student's function on small cases whose
answer is known and on the loaded data, and compares it with the library. A passing check
prints one line; a failing one raises :class:`CheckFailed` whose message says, in plain
words, which case failed, what was expected, what came back, and (when the result matches a
usual mistake) a hint that names the mistake without handing over the solution: the
handout's accelerometer formula, degrees for radians, the gyro rows not reordered, uint16
counts wrapping around, the bias taken during motion, the increment multiplied on the wrong
side, Euler angles summed, ``atan`` for ``atan2``, the sign of pitch, alpha the wrong way
round. Tolerances (:data:`TOLERANCES`) accept float32 arithmetic. A function that still
raises ``NotImplementedError`` fails with :class:`NotAttempted`.

``thorough=True`` (the hidden tests of the graded notebooks) adds random cases and every
data set found; under :func:`hidden_cases` the random cases come from a seed of the
grader's. :func:`probe_cases` gives random inputs on which the grader compares a student's
function with the library's. :func:`yours_or_library` lets the rest of a lesson run on the
library's version while the student's is not written yet. Only the library's public API is
used.

The package's rooms: :mod:`.hints` (the catalogue of hints, data), :mod:`.engine` (the comparison and its
words), :mod:`.references` (the library's version of each exercise), :mod:`.inputs` (the hidden seed, made-up
samples, the data sets in use), :mod:`.probes`, :mod:`.skeleton` (the one shape of every check),
:mod:`.lesson01` ... :mod:`.lesson05` and :mod:`.lesson09` (each graded lesson's checks) and :mod:`.fallback`.
"""
from .engine import (LESSON_01, TOLERANCES, UNIT_FACTORS, CheckFailed, NotAttempted, call, close, compare,
                     compare_rotations, constant_factor, fail, iterate, numbers, show)
from .fallback import CHECKS, yours_or_library
from .hints import HINTS, RETURNS
from .inputs import PARAMS, hidden_cases
from .lesson01 import check_accel_to_mps2, check_gyro_to_rads
from .lesson02 import check_overlap_mask, check_slerp
from .lesson03 import check_gyro_step, check_integrate
from .lesson04 import check_gravity_in_body, check_roll_pitch, on_the_circle
from .lesson05 import check_alpha_tau, check_complementary_step
from .lesson09 import check_choose_tau, check_mahony_step
from .probes import PROBES, PROBES_PER_EXERCISE, probe_cases
from .references import (REFERENCES, reference_accel_to_mps2, reference_alpha_from_tau, reference_complementary_step,
                         reference_gravity_in_body, reference_gyro_step, reference_gyro_to_rads, reference_integrate,
                         reference_overlap_mask, reference_roll_pitch, reference_slerp, reference_tau_from_alpha)
from .skeleton import Exercise, check_of

__all__ = ["CHECKS", "HINTS", "LESSON_01", "PARAMS", "PROBES", "PROBES_PER_EXERCISE", "REFERENCES", "RETURNS",
           "TOLERANCES", "UNIT_FACTORS", "CheckFailed", "Exercise", "NotAttempted", "call", "check_accel_to_mps2",
           "check_alpha_tau", "check_choose_tau", "check_complementary_step", "check_gravity_in_body",
           "check_gyro_step", "check_gyro_to_rads", "check_integrate", "check_mahony_step", "check_of",
           "check_overlap_mask", "check_roll_pitch", "check_slerp", "close", "compare", "compare_rotations",
           "constant_factor", "fail", "hidden_cases", "iterate", "numbers", "on_the_circle", "probe_cases",
           "reference_accel_to_mps2", "reference_alpha_from_tau", "reference_complementary_step",
           "reference_gravity_in_body", "reference_gyro_step", "reference_gyro_to_rads", "reference_integrate",
           "reference_overlap_mask", "reference_roll_pitch", "reference_slerp", "reference_tau_from_alpha", "show",
           "yours_or_library"]
