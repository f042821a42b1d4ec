"""The grader's one function in the student's kernel: it calls a function of the notebook on wire-encoded arguments.

:mod:`.worker` runs the function's source in the kernel before the notebook's first cell, so that it defines one
name there (its imports are inside it: the notebook's names are left as they are), and calls it by the name it
reads from this file. The result is displayed under the MIME type the worker gives, which the worker reads back
from the cell's outputs; no hook, no flag, no environment variable. Imported as a module, it is linted and tested
like any other (``namespace`` stands in for the notebook's).
"""


def __alohamora_call__(name, payload, iterate, mime, namespace=None):
    """Display ``{mime: {"ok": wire}}`` with ``namespace[name](*args, **kwargs)``'s result, or ``{mime: {"error":
    [type, message]}}``; ``payload`` is :func:`~alohamora_lib.assignments.wire.encode`'s ``(args, kwargs)``.

    With ``iterate`` the arguments are ``(first, steps)`` and the function runs a filter's whole loop,
    ``first = f(first, *step)`` for each step, its outputs coming back as one array (or a list of them).
    ``namespace`` defaults to the globals this source runs in: in the kernel, the notebook's.
    """
    import numpy as _np
    from IPython.display import display as _display

    from alohamora_lib.assignments import wire as _wire

    namespace = globals() if namespace is None else namespace
    if name not in namespace:
        _display({mime: {"error": ["NameError", f"name {name!r} is not defined"]}}, raw=True)
        return
    try:
        args, kwargs = _wire.decode(payload)
        func = namespace[name]
        if iterate:  # a filter's loop in one call: each output fed back as the first argument
            value, (carry, steps) = [], args
            for step in steps:
                carry = _np.asarray(func(carry, *step), dtype=float)
                value.append(carry)
            if value and len({v.shape for v in value}) == 1:
                value = _np.stack(value)  # one array crosses faster than thousands
        else:
            value = func(*args, **kwargs)
        reply = {"ok": _wire.encode(value)}
    except BaseException as exc:  # whatever the student's code raises (a KeyError too) is the reply
        reply = {"error": [type(exc).__name__, str(exc)[:2000]]}
    _display({mime: reply}, raw=True)
