"""Fixed-step Dormand–Prince 5(4) integration of the elbow ODE on the excitation grid, optionally compiled.

The excitations are piecewise linear between grid samples, so the right-hand side is smooth inside every
interval and has a kink at every sample: a one-step method that lands on every sample keeps its full order,
while a variable-step multistep method (CVODES) has to restart at every sample. :func:`dopri5_step` is one
Dormand–Prince step (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5) with the
first-same-as-last property: the accumulator carries the state and its derivative, so a step costs six
right-hand-side evaluations, and the difference of the embedded 4th-order solution is returned as the step's
local error estimate. :func:`integrate` runs the step over every (sub)interval through CasADi's
``mapaccum``, so the whole run is one call.

:func:`compiled_dopri5` turns the step and the model's output function into C (CasADi's code generator),
compiles them once with the system C compiler into a shared library cached under a hash of the model and the
method, and loads them with ``casadi.external``. The compiled functions perform the same floating-point
operations in the same order as CasADi's virtual machine (``-ffp-contract=off``: no fused multiply-adds), so
their outputs are bit-identical (``tests/test_fixed_step.py``); without a compiler (or for a right-hand side
that calls Python) it returns the virtual machine's functions and says why.
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

# Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Table II.5.2)
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
)
_B5 = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0)
_B4 = (5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40)

#: compiler flags: optimised, but no contraction of a*b+c into an FMA, which would change the last bits
COMPILE_FLAGS = ("-O2", "-ffp-contract=off", "-shared", "-fPIC")


def dopri5_step(ode: ca.Function, *, n_state: int, n_input: int) -> ca.Function:
    """One Dormand–Prince 5(4) step of ``xdot = ode(x, e)`` with ``e`` linear over the step.

    Args:
        ode: ``(x[n_state], e[n_input]) -> xdot`` (SX or MX function).
        n_state: number of states.
        n_input: number of inputs (excitations).

    Returns:
        ``dopri5_step: (xk[2 n_state] = [x; xdot(x, e0)], u = [e0; e1; h]) -> ([x1; xdot(x1, e1)],
        err[n_state])``, where ``x1`` is the 5th-order solution after ``h`` and ``err`` the difference of
        the embedded 4th-order one (the local error estimate, in each state's units).
    """
    sym = ca.SX.sym if ode.is_a("SXFunction") else ca.MX.sym
    xk: Any = sym("xk", 2 * n_state)  # SX or MX, as the ODE
    u: Any = sym("u", 2 * n_input + 1)
    x, k1 = xk[:n_state], xk[n_state:]
    e0, e1, h = u[:n_input], u[n_input : 2 * n_input], u[2 * n_input]
    stages = [k1]
    for i in range(1, 6):
        increment = sum((a * stages[j] for j, a in enumerate(_A[i])), 0 * x)
        stages.append(ode(x + h * increment, e0 + (e1 - e0) * _C[i]))
    x1 = x + h * sum((b * k for b, k in zip(_B5, stages, strict=False) if b != 0.0), 0 * x)
    stages.append(ode(x1, e1))
    err = h * sum(((b5 - b4) * k for b5, b4, k in zip(_B5, _B4, stages, strict=True)), 0 * x)
    # (no common-subexpression elimination: measured, it costs 0.25 s per build and saves no run time)
    return ca.Function(
        "emgsim_dopri5_step", [xk, u], [ca.vertcat(x1, stages[-1]), err], ["xk", "u"], ["xk1", "err"]
    )


def call_dense(fun: ca.Function, *args: np.ndarray) -> list[np.ndarray]:
    """``fun(*args)`` for a function with dense inputs and outputs, straight into numpy arrays.

    CasADi's own call returns ``DM`` matrices, whose conversion to numpy costs about as much as a compiled
    step of a whole cycle; a function buffer writes the results into numpy memory instead. CasADi stores
    matrices column by column, so an (r, c) matrix is a C-ordered (c, r) array, transposed.
    """
    buffer, evaluate = fun.buffer()
    inputs = [np.ascontiguousarray(np.asarray(a, dtype=float).T) for a in args]
    for i, a in enumerate(inputs):
        if a.size != fun.nnz_in(i) or not fun.sparsity_in(i).is_dense():
            raise ValueError(
                f"call_dense: input {i} of {fun.name()} has {a.size} values, expects {fun.nnz_in(i)}"
            )
        buffer.set_arg(i, memoryview(a))  # type: ignore[call-arg]  # SWIG maps (buffer, size) to one argument
    outputs = [np.empty((fun.size2_out(i), fun.size1_out(i))) for i in range(fun.n_out())]
    for i, out in enumerate(outputs):
        buffer.set_res(i, memoryview(out))  # type: ignore[call-arg]  # (as set_arg)
    evaluate()
    return [out.T for out in outputs]


def substeps(time_s: np.ndarray, max_step_s: float) -> int:
    """Steps per grid interval so that no step is longer than ``max_step_s`` (at least 1)."""
    longest = float(np.max(np.diff(time_s)))
    return max(1, math.ceil(longest / max_step_s * (1.0 - 1e-12)))


@dataclass(frozen=True)
class FixedStepResult:
    """States on the grid and the run's largest local error estimate."""

    states: np.ndarray  # (n_state, samples), the first column the initial state
    max_local_error: float  # max over steps and states of |err| (each state's units)
    argmax_time_s: float  # end time of the step with the largest estimate
    n_steps: int


def integrate(
    accumulate: ca.Function,
    ode: ca.Function,
    *,
    x0: np.ndarray,
    time_s: np.ndarray,
    drive: np.ndarray,
    n_substeps: int,
) -> FixedStepResult:
    """Integrate from ``x0`` over ``time_s``, ``drive`` linear between samples, ``n_substeps`` per interval.

    Args:
        accumulate: ``step.mapaccum(intervals * n_substeps)`` of a :func:`dopri5_step` of ``ode`` (or of
            its :func:`compiled_dopri5` copy); a caller that runs many simulations on one grid keeps it.
        ode: the right-hand side (for the derivative at the initial state).
        x0: initial state.
        time_s: the grid (strictly increasing).
        drive: inputs on the grid, shape (inputs, samples).
        n_substeps: equal steps per grid interval.

    Returns:
        :class:`FixedStepResult` with the states at the grid samples.
    """
    k = int(n_substeps)
    frac = np.arange(k + 1) / k
    t0, t1 = time_s[:-1], time_s[1:]
    # the substep boundaries of every interval; the drive is linear inside an interval, so interpolating it
    # at the boundaries is exact
    edges_t = t0[:, None] + (t1 - t0)[:, None] * frac[None, :]  # (intervals, k+1)
    edges_e = drive[:, :-1, None] + (drive[:, 1:] - drive[:, :-1])[:, :, None] * frac[None, None, :]
    n_int = t0.size
    e_start = edges_e[:, :, :-1].reshape(drive.shape[0], n_int * k)
    e_end = edges_e[:, :, 1:].reshape(drive.shape[0], n_int * k)
    h = np.diff(edges_t, axis=1).reshape(1, n_int * k)
    u = np.vstack([e_start, e_end, h])
    xk0 = np.concatenate([x0, np.asarray(ode(x0, drive[:, 0])).reshape(-1)])
    if accumulate.n_in() != 2 or accumulate.size2_in(1) != n_int * k:
        raise ValueError(f"integrate: accumulate must take {n_int * k} steps, takes {accumulate.size2_in(1)}")
    xk, err = call_dense(accumulate, xk0, u)
    err = np.abs(err)
    n = x0.size
    states = np.hstack([x0[:, None], xk[:n, k - 1 :: k]])
    per_step = np.nan_to_num(err, nan=np.inf).max(axis=0)
    worst = int(np.argmax(per_step))
    return FixedStepResult(
        states=states,
        max_local_error=float(per_step[worst]),
        argmax_time_s=float(edges_t[worst // k, worst % k + 1]),
        n_steps=n_int * k,
    )


def cache_dir() -> Path:
    """Where compiled functions are kept: ``$EMGSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/emgsim`` (default
    ``~/.cache/emgsim``)."""
    if os.environ.get("EMGSIM_CACHE_DIR"):
        return Path(os.environ["EMGSIM_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "emgsim"


def compiled_dopri5(
    ode: ca.Function, outputs: ca.Function, *, n_state: int, n_input: int
) -> tuple[ca.Function, ca.Function, str]:
    """:func:`dopri5_step` of ``ode``, and ``outputs``, as compiled C in one library (module docstring), or on
    CasADi's virtual machine if that fails.

    The cache key is the hash of what determines the library: CasADi's version, the compiler and its flags,
    this module's source (the method) and the serialised ``ode`` and ``outputs`` (the model), so a cached
    library is found without building or generating the step.

    Returns:
        The step, the outputs function and what happened: ``"cached"``, ``"compiled"`` or why not (no C
        compiler, a compiler error), for the caller's records.
    """
    step_name, outputs_name = "emgsim_dopri5_step", outputs.name()
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    why_not = ""
    if not (ode.is_a("SXFunction") and outputs.is_a("SXFunction")):
        why_not = "not compiled: the right-hand side calls Python (engine 'callback')"
    elif compiler is None:
        why_not = "not compiled: no C compiler (cc, gcc or $CC)"
    if why_not or compiler is None:
        return dopri5_step(ode, n_state=n_state, n_input=n_input), outputs, why_not
    digest = hashlib.sha256()
    for part in (ca.CasadiMeta.version(), compiler, *COMPILE_FLAGS, f"{n_state} {n_input}"):
        digest.update(part.encode() + b"\0")
    digest.update(Path(__file__).read_bytes())
    digest.update(ode.serialize().encode() + b"\0" + outputs.serialize().encode())
    target = cache_dir() / f"emgsim_elbow_{digest.hexdigest()[:24]}.so"

    def load(status: str) -> tuple[ca.Function, ca.Function, str]:
        return ca.external(step_name, str(target)), ca.external(outputs_name, str(target)), status

    if target.is_file():
        return load("cached")
    step = dopri5_step(ode, n_state=n_state, n_input=n_input)
    gen = ca.CodeGenerator("emgsim_elbow.c", {"with_header": False})
    gen.add(step)
    gen.add(outputs)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
            c_file = Path(tmp) / "emgsim_elbow.c"
            c_file.write_text(gen.dump())
            built = Path(tmp) / target.name
            subprocess.run(
                [compiler, *COMPILE_FLAGS, str(c_file), "-o", str(built), "-lm"],
                check=True,
                capture_output=True,
                text=True,
            )
            os.replace(built, target)  # atomic: a concurrent job sees the whole library or none
    except (OSError, subprocess.CalledProcessError) as exc:
        detail = (getattr(exc, "stderr", "") or str(exc)).strip()
        return step, outputs, f"not compiled: {detail.splitlines()[-1] if detail else type(exc).__name__}"
    return load("compiled")
