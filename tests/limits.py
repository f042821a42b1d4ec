"""A time bound for one test step: a hang or a blow-up fails the test instead of stalling the suite."""
import contextlib
import signal

#: How long one step may run before it counts as a hang, s. Only a bound against hanging, not a speed
#: target (those are the benchmarks'): generous, so that a step slowed by a CPU-bound process on every
#: core still passes, and a hang still ends.
HANG = 300


@contextlib.contextmanager
def within(seconds: float = HANG):
    """Raise ``TimeoutError`` in the block once it has run ``seconds`` (SIGALRM: the main thread only)."""
    def stop(*_):
        raise TimeoutError(f"ran over {seconds} s")
    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
