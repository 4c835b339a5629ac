"""Ride metrics per wheel (docs/scenarios.md), accumulated chunk by chunk.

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

__all__ = ["VELOCITY_BIN_EDGES", "RideAccumulator", "ride_metrics", "uniform_edges"]

#: Damper-velocity histogram edges [m/s]: 25 mm/s bins from -0.3 to 0.3 m/s,
#: compression positive; samples beyond fall in the open end bins.
VELOCITY_BIN_EDGES = np.round(np.linspace(-0.3, 0.3, 25), 6)


def uniform_edges(edges) -> tuple[float, float]:
    """First edge and inverse spacing of uniformly spaced histogram edges, else (0, 0).

    The compiled accumulator guesses a sample's bin from them and corrects the guess
    against the edges themselves, so the bin is exactly ``searchsorted(edges, v,
    side="right")``."""
    edges = np.asarray(edges, float)
    if edges.size >= 2:
        d = np.diff(edges)
        if np.all(d > 0) and np.ptp(d) <= 1e-6 * d.mean():
            return float(edges[0]), float(1.0 / d.mean())
    return 0.0, 0.0


class RideAccumulator:
    """Running sums for the ride metrics of ``nw`` wheels of a batch.

    The one metrics accumulator: :meth:`add` (compiled, :func:`models._compiled.accumulate_ride`)
    and the stepping core's time loop (:func:`models.core.run`, which adds each sample
    inside the loop) update the same arrays with the same per-sample rule.

    Parameters
    ----------
    batch : int
    wheels : sequence of str
    static_load : ndarray (batch, nw)
        Static tyre load [N].
    edges : ndarray, optional
        Velocity histogram edges [m/s].

    Attributes
    ----------
    s, ss : ndarray (4, nw, batch)
        Sums and sums of squares of tyre load minus static, body acceleration, travel
        and damper velocity (sums about the static load keep precision).
    lift, peak : ndarray (nw, batch)
        Samples with Fz <= 0; largest |travel|.
    hist : ndarray (nw, batch, len(edges) + 1)
        Samples per damper-velocity bin.
    n : int
        Samples per member.
    """

    def __init__(self, batch: int, wheels, static_load, edges=VELOCITY_BIN_EDGES):
        self.wheels = tuple(wheels)
        nw = len(self.wheels)
        self.batch = batch
        # internal layout: (wheel, batch), batch last like the integrator
        self.static = np.array(np.broadcast_to(np.asarray(static_load, float), (batch, nw)).T, order="C")
        self.edges = np.array(edges, dtype=float)
        self.n = 0
        self.s = np.zeros((4, nw, batch))
        self.ss = np.zeros((4, nw, batch))
        self.lift = np.zeros((nw, batch))
        self.peak = np.zeros((nw, batch))
        self.hist = np.zeros((nw, batch, self.edges.size + 1))

    def add(self, fz, acc, travel, vel):
        """Add samples, each (T, n_wheels, batch): total tyre load [N], body acceleration
        [m/s^2], damper travel from static [m], damper velocity [m/s]."""
        from damperopt.models._compiled import accumulate_ride

        def c(a):
            a = np.ascontiguousarray(a, dtype=float)
            return a if a.flags.writeable else a.copy()  # one compiled specialisation
        fz = c(fz)
        T = fz.shape[0]
        if T == 0:
            return
        self.n += T
        accumulate_ride(fz, c(acc), c(travel), c(vel), self.static, self.s, self.ss, self.lift, self.peak,
                        self.hist, self.edges, *uniform_edges(self.edges))

    def result(self) -> dict:
        """Arrays of metrics, each (batch, nw); histogram (batch, nw, bins)."""
        n = max(self.n, 1)
        mean = self.s / n
        std = np.sqrt(np.clip(self.ss / n - mean ** 2, 0, None))
        T = lambda a: np.ascontiguousarray(a.T)  # noqa: E731
        return {
            "fz_rms": T(std[0]),
            "fz_dlc": T(std[0] / self.static),
            "fz_mean": T(self.static + mean[0]),
            "lift_off_fraction": T(self.lift / n),
            "body_acc_rms": T(std[1]),
            "travel_rms": T(std[2]),
            "travel_peak": T(self.peak),
            "damper_velocity_rms": T(np.sqrt(self.ss[3] / n)),
            "drift": T(mean[2]),
            "damper_velocity_histogram": np.ascontiguousarray(self.hist.transpose(1, 0, 2) / n),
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
