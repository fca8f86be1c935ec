"""Float curves (3ds Max float controllers), evaluated at integer ticks: semantics.md section 2.

``compile_curve`` turns a model curve into a callable that maps an array of ticks to values, so
that the per-curve set-up (tangents, handles, TCB terms) is done once and every frame is one
vectorized pass.
"""
from __future__ import annotations

from typing import Callable, List

import numpy as np

from .model import BezierKey, ConstantCurve, Curve, KeyedCurve, SampledCurve
from .timebase import Timebase

THIRD = 1.0 / 3.0


class CompiledCurve:
    """A curve ready to evaluate: ``curve(ticks) -> values`` (float64 arrays)."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], constant: float | None = None,
                 warnings: List[str] | None = None):
        self._fn = fn
        self.constant = constant  # not None: the curve is this constant everywhere
        self.warnings = warnings or []

    def __call__(self, ticks) -> np.ndarray:
        ticks = np.asarray(ticks, dtype=np.float64)
        if self.constant is not None:
            return np.full(ticks.shape, self.constant)
        return self._fn(ticks)


def compile_curve(curve: Curve, tb: Timebase) -> CompiledCurve:
    if isinstance(curve, ConstantCurve):
        return CompiledCurve(lambda t: t, constant=float(curve.value))
    if isinstance(curve, SampledCurve):
        return _compile_sampled(curve, tb)
    if not isinstance(curve, KeyedCurve):
        raise TypeError(f"not a curve: {curve!r}")
    if len(curve.keys) == 1:  # section 2: a curve with one key is constant
        return CompiledCurve(lambda t: t, constant=float(curve.keys[0].value))
    times = tb.to_ticks([k.time for k in curve.keys])
    values = np.array([k.value for k in curve.keys], dtype=np.float64)
    warnings: List[str] = []
    if curve.type == "linear":
        inner = lambda t: lerp_keys(times, values, t)  # noqa: E731
    elif curve.type == "bezier":
        inner = _bezier_inner(curve.keys, times, values, tb, warnings)
    elif curve.type == "tcb":
        inner = _tcb_inner(curve.keys, times, values)
    else:  # the readers reject other types; this guards the library API
        raise ValueError(f"unknown curve type {curve.type!r}")
    if curve.range is not None:
        start, end = (float(x) for x in tb.to_ticks(curve.range))
    else:
        start, end = float(times[0]), float(times[-1])
    return CompiledCurve(_with_out_of_range(inner, start, end, curve.ort_before, curve.ort_after),
                         warnings=warnings)


def _compile_sampled(curve: SampledCurve, tb: Timebase) -> CompiledCurve:
    """Sampled: linear between samples, end samples held outside (section 2).

    Sample times are kept at their exact tick positions (not rounded): samples are not keys.
    """
    values = np.asarray(curve.values, dtype=np.float64)
    if len(values) == 1:
        return CompiledCurve(lambda t: t, constant=float(values[0]))
    times = tb.unit_to_ticks_exact(curve.start + curve.step * np.arange(len(values)))
    return CompiledCurve(lambda t: lerp_keys(times, values, t))


def lerp_keys(times, values, t):
    """Piecewise linear through (times, values), ends held: v = (1-s) v0 + s v1 (section 2).

    The literal formula rather than np.interp's v0 + slope (t - t0): the two round differently,
    and at 100 % a rounding either side decides between the end and the start of a looped path.
    """
    k, s = _segments(times, t)
    return (1.0 - s) * values[k] + s * values[k + 1]


# --- out-of-range types -------------------------------------------------------------------------

def _with_out_of_range(inner, start: float, end: float, before: str, after: str):
    """Wrap an in-range evaluator with 3ds Max's out-of-range types (section 2).

    ``inner`` already holds the end keys' values outside the keys, which is what a range wider
    than the keys needs. Tick arithmetic is on integer-valued float64, so it is exact.
    """
    length = end - start
    if length <= 0:  # a range of length <= 0 makes every ORT hold
        before = after = "constant"

    def fn(t: np.ndarray) -> np.ndarray:
        # hold the range ends (np.clip would misorder an inverted range)
        out = inner(np.where(t < start, start, np.where(t > end, end, t)))
        for side, ort, mask in (("before", before, t < start), ("after", after, t > end)):
            if ort == "constant" or not mask.any():
                continue
            ts = t[mask]
            out[mask] = _ort_side(inner, ts, start, end, length, ort, side)
        return out

    return fn


def _ort_side(inner, ts, start, end, length, ort, side):
    rel = ts - start
    cycles = np.floor(rel / length)
    phase = np.mod(rel, length)  # sign of the divisor: times before the range map into it
    if ort in ("cycle", "loop"):
        return inner(start + phase)
    if ort == "ping_pong":
        odd = np.mod(cycles, 2) == 1
        return inner(start + np.where(odd, length - phase, phase))
    if ort == "relative_repeat":
        v = inner(np.array([start, end]))
        return inner(start + phase) + cycles * (v[1] - v[0])
    if ort == "linear":
        if side == "after":
            v = inner(np.array([end - 1.0, end]))
            return v[1] + (v[1] - v[0]) * (ts - end)
        v = inner(np.array([start, start + 1.0]))
        return v[0] + (v[1] - v[0]) * (ts - start)
    raise ValueError(f"unknown out-of-range type {ort!r}")


def _hermite(s, v0, v1, m0, m1):
    """Cubic Hermite in s with tangents per unit s (section 2: TCB segments)."""
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * m0
            + (-2 * s3 + 3 * s2) * v1 + (s3 - s2) * m1)


def _segments(times, t):
    """Segment index and local parameter s in [0, 1]; outside the keys the end keys hold."""
    t = np.clip(t, times[0], times[-1])
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    dt = times[k + 1] - times[k]
    # sample times that coincide in float64 (a tiny step far from zero) hold the earlier sample
    return k, np.where(dt > 0, (t - times[k]) / np.where(dt > 0, dt, 1.0), 0.0)


# --- bezier -------------------------------------------------------------------------------------

def _smooth_slopes(times, values):
    """(v_next - v_prev) / (t_next - t_prev), one-sided at the ends (maxpath rule, section 2)."""
    slopes = np.empty_like(values)
    slopes[1:-1] = (values[2:] - values[:-2]) / (times[2:] - times[:-2])
    slopes[0] = (values[1] - values[0]) / (times[1] - times[0])
    slopes[-1] = (values[-1] - values[-2]) / (times[-1] - times[-2])
    return slopes


_MISSING_FACTOR = {"flat": 0.0, "fast": 1.5, "slow": 0.5}


def _bezier_inner(keys, times, values, tb: Timebase, warnings: List[str]):
    n = len(keys)
    smooth = _smooth_slopes(times, values)
    out_slope = np.empty(n)
    in_slope = np.empty(n)
    approximated = set()
    for i, k in enumerate(keys):
        for side, given, ttype, dest, sign in (("out", k.out_tangent, k.out_tangent_type, out_slope, 1.0),
                                                ("in", k.in_tangent, k.in_tangent_type, in_slope, -1.0)):
            if given is not None:
                dest[i] = tb.per_tick(given)
            else:
                dest[i] = sign * smooth[i] * _MISSING_FACTOR.get(ttype, 1.0)
                if ttype not in ("linear", "step"):
                    approximated.add(ttype)
        if k.constant_velocity:
            warnings.append(f"key at time {k.time:g} has constant velocity set; it is evaluated "
                            "as a normal key")
    if approximated:
        warnings.append("some keys have no tangents (" + ", ".join(sorted(approximated))
                        + "): the curve is an approximation of 3ds Max's")

    t0, t1 = times[:-1], times[1:]
    v0, v1 = values[:-1], values[1:]
    dt = t1 - t0
    chord = (v1 - v0) / dt

    def length(k: BezierKey, side: str, seg_dt: float) -> float:
        """Handle length as a fraction of the segment, clamped to [0, 1] (maxpath rule): a
        handle reaching past the neighbouring key would make X(s) non-monotone, so that
        X(s) = t had several solutions; within [0, 1] X is monotone (section 2)."""
        value = k.out_tangent_length if side == "out" else k.in_tangent_length
        if value is None:
            return THIRD
        frac = value * tb.ticks_per_frame / seg_dt if k.free_handle else value
        return min(max(frac, 0.0), 1.0)

    step = np.array([keys[i].out_tangent_type == "step" or keys[i + 1].in_tangent_type == "step"
                     for i in range(n - 1)])
    out_linear = np.array([keys[i].out_tangent_type == "linear" for i in range(n - 1)])
    in_linear = np.array([keys[i + 1].in_tangent_type == "linear" for i in range(n - 1)])
    a = np.array([length(keys[i], "out", dt[i]) for i in range(n - 1)])
    b = np.array([length(keys[i + 1], "in", dt[i]) for i in range(n - 1)])
    m_out = np.where(out_linear, chord, out_slope[:-1])
    a = np.where(out_linear, THIRD, a)
    m_in = np.where(in_linear, -chord, in_slope[1:])
    b = np.where(in_linear, THIRD, b)
    # Handles of the 2-D Bezier in (time, value), value part (section 2).
    p1 = v0 + m_out * a * dt
    p2 = v1 + m_in * b * dt
    hermite = np.abs(a - THIRD) + np.abs(b - THIRD) < 1e-15  # X(s) is linear: s = (t - t0)/dt

    def inner(t):
        k, sx = _segments(times, t)
        s = sx
        solve = ~hermite[k]
        if solve.any():
            s = sx.copy()
            s[solve] = solve_bezier_x(sx[solve], a[k[solve]], 1.0 - b[k[solve]])
        u = 1.0 - s
        y = u * u * u * v0[k] + 3 * u * u * s * p1[k] + 3 * u * s * s * p2[k] + s * s * s * v1[k]
        if step.any():
            st = step[k]
            y = np.where(st, np.where(t >= t1[k], v1[k], v0[k]), y)
        return y

    return inner


def solve_bezier_x(x, x1, x2, tol=1e-12, max_iter=100):
    """Solve X(s) = x on [0, 1] for X the Bezier with controls 0, x1, x2, 1 (section 2).

    Newton's method kept inside a shrinking bracket, falling back to bisection when a step
    would leave it; vectorized over all elements.
    """
    x = np.asarray(x, dtype=np.float64)
    lo = np.zeros_like(x)
    hi = np.ones_like(x)
    s = x.copy()
    for _ in range(max_iter):
        u = 1.0 - s
        f = 3 * u * u * s * x1 + 3 * u * s * s * x2 + s * s * s - x
        if np.all(np.abs(f) <= tol):
            break
        lo = np.where(f < 0, s, lo)
        hi = np.where(f > 0, s, hi)
        d = 3 * u * u * x1 + 6 * u * s * (x2 - x1) + 3 * s * s * (1.0 - x2)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s - f / d
        ok = (d > 0) & (newton > lo) & (newton < hi)
        s = np.where(np.abs(f) <= tol, s, np.where(ok, newton, 0.5 * (lo + hi)))
    return s


# --- TCB ----------------------------------------------------------------------------------------

def _ease(s, a, b):
    """3D Studio's ease curve (section 2), vectorized over s, a, b."""
    total = a + b
    scale = np.where(total > 1.0, 1.0 / np.where(total > 0, total, 1.0), 1.0)
    a = a * scale
    b = b * scale
    total = a + b
    with np.errstate(divide="ignore", invalid="ignore"):
        k = 1.0 / (2.0 - total)
        low = k / a * s * s
        mid = k * (2 * s - a)
        high = 1.0 - k / b * (1.0 - s) ** 2
    out = np.where(s < a, low, np.where(s < 1.0 - b, mid, high))
    plain = (s == 0) | (s == 1) | (total == 0)
    return np.where(plain, s, out)


def tcb_tangents(keys, times, values):
    """Incoming DS_i and outgoing DD_i of every key, per unit s (section 2)."""
    n = len(keys)
    T = np.array([(k.tension - 25.0) / 25.0 for k in keys])
    C = np.array([(k.continuity - 25.0) / 25.0 for k in keys])
    B = np.array([(k.bias - 25.0) / 25.0 for k in keys])
    ds = np.zeros(n)
    dd = np.zeros(n)
    if n == 2:
        dd[0] = (1 - T[0]) * (values[1] - values[0])
        ds[1] = (1 - T[1]) * (values[1] - values[0])
        return ds, dd
    i = np.arange(1, n - 1)
    tp, ti, tn = times[i - 1], times[i], times[i + 1]
    vp, vi, vn = values[i - 1], values[i], values[i + 1]
    fp = 2 * (ti - tp) / (tn - tp)
    fn = 2 * (tn - ti) / (tn - tp)
    c = np.abs(C[i])
    fp = fp + c - c * fp
    fn = fn + c - c * fn
    Ti, Ci, Bi = T[i], C[i], B[i]
    ds[i] = (1 - Ti) / 2 * ((1 - Ci) * (1 + Bi) * fp * (vi - vp) + (1 + Ci) * (1 - Bi) * fp * (vn - vi))
    dd[i] = (1 - Ti) / 2 * ((1 + Ci) * (1 + Bi) * fn * (vi - vp) + (1 - Ci) * (1 - Bi) * fn * (vn - vi))
    dd[0] = (1 - T[0]) / 2 * (3 * (values[1] - values[0]) - ds[1])
    dd_prev = dd[n - 2]
    ds[n - 1] = (1 - T[n - 1]) / 2 * (3 * (values[n - 1] - values[n - 2]) - dd_prev)
    return ds, dd


def _tcb_inner(keys, times, values):
    ds, dd = tcb_tangents(keys, times, values)
    ease_from = np.array([k.ease_from / 50.0 for k in keys])
    ease_to = np.array([k.ease_to / 50.0 for k in keys])

    def inner(t):
        k, s = _segments(times, t)
        s = _ease(s, ease_from[k], ease_to[k + 1])
        return _hermite(s, values[k], values[k + 1], dd[k], ds[k + 1])

    return inner
