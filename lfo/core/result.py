"""LFOResult: the one record of an LFO measurement or prediction, for every route.

All values are SI. A value that could not be obtained is None, and ``reason`` / ``notes``
say why; nothing is filled in with a made-up number. Conventions (paper §III):

* f_lfo_hz: the frequency of the maximum of the PSD, read off the fitted Langevin spectrum
  (the paper reads f_LFO off the PSD maximum). It equals sqrt(omega_lfo^2 - eta^2/2) / 2 pi,
  which is below the oscillator frequency omega_lfo / 2 pi of paper eq. (Langevin).
* f_lfo_argmax_hz: the raw arg-max of the (masked) Welch PSD, for comparison.
* tau_s: the decorrelation time from the envelope of xi(t0) (paper §III.C);
  tau_spectral_s = 2 / eta from the spectrum fit is the independent cross-check.
* i_lfo: the maximum of the paper's two-sided S(omega) per rad/s (m^2 s), i.e. half the
  one-sided per-Hz Welch PSD at the peak (psd_peak_m2_per_hz); with this convention
  I_LFO = 2 V_T^2 / [eta (omega_lfo^2 - eta^2/4)] (paper eq. ILFO) holds exactly.
* v_t2: V_T^2 (m^2/s^2) of the fitted Langevin spectrum, equivalently from the exact
  eq. (ILFO) with the fitted I_LFO, omega_lfo and eta.
* *_err: standard errors (delete-one-block jackknife over ``n_blocks`` blocks; Student t
  with n_blocks - 1 degrees of freedom for intervals).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from lfo.core import dimensionless, langevin

PSD_CONVENTION = ("i_lfo = max of the paper's two-sided S(omega) per rad/s (m^2 s) = half the "
                  "one-sided per-Hz Welch PSD at the peak; psd_peak_m2_per_hz is the Welch value")


@dataclass
class LFOResult:
    """An LFO measured from z_CM(t) (``lfo.analysis.pipeline.analyze``) or predicted by a model."""

    route: str = "signal"
    sources: list[str] = field(default_factory=list)
    peak_found: bool = False
    reason: str | None = None
    f_lfo_hz: float | None = None
    f_lfo_err_hz: float | None = None
    f_lfo_argmax_hz: float | None = None
    omega_lfo: float | None = None
    omega_lfo_err: float | None = None
    eta: float | None = None
    eta_err: float | None = None
    tau_s: float | None = None
    tau_err_s: float | None = None
    tau_spectral_s: float | None = None
    tau_spectral_err_s: float | None = None
    i_lfo: float | None = None
    i_lfo_err: float | None = None
    psd_peak_m2_per_hz: float | None = None
    v_t2: float | None = None
    v_t2_err: float | None = None
    f0_hz: float | None = None
    fs_hz: float | None = None
    f_c_hz: float | None = None
    duration_s: float | None = None
    n_acquisitions: int | None = None
    n_blocks: int | None = None
    B: float | None = None
    f_tilde: float | None = None
    f_tilde_err: float | None = None
    tau_over_tau_d: float | None = None
    tau_over_tau_d_err: float | None = None
    i_lfo_tilde: float | None = None
    i_lfo_tilde_err: float | None = None
    v_t2_tilde: float | None = None
    v_t2_tilde_err: float | None = None
    masked: list[dict] = field(default_factory=list)
    fit: dict = field(default_factory=dict)
    decorrelation: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    psd_convention: str = PSD_CONVENTION

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (NaN and inf become None, numpy scalars plain floats)."""
        return _clean(dataclasses.asdict(self))

    def record(self, z_cm_mean_m: float | None = None, z_cm_mean_err_m: float | None = None) -> dict[str, Any]:
        """The LFO record every route's --json carries (:func:`lfo_record`)."""
        return lfo_record(self, z_cm_mean_m, z_cm_mean_err_m)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LFOResult:
        """Inverse of :meth:`to_dict`; unknown keys are an error (a record of another version)."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown LFOResult keys {unknown}; known: {sorted(names)}")
        return cls(**data)

    @classmethod
    def from_langevin(cls, omega_lfo: float, eta: float, v_t2: float, scene=None, route: str = "model",
                      sources: list[str] | None = None) -> LFOResult:
        """The record of a Langevin oscillator with known parameters (a model's prediction).

        Everything follows from the exact relations of lfo.core.langevin: f_lfo_hz is the PSD
        maximum, tau = 2/eta, I_LFO the maximum of S(omega). Without a peak (omega_lfo^2 <=
        eta^2/2) peak_found is False and the peak quantities are None.
        """
        out = cls(route=route, sources=list(sources or []), omega_lfo=omega_lfo, eta=eta, v_t2=v_t2,
                  tau_spectral_s=2.0 / eta, f0_hz=scene.driving.frequency if scene is not None else None)
        if not langevin.has_peak(omega_lfo, eta):
            out.reason = f"over-damped: omega_lfo^2 = {omega_lfo**2:.4g} <= eta^2/2 = {eta**2 / 2:.4g}"
        else:
            out.peak_found = True
            out.f_lfo_hz = langevin.peak_angular_frequency(omega_lfo, eta) / (2 * math.pi)
            out.tau_s = 2.0 / eta
            out.i_lfo = langevin.intensity(omega_lfo, eta, v_t2)
            out.psd_peak_m2_per_hz = 2.0 * out.i_lfo
        if scene is not None:
            out.set_scene(scene)
        return out

    def set_scene(self, scene) -> None:
        """Fill B and the dimensionless groups (lfo.core.dimensionless) from the scene."""
        for key, value in dimensionless.groups(scene, dataclasses.asdict(self)).items():
            setattr(self, key, value)


#: The common LFO record: (key, its error's key), SI; see :func:`lfo_record`.
RECORD_KEYS = (("f_lfo_hz", "f_lfo_err_hz"), ("tau_s", "tau_err_s"), ("i_lfo", "i_lfo_err"), ("v_t2", "v_t2_err"),
               ("f_tilde", "f_tilde_err"), ("tau_over_tau_d", "tau_over_tau_d_err"), ("z_cm_mean_m", "z_cm_mean_err_m"))


def lfo_record(result: LFOResult | None, z_cm_mean_m: float | None = None,
               z_cm_mean_err_m: float | None = None) -> dict[str, Any]:
    """The one LFO record of every route's --json: f_lfo_hz (PSD peak), tau_s, i_lfo (m^2 s), v_t2 (m^2/s^2),
    f_tilde, tau_over_tau_d, z_cm_mean_m (mean height of the centre of mass above the plate's mean position),
    each with its standard error (``*_err*``, None where none is measured); a value a route does not give is
    None, and ``reason`` says why when the LFO itself is missing."""
    out: dict[str, Any] = {}
    for key, err in RECORD_KEYS[:-1]:
        found = result is not None and result.peak_found
        out[key] = getattr(result, key) if found else None
        out[err] = getattr(result, err) if found else None
    out["z_cm_mean_m"], out["z_cm_mean_err_m"] = z_cm_mean_m, z_cm_mean_err_m
    out["reason"] = None if result is None or result.peak_found else result.reason
    return _clean(out)


def format_value(value: float | None, err: float | None = None, unit: str = "") -> str:
    """'9.706 ± 0.030 Hz': the error to two significant digits and the value to match."""
    if value is None:
        return "n/a"
    tail = f" {unit}" if unit else ""
    if err is None or not err > 0 or not math.isfinite(err):
        return f"{value:.5g}{tail}"
    exponent = math.floor(math.log10(err)) - 1
    if -6 <= exponent <= 3 and abs(value) < 1e6:
        decimals = max(-exponent, 0)
        return f"{value:.{decimals}f} ± {err:.{decimals}f}{tail}"
    scale = 10.0 ** math.floor(math.log10(abs(value))) if value else 10.0 ** (exponent + 1)
    digits = max(math.floor(math.log10(scale)) - exponent, 0)
    power = round(math.log10(scale))
    return f"({value / scale:.{digits}f} ± {err / scale:.{digits}f})e{power:+d}{tail}"


def _clean(value):
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
