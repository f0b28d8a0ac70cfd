"""OpenMP wait policy and thread counts (docs/python.md, "Threads").

dynkern's OpenMP workers (libgomp) spin after every parallel region unless
``OMP_WAIT_POLICY=PASSIVE``; on a small machine they then steal the cores
OpenBLAS needs (docs/design.md, "Threads": a CV fit 5x slower). libgomp reads
the variable once, when it is loaded. The CLI re-executes itself with the
variable set; a Python module cannot, so importing :mod:`dynkern` sets it
(unless you set it yourself) before the compiled core loads libgomp. If
libgomp is already loaded -- scikit-learn loads it, so ``import sklearn``
before ``import dynkern`` does -- that is too late: dynkern warns, and you
should set ``OMP_WAIT_POLICY=PASSIVE`` in the environment or import dynkern
first. This module must be imported before ``dynkern._dynkern``.
"""

import contextlib
import numbers
import os
import warnings


def _libgomp_loaded():
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
            return any("libgomp" in line for line in maps)
    except OSError:  # not Linux: nothing to say
        return False


_FROM_ENVIRONMENT = os.environ.get("OMP_WAIT_POLICY")
_LOADED_BEFORE = _libgomp_loaded()
if _FROM_ENVIRONMENT is None:
    os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
    if _LOADED_BEFORE:
        warnings.warn(
            "dynkern: libgomp (OpenMP) was loaded before dynkern, e.g. by scikit-learn, without "
            "OMP_WAIT_POLICY: its idle threads spin and can slow dynkern's fits several times on a "
            "small machine. Set OMP_WAIT_POLICY=PASSIVE in the environment, or import dynkern first.",
            RuntimeWarning,
            stacklevel=3,
        )


def wait_policy():
    """The OpenMP wait policy in effect and where it came from.

    Returns a pair ``(policy, source)``: ``("PASSIVE", "dynkern")`` when
    ``import dynkern`` set it in time, ``(value, "environment")`` when it was
    set before, ``("default", "libgomp loaded before dynkern")`` otherwise.
    """
    if _FROM_ENVIRONMENT is not None:
        return _FROM_ENVIRONMENT, "environment"
    if _LOADED_BEFORE:
        return "default", "libgomp loaded before dynkern"
    return "PASSIVE", "dynkern"


def check_thread_count(n_threads):
    """``n_threads`` as an int (None: leave the setting alone); ValueError otherwise."""
    if n_threads is None:
        return None
    if isinstance(n_threads, bool) or not isinstance(n_threads, numbers.Integral) or n_threads < 0:
        raise ValueError(f"n_threads: expected None or an integer >= 0 (0 = all cores), got {n_threads!r}")
    return int(n_threads)


@contextlib.contextmanager
def thread_count(n_threads):
    """Runs the block with dynkern's thread count set to ``n_threads`` (None: unchanged), then restores it.

    The setting applies to dynkern's OpenMP regions started from this thread
    and to OpenBLAS (process-wide), as :func:`dynkern.set_num_threads`.
    """
    from ._dynkern import num_threads, set_num_threads  # after the policy above

    n = check_thread_count(n_threads)
    if n is None:
        yield
        return
    previous = num_threads()
    set_num_threads(n)
    try:
        yield
    finally:
        set_num_threads(previous)
