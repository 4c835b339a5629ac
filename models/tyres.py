"""Lateral tyre force: load-sensitive linear and simplified Magic Formula models, and a
property file's Magic Formula.

Three models, selected by the ``tyre.lateral.model`` key of a vehicle file
(docs/vehicle-file.md):

``linear``
    ``Fy = C_alpha(Fz) alpha``.
``magic_formula_simple``
    ``Fy = D sin(C atan(B alpha))`` (Pacejka's Magic Formula with E = 0, no
    shifts), ``D = mu(Fz) Fz``, ``B C D = C_alpha(Fz)``.
``tir``
    The pure lateral force of a ``.tir`` property file at zero camber and slip ratio
    (:func:`models.magic_formula.lateral_packed`; written by the vehicle reader for a
    ``tyre.model: tir`` tyre without ``lateral``, docs/tyres.md).

The first two are load sensitive through

.. math::
    dfz = (F_z - F_{z0}) / F_{z0},\\qquad
    \\mu(F_z) = \\mu_0 (1 + \\epsilon_\\mu\\, dfz),\\qquad
    C_\\alpha(F_z) = c_\\alpha F_z (1 + \\epsilon_c\\, dfz)

with ``c_alpha`` = ``cornering_stiffness`` (cornering stiffness per unit load at
Fz0 [1/rad]), ``epsilon_c`` = ``cornering_stiffness_load_sensitivity``,
``mu_0`` = ``peak_friction``, ``epsilon_mu`` = ``friction_load_sensitivity``.
Both coefficients are clipped at zero for very large loads, and Fy = 0 when
Fz <= 0 (a wheel off the ground carries no side force).

Sign: slip angle ``alpha`` [rad] positive gives a positive (leftward, +y) force:
``alpha = delta - (v + x r) / u`` for a wheel at ``x`` ahead of the reference point
steered by ``delta`` (vehicle axes x forward, y left). Relaxation (a lag of the
slip angle over the relaxation length) is applied by the vehicle model, not here.

References
----------
.. [1] H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., Butterworth-Heinemann,
   2012, sections 4.3 (Magic Formula) and 7.2 (relaxation length).
.. [2] W. F. Milliken, D. L. Milliken, *Race Car Vehicle Dynamics*, SAE, 1995,
   ch. 2 (load sensitivity).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["TyreLateral", "cornering_stiffness", "peak_friction", "linear", "magic_formula_simple",
           "lateral_force", "peak_slip_angle", "TYRE_MODELS"]

#: Lateral tyre models by their ``model`` key (``tir``: the pure lateral Magic Formula of a
#: property file at zero camber and slip ratio, :func:`models.magic_formula.lateral_packed`).
TYRE_MODELS = ("linear", "magic_formula_simple", "tir")
#: Length of a packed Magic Formula coefficient row (:data:`models.magic_formula.PACK_LATERAL`).
PACK_SIZE = 16


def _dfz(fz, nominal_load):
    return (np.asarray(fz, float) - nominal_load) / nominal_load


def cornering_stiffness(fz, nominal_load, cornering_stiffness, load_sensitivity=0.0):
    """Cornering stiffness at load ``fz`` [N/rad].

    Parameters
    ----------
    fz : array_like
        Vertical load [N].
    nominal_load : array_like
        Fz0 [N].
    cornering_stiffness : array_like
        Cornering stiffness / load at Fz0 [1/rad].
    load_sensitivity : array_like
        Relative change of the coefficient per unit (Fz - Fz0)/Fz0 [-].

    Returns
    -------
    ndarray
        ``c_alpha Fz (1 + eps_c dfz)``, zero for Fz <= 0 [N/rad].

    Notes
    -----
    With ``eps_c < 0`` the stiffness peaks at ``Fz / Fz0 = (1 - 1/eps_c) / 2``.
    """
    fz = np.maximum(np.asarray(fz, float), 0.0)
    coef = np.maximum(cornering_stiffness * (1.0 + load_sensitivity * _dfz(fz, nominal_load)), 0.0)
    return coef * fz


def peak_friction(fz, nominal_load, peak_friction, load_sensitivity=0.0):
    """Friction coefficient at load ``fz`` [-]: ``mu0 (1 + eps_mu dfz)``, >= 0."""
    return np.maximum(peak_friction * (1.0 + load_sensitivity * _dfz(fz, nominal_load)), 0.0)


def linear(alpha, fz, nominal_load, cornering_stiffness_, load_sensitivity=0.0):
    """Linear, load-sensitive lateral force [N]: ``C_alpha(Fz) alpha``.

    Parameters
    ----------
    alpha : array_like
        Slip angle [rad].
    fz : array_like
        Vertical load [N].
    nominal_load, cornering_stiffness_, load_sensitivity : array_like
        See :func:`cornering_stiffness`.
    """
    return cornering_stiffness(fz, nominal_load, cornering_stiffness_, load_sensitivity) * np.asarray(alpha, float)


def magic_formula_simple(alpha, fz, nominal_load, peak_friction_, friction_load_sensitivity,
                         cornering_stiffness_, cornering_stiffness_load_sensitivity, shape_factor):
    """Simplified Magic Formula lateral force [N].

    Parameters
    ----------
    alpha : array_like
        Slip angle [rad].
    fz : array_like
        Vertical load [N].
    nominal_load : array_like
        Fz0 [N].
    peak_friction_, friction_load_sensitivity : array_like
        mu at Fz0 [-] and its load sensitivity [-].
    cornering_stiffness_, cornering_stiffness_load_sensitivity : array_like
        Cornering stiffness / Fz0 [1/rad] and its load sensitivity [-].
    shape_factor : array_like
        Magic Formula C [-], 0 < C <= 2.

    Returns
    -------
    ndarray
        ``D sin(C atan(B alpha))`` [N].

    Notes
    -----
    ``D = mu(Fz) Fz`` (peak force), ``B = C_alpha(Fz) / (C D)`` so that the slope at
    zero slip is the cornering stiffness. The peak is at ``B alpha = tan(pi / 2C)``
    (for C > 1); beyond it the force falls towards ``D sin(C pi / 2)``.
    """
    fz = np.maximum(np.asarray(fz, float), 0.0)
    D = peak_friction(fz, nominal_load, peak_friction_, friction_load_sensitivity) * fz
    Ca = cornering_stiffness(fz, nominal_load, cornering_stiffness_, cornering_stiffness_load_sensitivity)
    with np.errstate(divide="ignore", invalid="ignore"):
        B = np.where(D > 0, Ca / (shape_factor * np.where(D > 0, D, 1.0)), 0.0)
    return D * np.sin(shape_factor * np.arctan(B * np.asarray(alpha, float)))


@dataclass(frozen=True)
class TyreLateral:
    """Lateral tyre parameters of a set of wheels (arrays broadcastable together).

    Attributes
    ----------
    is_linear : ndarray of bool
        True for ``linear``, False for ``magic_formula_simple``.
    nominal_load : ndarray
        Fz0 [N].
    peak_friction : ndarray
        mu at Fz0 [-] (unused by ``linear``).
    friction_load_sensitivity : ndarray
        [-]
    cornering_stiffness : ndarray
        Cornering stiffness / Fz0 [1/rad].
    cornering_stiffness_load_sensitivity : ndarray
        [-]
    shape_factor : ndarray
        Magic Formula C [-].
    relaxation_length : ndarray
        [m] (0 = none).
    """

    is_linear: np.ndarray
    nominal_load: np.ndarray
    peak_friction: np.ndarray
    friction_load_sensitivity: np.ndarray
    cornering_stiffness: np.ndarray
    cornering_stiffness_load_sensitivity: np.ndarray
    shape_factor: np.ndarray
    relaxation_length: np.ndarray
    mf: np.ndarray = field(default_factory=lambda: np.zeros(PACK_SIZE))
    """Packed Magic Formula lateral coefficients (..., 16) of ``tir`` wheels
    (:func:`models.magic_formula.pack_lateral`); model code ``mf[..., 0]`` 0 for the others."""

    @classmethod
    def from_specs(cls, specs, sides=None) -> "TyreLateral":
        """From a sequence of :class:`models.vehicle.LateralTyre` (one per wheel).

        ``sides`` ('left'/'right' per wheel) mirrors a ``tir`` tyre mounted on the side
        other than the one its file was measured on (default: all on that side)."""
        def arr(name, default=0.0):
            return np.array([default if getattr(s, name, None) is None else getattr(s, name) for s in specs], float)
        mfc = np.zeros((len(specs), PACK_SIZE))
        for i, s in enumerate(specs):
            if s.model == "tir":
                mfc[i] = s.packed
                mfc[i, 1] = 1.0 if sides is None or sides[i] == s.measured_side else -1.0
        return cls(np.array([s.model == "linear" for s in specs]), arr("nominal_load"), arr("peak_friction"),
                   arr("friction_load_sensitivity"), arr("cornering_stiffness"),
                   arr("cornering_stiffness_load_sensitivity"), arr("shape_factor", 1.4),
                   arr("relaxation_length"), mfc)

    def reshape(self, shape) -> "TyreLateral":
        """The same parameters reshaped (for a ``(batch, wheels)`` layout)."""
        shape = tuple(np.atleast_1d(shape))

        def one(f):
            a = np.asarray(getattr(self, f))
            if f == "mf":  # a single row (the default) stands for every wheel
                return np.broadcast_to(a, shape + (PACK_SIZE,)).copy() if a.ndim == 1 else \
                    np.reshape(a, shape + (PACK_SIZE,))
            return np.reshape(a, shape)
        return TyreLateral(*(one(f) for f in self.__dataclass_fields__))

    @property
    def is_mf(self) -> np.ndarray:
        """True for wheels with a Magic Formula property file."""
        return np.asarray(self.mf)[..., 0] > 0

    def stiffness(self, fz):
        """Cornering stiffness at ``fz`` [N/rad] (``tir`` wheels: the MF's own, at its origin)."""
        base = cornering_stiffness(fz, self.nominal_load, self.cornering_stiffness,
                                   self.cornering_stiffness_load_sensitivity)
        if not np.any(self.is_mf):
            return base
        from damperopt.models.magic_formula import lateral_packed_stiffness

        return np.where(self.is_mf, lateral_packed_stiffness(self.mf, fz), base)

    def force(self, alpha, fz):
        """Lateral force [N] at slip angle ``alpha`` [rad] and load ``fz`` [N]."""
        return lateral_force(self, alpha, fz)

    def peak_force(self, fz):
        """Largest lateral force the tyre can give at ``fz`` [N] (linear: unbounded, inf)."""
        fz = np.maximum(np.asarray(fz, float), 0.0)
        mf = peak_friction(fz, self.nominal_load, self.peak_friction, self.friction_load_sensitivity) * fz
        out = np.where(self.is_linear, np.inf, mf)
        if np.any(self.is_mf):
            a, f = _mf_sweep(self, fz)
            out = np.where(self.is_mf, np.abs(f).max(axis=-1), out)
        return out


def lateral_force(tyre: TyreLateral, alpha, fz):
    """Lateral force of :class:`TyreLateral` wheels [N] (dispatches on the model)."""
    lin = linear(alpha, fz, tyre.nominal_load, tyre.cornering_stiffness, tyre.cornering_stiffness_load_sensitivity)
    is_mf = tyre.is_mf
    if np.all(tyre.is_linear) and not np.any(is_mf):
        return lin
    mf = magic_formula_simple(alpha, fz, tyre.nominal_load, tyre.peak_friction, tyre.friction_load_sensitivity,
                              tyre.cornering_stiffness, tyre.cornering_stiffness_load_sensitivity,
                              tyre.shape_factor)
    out = np.where(tyre.is_linear, lin, mf)
    if np.any(is_mf):
        from damperopt.models.magic_formula import lateral_packed

        out = np.where(is_mf, lateral_packed(tyre.mf, np.asarray(alpha, float), np.asarray(fz, float)), out)
    return out


def _mf_sweep(tyre: TyreLateral, fz, n: int = 1201):
    """Slip angles 0..0.6 rad and the force of the ``tir`` wheels there (vehicle axes)."""
    from damperopt.models.magic_formula import lateral_packed

    a = np.linspace(0.0, 0.6, n)
    fz = np.asarray(fz, float)
    c = np.broadcast_to(np.asarray(tyre.mf)[..., None, :], np.broadcast_shapes(fz.shape, tyre.mf.shape[:-1]) + (n, PACK_SIZE))
    return a, lateral_packed(c, a, fz[..., None])


def peak_slip_angle(tyre: TyreLateral, fz):
    """Slip angle of the peak force [rad] (inf for ``linear`` or C <= 1)."""
    fz = np.maximum(np.asarray(fz, float), 0.0)
    D = peak_friction(fz, tyre.nominal_load, tyre.peak_friction, tyre.friction_load_sensitivity) * fz
    Ca = tyre.stiffness(fz)
    C = tyre.shape_factor
    with np.errstate(divide="ignore", invalid="ignore"):
        B = Ca / (C * D)
        a = np.where(C > 1, np.tan(np.pi / (2 * np.where(C > 1, C, 2.0))) / B, np.inf)
    out = np.where(tyre.is_linear, np.inf, a)
    if np.any(tyre.is_mf):
        grid, f = _mf_sweep(tyre, fz)
        out = np.where(tyre.is_mf, grid[np.argmax(f, axis=-1)], out)
    return out
