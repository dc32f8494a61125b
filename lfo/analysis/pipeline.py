"""The LFO analysis of the paper's section III, on any uniformly sampled z_CM(t).

    result = analyze(z_cm, fs, f0=None, scene=None, acquisitions=None)

``z_cm`` is one signal (m) or a list of signals, one per acquisition (the paper combines
5–10 acquisitions of 2 min each); ``acquisitions`` optionally names them (file names) for
messages and the record. ``f0`` is the drive frequency (Hz), taken from ``scene`` when not
given; with a scene the record also carries the paper's dimensionless groups.

The pipeline (each step in its own module):

1. PSD (lfo.analysis.spectrum): Welch, Hann segments of ``segment_s`` with 50% overlap, one-sided
   per Hz (m^2/Hz), averaged over all segments of all acquisitions.
2. f_LFO: the drive f0, its harmonics and their sidebands k f0 +- f_LFO are masked; the
   Langevin spectrum plus a white floor is fitted in log space around the broad peak;
   f_lfo_hz is the maximum of the fitted Langevin PSD, omega_lfo and eta its parameters.
   A spectrum without a clear peak gives peak_found = False and the reason.
3. tau (lfo.analysis.decorrelation): zero-phase low-pass at f_c = f_LFO + (f0 - f_LFO)/2, xi(t0)
   (with the filtered white floor of step 2 taken out), the paper's fit exp(-t0/tau) to its
   successive extrema; 2/eta from the spectrum fit is reported beside it.
4. I_LFO and V_T^2 (lfo.core.langevin): exact Langevin relations, the paper's S(omega)
   normalisation (see lfo.core.result for the conventions of every field).
5. Dimensionless groups (lfo.core.dimensionless) when a scene is given.
6. Standard errors: each acquisition is cut into blocks (``blocks`` in total, at least
   two Welch segments long); the estimate is recomputed with each block left out and the
   delete-one jackknife variance (n-1)/n sum (theta_i - theta_mean)^2 is reported. Leaving
   out a block of pooled sums keeps every replicate as long as the full data, so the
   jackknife does not inherit the small-sample bias of per-block estimates.

Signals the pipeline cannot use raise lfo.core.errors.AnalysisError: non-finite samples (the
first is named), fs <= 0 or fs <= 2 f0, an acquisition shorter than two Welch segments
resolving f0/40 or than ``min_lfo_periods`` periods of any LFO below 0.9 f0, and, once the
peak is found, shorter than ``min_lfo_periods`` periods of that LFO.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from lfo.analysis import decorrelation as deco
from lfo.core import langevin
from lfo.analysis import spectrum
from lfo.core.errors import AnalysisError
from lfo.core.result import LFOResult

__all__ = ["Curves", "LFOResult", "analyze", "analyze_with_curves"]

LFO_MAX_FRACTION_OF_F0 = 0.9    # the LFO is searched below 0.9 f0
MIN_BLOCKS = 8                  # shorter Welch segments are used before fewer blocks than this ...
BINS_BELOW_F0 = 40              # ... but never a resolution coarser than f0 / BINS_BELOW_F0
EXCERPT_PERIODS = 12            # LFO periods of z_CM(t) kept for the plot


@dataclass
class Curves:
    """Arrays behind an LFOResult, for plots (not part of the record)."""

    f: np.ndarray                          # Hz
    psd: np.ndarray                        # one-sided, m^2/Hz
    kept: np.ndarray                       # bool, bins outside every mask
    masks: list[spectrum.Mask]
    model: np.ndarray | None = None        # fitted one-sided PSD (m^2/Hz) on f
    fit_window_hz: tuple[float, float] | None = None
    t: np.ndarray | None = None            # s, excerpt of the first acquisition
    z: np.ndarray | None = None            # m, z_CM - <z_CM>
    z_filtered: np.ndarray | None = None   # m, after the low-pass
    t0: np.ndarray | None = None           # s, lags
    xi_raw: np.ndarray | None = None       # autocorrelation of the unfiltered signal
    xi: np.ndarray | None = None           # autocorrelation of the filtered signal
    xi_langevin: np.ndarray | None = None  # xi(t0) of the spectrum fit's Langevin oscillator
    t_extrema: np.ndarray | None = None
    xi_extrema: np.ndarray | None = None
    n_extrema_used: int = 0


def analyze(z_cm, fs: float, f0: float | None = None, scene=None, acquisitions=None, **options) -> LFOResult:
    """Measure the LFO of z_CM(t) sampled at fs (Hz); see the module docstring and lfo.core.result.

    Options: route="signal", blocks=20, segment_s=8.0, min_lfo_periods=20,
    line_halfwidth_hz=None (max(0.5 Hz, 4 bins)), min_peak_contrast=1.5.
    """
    return analyze_with_curves(z_cm, fs, f0, scene, acquisitions, **options)[0]


def analyze_with_curves(z_cm, fs: float, f0: float | None = None, scene=None, acquisitions=None, *,
                        route: str = "signal", blocks: int = 20, segment_s: float = 8.0,
                        min_lfo_periods: float = 20.0, line_halfwidth_hz: float | None = None,
                        min_peak_contrast: float = 1.5) -> tuple[LFOResult, Curves]:
    """As :func:`analyze`, and the arrays for a plot (lfo.analysis.plot)."""
    signals, names = _acquisitions(z_cm, acquisitions)
    fs, f0 = _check_rates(fs, f0, scene)
    for x, name in zip(signals, names):
        _check_values(x, name, fs)
    _check_length(signals, names, fs, f0, min_lfo_periods)
    signals = [x - x.mean() for x in signals]
    nperseg, bounds = block_layout([len(x) for x in signals], fs, f0, segment_s, blocks)
    result = LFOResult(route=route, sources=list(names), f0_hz=f0, fs_hz=fs,
                       duration_s=sum(len(x) for x in signals) / fs, n_acquisitions=len(signals),
                       n_blocks=len(bounds))

    spec = _spectral_stage(signals, bounds, fs, f0, nperseg, line_halfwidth_hz, min_peak_contrast)
    if spec.reason is not None and spec.fit is not None and spectrum.too_narrow(spec.fit, float(spec.f[1])):
        transient = scene.run.transient if scene is not None and route != "signal" else 0.0
        spec.reason = _too_short_reason(spec.fit, [len(x) for x in signals], fs, f0, nperseg, segment_s,
                                        transient) or spec.reason
    _record_spectrum(result, spec, nperseg)
    curves = Curves(spec.f, spec.psd, spec.kept, spec.masks)
    excerpt_s = 1.0
    if spec.fit is not None:
        curves.model, curves.fit_window_hz = spec.fit.model(spec.f), spec.fit.window_hz
    if spec.reason is None:
        fit = spec.fit
        _check_periods(signals, names, fs, fit.peak_hz, min_lfo_periods)
        result.f_c_hz = fit.peak_hz + 0.5 * (f0 - fit.peak_hz)
        decay = _decorrelation_stage(signals, bounds, fs, result.f_c_hz, fit)
        _record_lfo(result, spec, decay)
        _add_decorrelation_curves(curves, decay, fit)
        excerpt_s = EXCERPT_PERIODS / fit.peak_hz
    if scene is not None:
        result.set_scene(scene)
    n_ex = min(len(signals[0]), int(excerpt_s * fs))
    curves.t, curves.z = np.arange(n_ex) / fs, signals[0][:n_ex]
    if result.f_c_hz is not None:
        curves.z_filtered = deco.lowpass(signals[0], fs, result.f_c_hz)[:n_ex]
    return result, curves


def _record_spectrum(result: LFOResult, spec, nperseg: int) -> None:
    """What the spectrum stage found: masks, raw arg-max, fit quality, and no-peak reason."""
    result.masked = [m.to_dict() for m in spec.masks]
    result.f_lfo_argmax_hz = spec.argmax_hz
    result.notes += spec.notes
    result.reason = spec.reason
    if spec.fit is not None:
        result.fit = spec.fit.quality() | {"dof_welch": spec.dof, "nperseg": nperseg,
                                           "resolution_hz": float(spec.f[1])}


def _record_lfo(result: LFOResult, spec, decay) -> None:
    """The LFO quantities of a found peak and their jackknife standard errors."""
    fit, reps = spec.fit, spec.replicates
    failed = sum(not r.converged for r in reps)
    if failed:
        result.notes.append(f"the spectrum fit failed on {failed} of {len(reps)} leave-one-block-out replicates: "
                            "no standard errors from the spectrum")
        reps = []
    result.peak_found = True
    result.f_lfo_hz, result.omega_lfo, result.eta = fit.peak_hz, fit.omega_lfo, fit.eta
    result.tau_spectral_s, result.v_t2, result.i_lfo = 2.0 / fit.eta, fit.v_t2, fit.intensity
    result.psd_peak_m2_per_hz = 2.0 * fit.intensity
    errors = {"f_lfo_err_hz": [r.peak_hz for r in reps], "omega_lfo_err": [r.omega_lfo for r in reps],
              "eta_err": [r.eta for r in reps], "tau_spectral_err_s": [2.0 / r.eta for r in reps],
              "v_t2_err": [r.v_t2 for r in reps], "i_lfo_err": [r.intensity for r in reps]}
    result.decorrelation = {"filter": f"Butterworth order {deco.FILTER_ORDER}, forwards-backwards",
                            "n_extrema": decay.fit.n_used, "white_noise_share_of_c0": decay.noise_share,
                            "xi_noise": decay.fit.noise, "max_lag_s": float(decay.t0[-1])}
    if decay.fit.tau is None:
        result.notes.append(f"tau from xi(t0) not available: {decay.fit.reason}")
    else:
        result.tau_s = decay.fit.tau
        errors["tau_err_s"] = decay.replicate_taus
    for key, values in errors.items():
        setattr(result, key, jackknife_se(values))
    if result.n_blocks < 2:
        result.notes.append("one block only: no standard errors")
    _note_consistency(result)


def _add_decorrelation_curves(curves: Curves, decay, fit) -> None:
    curves.t0, curves.xi_raw, curves.xi = decay.t0, decay.xi_raw, decay.xi
    curves.xi_langevin = langevin.autocorrelation(decay.t0, fit.omega_lfo, fit.eta)
    curves.t_extrema, curves.xi_extrema = decay.fit.t_extrema, decay.fit.xi_extrema
    curves.n_extrema_used = decay.fit.n_used


# ------------------------------------------------------------------ input checks
def _acquisitions(z_cm, names) -> tuple[list[np.ndarray], list[str]]:
    """The list of 1-D float arrays and their names."""
    if isinstance(z_cm, np.ndarray) and z_cm.ndim == 1:
        signals = [z_cm]
    elif isinstance(z_cm, np.ndarray) and z_cm.ndim != 1:
        raise AnalysisError(f"z_cm has shape {z_cm.shape}; give a 1-D signal or a list of 1-D signals")
    else:
        signals = list(z_cm)
    if not signals:
        raise AnalysisError("no acquisition given: z_cm is empty")
    out = []
    for i, x in enumerate(signals):
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise AnalysisError(f"acquisition {i + 1} is not numeric; z_CM must be heights in m") from None
        if a.ndim != 1:
            raise AnalysisError(f"acquisition {i + 1} has shape {a.shape}; each must be 1-D")
        out.append(a)
    names = list(names) if names is not None else [f"acquisition {i + 1}" for i in range(len(out))]
    if len(names) != len(out):
        raise AnalysisError(f"{len(names)} acquisition names for {len(out)} signals")
    return out, names


def _check_rates(fs, f0, scene) -> tuple[float, float]:
    """Sample rate and drive frequency, both finite and positive, with fs > 2 f0."""
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise AnalysisError(f"sample rate fs = {fs!r} is not a number of Hz") from None
    if not (math.isfinite(fs) and fs > 0):
        raise AnalysisError(f"sample rate fs = {fs} Hz: must be a positive number of Hz")
    if f0 is None:
        if scene is None:
            raise AnalysisError("drive frequency f0 unknown: give f0 (--f0 on the command line) or a scene")
        f0 = scene.driving.frequency
    f0 = float(f0)
    if not (math.isfinite(f0) and f0 > 0):
        raise AnalysisError(f"drive frequency f0 = {f0} Hz: must be a positive number of Hz")
    if fs <= 2 * f0:
        raise AnalysisError(f"sample rate fs = {fs:g} Hz does not resolve the drive f0 = {f0:g} Hz: "
                            f"need fs > 2 f0 = {2 * f0:g} Hz")
    return fs, f0


def _check_values(x: np.ndarray, name: str, fs: float) -> None:
    """Every sample finite (the first bad one is named), and not all equal."""
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        i = int(bad[0])
        raise AnalysisError(f"{name}: sample {i} (t = {i / fs:.6g} s) is {x[i]}; z_CM must be finite "
                            f"({bad.size} bad samples)")
    if x.size and np.all(x == x[0]):
        raise AnalysisError(f"{name}: z_CM = {x[0]:g} m at every sample; a constant signal has no LFO")


def finest_useful_segment(fs: float, f0: float) -> int:
    """The shortest Welch segment allowed: a power of two resolving f0 / BINS_BELOW_F0 (samples)."""
    return int(2 ** math.ceil(math.log2(BINS_BELOW_F0 * fs / f0)))


def _check_length(signals, names, fs, f0, min_periods) -> None:
    """Each acquisition must hold two of the shortest segments and min_periods periods of the
    fastest LFO searched (0.9 f0)."""
    need_samples = max(2 * finest_useful_segment(fs, f0), math.ceil(min_periods * fs / (LFO_MAX_FRACTION_OF_F0 * f0)))
    for x, name in zip(signals, names):
        if len(x) < need_samples:
            raise AnalysisError(f"{name} lasts {len(x) / fs:.3g} s ({len(x)} samples): too short; at least "
                                f"{need_samples / fs:.3g} s are needed (two Welch segments resolving "
                                f"f0/{BINS_BELOW_F0} = {f0 / BINS_BELOW_F0:.3g} Hz, and {min_periods:g} periods "
                                f"of any LFO below {LFO_MAX_FRACTION_OF_F0:g} f0)")


def _check_periods(signals, names, fs, f_lfo, min_periods) -> None:
    """After the peak is found: each acquisition must hold min_periods LFO periods."""
    for x, name in zip(signals, names):
        periods = len(x) / fs * f_lfo
        if periods < min_periods:
            raise AnalysisError(f"{name} lasts {len(x) / fs:.3g} s = {periods:.3g} periods of the LFO at "
                                f"{f_lfo:.3g} Hz: too short; at least {min_periods:g} periods "
                                f"({min_periods / f_lfo:.3g} s) are needed")


def minimum_record(fwhm_hz: float, fs: float, f0: float, segment_s: float) -> tuple[int, int] | None:
    """(Welch segment, samples in all) that :func:`block_layout` needs to resolve a peak ``fwhm_hz`` wide.

    The segment is the shortest power of two (not below :func:`finest_useful_segment`) whose bins
    fs / nperseg are narrower than fwhm_hz / spectrum.BINS_ACROSS_PEAK; block_layout keeps it only
    for MIN_BLOCKS blocks of two segments, so the record must hold 2 MIN_BLOCKS segments (and
    each acquisition two). None when even the longest segment (``segment_s``) cannot resolve the
    peak: it is then a line, not a short record's broad LFO.
    """
    longest = max(spectrum.segment_length(fs, segment_s), finest_useful_segment(fs, f0))
    nperseg = finest_useful_segment(fs, f0)
    while spectrum.BINS_ACROSS_PEAK * fs / nperseg > fwhm_hz:
        if nperseg >= longest:
            return None
        nperseg *= 2
    return nperseg, 2 * MIN_BLOCKS * nperseg


def _too_short_reason(fit, lengths, fs, f0, nperseg, segment_s, transient) -> str | None:
    """The verdict on a peak too narrow for this record's bins, with the run length that resolves it
    (:func:`minimum_record`; ``transient`` s of a run are cut before the analysis), or None when no
    record length would (a line)."""
    need = minimum_record(fit.fwhm_hz, fs, f0, segment_s)
    if need is None or (sum(lengths) >= need[1] and min(lengths) >= 2 * need[0]):
        return None
    segment, samples = need
    analysed = samples / fs
    what = (f"run at least {math.ceil(transient + analysed)} s ({transient:g} s transient + {analysed:.3g} s analysed"
            if transient > 0 else f"give at least {math.ceil(analysed)} s of signal ({analysed:.3g} s in all")
    each = f", each acquisition at least {2 * segment / fs:.3g} s" if len(lengths) > 1 else ""
    return (f"no LFO peak found: the candidate at {fit.peak_hz:.3g} Hz is {fit.fwhm_hz:.2g} Hz wide, narrower "
            f"than two frequency bins ({2 * fs / nperseg:.3g} Hz) of the {nperseg / fs:.3g} s Welch segments "
            f"that {sum(lengths) / fs:.3g} s of signal allow; {what}: {2 * MIN_BLOCKS} segments of "
            f"{segment / fs:.3g} s, whose {fs / segment:.3g} Hz bins resolve it{each}; the errors then fall "
            "as 1/sqrt(duration), studies/results/particles_error_vs_runtime.md)")


# ------------------------------------------------------------------ blocks and jackknife
def block_layout(lengths: list[int], fs: float, f0: float, segment_s: float,
                 blocks: int) -> tuple[int, list[tuple]]:
    """Welch segment length and the blocks (acquisition, start, stop) of the jackknife.

    The segment is the power of two nearest segment_s * fs, halved while an acquisition is
    shorter than two segments or the data cannot give MIN_BLOCKS blocks of two segments, but
    never below :func:`finest_useful_segment` (resolution first, then error bars). Each
    acquisition gets blocks in proportion to its length (at least one, each at least two
    segments long when possible); blocks never straddle acquisitions.
    """
    finest = finest_useful_segment(fs, f0)
    nperseg = max(spectrum.segment_length(fs, segment_s), finest)
    total = sum(lengths)
    while nperseg > finest and (total < MIN_BLOCKS * 2 * nperseg or min(lengths) < 2 * nperseg):
        nperseg //= 2
    bounds = []
    for i, n in enumerate(lengths):
        m = max(1, min(n // (2 * nperseg), round(blocks * n / total)))
        edges = np.linspace(0, n, m + 1).astype(int)
        bounds += [(i, int(a), int(b)) for a, b in itertools.pairwise(edges)]
    return nperseg, bounds


def jackknife_se(replicates) -> float | None:
    """Delete-one jackknife standard error sqrt((n-1)/n sum (theta_i - mean)^2); None if n < 2."""
    v = np.asarray(replicates, dtype=float)
    if v.size < 2 or not np.all(np.isfinite(v)):
        return None
    return float(math.sqrt((v.size - 1) / v.size * np.sum((v - v.mean()) ** 2)))


def _leave_one_out(sums: np.ndarray, counts: np.ndarray):
    """Yield (sums, counts) pooled over all blocks but one, for each block."""
    total_s, total_c = sums.sum(axis=0), counts.sum(axis=0)
    for s, c in zip(sums, counts):
        yield total_s - s, total_c - c


# ------------------------------------------------------------------ the spectrum
@dataclass
class _Spectral:
    f: np.ndarray
    psd: np.ndarray
    kept: np.ndarray
    dof: float
    masks: list
    argmax_hz: float | None
    fit: spectrum.LangevinFit | None
    reason: str | None
    notes: list
    replicates: list | None = None


def _spectral_stage(signals, bounds, fs, f0, nperseg, line_halfwidth_hz, min_contrast) -> _Spectral:
    """The pooled Welch PSD, its Langevin fit, and the fits of every leave-one-block-out PSD.

    A replicate keeps the masks and the fit window of the full data; repeating the whole
    procedure per replicate was tried and changed no error bar (100 seeds) at 2.4 times the
    cost (studies/analysis_calibration.py).
    """
    f = spectrum.frequencies(fs, nperseg)
    per_block = [spectrum.segment_sums(signals[i][a:b], fs, nperseg) for i, a, b in bounds]
    sums = np.array([s for s, _ in per_block])
    counts = np.array([c for _, c in per_block], dtype=float)
    halfwidth = line_halfwidth_hz if line_halfwidth_hz is not None else max(0.5, 4 * float(f[1]))
    out = _spectral_estimate(f, sums.sum(axis=0) / counts.sum(), spectrum.welch_dof(int(counts.sum()), nperseg),
                             fs, f0, halfwidth, min_contrast)
    if out.reason is None:
        fit = out.fit
        x0 = np.log([fit.omega_lfo, fit.eta, fit.v_t2, fit.floor])
        out.replicates = [spectrum.fit_langevin(f, s / c, out.kept, fit.window_hz,
                                                spectrum.welch_dof(int(c), nperseg), x0)
                          for s, c in _leave_one_out(sums, counts)]
    return out


def _spectral_estimate(f, psd, dof, fs, f0, halfwidth, min_contrast) -> _Spectral:
    """Masks, a first fit around the smoothed maximum, sideband masks from it, the final fit."""
    df = float(f[1])
    masks = spectrum.drive_line_masks(f0, fs, halfwidth, f, psd)
    kept = spectrum.unmasked(f, masks)
    band = (3 * df, LFO_MAX_FRACTION_OF_F0 * f0)
    out = _Spectral(f, psd, kept, dof, masks, spectrum.raw_peak(f, psd, kept, band), None, None, [])
    guess = spectrum.smoothed_peak(f, psd, kept, band)
    if guess is None:
        out.reason = f"no LFO peak found: no unmasked PSD bin between {band[0]:.3g} and {band[1]:.3g} Hz"
        return out
    fit = _fit_around(f, psd, kept, dof, fs, *guess)
    plausible = spectrum.peak_verdict(fit, df, min_contrast) is None
    peak, width = (fit.peak_hz, fit.fwhm_hz) if plausible else guess
    sidebands, skipped = spectrum.sideband_masks(f0, fs, masks, peak, width, (peak - width, peak + width))
    out.masks = masks + sidebands
    out.kept = kept = spectrum.unmasked(f, out.masks)
    out.notes += [f"sideband {m.harmonic} f0 {'+' if m.sign > 0 else '-'} f_LFO at {m.center_hz:.3g} Hz "
                  "overlaps the LFO peak: not masked" for m in skipped]
    out.fit = _fit_around(f, psd, kept, dof, fs, peak, width, start=fit if plausible else None)
    out.reason = spectrum.peak_verdict(out.fit, df, min_contrast)
    return out


def _fit_around(f, psd, kept, dof, fs, peak_hz, fwhm_hz, start=None) -> spectrum.LangevinFit:
    """Fit over the window 0.2 f_p .. max(2.5 f_p, f_p + 4 FWHM) (bounded by 2 bins and 0.95 fs/2)."""
    df = f[1]
    window = (max(2 * df, 0.2 * peak_hz), min(max(2.5 * peak_hz, peak_hz + 4 * fwhm_hz), 0.95 * fs / 2))
    sel = kept & (f >= window[0]) & (f <= window[1])
    if start is not None:
        x0 = np.log([start.omega_lfo, start.eta, start.v_t2, start.floor])
    elif sel.sum() < spectrum.MIN_FIT_BINS:
        x0 = np.zeros(4)   # fit_langevin refuses the window anyway
    else:
        near = sel & (np.abs(f - peak_hz) <= 0.25 * fwhm_hz + df)
        height = float(np.median(psd[near])) if near.any() else float(psd[sel].max())
        x0 = spectrum.start_values(peak_hz, fwhm_hz, height, float(np.percentile(psd[sel], 5)))
    return spectrum.fit_langevin(f, psd, kept, window, dof, x0)


# ------------------------------------------------------------------ the decorrelation
@dataclass
class _Decorrelation:
    fit: deco.DecayFit
    replicate_taus: list
    noise_share: float        # white-noise share of the filtered signal's variance
    t0: np.ndarray            # s
    xi_raw: np.ndarray
    xi: np.ndarray


def _decorrelation_stage(signals, bounds, fs, f_c, fit) -> _Decorrelation:
    """tau of the full data and of each leave-one-block-out replicate, with the xi curves."""
    filtered = [deco.lowpass(x, fs, f_c) for x in signals]
    filtered = [x - x.mean() for x in filtered]
    shortest = min(b - a for _, a, b in bounds)
    max_lag = int(min((10.0 * 2.0 / fit.eta + 3.0 / fit.peak_hz) * fs, shortest // 2))

    def pooled(series):
        sums = np.array([deco.lag_product_sums(series[i][a:b], max_lag) for i, a, b in bounds])
        counts = np.array([(b - a) - np.arange(max_lag + 1) for _, a, b in bounds], dtype=float)
        return sums, counts

    sums, counts = pooled(filtered)
    n_samples = int(counts[:, 0].sum())
    white = deco.white_noise_autocovariance(fit.floor, fs, f_c, max_lag)
    xi = deco.pooled_xi(sums, counts, white)
    decay = deco.fit_decay(xi, 1.0 / fs, n_samples)
    taus = []
    if decay.tau is not None:
        for s, c in _leave_one_out(sums, counts):
            tau = deco.fit_decay(deco.pooled_xi(s[None], c[None], white), 1.0 / fs, n_samples,
                                 n_use=decay.n_used).tau
            taus.append(math.nan if tau is None else tau)
    noise_share = float(white[0] / (sums[:, 0].sum() / counts[:, 0].sum()))
    raw = deco.pooled_xi(*pooled(signals))
    return _Decorrelation(decay, taus, noise_share, np.arange(max_lag + 1) / fs, raw, xi)


def _note_consistency(result: LFOResult) -> None:
    """Say so when tau from xi(t0) and 2/eta from the spectrum disagree by more than 3 sigma."""
    if None in (result.tau_s, result.tau_err_s, result.tau_spectral_s, result.tau_spectral_err_s):
        return
    diff = result.tau_s - result.tau_spectral_s
    sd = math.hypot(result.tau_err_s, result.tau_spectral_err_s)
    if sd > 0 and abs(diff) > 3 * sd:
        result.notes.append(f"tau from xi(t0) ({result.tau_s:.4g} s) and 2/eta from the spectrum "
                            f"({result.tau_spectral_s:.4g} s) differ by {abs(diff) / sd:.1f} sigma: "
                            "the PSD is not a single Langevin peak")
