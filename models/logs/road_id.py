"""Road identification: the ISO 8608 road (Gd(n0), w) that makes the quarter car
reproduce the logged damper-velocity spectrum.

Method
------
For each logged corner the quarter car of its axle is linearised at the logged motion:
its damper law F(v) is replaced by the equivalent coefficient
``c_eq = sum F(v_i) v_i / sum v_i^2`` over the *logged* damper velocities (statistical
linearisation with the measured velocity distribution in place of the Gaussian one,
cf. :mod:`models.equivalent`). Its frequency response H(f) from road velocity to damper
velocity comes from :func:`models.linear.frequency_response`.

The log is cut into non-overlapping windows of ``window_s`` (4 s) without gaps; a
window whose speed varies by more than ``max_speed_cv`` (10 %) of its mean, or whose
mean speed is below ``min_speed``, is left out. In each window j, at mean speed v_j,
the Hann-windowed periodogram P(f) of the logged damper velocity gives, line by line in
the band,

.. math::
    G_d(n) = \\frac{v_j}{(2\\pi f)^2}\\,
             \\frac{P(f) - (2\\pi f)^2 g(f)^2 N_x}{|H(f)|^2\\, g(f)^2\\, \\kappa(f)},\\qquad n = f / v_j

because the road-velocity PSD in time is :math:`(2\\pi f)^2 G_d(f/v)/v`. g(f) is the
Savitzky-Golay derivative's gain relative to the ideal derivative
(:func:`channels.savgol_gain`), N_x the sensor-noise floor of the position: its mean
periodogram over 0.6-0.95 of the Nyquist frequency, where the tyre leaves no road
content (``noise_correction``), and kappa(f) the Hann window's leakage for the model's
spectral shape (:func:`leakage_factor`: below the body mode |H|^2 rises as f^4 and the
window's main lobe would read the lowest lines high; computed at the current w, two
passes). The lines of all windows and corners are averaged in
log-spaced bins of spatial frequency (10 per decade), after pre-whitening by the
current slope (so the slope inside a bin does not bias its value), and
:math:`\\log_{10} G_d = \\log_{10} G_d(n_0) - w \\log_{10}(n/n_0)` is fitted by least
squares weighted by the number of lines per bin, iterated from w = 2.

The confidence interval (95 %) is a bootstrap over the windows (400 resamples with
replacement, fixed seed): windows of 4 s are nearly independent, lines inside one are
not, so resampling windows keeps the correlation the log really has.

Validity: the inversion is linear. When the identified road makes the linear quarter
car's dynamic load coefficient (fz_rms / static load) exceed :data:`DLC_LIMIT` (0.5),
the tyre leaves the ground often and the inversion does not hold; a warning says so.
In the tests, 12 % lift-off time gave Gd(n0) 1.13x and w +0.15 off the truth, 35 %
gave 1.65x and +0.55 (docs/logged-data.md).

Band: ``band_hz`` (1-25 Hz by default) cut to at least 4 periodogram lines above 0
(``4 / window_s``), at most 0.4 of the sample rate and where the derivative filter's
gain is at least 0.7.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from damperopt.errors import InputError
from damperopt.models.logs.channel_map import CORNERS
from damperopt.models.logs.channels import POLYORDER, WINDOW_MS, damper_velocity, pieces, savgol_gain
from damperopt.roads.iso8608 import N0, classify

__all__ = ["RoadEstimate", "identify_road", "equivalent_coefficient", "damper_velocity_response", "predicted_dlc",
           "leakage_factor", "DLC_LIMIT"]

BINS_PER_DECADE = 10
BOOTSTRAP = 400


@dataclass(frozen=True)
class RoadEstimate:
    """An identified road.

    Attributes
    ----------
    gd_n0 : float
        [m^3] at n0 = 0.1 cycles/m.
    waviness : float
        [-]
    gd_n0_interval, waviness_interval : (float, float)
        Bootstrap interval at ``confidence``.
    band_hz, band_n : (float, float)
        Fitted temporal band [Hz] and the spatial band it covered [cycles/m].
    points : dict
        Binned estimate: ``n`` [cycles/m], ``gd`` [m^3], ``lines`` per bin.
    details : dict
        Per corner: equivalent damping, noise floor; windows used and left out, speeds.
    """

    gd_n0: float
    waviness: float
    gd_n0_interval: tuple
    waviness_interval: tuple
    confidence: float
    band_hz: tuple
    band_n: tuple
    points: dict
    details: dict = field(default_factory=dict)

    @property
    def iso_class(self) -> str:
        return classify(self.gd_n0)

    def road_spec(self) -> dict:
        """A road spec a job can use (``kind: iso8608``, ``gd_n0`` [m^3], ``waviness``)."""
        return {"kind": "iso8608", "gd_n0": float(f"{self.gd_n0:.4g}"), "waviness": round(float(self.waviness), 3)}

    def to_dict(self) -> dict:
        return {
            "road": self.road_spec(),
            "interval": {"confidence": self.confidence, "gd_n0": list(self.gd_n0_interval),
                         "waviness": list(self.waviness_interval)},
            "iso_class": self.iso_class, "band_hz": list(self.band_hz), "band_n": list(self.band_n),
            "points": self.points, "details": self.details,
        }

    def to_yaml(self, source: str = "the log") -> str:
        """The road spec as YAML with the interval beside each value (comments)."""
        p = int(round(100 * self.confidence))
        (g0, g1), (w0, w1) = self.gd_n0_interval, self.waviness_interval
        spec = self.road_spec()
        return (
            f"# road identified from {source} by damperopt log road (docs/logged-data.md)\n"
            f"# fitted over {self.band_n[0]:.3g}-{self.band_n[1]:.3g} cycles/m "
            f"({self.band_hz[0]:.3g}-{self.band_hz[1]:.3g} Hz); ISO 8608 class {self.iso_class}\n"
            f"kind: iso8608\n"
            f"gd_n0: {spec['gd_n0']:.4g}    # [m^3] {p} % interval {g0:.4g} .. {g1:.4g}\n"
            f"waviness: {spec['waviness']:.3f}    # [-] {p} % interval {w0:.3f} .. {w1:.3f}\n"
        )


def equivalent_coefficient(damper_spec, velocity) -> float:
    """``sum F(v) v / sum v^2`` [N s/m] of a damper law over logged velocities [m/s]."""
    from damperopt.models.dampers import DamperBatch

    v = np.asarray(velocity, float)
    v = v[np.isfinite(v)]
    if v.size == 0 or not np.any(v != 0):
        raise InputError("damper velocity: no finite, non-zero samples to linearise the damper at", field="damper")
    F = np.asarray(DamperBatch.from_specs([damper_spec]).force(v[None, :]), float).reshape(-1)
    return float(np.sum(F * v) / np.sum(v * v))


def damper_velocity_response(vehicle, axle: str, damping: float, frequency) -> np.ndarray:
    """|H(f)|^2 from road velocity to damper velocity of the axle's linear quarter car."""
    from damperopt.models.linear import frequency_response
    from damperopt.models.quarter_car import corner_parameters, quarter_car, quarter_car_state_space

    p = corner_parameters(vehicle, axle)
    rm = quarter_car(p["sprung_mass"], p["unsprung_mass"], p["spring_rate"], p["motion_ratio"], [damping],
                     p["tyre_rate"], p["tyre_damping"], p["inertance"], corner=axle)
    lin = quarter_car_state_space(rm)
    H = frequency_response(lin, frequency)[0, :, lin.output_index(f"damper_velocity_{axle}"), 0]
    return np.abs(H) ** 2


DLC_LIMIT = 0.5
"""Predicted fz_rms / static load above which lift-off is frequent (> ~2 % of the time
for a Gaussian load) and the identification is flagged [-]."""


def predicted_dlc(vehicle, axle: str, damping: float, gd_n0: float, waviness: float, speed: float) -> float:
    """Dynamic load coefficient fz_rms / static load of the linear quarter car on the road (0.5-60 Hz)."""
    from damperopt.models.linear import road_velocity_psd, spectral_rms
    from damperopt.models.quarter_car import corner_parameters, quarter_car, quarter_car_state_space
    from damperopt.models.ride import G_ACC

    p = corner_parameters(vehicle, axle)
    rm = quarter_car(p["sprung_mass"], p["unsprung_mass"], p["spring_rate"], p["motion_ratio"], [damping],
                     p["tyre_rate"], p["tyre_damping"], p["inertance"], corner=axle)
    lin = quarter_car_state_space(rm)
    rms = spectral_rms(lin, lambda f: road_velocity_psd(f, speed, gd_n0, waviness), (0.5, 60.0))
    static = float((p["sprung_mass"][0] + p["unsprung_mass"][0]) * G_ACC)
    return float(rms[0, lin.output_index(f"fz_{axle}")] / static)


def leakage_factor(f, df: float, vehicle, axle: str, damping: float, waviness: float, rate: float,
                   window_ms: float, polyorder: int) -> np.ndarray:
    """Expected Hann periodogram over the true PSD at each line f [-], for the model's spectral shape.

    The shape of the damper-velocity PSD is |H(f)|^2 g(f)^2 f^(2-w) (the speed only scales
    it). A Hann periodogram of resolution ``df`` averages the PSD over its spectral window
    |W|^2 (main lobe +-2 lines); where the shape curves strongly (|H|^2 rises as f^4 below
    the body mode) that average differs from the PSD at the line. The window is
    W(d) = 0.5 D(d) + 0.25 D(d - 1) + 0.25 D(d + 1), D(d) = sinc(d), d in lines, taken
    over +-8 lines in steps of 1/16 (the one-sided PSD mirrored at 0 Hz).
    """
    d = np.arange(-128, 129) / 16.0
    W = (0.5 * np.sinc(d) + 0.25 * np.sinc(d - 1) + 0.25 * np.sinc(d + 1)) ** 2
    W /= W.sum()
    ff = np.abs(f[:, None] + d[None, :] * df)
    ff = np.where(ff > 0, ff, df / 64)
    uniq, inv = np.unique(ff, return_inverse=True)

    def shape(x):
        return (damper_velocity_response(vehicle, axle, damping, x) * savgol_gain(x, rate, window_ms, polyorder) ** 2
                * x ** (2.0 - waviness))

    S = shape(uniq)[inv].reshape(ff.shape)
    return (S * W[None, :]).sum(axis=1) / shape(f)


def _fit(G, logn, b, nb: int, weight, iterations: int = 4):
    """WLS fit of log10 Gd = log10 Gd(n0) - w log10(n/n0) to binned lines; returns (gd_n0, w, bins).

    The lines are averaged per bin after *pre-whitening* by the current slope,
    mean(G (n/n0)^w) / (n_c/n0)^w at the bin's geometric-mean frequency n_c, so that the
    slope inside a bin does not bias the bin value (Jensen); the fit is iterated from w = 2.
    ``weight`` is the weight of each line (1, or a bootstrap count of its window).
    """
    x0 = np.log10(N0)
    w = 2.0
    out = (np.nan, np.nan, None)
    for _ in range(iterations):
        flat = G * 10.0 ** (w * (logn - x0))
        C = np.bincount(b, weight, nb)
        S = np.bincount(b, weight * flat, nb)
        L = np.bincount(b, weight * logn, nb)
        ok = C >= 4
        if ok.sum() < 3:
            return np.nan, np.nan, None
        xc = L[ok] / C[ok]
        g = S[ok] / C[ok] * 10.0 ** (-w * (xc - x0))
        pos = g > 0
        if pos.sum() < 3:
            return np.nan, np.nan, None
        A = np.stack([np.ones(pos.sum()), -(xc[pos] - x0)], axis=1) * np.sqrt(C[ok][pos])[:, None]
        coef, *_ = np.linalg.lstsq(A, np.log10(g[pos]) * np.sqrt(C[ok][pos]), rcond=None)
        w = float(coef[1])
        out = (float(10 ** coef[0]), w, (10 ** xc[pos], g[pos], C[ok][pos]))
    return out


def identify_road(log, vehicle, band_hz=(1.0, 25.0), window_s: float = 4.0, max_speed_cv: float = 0.1,
                  min_speed: float = 5.0, window_ms: float = WINDOW_MS, polyorder: int = POLYORDER,
                  noise_correction: bool = True, confidence: float = 0.95, seed: int = 0,
                  mask=None) -> RoadEstimate:
    """Identify Gd(n0) and w from a log's damper positions and speed (module doc).

    Parameters
    ----------
    log : Log
    vehicle : Vehicle
        Its front/rear corners give the quarter cars.
    mask : array of bool, optional
        Samples to use (e.g. :func:`channels.segment_mask`).

    Raises
    ------
    InputError
        No damper channel or no speed, too few usable windows, a band that is empty
        after the limits.
    """
    rate = log.rate
    speed = log.get("speed")
    corners = [c for c in CORNERS if log.has(f"damper_{c}")
               and getattr(vehicle, "front" if c[0] == "F" else "rear") is not None]
    if not corners:
        raise InputError("damper_FL: the log has no damper position channel for an axle of the vehicle "
                         "(damper_FL .. damper_RR)", field="damper_FL")
    nper = int(round(window_s * rate))
    f = np.fft.rfftfreq(nper, 1.0 / rate)
    f_lo = max(band_hz[0], 4.0 / window_s)
    gain = savgol_gain(f, rate, window_ms, polyorder)
    f_hi = min(band_hz[1], 0.4 * rate)
    low_gain = f[(gain < 0.7) & (f > 0)]
    if low_gain.size:
        f_hi = min(f_hi, float(low_gain[0]))
    if not f_hi > f_lo:
        raise InputError(f"band_hz = {list(band_hz)}: empty after the limits (from {f_lo:g} Hz: 4 lines of a "
                         f"{window_s:g} s window; to {f_hi:g} Hz: 0.4 x rate and the filter's gain)", field="band_hz")
    inband = (f >= f_lo) & (f <= f_hi)
    fb, gb = f[inband], gain[inband]
    noise_band = (f >= 0.6 * rate / 2) & (f <= 0.95 * rate / 2)
    sel = np.ones(log.time.size, bool) if mask is None else np.asarray(mask, bool)

    # windows: shared across corners so that the bootstrap resamples time blocks
    valid = sel & np.isfinite(speed)
    vel = {}
    pos = {}
    for c in corners:
        x = np.where(sel, log.get(f"damper_{c}"), np.nan)
        vel[c] = damper_velocity(x, rate, window_ms, polyorder, channel=f"damper_{c}")
        pos[c] = x
        valid &= np.isfinite(vel[c])
    windows = []
    for s in pieces(valid, nper):
        for k in range((s.stop - s.start) // nper):
            windows.append(slice(s.start + k * nper, s.start + (k + 1) * nper))
    speeds, used = [], []
    skipped = {"speed_varies": 0, "too_slow": 0}
    for w in windows:
        sp = speed[w]
        m = float(np.mean(sp))
        if m < min_speed:
            skipped["too_slow"] += 1
            continue
        if np.std(sp) > max_speed_cv * m:
            skipped["speed_varies"] += 1
            continue
        used.append(w)
        speeds.append(m)
    if len(used) < 3:
        raise InputError(
            f"speed: {len(used)} usable window(s) of {window_s:g} s (need at least 3): {len(windows)} windows "
            f"without gaps, {skipped['too_slow']} below {min_speed:g} m/s, {skipped['speed_varies']} with the "
            f"speed varying by more than {100 * max_speed_cv:g} %; log longer or select a steadier segment",
            field="speed")
    speeds = np.array(speeds)
    n_all = fb[None, :] / speeds[:, None]
    lo, hi = np.log10(n_all.min()), np.log10(n_all.max())
    edges = np.arange(np.floor(lo * BINS_PER_DECADE), np.ceil(hi * BINS_PER_DECADE) + 1) / BINS_PER_DECADE
    nb = edges.size - 1
    J = len(used)
    lines_G, lines_logn, lines_win, lines_k, lines_c = [], [], [], [], []
    details: dict = {"corners": {}, "windows_used": J, "windows_skipped": skipped,
                     "speed_m_s": [float(speeds.min()), float(speeds.mean()), float(speeds.max())],
                     "window_s": window_s, "savgol_window_ms": window_ms, "savgol_polyorder": polyorder}
    corner_h2: dict = {}
    for c in corners:
        axle = "front" if c[0] == "F" else "rear"
        ax = getattr(vehicle, axle)
        v_all = np.concatenate([vel[c][w] for w in used])
        c_eq = equivalent_coefficient(ax.damper, v_all)
        H2 = damper_velocity_response(vehicle, axle, c_eq, fb)
        noise_levels = []
        for j, w in enumerate(used):
            _, P = scipy.signal.periodogram(vel[c][w], rate, window="hann", detrend="constant")
            Pb = P[inband]
            if noise_correction:
                _, Px = scipy.signal.periodogram(pos[c][w], rate, window="hann", detrend="linear")
                nx = float(np.mean(Px[noise_band])) if noise_band.any() else 0.0
                noise_levels.append(nx)
                Pb = np.maximum(Pb - (2 * np.pi * fb) ** 2 * gb**2 * nx, 0.05 * Pb)
            G = speeds[j] * Pb / ((2 * np.pi * fb) ** 2 * H2 * gb**2)
            n = fb / speeds[j]
            lines_G.append(G)
            lines_logn.append(np.log10(n))
            lines_win.append(np.full(n.size, j))
            lines_k.append(np.arange(n.size))
            lines_c.append(np.full(n.size, len(corner_h2)))
        nx = float(np.mean(noise_levels)) if noise_levels else 0.0
        corner_h2[c] = (axle, c_eq)
        details["corners"][c] = {
            "equivalent_damping_n_s_m": c_eq, "velocity_rms_m_s": float(np.sqrt(np.mean(v_all**2))),
            "position_noise_rms_m": float(np.sqrt(nx * rate / 2.0)),
        }
    G_raw, logn_all, win_all = np.concatenate(lines_G), np.concatenate(lines_logn), np.concatenate(lines_win)
    k_all, c_all = np.concatenate(lines_k), np.concatenate(lines_c)
    b_all = np.clip(np.searchsorted(edges, logn_all, side="right") - 1, 0, nb - 1)
    # the Hann window's leakage, for the model's spectral shape at the current w (two passes)
    wv = 2.0
    for _ in range(2):
        kappa = np.stack([leakage_factor(fb, rate / nper, vehicle, axle, c_eq, wv, rate, window_ms, polyorder)
                          for axle, c_eq in corner_h2.values()])
        G_all = G_raw / kappa[c_all, k_all]
        gd, wv, bins = _fit(G_all, logn_all, b_all, nb, np.ones(G_all.size))
        if not np.isfinite(wv):
            break
    details["leakage_factor_range"] = [float(kappa.min()), float(kappa.max())]
    if not np.isfinite(gd):
        raise InputError("band_hz: too few spatial-frequency bins with data to fit Gd(n0) and w; widen the band "
                         "or log longer", field="band_hz")
    warnings = []
    for c, (axle, c_eq) in corner_h2.items():
        dlc = predicted_dlc(vehicle, axle, c_eq, gd, wv, float(speeds.mean()))
        details["corners"][c]["predicted_dlc"] = dlc
        if dlc > DLC_LIMIT:
            warnings.append(f"damper_{c}: the identified road gives a predicted dynamic load coefficient of "
                            f"{dlc:.2f} (> {DLC_LIMIT}): the tyre lifts off often, where the linear "
                            "inversion does not hold; the result is biased (in the tests rougher and steeper "
                            "than the truth)")
    details["warnings"] = warnings
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, J, size=(BOOTSTRAP, J))
    counts = np.stack([np.bincount(p, minlength=J) for p in picks]).astype(float)  # (B, J)
    boot = np.array([_fit(G_all, logn_all, b_all, nb, counts[i, win_all])[:2] for i in range(BOOTSTRAP)])
    boot = boot[np.all(np.isfinite(boot), axis=1)]
    a = (1 - confidence) / 2
    g_lo, g_hi = np.quantile(boot[:, 0], [a, 1 - a])
    w_lo, w_hi = np.quantile(boot[:, 1], [a, 1 - a])
    points = {"n": [float(x) for x in bins[0]], "gd": [float(x) for x in bins[1]],
              "lines": [int(x) for x in bins[2]]}
    return RoadEstimate(
        gd_n0=gd, waviness=wv, gd_n0_interval=(float(g_lo), float(g_hi)), waviness_interval=(float(w_lo), float(w_hi)),
        confidence=confidence, band_hz=(float(fb[0]), float(fb[-1])),
        band_n=(float(n_all.min()), float(n_all.max())), points=points, details=details,
    )
