"""Responses to the drive schedule's switches, averaged over switches and seeds, and their relaxation times.

A run with a drive schedule (:mod:`lfo.core.drive_schedule`) holds one response window per
switch: from the switch at t_s to the next one. For a quantity y(t) (kinetic energy, J; z_CM, m)
each window is cut into bins of width ``bin_width`` (s; default one drive period 1/f0, so that
the forced oscillation at f0 averages out and every bin starts at the same drive phase — the
switches are at upward zero crossings t = k/f0) and the bin means y_w(t_j) form the window's
response at t_j = t_s + (j + 1/2) bin_width. Windows of one protocol (step up, step down, drive
off) from all switches and all runs (seeds) are averaged: :class:`Response` holds the mean and
its standard error over windows.

Fits (:func:`fit_response`), by least squares on the mean response:

- ``"exp"``: y = c + a exp(−t/τ) (one relaxation time with a fitted offset c), with the derived
  initial e-folding time of y itself, y(0)/|y'(0)| = τ (c + a)/|a| (``"initial_time"``, s): the time the
  initial rate takes to remove the initial value — the cooling time E(0)/|dE/dt(0)| of an energy decaying
  after the drive stops, which equals τ only when the fitted offset c is 0;
- ``"exp2"``: y = c + a₁ exp(−t/τ₁) + a₂ exp(−t/τ₂), τ₁ < τ₂;
- ``"dcos"``: y = c + e^(−t/τ) (p cos ωt + q sin ωt) = c + a e^(−t/τ) cos(ωt + φ) — a damped
  oscillation (the centre of mass after a step: the LFO rung by the step), with the derived
  τ_osc = 1/ω (s per radian) and a = √(p² + q²). Bin means of a damped cosine are the damped cosine at the
  bin centres times a constant complex factor, absorbed in p and q, so τ and ω are unbiased by the
  binning; ω must lie between π/t_last (half a period in the range) and π/Δt (the bins' Nyquist
  frequency), τ within :func:`tau_bounds`, else the oscillation is not resolved;
- ``"haff"``: y = E₀ / (1 + t/t₀)² — Haff's law for the free cooling of a homogeneous gas
  (Haff, J. Fluid Mech. 134, 401 (1983); docs/physics.md §3.6), fitted to ln y.

The fit may stop early (``t_max``, or ``floor``: at the first bin where y − min y has fallen below
``floor`` times its first value, i.e. before a cooling column comes to rest — the TC model and the
collapse detection of the engine guard what happens after).

Errors: the windows are independent realisations (different switches, different seeds), while
bins within a window are correlated (the LFO and the slow fluctuations of the column last
several bins), so a per-bin weighted fit would understate the error. With n ≥ 3 windows the
parameters' standard errors are the jackknife over windows (leave one window out, refit:
se² = (n − 1)/n Σ (θ_i − θ̄)²) and their intervals use Student's t with n − 1 degrees of
freedom; with fewer windows they come from the fit's covariance with the residual scatter
(marked ``"covariance"``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, stats

from lfo.core.errors import AnalysisError

MODELS = ("exp", "exp2", "dcos", "haff")
#: Quantities computed from the run-file series (run_responses).
DERIVED = ("mechanical_energy", "fluctuation_energy")
#: Bins needed per fitted parameter.
BINS_PER_PARAMETER = 2


@dataclass
class Response:
    """A quantity's response to one protocol: bin times since the switch (s), mean and standard error
    over ``windows`` windows (the quantity's unit), and the windows themselves (windows, bins)."""

    protocol: str
    quantity: str
    t: np.ndarray
    mean: np.ndarray
    err: np.ndarray
    samples: np.ndarray

    @property
    def windows(self) -> int:
        return int(self.samples.shape[0])

    def to_dict(self) -> dict:
        return {"protocol": self.protocol, "quantity": self.quantity, "windows": self.windows,
                "t_s": self.t.tolist(), "mean": self.mean.tolist(), "err": self.err.tolist()}


@dataclass
class Fit:
    """A fitted response: parameters and standard errors by name (SI), the fitted range, the method."""

    model: str
    params: dict[str, float]
    errors: dict[str, float]
    dof: int
    t_fit: np.ndarray
    curve: np.ndarray
    error_method: str
    notes: list[str] = field(default_factory=list)

    def interval(self, name: str, confidence: float = 0.95) -> tuple[float, float]:
        """Two-sided interval of a parameter (Student's t with ``dof`` degrees of freedom)."""
        q = stats.t.ppf(0.5 + confidence / 2.0, self.dof) if self.dof > 0 else math.inf
        return self.params[name] - q * self.errors[name], self.params[name] + q * self.errors[name]

    def to_dict(self) -> dict:
        return {"model": self.model, "params": self.params, "errors": self.errors, "dof": self.dof,
                "error_method": self.error_method, "t_fit_s": [float(self.t_fit[0]), float(self.t_fit[-1])],
                "notes": self.notes}


def windows(y: np.ndarray, fs: float, starts, length: float, bin_width: float, first: float = 0.0) -> np.ndarray:
    """Bin means of y over [s + j w, s + (j + 1) w), j = 0 … floor(length/w) − 1, for each start s (s).

    ``y`` is sampled at ``fs`` (Hz) from t = ``first`` (sample k at first + k / fs; a sample within 1e-6 of an
    interval of an edge counts as at it); a start whose window runs past the samples is left out. Returns
    (windows, bins).
    """
    n_bins = int(math.floor(length / bin_width + 1e-9))
    if n_bins < 1:
        raise AnalysisError(f"response window of {length:g} s is shorter than one bin of {bin_width:g} s")
    out = []
    for s in starts:
        index = np.ceil((s - first + bin_width * np.arange(n_bins + 1)) * fs - 1e-6).astype(np.int64)
        if index[-1] > len(y):
            continue
        counts = np.diff(index)
        if np.any(counts == 0):
            raise AnalysisError(f"bins of {bin_width:g} s hold no sample at the run's sample rate; use wider bins")
        out.append(np.add.reduceat(y[:index[-1]], index[:-1]) / counts)
    return np.array(out).reshape(len(out), n_bins)


def average(protocol: str, quantity: str, blocks, bin_width: float, deterministic: bool = False) -> Response:
    """The Response of stacked window arrays ``blocks`` (each (windows, bins); cut to the shortest), its bins
    centred at (j + 1/2) ``bin_width``.

    The standard error is over the windows (NaN for a single window: its error is not known), except with
    ``deterministic``: the blocks hold exactly one window of a computation without noise (a prediction, a
    deterministic run), which is the response itself, mean bitwise equal to that window, standard error zero
    (ValueError for more than one window: their spread would be no statistical error).
    """
    blocks = [b for b in blocks if b.size]
    if not blocks:
        raise AnalysisError(f"no complete {protocol} window of {quantity} in the runs (run longer, or hold shorter)")
    bins = min(b.shape[1] for b in blocks)
    samples = np.concatenate([b[:, :bins] for b in blocks])
    n = samples.shape[0]
    if deterministic and n != 1:
        raise ValueError(f"a deterministic {protocol} response of {quantity} is one window, not {n}")
    if deterministic:
        err = np.zeros(bins)
    else:
        err = samples.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.full(bins, np.nan)
    t = (np.arange(bins) + 0.5) * bin_width
    return Response(protocol, quantity, t, samples.mean(axis=0), err, samples)


# ------------------------------------------------------------------ models
def _exp(t, c, a, tau):
    return c + a * np.exp(-t / tau)


def _exp2(t, c, a1, tau1, a2, tau2):
    return c + a1 * np.exp(-t / tau1) + a2 * np.exp(-t / tau2)


def _dcos(t, c, p, q, tau, omega):
    return c + np.exp(-t / tau) * (p * np.cos(omega * t) + q * np.sin(omega * t))


def _log_haff(t, log_e0, t0):
    return log_e0 - 2.0 * np.log1p(t / t0)


NAMES = {"exp": ("c", "a", "tau"), "exp2": ("c", "a1", "tau1", "a2", "tau2"), "dcos": ("c", "p", "q", "tau", "omega"),
         "haff": ("E0", "t0")}
#: Parameters computed from the fitted ones (their errors by the same jackknife, or the delta method).
DERIVED_PARAMS = {"dcos": {"tau_osc": lambda p: 1.0 / p[4], "a": lambda p: math.hypot(p[1], p[2])},
                  "exp": {"initial_time": lambda p: p[2] * (p[0] + p[1]) / abs(p[1]) if p[1] != 0 else math.inf}}
#: Start values of the damped-cosine fit: a grid of (τ, ω) within the bounds, c, p, q by linear least squares.
DCOS_GRID = (16, 32)


def _guess_exp(t, y):
    c = float(np.mean(y[-max(1, len(y) // 5):]))
    a = float(y[0] - c)
    if a == 0.0:
        return c, 1e-30, float(t[-1])
    below = np.flatnonzero(np.abs(y - c) < abs(a) / math.e)
    tau = float(t[below[0]]) if below.size and t[below[0]] > 0 else float(t[-1] / 3)
    return c, a, max(tau, 0.5 * float(t[0]) or 1e-9)


def omega_bounds(t: np.ndarray) -> tuple[float, float]:
    """The angular frequencies (rad/s) a damped-cosine fit can resolve on bins at times t (s, evenly spaced):
    from half a period within the range, π/t_last, to the bins' Nyquist frequency π/Δt."""
    return math.pi / float(t[-1]), math.pi / float(t[1] - t[0])


def _guess_dcos(t, y):
    """(c, p, q, τ, ω) of the least-squares best point of a log-spaced (τ, ω) grid (DCOS_GRID)."""
    (t_lo, t_hi), (w_lo, w_hi) = tau_bounds(t), omega_bounds(t)
    tau = np.geomspace(1.05 * t_lo, 0.95 * t_hi, DCOS_GRID[0])[:, None, None]
    omega = np.geomspace(1.05 * w_lo, 0.95 * w_hi, DCOS_GRID[1])[None, :, None]
    decay = np.exp(-t / tau)
    basis = np.stack(np.broadcast_arrays(np.ones_like(t), decay * np.cos(omega * t), decay * np.sin(omega * t)), -1)
    trans = np.swapaxes(basis, -1, -2)
    coef = np.linalg.solve(trans @ basis + 1e-12 * np.eye(3), trans @ y[:, None])
    ssr = np.sum(((basis @ coef)[..., 0] - y) ** 2, axis=-1)
    coef = coef[..., 0]
    i, j = np.unravel_index(np.argmin(ssr), ssr.shape)
    return (*coef[i, j], float(tau[i, 0, 0]), float(omega[0, j, 0]))


def _dcos_jacobian(t, c, p, q, tau, omega):
    decay, cos, sin = np.exp(-t / tau), np.cos(omega * t), np.sin(omega * t)
    osc = decay * (p * cos + q * sin)
    return np.column_stack([np.ones_like(t), decay * cos, decay * sin, osc * t / tau**2,
                            decay * t * (q * cos - p * sin)])


def _fit_once(model: str, t: np.ndarray, y: np.ndarray, start=None):
    """(parameters, covariance) of one least-squares fit; RuntimeError when it does not converge."""
    if model == "dcos":         # unbounded (Levenberg-Marquardt); fit_response rejects a time outside the bounds
        p0 = start if start is not None else _guess_dcos(t, y)
        return optimize.curve_fit(_dcos, t, y, p0=p0, jac=_dcos_jacobian, maxfev=20000)
    if model == "exp":
        lo, hi = tau_bounds(t)
        p0 = np.array(start if start is not None else _guess_exp(t, y), dtype=float)
        p0[2] = min(max(p0[2], 1.01 * lo), 0.99 * hi)
        return optimize.curve_fit(_exp, t, y, p0=p0, bounds=([-np.inf, -np.inf, lo], [np.inf, np.inf, hi]),
                                  max_nfev=20000)
    if model == "exp2":
        if start is None:        # the slow term from the later bins, the fast one from what it leaves early on
            late = slice(len(t) // 4, None)
            c, a2, tau2 = optimize.curve_fit(_exp, t[late], y[late], p0=_guess_exp(t[late], y[late]), maxfev=20000)[0]
            _, a1, tau1 = _guess_exp(t, y - _exp(t, c, a2, tau2) + c)
            start = (c, a1, min(tau1, 0.5 * tau2), a2, tau2)
        return optimize.curve_fit(_exp2, t, y, p0=start, maxfev=40000)
    if np.any(y <= 0):
        raise AnalysisError("the Haff fit needs a positive response (an energy)")
    log_y = np.log(y)
    if start is None:
        half = np.flatnonzero(log_y < log_y[0] - 2.0 * math.log(2.0))     # E at a quarter: t = t0
        start = (float(log_y[0]), float(t[half[0]]) if half.size else float(t[-1]))
    else:
        start = (math.log(start[0]), start[1])
    p, cov = optimize.curve_fit(_log_haff, t, log_y, p0=start, maxfev=20000)
    jac = np.diag([math.exp(p[0]), 1.0])
    return np.array([math.exp(p[0]), p[1]]), jac @ cov @ jac


def tau_bounds(t: np.ndarray) -> tuple[float, float]:
    """The relaxation times a fit can resolve on bins at times t (s): from a third of the first bin's time (a
    faster relaxation is > 95 % done within the first bin) to ten times the last; a fit that ends at either
    bound has not resolved its time."""
    return float(t[0]) / 3.0 if t[0] > 0 else 1e-12, 10.0 * float(t[-1])


def _ordered(model, p, cov):
    """exp2: the faster term first."""
    if model == "exp2" and p[2] > p[4]:
        order = [0, 3, 4, 1, 2]
        return p[order], cov[np.ix_(order, order)]
    return p, cov


def fit_range(response: Response, t_max: float | None = None, floor: float | None = None,
              to_minimum: bool = False) -> np.ndarray:
    """Indices of the bins fitted: t <= t_max, before the mean's excess over its minimum first falls below
    floor × that of its first bin, and (``to_minimum``) up to the first bin after which the mean rises again
    (a decay interrupted, e.g. by the bed landing on the stopped plate)."""
    keep = np.ones(response.t.size, bool) if t_max is None else response.t <= t_max
    if to_minimum:
        rise = np.flatnonzero(np.diff(response.mean) > 0)
        if rise.size:
            keep[rise[0] + 1:] = False
    if floor is not None:
        y = response.mean
        low = np.flatnonzero(y - y.min() < floor * (y[0] - y.min()))
        if low.size:
            keep[low[0]:] = False
    return np.flatnonzero(keep)


def fit_response(response: Response, model: str = "exp", t_max: float | None = None,
                 floor: float | None = None, to_minimum: bool = False) -> Fit:
    """Fit ``model`` (MODELS) to the mean response over the fit range (module docstring), with errors."""
    if model not in MODELS:
        raise AnalysisError(f"fit model {model!r} is not known; allowed: {', '.join(MODELS)}")
    names = NAMES[model]
    index = fit_range(response, t_max, floor, to_minimum)
    if index.size < BINS_PER_PARAMETER * len(names):
        raise AnalysisError(f"{response.quantity} {response.protocol}: {index.size} bins in the fit range; "
                            f"the {model} fit needs >= {BINS_PER_PARAMETER * len(names)} (a longer hold or shorter bins)")
    t = response.t[index]
    try:
        p, cov = _ordered(model, *_fit_once(model, t, response.mean[index]))
    except (RuntimeError, ValueError, optimize.OptimizeWarning) as exc:
        raise AnalysisError(f"{response.quantity} {response.protocol}: the {model} fit did not converge ({exc})") from None
    _check_resolved(model, p, t, f"{response.quantity} {response.protocol}")
    derived = DERIVED_PARAMS.get(model, {})
    names = names + tuple(derived)

    def extended(q):
        return np.concatenate([q, [f(q) for f in derived.values()]])

    n = response.windows
    notes = []
    if n >= 3:
        reps = []
        for i in range(n):
            rest = np.delete(response.samples[:, index], i, axis=0).mean(axis=0)
            try:
                reps.append(extended(_ordered(model, *_fit_once(model, t, rest, start=p))[0]))
            except (RuntimeError, ValueError):
                notes.append(f"jackknife replicate {i} did not converge")
        reps = np.array(reps)
        m = len(reps)
        se = np.sqrt((m - 1) / m * ((reps - reps.mean(axis=0)) ** 2).sum(axis=0)) if m >= 3 else np.full(len(names), np.nan)
        method, dof = "jackknife", m - 1
    else:
        se = np.sqrt(np.diag(_delta_covariance(cov, p, derived.values())))
        method, dof = "covariance", index.size - len(p)
    curve = {"exp": _exp, "exp2": _exp2, "dcos": _dcos}.get(model)
    fitted = curve(t, *p) if curve else p[0] / (1.0 + t / p[1]) ** 2
    return Fit(model, dict(zip(names, map(float, extended(p)))), dict(zip(names, map(float, se))), int(dof), t,
               fitted, method, notes)


def _check_resolved(model: str, p: np.ndarray, t: np.ndarray, what: str) -> None:
    """AnalysisError when a fitted time or frequency ends at the bound of what the bins resolve."""
    checks = {"exp": ((2, "time", "s", tau_bounds(t)),),
              "dcos": ((3, "decay time", "s", tau_bounds(t)), (4, "angular frequency", "rad/s", omega_bounds(t)))}
    for k, name, unit, (lo, hi) in checks.get(model, ()):
        if not lo * 1.001 < p[k] < hi * 0.999:
            raise AnalysisError(f"{what}: the fitted {name} {p[k]:.3g} {unit} is at or beyond the bounds of what "
                                f"the bins resolve ({lo:.3g} to {hi:.3g} {unit}): no {'oscillation' if k == 4 else 'relaxation'} seen")


def _delta_covariance(cov: np.ndarray, p: np.ndarray, functions) -> np.ndarray:
    """The covariance of the parameters and of functions of them (delta method, central differences)."""
    functions = list(functions)
    rows = [np.eye(len(p))]
    for f in functions:
        h = 1e-6 * np.maximum(np.abs(p), 1e-300)
        rows.append(np.array([[(f(p + h[j] * e) - f(p - h[j] * e)) / (2 * h[j]) for j, e in enumerate(np.eye(len(p)))]]))
    jac = np.vstack(rows)
    return jac @ cov @ jac.T


def first_sample_time(route: str, fs: float) -> float:
    """Time (s) of a run file's first sample: 0 for the particles, 1/fs for the continuum (hydro.simulate
    writes the states after each sample interval, not the initial one)."""
    return 1.0 / fs if route.startswith("hydro") else 0.0


def run_responses(paths, quantities=("kinetic_energy", "z_cm", "mechanical_energy", "fluctuation_energy"),
                  bin_width: float | None = None) -> dict:
    """{(protocol, quantity): Response} of the run files ``paths`` (runs of one scene and schedule, e.g.
    several seeds). Quantities: run-file series, or :data:`DERIVED` ones: ``"mechanical_energy"`` = kinetic
    energy + N m g z_CM (J; with the drive off it only decreases: the losses), ``"fluctuation_energy"`` =
    kinetic energy − ½ N m V_CM² (J), V_CM = dz_CM/dt by central differences (exact on the free-flight
    parabolas of a column without drive): the granular temperature's energy, without the bed's flight. ``bin_width`` (s): default one drive period (a
    column) or one sample (a box, and after the drive stops: the plate at rest forces no oscillation)."""
    from lfo.core.drive_schedule import DriveSchedule
    from lfo.core.runfile import RunFile

    blocks: dict = {}
    reference = None
    width = bin_width
    for path in paths:
        with RunFile(path) as rf:
            scene, fs, route = rf.scene, rf.fs, rf.route
            series = {q: rf.timeseries(q) for q in quantities if q not in DERIVED}
            if set(quantities) & set(DERIVED):
                mass = scene.n_particles * scene.mass
                ke, z = rf.timeseries("kinetic_energy"), rf.timeseries("z_cm")
                derived = {"mechanical_energy": ke + mass * scene.driving.gravity * z,
                           "fluctuation_energy": ke - 0.5 * mass * np.gradient(z, 1.0 / rf.fs) ** 2}
                series.update({q: derived[q] for q in quantities if q in DERIVED})
        schedule = DriveSchedule.from_scene(scene)
        if not schedule.active:
            raise AnalysisError(f"{path}: its scene has no drive schedule (driving.schedule = \"none\"); "
                                "allowed: runs of a scene with driving.schedule = \"step\" or \"off\"")
        key = (schedule.switches, fs)
        if reference is not None and key != reference:
            raise AnalysisError(f"{path}: its drive schedule or sample rate differs from the first run's; "
                                "allowed: runs of one scene (seeds may differ)")
        reference = key
        if width is None:
            width = 1.0 / scene.driving.frequency if scene.is_column else 1.0 / fs
        fine = 1.0 / fs if bin_width is None else bin_width
        n = len(next(iter(series.values())))
        first = first_sample_time(route, fs)
        by_protocol: dict = {}
        for switch, length in schedule.responses(first + n / fs, clip=True):
            by_protocol.setdefault(switch.protocol, []).append((switch.time, length))
        for protocol, items in by_protocol.items():
            length = min(length for _, length in items)
            starts = [s for s, _ in items]
            w = fine if protocol == "drive_off" else width
            for q, y in series.items():
                blocks.setdefault((protocol, q), []).append((windows(y, fs, starts, length, w, first), w))
    return {key: average(key[0], key[1], [b for b, _ in items], items[0][1]) for key, items in blocks.items()}


@dataclass
class ProfileResponse:
    """A height profile's response to one protocol (e.g. the temperature T(z), J): time-bin centres since the
    switch t (s), heights z (m, above the plate's mean position), mean and standard error over the windows
    (bins, heights; NaN where no window has a value) and the number of windows with a value."""

    protocol: str
    quantity: str
    t: np.ndarray
    z: np.ndarray
    mean: np.ndarray
    err: np.ndarray
    count: np.ndarray

    def to_dict(self) -> dict:
        def clean(a):
            return [[None if not np.isfinite(v) else float(v) for v in row] for row in a]

        return {"protocol": self.protocol, "quantity": self.quantity, "t_s": self.t.tolist(), "z_m": self.z.tolist(),
                "mean": clean(self.mean), "err": clean(self.err), "windows": self.count.max(initial=0).item()}


def profile_windows(times: np.ndarray, values: np.ndarray, starts, length: float, bin_width: float) -> np.ndarray:
    """Means of the profiles ``values`` (snapshots, heights) taken at ``times`` (s) over the time bins
    [s + j w, s + (j + 1) w) of each start s: (windows, bins, heights); NaN where a bin holds no snapshot."""
    n_bins = int(math.floor(length / bin_width + 1e-9))
    out = np.full((len(starts), n_bins, values.shape[1]), np.nan)
    for w, s in enumerate(starts):
        j = np.floor((times - s) / bin_width + 1e-9).astype(np.int64)
        for b in range(n_bins):
            inside = values[j == b]
            if inside.shape[0]:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)      # heights without a value: NaN
                    out[w, b] = np.nanmean(inside, axis=0)
    return out


def average_profiles(protocol: str, quantity: str, blocks, z: np.ndarray, bin_width: float) -> ProfileResponse:
    """The ProfileResponse of stacked (windows, bins, heights) arrays (cut to the fewest bins)."""
    blocks = [b for b in blocks if b.size]
    if not blocks:
        raise AnalysisError(f"no {protocol} window with {quantity} profiles (the runs hold no snapshots in them)")
    bins = min(b.shape[1] for b in blocks)
    samples = np.concatenate([b[:, :bins] for b in blocks])
    count = np.isfinite(samples).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)       # empty cells: NaN
        mean = np.nanmean(samples, axis=0)
        err = np.nanstd(samples, axis=0, ddof=1) / np.sqrt(count)
    err[count < 2] = np.nan
    return ProfileResponse(protocol, quantity, (np.arange(bins) + 0.5) * bin_width, z, mean, err, count)
