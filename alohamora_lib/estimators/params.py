"""Every estimator's tunables in one frozen dataclass, :class:`EstimatorParams` (as vqf's ``PyVQFParams``).

Each field has a unit and says which estimators read it (``fields`` metadata). Two named
instances: :data:`DEFAULT_PARAMS` for any calibrated MEMS IMU at any rate, :data:`COURSE_PARAMS`
for the course rig (its poor raw gyro, its bias taken at the start). ``replace`` changes one,
``with_alpha`` sets the time constant from the handout's per-sample gyro weight (the one place
where alpha becomes tau). ``as_dict`` / ``from_dict`` carry it through JSON (the ``.npz``
``settings``), ``describe`` / ``parse`` through one printed line (``name=value unit, ...``).

>>> COURSE_PARAMS.replace(tau=1.0).tau, COURSE_PARAMS.tau
(1.0, 0.244966)
>>> EstimatorParams.parse(DEFAULT_PARAMS.describe()) == DEFAULT_PARAMS
True
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields

import numpy as np

from ..constants import COURSE_DT
from ..errors import AlohamoraDataError
from ..validate import as_weight
from .common import time_constant
from .rest import REST_ACCEL_STD, REST_BIAS_TAU, REST_GYRO_MEAN, REST_GYRO_STD, REST_WINDOW

# -- the complementary filter's values --
#: The handout's gyro weight per sample at the course's 100 Hz, one value for every set.
#:
#: Chosen on the six course training sets: the mean tilt error against Vicon over
#: alpha = 0.90 ... 0.97 is 1.72, 1.67, 1.64, 1.61, 1.59, **1.57**, 1.59 degrees
#: (``python benchmarks/accuracy.py --sweep``); chosen leave-one-set-out it is 0.955-0.965.
COURSE_ALPHA = 0.96
#: The course rig's time constant, s: :data:`COURSE_ALPHA` at 100 Hz. Short, because the
#: rig's raw gyro is poor; the course pipeline passes it (with ``bias="none"``).
COURSE_TAU = round(time_constant(COURSE_ALPHA), 6)
#: The default time constant, s, for any calibrated modern IMU at any rate (with
#: ``bias="learn"``): the best of a sweep over simulated modern IMUs at 100-1000 Hz
#: (``python benchmarks/modern_imu.py --classic`` prints the sweep).
DEFAULT_TAU = 2.0
#: How the gyro bias is handled by default: learnt while running (:mod:`.bias`).
DEFAULT_BIAS = "learn"
#: Time constant where the gyro is known to be faulty (``valid`` False). Through a dropout
#: the gyro says nothing, so gravity must steer tilt quickly: as on raw data, 0.245 s. On the
#: repaired course sets it lowers the mean tilt error from 1.09 to 1.02 degrees against
#: keeping the clean-gyro time constant through the dropouts.
FAULT_TAU = COURSE_TAU
#: Acceleration gate, as a fraction of g: the accelerometer is fully trusted while its
#: magnitude is within ``gate * g`` of g, not at all beyond ``2 * gate * g``, linearly between
#: (the correction's weight). A burst of linear acceleration then cannot tilt the estimate.
#: On the course sets (hand-held, under 1.5 g) it changes the mean tilt error by < 0.005 deg
#: (gate None, 1, 0.5, 0.3: 1.573, 1.573, 1.573, 1.572; 0.2: 1.577; 0.1: 1.645).
DEFAULT_GATE = 0.3
#: How the complementary filter may handle the gyro bias: learnt while running, at rest only, or as given.
BIAS_MODES = ("learn", "rest", "none")

# -- Madgwick's and Mahony's --
#: Gain of the gravity step on the course rig, rad/s: the rate at which the accelerometer may turn
#: the estimate. Tuned on the six course training sets (see the module docstring and
#: ``benchmarks/tuning.py``): mean tilt error 1.66 deg; leave-one-set-out chose 0.15-0.2.
COURSE_BETA = 0.175
#: The default gain, rad/s, for a calibrated modern IMU (see the module docstring).
DEFAULT_BETA = 0.04
#: Proportional gain on the course rig, 1/s (time constant 1/kp = 0.25 s). Tuned by
#: leave-one-set-out on the six course training sets; see the module docstring.
COURSE_KP = 4.0
#: Integral gain on the course rig, 1/s² (gyro-bias learning). Zero is best on the course data,
#: whose bias is removed at start-up; see the module docstring for the numbers.
COURSE_KI = 0.0
#: The default gains for a calibrated modern IMU: 1/s and 1/s² (see the module docstring).
DEFAULT_KP = 0.5
DEFAULT_KI = 0.05


def _tunable(default, unit: str, doc: str, used_by: str, *, least: float = 0.0, above: bool = True,
             infinite: bool = False, optional: bool = False, choices: tuple = ()):
    """A field: ``least`` the smallest value (excluded if ``above``), ``infinite`` allows inf, ``optional``
    allows None (the feature off), ``choices`` the words a text field may hold."""
    return field(default=default, metadata={"unit": unit, "doc": doc, "used_by": used_by, "least": least,
                                             "above": above, "infinite": infinite, "optional": optional,
                                             "choices": choices})


@dataclass(frozen=True)
class EstimatorParams:
    """Every tunable of every estimator, each with its unit and readers (see the module)."""

    # the complementary filter (complementary, complementary_offline, complementary_euler)
    tau: float = _tunable(DEFAULT_TAU, "s", "time constant: motion faster is the gyro's, slower tilt gravity's",
                          "complementary", above=False, infinite=True)
    gate: float | None = _tunable(DEFAULT_GATE, "g", "acceleration gate: |a| this far from g is trusted, "
                                  "twice as far not at all (None: every sample)", "complementary", above=False,
                                  optional=True)
    bias: str = _tunable(DEFAULT_BIAS, "", "gyro bias: 'learn' (in motion and at rest), 'rest' (at rest only) "
                         "or 'none' (as given)", "complementary", choices=BIAS_MODES)
    fault_tau: float = _tunable(FAULT_TAU, "s", "time constant where the gyro is known to be faulty",
                                "complementary", above=False)
    # Madgwick and Mahony
    beta: float = _tunable(DEFAULT_BETA, "rad/s", "Madgwick's gravity gain", "madgwick", above=False)
    kp: float = _tunable(DEFAULT_KP, "1/s", "Mahony's proportional gain", "mahony", above=False)
    ki: float = _tunable(DEFAULT_KI, "1/s²", "Mahony's integral gain (bias learning)", "mahony", above=False)
    # the inertial-frame low-pass
    tau_acc: float = _tunable(3.0, "s", "time constant of the accelerometer's low-pass in the inertial frame",
                              "inertial")
    bias_at_rest: bool = _tunable(True, "", "learn the gyro bias where the IMU rests", "inertial")
    bias_in_motion: bool = _tunable(True, "", "learn gyro bias and scale in motion, from gravity's drift",
                                    "inertial")
    bias_memory: float = _tunable(3.0, "s", "memory of the in-motion bias and scale estimate", "inertial")
    bias_prior: float = _tunable(0.1, "s", "evidence, before any, that the in-motion bias is zero", "inertial")
    bias_clip: float = _tunable(0.035, "rad/s", "largest in-motion bias correction (2 deg/s)", "inertial")
    scale_clip: float = _tunable(0.05, "", "largest in-motion gyro scale correction, a fraction", "inertial")
    bias_solve_every: float = _tunable(0.1, "s", "how often the in-motion estimate is solved for", "inertial")
    rest_weight: float = _tunable(5.0, "", "weight of a second at rest (bias known) against one in motion",
                                  "inertial")
    rest_window: float = _tunable(REST_WINDOW, "s", "window over which rest is judged", "inertial")
    rest_gyro_std: float = _tunable(REST_GYRO_STD, "rad/s", "largest gyro standard deviation at rest", "inertial")
    rest_gyro_mean: float = _tunable(REST_GYRO_MEAN, "rad/s", "largest mean gyro rate at rest", "inertial")
    rest_accel_std: float = _tunable(REST_ACCEL_STD, "m/s²", "largest accelerometer standard deviation at rest",
                                     "inertial")
    rest_bias_tau: float = _tunable(REST_BIAS_TAU, "s", "time constant of the bias estimate at rest", "inertial")

    def __post_init__(self):
        for f in fields(self):
            _check(f, getattr(self, f.name))

    def replace(self, **changes) -> EstimatorParams:
        """A copy with ``changes`` (names of the fields) applied; an unknown name is an error."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            raise AlohamoraDataError(f"EstimatorParams has no {', '.join(unknown)}; its fields: "
                                     f"{', '.join(self.names())}")
        return dataclasses.replace(self, **changes)

    def with_alpha(self, alpha: float, dt: float = COURSE_DT) -> EstimatorParams:
        """A copy whose ``tau`` is that of the handout's gyro weight per sample ``alpha`` at period ``dt`` s
        (:func:`~.common.time_constant`: ``-dt / ln(alpha)``)."""
        return self.replace(tau=time_constant(as_weight("alpha", alpha), dt))

    def as_dict(self) -> dict:
        """``{name: value}`` of plain Python floats, bools, strings and None (JSON-ready)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, values: dict) -> EstimatorParams:
        """The inverse of :meth:`as_dict`: missing names keep their defaults, unknown ones are an error."""
        return cls().replace(**values)

    def describe(self) -> str:
        """One line, ``tau=2.0 s, gate=0.3 g, bias='learn', ...``: every field, its value and unit (:meth:`parse`
        reads it)."""
        return ", ".join(f"{f.name}={_plain(getattr(self, f.name))!r}"
                         + (f" {f.metadata['unit']}" if f.metadata["unit"] else "") for f in fields(self))

    @classmethod
    def parse(cls, text: str, base: EstimatorParams | None = None) -> EstimatorParams:
        """``base`` (default: the defaults) with what a :meth:`describe` line (or any ``name=value`` list,
        units and quotes optional) names."""
        kinds = {f.name: f for f in fields(cls)}
        values = {}
        for item in filter(None, (part.strip() for part in text.split(","))):
            name, sep, value = item.partition("=")
            name = name.strip()
            if not sep:
                raise AlohamoraDataError(f"{item!r}: expected name=value (one of {', '.join(cls.names())})")
            if name not in kinds:
                raise AlohamoraDataError(f"EstimatorParams has no {name}; its fields: {', '.join(cls.names())}")
            values[name] = _word(kinds[name], value.split()[0] if value.split() else "")
        return (base or cls()).replace(**values)

    @classmethod
    def names(cls) -> list[str]:
        """The fields' names, in order."""
        return [f.name for f in fields(cls)]


def _check(f, value) -> None:
    """Refuse a value that field ``f`` cannot hold, in one line that says what it is."""
    m = f.metadata
    what = f"EstimatorParams.{f.name} ({m['doc']}, {m['unit'] or 'no unit'})"
    if value is None and m["optional"]:
        return
    if isinstance(f.default, bool):
        if not isinstance(value, (bool, np.bool_)):
            raise AlohamoraDataError(f"{what} must be True or False, got {value!r}")
    elif m["choices"]:
        if value not in m["choices"]:
            raise AlohamoraDataError(f"{what} must be one of {', '.join(map(repr, m['choices']))}, got {value!r}")
    elif (isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or np.isnan(value)
          or (np.isinf(value) and not m["infinite"]) or value < m["least"] or (m["above"] and value == m["least"])):
        bound = f"{'>' if m['above'] else '>='} {m['least']:g}" + (" (inf allowed)" if m["infinite"] else ", finite")
        raise AlohamoraDataError(f"{what} must be a number {bound}" + (" or None" if m["optional"] else "")
                                 + f", got {value!r}")


def _plain(value):
    if value is None or isinstance(value, str):
        return value
    return bool(value) if isinstance(value, (bool, np.bool_)) else float(value)


def _word(f, word: str):
    """The value a printed ``word`` stands for in field ``f``."""
    if word in ("True", "False", "None"):
        return {"True": True, "False": False, "None": None}[word]
    if f.metadata["choices"]:
        return word.strip("'\"")
    try:
        return float(word)
    except ValueError:
        raise AlohamoraDataError(f"EstimatorParams: {f.name}={word!r} is not a number") from None


#: The defaults for any calibrated MEMS IMU at any rate.
DEFAULT_PARAMS = EstimatorParams()
#: The course rig's: the complementary filter's ``COURSE_TAU`` with the bias as prepared (taken at the
#: start), ``COURSE_BETA``, ``COURSE_KP``, ``COURSE_KI``; for the inertial-frame estimator a shorter
#: ``tau_acc``, as the rig's gyro's scale is 5-9 % off (``scale_clip``) and drops out, so gravity must
#: steer sooner. Its mean tilt error on the six training sets, raw / repaired, deg: ``tau_acc`` 3 s
#: 3.70 / 1.48, 1 s 1.78 / 1.24, 0.5 s 1.56 / 1.34; 0.6 s with ``bias_memory`` 10 s **1.51** / 1.28 (the
#: classic filter at ``COURSE_ALPHA``: 1.57 / 1.01 at ``REPAIRED_ALPHA``).
COURSE_PARAMS = DEFAULT_PARAMS.replace(tau=COURSE_TAU, bias="none", beta=COURSE_BETA, kp=COURSE_KP, ki=COURSE_KI,
                                       tau_acc=0.6, bias_memory=10.0, scale_clip=0.12)


def as_params(params) -> EstimatorParams:
    """``params`` if it is an :class:`EstimatorParams`, else a one-line error."""
    if not isinstance(params, EstimatorParams):
        raise AlohamoraDataError(f"params must be an EstimatorParams (DEFAULT_PARAMS.replace(...)), "
                                 f"got {type(params).__name__}")
    return params
