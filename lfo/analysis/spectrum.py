"""Power spectrum of z_CM(t): Welch estimate, drive-line masks, Langevin fit (paper §III.A).

Normalisation: every PSD array in this module is Welch's one-sided density per Hz
(m^2/Hz; scipy ``scaling="density"``), so that the variance of the signal is
integral psd df over 0..fs/2. The Langevin model is compared in that normalisation,
S1(f) = 2 S(2 pi f) with the paper's two-sided, per-rad/s S(omega) (see lfo.core.langevin).

The fit is a least-squares fit of log S1 with equal weights: the log of a Welch estimate
with nu degrees of freedom has the same variance psi'(nu/2) in every bin and a known bias
psi(nu/2) - ln(nu/2), which is removed. The model is the Langevin spectrum plus a white
floor (measurement noise and the excess of high frequencies the paper notes):
S1(f) = 4 eta V_T^2 / [(omega_lfo^2 - w^2)^2 + eta^2 w^2] + floor, w = 2 pi f.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import get_window
from scipy.special import digamma, polygamma

from lfo.core import langevin

WINDOW = "hann"
MIN_FIT_BINS = 12
MAX_LOG = 700.0
"""Largest exponent the fit's parameters are evaluated at (e^709 is the largest float64)."""
#: A broad LFO peak spans at least this many frequency bins across its width eta / 2 pi.
BINS_ACROSS_PEAK = 2


@dataclass(frozen=True)
class Mask:
    """A frequency band left out of the fit: a drive line k f0 or a sideband k f0 +- f_LFO.

    ``harmonic`` is k; ``sign`` is 0 for a line, +1/-1 for the upper/lower sideband;
    ``center_hz`` is the frequency as seen after folding about the Nyquist frequency.
    """

    kind: str
    harmonic: int
    sign: int
    center_hz: float
    lo_hz: float
    hi_hz: float

    def to_dict(self) -> dict:
        return {"kind": self.kind, "harmonic": self.harmonic, "sign": self.sign,
                "center_hz": self.center_hz, "lo_hz": self.lo_hz, "hi_hz": self.hi_hz}


@dataclass(frozen=True)
class LangevinFit:
    """A Langevin-plus-floor fit of a one-sided per-Hz PSD over a frequency window."""

    omega_lfo: float      # rad/s
    eta: float            # 1/s
    v_t2: float           # m^2/s^2
    floor: float          # m^2/Hz, one-sided
    window_hz: tuple[float, float]
    n_bins: int
    log_rms: float        # rms of the log residuals
    log_rms_expected: float   # sqrt(psi'(nu/2)), what pure estimation noise gives
    converged: bool
    message: str

    @property
    def peak_hz(self) -> float:
        """Frequency of the maximum of the fitted Langevin part (Hz)."""
        return langevin.peak_angular_frequency(self.omega_lfo, self.eta) / (2 * math.pi)

    @property
    def intensity(self) -> float:
        """I_LFO, the maximum of the paper's two-sided S(omega) per rad/s (m^2 s)."""
        return langevin.intensity(self.omega_lfo, self.eta, self.v_t2)

    @property
    def fwhm_hz(self) -> float:
        """Approximate full width at half maximum of the peak, eta / 2 pi (Hz)."""
        return self.eta / (2 * math.pi)

    def model(self, f) -> np.ndarray:
        """The fitted one-sided per-Hz PSD at frequencies f (Hz), floor included."""
        return langevin.psd_one_sided_per_hz(f, self.omega_lfo, self.eta, self.v_t2) + self.floor

    def quality(self) -> dict:
        """Fit window and residual statistics for the result record."""
        return {"window_hz": list(self.window_hz), "n_bins": self.n_bins,
                "floor_m2_per_hz": self.floor, "log_rms": self.log_rms,
                "log_rms_expected": self.log_rms_expected,
                "chi2_reduced": (self.log_rms / self.log_rms_expected) ** 2 * self.n_bins
                / max(self.n_bins - 4, 1),
                "converged": self.converged, "message": self.message}


def segment_length(fs: float, segment_s: float) -> int:
    """Welch segment length: the power of two nearest to segment_s * fs samples."""
    return int(2 ** max(round(math.log2(max(segment_s * fs, 2.0))), 1))


def segment_sums(x: np.ndarray, fs: float, nperseg: int) -> tuple[np.ndarray, int]:
    """Sum of the one-sided per-Hz Hann periodograms of the 50%-overlapping segments of x.

    Returns (sum over segments, number of segments); sum / count is scipy.signal.welch with
    window="hann", noverlap=nperseg//2, detrend="constant", scaling="density".
    """
    step = nperseg // 2
    n_seg = 1 + (len(x) - nperseg) // step
    if n_seg < 1:
        return np.zeros(nperseg // 2 + 1), 0
    win = get_window(WINDOW, nperseg)
    idx = np.arange(nperseg)[None, :] + step * np.arange(n_seg)[:, None]
    seg = x[idx]
    seg = seg - seg.mean(axis=1, keepdims=True)
    spec = np.abs(np.fft.rfft(seg * win, axis=1)) ** 2 / (fs * np.sum(win**2))
    spec[:, 1:] *= 2.0
    if nperseg % 2 == 0:
        spec[:, -1] /= 2.0
    return spec.sum(axis=0), n_seg


def frequencies(fs: float, nperseg: int) -> np.ndarray:
    """The Welch frequency grid (Hz)."""
    return np.fft.rfftfreq(nperseg, 1.0 / fs)


def welch_dof(n_segments: int, nperseg: int) -> float:
    """Equivalent degrees of freedom of a Welch average (Percival & Walden 1993, eq. 292b).

    nu = 2 K / (1 + 2 sum_m (1 - m/K) c_m^2), c_m the normalised overlap of the Hann window
    with itself shifted by m half-segments (only m = 1 is non-zero at 50% overlap).
    """
    win = get_window(WINDOW, nperseg)
    step = nperseg // 2
    c1 = np.sum(win[step:] * win[:-step]) / np.sum(win**2)
    k = n_segments
    return 2.0 * k / (1.0 + 2.0 * (1.0 - 1.0 / k) * c1**2) if k > 1 else 2.0


def log_bias(dof: float) -> float:
    """E[ln(chi^2_nu / nu)] = psi(nu/2) - ln(nu/2): the bias of a log Welch estimate."""
    return float(digamma(dof / 2) - math.log(dof / 2))


def log_sd(dof: float) -> float:
    """Standard deviation of ln(chi^2_nu / nu): sqrt(psi'(nu/2))."""
    return float(math.sqrt(polygamma(1, dof / 2)))


def fold(f: float, fs: float) -> float:
    """The frequency at which a tone at f appears after sampling at fs (0..fs/2)."""
    r = f % fs
    return min(r, fs - r)


def drive_line_masks(f0: float, fs: float, halfwidth_hz: float, f: np.ndarray, psd: np.ndarray,
                     max_harmonic: int = 20) -> list[Mask]:
    """Masks around the drive f0 and its harmonics k f0 (k <= max_harmonic).

    Harmonics below the Nyquist frequency are always masked. Those above it appear folded
    (``fold``) anywhere in 0..fs/2, also inside the LFO band, so they are masked only where
    the PSD shows them: a maximum within the mask 10 times the median of the band of 5 mask
    half-widths around it.
    """
    masks = []
    for k in range(1, max_harmonic + 1):
        c = fold(k * f0, fs)
        m = Mask("line", k, 0, c, c - halfwidth_hz, c + halfwidth_hz)
        if k * f0 <= fs / 2 or line_visible(f, psd, m):
            masks.append(m)
    return masks


def line_visible(f: np.ndarray, psd: np.ndarray, m: Mask, ratio: float = 10.0) -> bool:
    """True when the PSD inside mask m peaks at ``ratio`` times the median of its surroundings."""
    half = m.hi_hz - m.center_hz
    inside = (f >= m.lo_hz) & (f <= m.hi_hz)
    ring = (np.abs(f - m.center_hz) > half) & (np.abs(f - m.center_hz) <= 6 * half)
    return bool(inside.any() and ring.any() and psd[inside].max() > ratio * np.median(psd[ring]))


def sideband_masks(f0: float, fs: float, lines: list[Mask], f_lfo: float, halfwidth_hz: float,
                   protect: tuple[float, float]) -> tuple[list[Mask], list[Mask]]:
    """Masks around the mixing products k f0 +- f_lfo of each masked line (folded into 0..fs/2).

    A sideband that would overlap the band ``protect`` (the LFO peak itself) is not masked;
    it is returned in the second list so that the record can say so.
    """
    kept, skipped = [], []
    for line in lines:
        for sign in (-1, 1):
            c = fold(line.harmonic * f0 + sign * f_lfo, fs)
            m = Mask("sideband", line.harmonic, sign, c, c - halfwidth_hz, c + halfwidth_hz)
            (skipped if m.lo_hz < protect[1] and m.hi_hz > protect[0] else kept).append(m)
    return kept, skipped


def unmasked(f: np.ndarray, masks: list[Mask]) -> np.ndarray:
    """Boolean array: True where f lies outside every mask."""
    keep = np.ones(f.shape, dtype=bool)
    for m in masks:
        keep &= (f < m.lo_hz) | (f > m.hi_hz)
    return keep


def raw_peak(f: np.ndarray, psd: np.ndarray, keep: np.ndarray, band: tuple[float, float]) -> float | None:
    """Arg-max of the unmasked PSD inside band (Hz), or None if the band has no bin."""
    sel = keep & (f >= band[0]) & (f <= band[1])
    if not sel.any():
        return None
    return float(f[sel][np.argmax(psd[sel])])


def smoothed_peak(f: np.ndarray, psd: np.ndarray, keep: np.ndarray, band: tuple[float, float],
                  width_bins: int = 9) -> tuple[float, float] | None:
    """Start values for the fit: (peak frequency, FWHM), both Hz, of the log-smoothed PSD.

    The unmasked PSD in ``band`` is averaged in log over ``width_bins`` neighbouring bins; the
    FWHM is read where the smoothed curve falls to half its maximum (f_peak / 2 when it never
    does on one side).
    """
    sel = np.flatnonzero(keep & (f >= band[0]) & (f <= band[1]) & (psd > 0))
    if sel.size < 3:
        return None
    logp = np.log(psd[sel])
    w = min(width_bins, sel.size)
    smooth = np.convolve(logp, np.ones(w) / w, mode="same")
    smooth[: w // 2] = logp[: w // 2]
    smooth[len(smooth) - w // 2:] = logp[len(logp) - w // 2:]
    i = int(np.argmax(smooth))
    fp = float(f[sel][i])
    below = smooth < smooth[i] - math.log(2.0)
    left = np.flatnonzero(below[:i])
    right = np.flatnonzero(below[i:])
    f_left = f[sel][left[-1]] if left.size else 0.0
    f_right = f[sel][i + right[0]] if right.size else 1.5 * fp
    return fp, float(max(f_right - f_left, 2 * (f[1] - f[0])))


def start_values(peak_hz: float, fwhm_hz: float, psd_peak: float, psd_floor: float) -> np.ndarray:
    """Log-parameters (ln omega_lfo, ln eta, ln V_T^2, ln floor) from a peak's position and size."""
    eta = 2 * math.pi * fwhm_hz
    omega = langevin.omega_lfo_from_peak(2 * math.pi * peak_hz, eta)
    v_t2 = langevin.v_t2_from_intensity(0.5 * psd_peak, omega, eta)
    return np.log([omega, eta, max(v_t2, 1e-300), max(psd_floor, 1e-300)])


def fit_langevin(f: np.ndarray, psd: np.ndarray, keep: np.ndarray, window_hz: tuple[float, float],
                 dof: float, x0: np.ndarray) -> LangevinFit:
    """Fit ln psd = ln[S1_Langevin + floor] + log_bias(dof) on the unmasked bins of the window.

    ``x0`` is (ln omega_lfo, ln eta, ln V_T^2, ln floor). Equal weights are the right ones:
    every bin's log estimate has the same variance psi'(dof/2).
    """
    sel = keep & (f >= window_hz[0]) & (f <= window_hz[1]) & (psd > 0)
    n_bins = int(sel.sum())
    if n_bins < MIN_FIT_BINS:
        nan = math.nan
        return LangevinFit(nan, nan, nan, nan, tuple(map(float, window_hz)), n_bins, nan, log_sd(dof), False,
                           f"only {n_bins} unmasked bins in the window")
    fs_, ys = f[sel], np.log(psd[sel]) - log_bias(dof)
    w2 = (2 * math.pi * fs_) ** 2
    floor_lo = math.log(max(psd[sel].min(), 1e-300)) - 20.0
    floor_hi = math.log(max(psd[sel].max(), 1e-300)) + 2.0
    x0 = np.array(x0, dtype=float)
    x0[3] = min(max(x0[3], floor_lo + 1.0), floor_hi - 1.0)

    def parts(x):
        # a trial step of the trust region may ask for e^(>709): capped there, its residual is huge
        # and finite, and the step is refused (a short record's flat spectrum can lead it so far)
        omega2, eta, v_t2, floor = (math.exp(min(v, MAX_LOG)) for v in (2 * x[0], x[1], x[2], x[3]))
        d = (omega2 - w2) ** 2 + eta**2 * w2
        lang = 4.0 * eta * v_t2 / d
        return omega2, eta, floor, d, lang, lang + floor

    def residuals(x):
        return np.log(parts(x)[5]) - ys

    def jacobian(x):
        omega2, eta, floor, d, lang, model = parts(x)
        return np.column_stack([-lang / d * 4 * omega2 * (omega2 - w2) / model,
                                lang * (1 - 2 * eta**2 * w2 / d) / model,
                                lang / model,
                                np.full_like(model, floor) / model])

    lower = [-np.inf, -np.inf, -np.inf, floor_lo]
    upper = [np.inf, np.inf, np.inf, floor_hi]
    sol = least_squares(residuals, x0, jac=jacobian, bounds=(lower, upper), method="trf", x_scale=1.0,
                        xtol=1e-10, ftol=1e-10, max_nfev=2000)
    omega, eta, v_t2, floor = np.exp(sol.x)
    rms = float(np.sqrt(np.mean(sol.fun**2))) if sol.fun.size else math.nan
    return LangevinFit(float(omega), float(eta), float(v_t2), float(floor), tuple(map(float, window_hz)),
                       n_bins, rms, log_sd(dof), bool(sol.success), str(sol.message))


def too_narrow(fit: LangevinFit, df: float) -> bool:
    """True when the fitted peak is narrower (eta / 2 pi) than BINS_ACROSS_PEAK bins of width df (Hz)."""
    return fit.fwhm_hz < BINS_ACROSS_PEAK * df


def peak_verdict(fit: LangevinFit, df: float, min_contrast: float) -> str | None:
    """None if the fit shows a broad LFO peak, else the reason why not ("no LFO peak found: ...").

    A peak needs: a converged fit on at least MIN_FIT_BINS bins; an under-damped spectrum (a
    maximum at f > 0) inside the fitted window; a width eta / 2 pi of at least two frequency
    bins (a narrower "peak" is a line or a noise spike, not the broad LFO); the fitted PSD at the maximum at least ``min_contrast``
    times its values at both window edges (floor included); and that contrast significant,
    ln(contrast) > 5 psi'(nu/2)^(1/2) / sqrt(bins across the FWHM).
    """
    lo, hi = fit.window_hz
    if fit.n_bins < MIN_FIT_BINS:
        return (f"no LFO peak found: the candidate leaves only {fit.n_bins} unmasked bins in {lo:.3g}–{hi:.3g} Hz "
                f"to fit; at least {MIN_FIT_BINS} are needed")
    if not fit.converged:
        return f"no LFO peak found: the Langevin fit did not converge ({fit.message})"
    if not langevin.has_peak(fit.omega_lfo, fit.eta):
        return (f"no LFO peak found: the fitted spectrum is over-damped (omega_lfo = {fit.omega_lfo:.3g} rad/s, "
                f"eta = {fit.eta:.3g} 1/s), its maximum is at f = 0")
    fp = fit.peak_hz
    if too_narrow(fit, df):
        return (f"no LFO peak found: the candidate at {fp:.3g} Hz is {fit.fwhm_hz:.2g} Hz wide, narrower than "
                f"two frequency bins ({2 * df:.3g} Hz): a line or a noise spike, not a broad peak")
    if not lo < fp < hi:
        return f"no LFO peak found: the fitted maximum at {fp:.3g} Hz lies outside the fitted band {lo:.3g}–{hi:.3g} Hz"
    edges = fit.model(np.array([lo, hi]))
    contrast = float(fit.model(fp) / edges.max())
    needed = max(min_contrast, math.exp(5 * fit.log_rms_expected / math.sqrt(max(fit.fwhm_hz / df, 1.0))))
    if contrast < needed:
        return (f"no LFO peak found: the PSD at its fitted maximum ({fp:.3g} Hz) is only {contrast:.3g} times "
                f"its level at the band edges {lo:.3g} and {hi:.3g} Hz; at least {needed:.3g} is required")
    return None
