"""Ride metrics per wheel (spec/scenarios.md), accumulated chunk by chunk.

Definitions over the analysis window (after the settle time):

- ``fz_rms`` [N]: standard deviation of the vertical tyre load; ``fz_dlc`` [-]:
  fz_rms / static load; ``fz_mean`` [N];
- ``lift_off_fraction`` [-]: share of samples with Fz = 0;
- ``body_acc_rms`` [m/s^2]: standard deviation of the vertical body acceleration
  at the corner;
- ``travel_rms`` [m]: standard deviation of the damper travel; ``travel_peak``
  [m]: the largest |travel - static| (compression positive);
- ``damper_velocity_rms`` [m/s]: root mean square of the damper velocity;
- ``drift`` [m]: mean damper position minus static (positive = compressed,
  i.e. jacking down);
- ``damper_velocity_histogram``: share of samples per velocity bin, bins
  :data:`VELOCITY_BIN_EDGES` [m/s] plus one open bin below and one above.
"""

from __future__ import annotations

import numpy as np

__all__ = ["VELOCITY_BIN_EDGES", "RideAccumulator", "ride_metrics"]

#: Damper-velocity histogram edges [m/s]: 25 mm/s bins from -0.3 to 0.3 m/s,
#: compression positive; samples beyond fall in the open end bins.
VELOCITY_BIN_EDGES = np.round(np.linspace(-0.3, 0.3, 25), 6)


class RideAccumulator:
    """Running sums for the ride metrics of ``nw`` wheels of a batch.

    Parameters
    ----------
    batch : int
    wheels : sequence of str
    static_load : ndarray (batch, nw)
        Static tyre load [N].
    edges : ndarray, optional
        Velocity histogram edges [m/s].
    """

    def __init__(self, batch: int, wheels, static_load, edges=VELOCITY_BIN_EDGES):
        self.wheels = tuple(wheels)
        nw = len(self.wheels)
        self.batch = batch
        # internal layout: (wheel, batch), batch last like the integrator
        self.static = np.ascontiguousarray(np.broadcast_to(np.asarray(static_load, float), (batch, nw)).T)
        self.edges = np.asarray(edges, float)
        self.n = 0
        z = lambda: np.zeros((nw, batch))  # noqa: E731
        self.s = {k: z() for k in ("fz", "acc", "travel", "vel")}
        self.ss = {k: z() for k in ("fz", "acc", "travel", "vel")}
        self.lift = z()
        self.peak = z()
        self.hist = np.zeros(nw * batch * (self.edges.size + 1))

    def add(self, fz, acc, travel, vel):
        """Add samples, each (T, n_wheels, batch): total tyre load [N], body acceleration
        [m/s^2], damper travel from static [m], damper velocity [m/s]."""
        T = fz.shape[0]
        if T == 0:
            return
        self.n += T
        fzd = fz - self.static  # sums about the static load keep precision
        for key, a in (("fz", fzd), ("acc", acc), ("travel", travel), ("vel", vel)):
            self.s[key] += a.sum(axis=0)
            self.ss[key] += np.einsum("twb,twb->wb", a, a)
        self.lift += (fz <= 0.0).sum(axis=0)
        np.maximum(self.peak, np.abs(travel).max(axis=0), out=self.peak)
        nbin = self.edges.size + 1
        idx = np.searchsorted(self.edges, vel, side="right")  # 0..len(edges)
        idx += nbin * np.arange(self.static.size).reshape(1, *self.static.shape)
        self.hist += np.bincount(idx.ravel(), minlength=self.hist.size)

    def result(self) -> dict:
        """Arrays of metrics, each (batch, nw); histogram (batch, nw, bins)."""
        n = max(self.n, 1)
        mean = {k: v / n for k, v in self.s.items()}
        std = {k: np.sqrt(np.clip(self.ss[k] / n - mean[k] ** 2, 0, None)) for k in self.s}
        T = lambda a: np.ascontiguousarray(a.T)  # noqa: E731
        nw = len(self.wheels)
        return {
            "fz_rms": T(std["fz"]),
            "fz_dlc": T(std["fz"] / self.static),
            "fz_mean": T(self.static + mean["fz"]),
            "lift_off_fraction": T(self.lift / n),
            "body_acc_rms": T(std["acc"]),
            "travel_rms": T(std["travel"]),
            "travel_peak": T(self.peak),
            "damper_velocity_rms": T(np.sqrt(self.ss["vel"] / n)),
            "drift": T(mean["travel"]),
            "damper_velocity_histogram": np.ascontiguousarray(
                self.hist.reshape(nw, self.batch, -1).transpose(1, 0, 2) / n),
            "samples": self.n,
        }


def ride_metrics(result: dict, member: int = 0, edges=VELOCITY_BIN_EDGES, wheels=None) -> dict:
    """The metrics of one batch member as plain floats keyed by wheel (JSON form)."""
    wheels = wheels or result["wheels"]
    out = {}
    for w, name in enumerate(wheels):
        d = {k: float(result[k][member, w]) for k in
             ("fz_rms", "fz_dlc", "fz_mean", "lift_off_fraction", "body_acc_rms", "travel_rms",
              "travel_peak", "damper_velocity_rms", "drift")}
        d["damper_velocity_histogram"] = {
            "edges_m_s": [float(e) for e in edges],
            "fraction": [float(f) for f in result["damper_velocity_histogram"][member, w]],
            "note": "first bin below the first edge, last bin above the last; compression positive",
        }
        out[name] = d
    return out
