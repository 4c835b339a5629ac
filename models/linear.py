"""Linear analysis of ride models: state space, modes, frequency response, RMS.

Every ride model (eighth, quarter, half car) builds a :class:`LinearModel`:
``x' = A x + B u``, ``y = C x + D u`` with the road *velocity* as input, so that a
road whose displacement PSD falls as n^-2 (waviness w = 2) is white noise at the
input and the output covariance follows exactly from a Lyapunov equation.
Arrays may carry leading batch dimensions: ``A`` is ``(..., n, n)``.

References
----------
.. [1] D. Nowlan, "Race Car Damping", parts 3 and 4 (state-space analysis),
   Racecar Engineering / ChassisSim.
.. [2] J. B. Roberts and P. D. Spanos, *Random Vibration and Statistical
   Linearization*, Wiley, 1990 (Lyapunov covariance, equivalent linearisation).
.. [3] ISO 8608:2016, Mechanical vibration - Road surface profiles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import factorial

import numpy as np
import scipy.linalg
import scipy.signal

from damperopt.errors import InputError

__all__ = [
    "LinearModel",
    "Mode",
    "modes",
    "frequency_response",
    "solve_lyapunov",
    "white_road_intensity",
    "lyapunov_rms",
    "spectral_rms",
    "road_velocity_psd",
    "pade_delay",
    "with_delayed_input",
]


@dataclass(frozen=True)
class LinearModel:
    """A (possibly batched) linear time-invariant ride model.

    Attributes
    ----------
    A : ndarray, shape (..., n, n)
        State matrix [1/s and SI].
    B : ndarray, shape (..., n, m)
        Input matrix; inputs are road velocities [m/s].
    C : ndarray, shape (..., p, n)
        Output matrix.
    D : ndarray, shape (..., p, m)
        Feed-through matrix.
    state_names, input_names, output_names : tuple of str
        Labels of states, inputs and outputs.
    dof_matrix : ndarray, shape (..., q, n)
        Maps the state to the absolute displacement of each degree of freedom
        (road at rest), used for mode shapes.
    dof_names : tuple of str
        Degree-of-freedom names (``z_s``, ``theta``, ``z_u``...).
    dof_mass : ndarray, shape (..., q)
        Mass or inertia of each degree of freedom [kg or kg m^2]; modes are named
        after the degree of freedom holding most of the kinetic energy.
    mode_names : dict
        Mode name for each dominant degree of freedom.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple
    input_names: tuple
    output_names: tuple
    dof_matrix: np.ndarray
    dof_names: tuple
    dof_mass: np.ndarray
    mode_names: dict = field(default_factory=dict)

    @property
    def batch_shape(self) -> tuple:
        """Leading batch dimensions of the matrices."""
        return self.A.shape[:-2]

    def output_index(self, name: str) -> int:
        """Index of the output called ``name``."""
        try:
            return self.output_names.index(name)
        except ValueError:
            raise InputError(
                f"output = {name!r}: must be one of {', '.join(self.output_names)}", field="output"
            ) from None

    def select(self, index) -> "LinearModel":
        """The model of one batch member (or a sub-batch) ``index``."""
        return LinearModel(
            A=self.A[index], B=self.B[index], C=self.C[index], D=self.D[index],
            state_names=self.state_names, input_names=self.input_names,
            output_names=self.output_names, dof_matrix=self.dof_matrix[index],
            dof_names=self.dof_names, dof_mass=self.dof_mass[index], mode_names=self.mode_names,
        )


@dataclass(frozen=True)
class Mode:
    """One mode of vibration.

    Attributes
    ----------
    name : str
        Name after the dominant degree of freedom (``bounce``, ``pitch``, ``wheel_hop``).
    eigenvalue : complex
        Eigenvalue [1/s]; the one with non-negative imaginary part for a pair.
    natural_frequency_hz : float
        |eigenvalue| / 2 pi [Hz].
    damping_ratio : float
        -Re(eigenvalue) / |eigenvalue| [-]; 1 for a real (non-oscillatory) mode.
    shape : dict
        Displacement of each degree of freedom normalised so the dominant one is 1,
        as ``(re, im)``.
    energy_share : dict
        Share of modal kinetic energy per degree of freedom [-].
    """

    name: str
    eigenvalue: complex
    natural_frequency_hz: float
    damping_ratio: float
    shape: dict
    energy_share: dict

    def to_dict(self) -> dict:
        """JSON-friendly form (docs/interfaces.md)."""
        return {
            "name": self.name,
            "eigenvalue": [float(self.eigenvalue.real), float(self.eigenvalue.imag)],
            "natural_frequency_hz": float(self.natural_frequency_hz),
            "damping_ratio": float(self.damping_ratio),
            "shape": {k: [float(v[0]), float(v[1])] for k, v in self.shape.items()},
            "energy_share": {k: float(v) for k, v in self.energy_share.items()},
        }


def modes(model: LinearModel) -> list[Mode]:
    """Eigenvalues, natural frequencies, damping ratios and named mode shapes.

    Parameters
    ----------
    model : LinearModel
        One (un-batched) model.

    Returns
    -------
    list of Mode
        Sorted by natural frequency; a complex pair is one mode.

    Notes
    -----
    For an eigenvalue :math:`\\lambda = -\\sigma \\pm i\\omega_d`:
    :math:`\\omega_n = |\\lambda|`, :math:`\\zeta = \\sigma/\\omega_n` [1]_.
    A real eigenvalue gives :math:`\\zeta = 1` and :math:`f_n = |\\lambda|/2\\pi`.
    The displacement part of each eigenvector is mapped to the degrees of freedom,
    and the mode is named after the one with the largest kinetic energy
    :math:`m_j |\\lambda q_j|^2`.
    """
    if model.A.ndim != 2:
        raise InputError("modes: expected one model, not a batch; use model.select(i)")
    lam, vec = np.linalg.eig(model.A)
    q = model.dof_matrix @ vec  # (q, n) displacement of each dof per eigenvector
    out = []
    taken = np.zeros(lam.size, bool)
    scale = np.max(np.abs(lam)) if lam.size else 1.0
    for i in np.argsort(np.abs(lam)):
        if taken[i]:
            continue
        taken[i] = True
        li = lam[i]
        if abs(li.imag) > 1e-9 * scale:
            # the conjugate partner
            j = np.argmin(np.where(taken, np.inf, np.abs(lam - np.conj(li))))
            taken[j] = True
            if li.imag < 0:
                li, i = lam[j], j
        else:
            li = complex(li.real, 0.0)
        qi = q[:, i]
        energy = model.dof_mass * np.abs(qi) ** 2
        total = energy.sum()
        share = energy / total if total > 0 else energy
        dom = int(np.argmax(share))
        normed = qi / qi[dom] if abs(qi[dom]) > 0 else qi
        wn = abs(li)
        zeta = -li.real / wn if wn > 0 else 1.0
        dof = model.dof_names[dom]
        out.append(
            Mode(
                name=model.mode_names.get(dof, dof),
                eigenvalue=complex(li),
                natural_frequency_hz=wn / (2 * np.pi),
                damping_ratio=float(zeta),
                shape={n: (float(v.real), float(v.imag)) for n, v in zip(model.dof_names, normed)},
                energy_share={n: float(s) for n, s in zip(model.dof_names, share)},
            )
        )
    out.sort(key=lambda m: m.natural_frequency_hz)
    return out


def frequency_response(model: LinearModel, frequency) -> np.ndarray:
    """Complex frequency response from road velocity to each output.

    Parameters
    ----------
    model : LinearModel
    frequency : array_like, shape (nf,)
        Frequencies [Hz].

    Returns
    -------
    ndarray, shape (..., nf, p, m)
        :math:`H(j\\omega) = C (j\\omega I - A)^{-1} B + D` per unit road velocity.
        Multiply by :math:`j\\omega` for the response per unit road displacement.
    """
    f = np.asarray(frequency, float)
    w = 2j * np.pi * f
    n = model.A.shape[-1]
    A = model.A[..., None, :, :]
    M = w[:, None, None] * np.eye(n) - A
    X = np.linalg.solve(M, np.broadcast_to(model.B[..., None, :, :], M.shape[:-1] + model.B.shape[-1:]))
    return model.C[..., None, :, :] @ X + model.D[..., None, :, :]


def solve_lyapunov(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Solve :math:`A P + P A^T + Q = 0` for a batch of small systems.

    Parameters
    ----------
    A : ndarray, shape (..., n, n)
        Stable state matrices.
    Q : ndarray, shape (..., n, n)
        Symmetric input intensity matrices.

    Returns
    -------
    ndarray, shape (..., n, n)
        The covariance P.

    Notes
    -----
    Un-batched input goes to :func:`scipy.linalg.solve_continuous_lyapunov`
    (Bartels-Stewart). A batch is solved at once through the Kronecker form
    :math:`(I \\otimes A + A \\otimes I)\\,\\mathrm{vec}(P) = -\\mathrm{vec}(Q)`,
    an (n^2 x n^2) linear system per member; for the 4-state quarter car that is
    16 unknowns and many thousands of solutions per second.
    """
    A = np.asarray(A, float)
    Q = np.asarray(Q, float)
    n = A.shape[-1]
    if A.ndim == 2 and Q.ndim == 2:
        return scipy.linalg.solve_continuous_lyapunov(A, -Q)
    A, Q = np.broadcast_arrays(A, Q)
    eye = np.eye(n)
    # vec in row-major order: vec(A P) = (A kron I) vec(P), vec(P A^T) = (I kron A) vec(P)
    K = np.einsum("...ij,kl->...ikjl", A, eye).reshape(A.shape[:-2] + (n * n, n * n))
    K = K + np.einsum("ij,...kl->...ikjl", eye, A).reshape(K.shape)
    p = np.linalg.solve(K, -Q.reshape(Q.shape[:-2] + (n * n, 1)))
    P = p.reshape(A.shape)
    return 0.5 * (P + np.swapaxes(P, -1, -2))


def white_road_intensity(c, speed):
    """Intensity of the white road-velocity input for S(n) = c n^-2.

    Parameters
    ----------
    c : float or array_like
        PSD coefficient of the one-sided displacement PSD S(n) = c n^-2 [m]
        (n in cycles/m); for ISO 8608 with w = 2, c = Gd(n0) n0^2.
    speed : float or array_like
        Vehicle speed [m/s].

    Returns
    -------
    float or ndarray
        q in :math:`E[\\dot z_r(t)\\dot z_r(t+\\tau)] = q\\,\\delta(\\tau)` [m^2/s].

    Notes
    -----
    In time, :math:`S_z(f) = S(n)/v` at :math:`n = f/v`, so the one-sided velocity PSD
    is :math:`(2\\pi f)^2 c v^2 f^{-2} / v = 4\\pi^2 c v`, constant; a one-sided PSD G
    of white noise corresponds to :math:`q = G/2`, hence :math:`q = 2\\pi^2 c v`.
    """
    return 2.0 * np.pi**2 * np.asarray(c, float) * np.asarray(speed, float)


def lyapunov_rms(model: LinearModel, intensity) -> np.ndarray:
    """Exact RMS of every output for white road-velocity input (waviness w = 2).

    Parameters
    ----------
    model : LinearModel
        Stable (batched) model; inputs are road velocities.
    intensity : float or ndarray, shape (..., m, m)
        Input intensity q [m^2/s] (scalar: the same independent white noise on
        every input; a matrix: cross-intensities, e.g. all ones for identical inputs).

    Returns
    -------
    ndarray, shape (..., p)
        RMS (standard deviation) of each output; ``inf`` for an output with direct
        feed-through of the white input (its variance is unbounded).

    Notes
    -----
    :math:`A P + P A^T + B W B^T = 0`, :math:`\\Sigma_y = C P C^T` [2]_.
    """
    m = model.B.shape[-1]
    W = np.asarray(intensity, float)
    if W.ndim == 0 or W.shape[-2:] != (m, m):
        W = W[..., None, None] * np.eye(m)
    Q = model.B @ W @ np.swapaxes(model.B, -1, -2)
    P = solve_lyapunov(model.A, Q)
    var = np.einsum("...ij,...jk,...ik->...i", model.C, P, model.C)
    feed = np.any(np.abs(model.D) > 0, axis=-1)
    rms = np.sqrt(np.clip(var, 0.0, None))
    return np.where(feed, np.inf, rms)


def road_velocity_psd(frequency, speed, gd_n0=None, waviness=2.0, c=None):
    """One-sided time-domain PSD of road velocity [(m/s)^2/Hz].

    Parameters
    ----------
    frequency : array_like
        Temporal frequency f [Hz].
    speed : float
        Vehicle speed v [m/s].
    gd_n0 : float, optional
        ISO 8608 Gd(n0) at n0 = 0.1 cycles/m [m^3].
    waviness : float
        w [-].
    c : float, optional
        Coefficient of S(n) = c n^-w instead of ``gd_n0``.

    Notes
    -----
    :math:`S_{\\dot z}(f) = (2\\pi f)^2\\,S(f/v)/v` [3]_.
    """
    from damperopt.roads.iso8608 import c_to_gd_n0, psd

    f = np.asarray(frequency, float)
    if gd_n0 is None:
        if c is None:
            raise InputError("road: give gd_n0 or c")
        gd_n0 = c_to_gd_n0(c, waviness)
    return (2 * np.pi * f) ** 2 * psd(f / speed, gd_n0, waviness) / speed


def spectral_rms(model: LinearModel, psd, band, n_points: int = 4000,
                 coherence=None) -> np.ndarray:
    """RMS of every output by integrating the response spectrum over a band.

    Parameters
    ----------
    model : LinearModel
    psd : callable
        ``psd(f)`` one-sided road-velocity PSD [(m/s)^2/Hz], the same on every input.
    band : (float, float)
        Temporal frequency band [Hz].
    n_points : int
        Log-spaced integration points (trapezoidal rule in log f).
    coherence : callable, optional
        ``coherence(f) -> (m, m)`` complex cross-spectral weights between inputs
        (e.g. the wheelbase delay ``exp(-j 2 pi f tau)``); default: independent inputs.

    Returns
    -------
    ndarray, shape (..., p)

    Notes
    -----
    :math:`\\sigma_y^2 = \\int_{f_1}^{f_2} H(f) S_u(f) H(f)^* df`.
    """
    f1, f2 = band
    if not (0 < f1 < f2):
        raise InputError(f"band = {band!r}: must be 0 < f1 < f2 [Hz]", field="band")
    f = np.geomspace(f1, f2, n_points)
    H = frequency_response(model, f)  # (..., nf, p, m)
    S = np.asarray(psd(f), float)
    m = model.B.shape[-1]
    if coherence is None:
        G = np.broadcast_to(np.eye(m), (f.size, m, m))
    else:
        G = np.asarray(coherence(f))
    spec = np.einsum("...fpi,fij,...fpj->...fp", H, G, np.conj(H)).real * S[:, None]
    # trapezoid in log f: integral of spec(f) df = integral of spec*f dlnf
    y = spec * f[:, None]
    lnf = np.log(f)
    var = np.sum(0.5 * (y[..., 1:, :] + y[..., :-1, :]) * np.diff(lnf)[:, None], axis=-2)
    return np.sqrt(var)


def pade_delay(tau: float, order: int = 6):
    """State-space Pade approximant of a pure delay :math:`e^{-s\\tau}`.

    Parameters
    ----------
    tau : float
        Delay [s].
    order : int
        Order N of the diagonal [N/N] approximant.

    Returns
    -------
    (Ad, Bd, Cd, Dd) : ndarrays
        All-pass realisation (gain exactly 1 at every frequency; phase exact
        below roughly :math:`\\omega\\tau \\approx N`).

    Notes
    -----
    Coefficients :math:`a_k = \\frac{(2N-k)!\\,N!}{(2N)!\\,k!\\,(N-k)!}\\tau^k`,
    numerator :math:`\\sum a_k (-s)^k`, denominator :math:`\\sum a_k s^k`.
    """
    N = int(order)
    a = np.array([factorial(2 * N - k) * factorial(N) / (factorial(2 * N) * factorial(k) * factorial(N - k))
                  * tau**k for k in range(N + 1)])
    num = (a * (-1.0) ** np.arange(N + 1))[::-1]
    den = a[::-1]
    return scipy.signal.tf2ss(num, den)


def with_delayed_input(model: LinearModel, lead: int, lag: int, tau: float, order: int = 6) -> LinearModel:
    """Drive input ``lag`` with input ``lead`` delayed by ``tau`` (Pade).

    The result has one input (the lead road velocity); used for the exact-for-w=2
    Lyapunov RMS of the half car, whose rear wheel sees the front input
    wheelbase/speed later. Un-batched models only.
    """
    Ad, Bd, Cd, Dd = pade_delay(tau, order)
    A, B, C, D = model.A, model.B, model.C, model.D
    n, nd = A.shape[0], Ad.shape[0]
    bl, bf = B[:, [lag]], B[:, [lead]]
    A2 = np.block([[A, bl @ Cd], [np.zeros((nd, n)), Ad]])
    B2 = np.vstack([bf + bl @ Dd, Bd])
    C2 = np.hstack([C, D[:, [lag]] @ Cd])
    D2 = D[:, [lead]] + D[:, [lag]] @ Dd
    dof = np.hstack([model.dof_matrix, np.zeros((model.dof_matrix.shape[0], nd))])
    return LinearModel(A2, B2, C2, D2, model.state_names + tuple(f"pade{i}" for i in range(nd)),
                       (model.input_names[lead],), model.output_names, dof, model.dof_names,
                       model.dof_mass, model.mode_names)
