"""The one skeleton of every graded check: an :class:`Exercise` says what is particular, :func:`check_of` runs it.

A check takes the student's function(s) and ``thorough=False``; it judges each of the exercise's cases (its fixed
ones, its random ones when thorough, one per data set in use), fails on the first wrong answer (or, for a judge that
returns its failures, on the one that names the mistake every failing case shares), prints one line when all pass,
and remembers for :func:`~alohamora_lib.checks.yours_or_library` whether each function it was given passed.
"""
from __future__ import annotations

import contextlib
import inspect
import io
import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .engine import CheckFailed, fail_named
from .inputs import thorough_rng


@dataclass(frozen=True)
class Exercise:
    """What one check needs: the cases are tuples ``(case name, *arguments)``.

    ``fixed(public)`` gives the public cases (``public`` is ``np.random.default_rng(stream)``); ``random(rng)`` the
    thorough ones (``rng`` from :func:`~.inputs.thorough_rng`: the hidden seed's under ``hidden_cases``);
    ``data(every)`` one case per data set in use (all of them if ``every``). ``judge(*funcs, case, *arguments)``
    raises :class:`CheckFailed`, or returns a failure ``(case, expected, got, mistakes, hint)`` to be told with the
    others. ``extra(*funcs, thorough)`` judges what is not a case of its own (a filter's loop, a gravity check)
    and returns how many more cases passed. ``per_case``: the cases each tuple counts for (two for two functions).
    """

    name: str
    stream: int
    params: tuple[str, ...]
    fixed: Callable
    judge: Callable
    random: Callable = lambda rng: []
    data: Callable = lambda every: []
    extra: Callable | None = None
    per_case: int = 1
    label: str | None = None


def unwrap(func):
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    if not callable(func):
        raise CheckFailed(f"expected a function, got {type(func).__name__}: pass the function itself, without ()")
    return inspect.unwrap(func)


def run(exercise: Exercise, *funcs, thorough: bool = False) -> None:
    """Judge every case of ``exercise`` on ``funcs``; print one line if all pass."""
    __tracebackhide__ = True  # IPython shows the message, not the checker's frames
    funcs = tuple(unwrap(f) for f in funcs)
    public = np.random.default_rng(exercise.stream)
    cases = list(exercise.fixed(public))
    if thorough:
        cases += exercise.random(thorough_rng(exercise.stream, public))
    cases += exercise.data(thorough)
    failed = [f for case in cases if (f := exercise.judge(*funcs, *case)) is not None]
    if failed:
        fail_named(exercise.name, failed)
    passed = exercise.per_case * len(cases) + (exercise.extra(*funcs, thorough) if exercise.extra else 0)
    print(f"{exercise.label or exercise.name}: all {passed} cases passed.")


def check_of(exercise: Exercise, doc: str) -> Callable:
    """The check ``check(*funcs, thorough=False)`` of ``exercise``, documented by ``doc``; it remembers its outcome."""
    def check(*funcs, thorough: bool = False) -> None:
        __tracebackhide__ = True  # IPython shows the message, not the checker's frames
        try:
            run(exercise, *funcs, thorough=thorough)
        except CheckFailed:
            _remember(funcs, False)
            raise
        _remember(funcs, True)

    check.__name__ = check.__qualname__ = f"check_{exercise.name}"
    check.__doc__ = doc
    params = [inspect.Parameter(p, inspect.Parameter.POSITIONAL_OR_KEYWORD) for p in exercise.params]
    check.__signature__ = inspect.Signature(
        params + [inspect.Parameter("thorough", inspect.Parameter.KEYWORD_ONLY, default=False, annotation=bool)],
        return_annotation=None)
    return check


_OUTCOMES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # function -> passed the check the student ran
_QUIET: list = []  # non-empty while a check runs on the checker's own behalf (not remembered)


def _remember(funcs, passed: bool) -> None:
    for f in funcs if not _QUIET else ():
        with contextlib.suppress(TypeError):  # not a plain function (no weak reference): nothing to remember
            _OUTCOMES[inspect.unwrap(f)] = passed


def checked(func) -> bool | None:
    """True / False if the student ran ``func``'s check and it passed / failed; None if it was not checked."""
    try:
        return _OUTCOMES.get(func)
    except TypeError:
        return None


def quietly(check: Callable, func) -> None:
    """Run ``check(func)`` on the checker's behalf: no printout, not remembered as the student's check."""
    _QUIET.append(True)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            check(func)
    finally:
        _QUIET.pop()


def failing_helper(func, helper: str, check: Callable, library: Callable | None) -> str | None:
    """If ``func`` calls the student's ``helper`` (not ``library``, the library's version) and that fails
    ``check``, say so: the mistake is there, not in ``func``."""
    try:
        mine = inspect.getclosurevars(func).globals.get(helper)
    except (TypeError, ValueError):  # not a plain Python function (a builtin, a proxy)
        return None
    if not callable(mine) or mine is library:
        return None
    try:
        quietly(check, mine)
    except CheckFailed as failed:
        lines = str(failed).splitlines()
        hint = next((ln.strip()[len("hint: "):] for ln in lines if ln.strip().startswith("hint: ")), None)
        said = f"{lines[0]} {hint}" if hint else lines[0]
        return f"your {helper}, which this function calls, fails its own check ({said}): fix {helper} first"
    return None

