"""Whether the ray tracer can run here: the ``[raytrace]`` extra and a usable system LLVM.

Notes
-----
Sionna RT runs on Mitsuba 3 and Dr.Jit.  Without a GPU, Dr.Jit compiles its kernels with
the system's libLLVM, found through the ``DRJIT_LIBLLVM_PATH`` environment variable (the
file itself), and Sionna needs the Mitsuba variant :data:`VARIANT`.  LLVM 14-16 cannot
compile Dr.Jit's float maximum ("LLVM ERROR: Cannot select ... fmaximum") and abort the
process rather than raise, so a library is tried in a child process first
(:func:`probe_llvm`); only one that passed is handed to this process.

:func:`raytrace_problem` says in words why ray tracing cannot run, or None;
:func:`require_raytrace` raises it as an :class:`~geometry.errors.InputError` of the
``propagation`` keyword, which the commands report as one line, exit status 2.
"""

from __future__ import annotations

import functools
import glob
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

from geometry.errors import InputError

__all__ = ["INSTALL_HINT", "LLVM_MIN", "VARIANT", "find_libllvm", "llvm_version",
           "probe_llvm", "raytrace_problem", "require_raytrace"]

#: The Mitsuba variant Sionna RT needs on a CPU.
VARIANT = "llvm_ad_mono_polarized"
#: The oldest LLVM major version Dr.Jit's kernels compile with.
LLVM_MIN = 17
#: How to get the extra.
INSTALL_HINT = "pip install 'emitter-patrol[raytrace]'"
ENV = "DRJIT_LIBLLVM_PATH"

_PLACES = ("/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/lib/x86_64-linux-gnu/libLLVM*.so*",
           "/usr/lib/aarch64-linux-gnu/libLLVM*.so*", "/usr/lib64/libLLVM*.so*",
           "/usr/local/lib/libLLVM*.so*", "/opt/homebrew/opt/llvm/lib/libLLVM.dylib",
           "/usr/local/opt/llvm/lib/libLLVM.dylib")
_PROBE_TIMEOUT_S = 120.0
# The child compiles and runs one float maximum, the kernel LLVM < 17 cannot select.
_PROBE = f"""
import drjit as dr, mitsuba as mi
mi.set_variant({VARIANT!r})
from drjit.llvm import Float
x = dr.maximum(Float([1.0, -2.0, 3.0]), Float([0.5, 0.5, 0.5]))
dr.eval(x)
print('ok' if abs(float(x.numpy().sum()) - 4.5) < 1e-6 else 'wrong sum')
"""


def llvm_version(path: str) -> int | None:
    """The LLVM major version a library's path names, or None.

    Examples
    --------
    >>> [llvm_version(p) for p in ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
    ...                            "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1",
    ...                            "/usr/lib/llvm-14/lib/libLLVM.so", "/x/libLLVM.dylib")]
    [19, 19, 14, None]
    """
    name = Path(path).name
    for pattern in (r"libLLVM-(\d+)", r"libLLVM\.so\.(\d+)"):
        m = re.search(pattern, name)
        if m:
            return int(m.group(1))
    m = re.search(r"llvm-(\d+)", path)
    return int(m.group(1)) if m else None


def find_libllvm() -> tuple[str | None, list[int]]:
    """The newest system libLLVM of version >= :data:`LLVM_MIN`, and every version seen.

    ``DRJIT_LIBLLVM_PATH``, when set, is the only candidate.
    """
    given = os.environ.get(ENV)
    if given:
        return given, [v for v in [llvm_version(given)] if v is not None]
    found: dict[str, int | None] = {}
    for place in _PLACES:
        for p in sorted(glob.glob(place)):
            if os.path.isfile(p):
                found[os.path.realpath(p)] = llvm_version(p)
    seen = sorted({v for v in found.values() if v is not None})
    good = [(v, p) for p, v in found.items() if v is not None and v >= LLVM_MIN]
    return (max(good)[1] if good else None), seen


@functools.cache
def probe_llvm(path: str) -> str | None:
    """Run a Dr.Jit kernel with ``path`` in a child process; None if it worked, else why."""
    env = dict(os.environ, **{ENV: path})
    try:
        done = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                              text=True, timeout=_PROBE_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return f"{path} did not run a Dr.Jit kernel within {_PROBE_TIMEOUT_S:g} s"
    if done.returncode == 0 and done.stdout.strip().endswith("ok"):
        return None
    lines = [ln.strip() for ln in (done.stderr or done.stdout).splitlines() if ln.strip()]
    why = next((ln for ln in lines if "LLVM ERROR" in ln), lines[-1] if lines else "")
    return f"{path} failed a Dr.Jit kernel (exit {done.returncode}: {why[:120]})"


@functools.cache
def raytrace_problem() -> str | None:
    """Why ray tracing cannot run here, in words, or None when it can.

    On success ``DRJIT_LIBLLVM_PATH`` is set in this process to the library that passed
    :func:`probe_llvm`, so that Dr.Jit, when it loads, finds it.
    """
    if importlib.util.find_spec("sionna") is None or importlib.util.find_spec("mitsuba") is None:
        return f"sionna-rt is not installed (the [raytrace] extra: {INSTALL_HINT})"
    path, seen = find_libllvm()
    if path is None:
        versions = ", ".join(map(str, seen)) if seen else "none"
        return (f"no system libLLVM >= {LLVM_MIN} (found: {versions}); install one, e.g. "
                f"apt-get install libllvm19, or name it in {ENV}")
    problem = probe_llvm(path)
    if problem is not None:
        return problem
    os.environ[ENV] = path
    return None


def require_raytrace() -> None:
    """Raise the reason ray tracing cannot run here, if there is one.

    Raises
    ------
    InputError
        Source ``raytrace``, field ``propagation``: the commands name ``--propagation``.
    """
    problem = raytrace_problem()
    if problem is not None:
        raise InputError("raytrace", "propagation",
                         "a usable ray tracer (Sionna RT on a system libLLVM >= "
                         f"{LLVM_MIN})", problem)
