"""The one stepping core of every time-domain model (quarter, half and full car).

A model hands the core

- its exact discretisation ``x_{k+1} = M [x_k; u_k; r_k]`` with ``M = [Phi Gu Gr]``
  (:func:`models.integrate.discretise`, built in NumPy/SciPy);
- its corners (:class:`Corners`): which states are the suspension extension ``s``,
  the tyre extension ``d`` and the wheel velocity ``zu'`` of each corner, the damper
  velocity as a linear form of the state, the damper laws (a
  :class:`models.ride.DamperTable`), bump stops, tyre rates and static loads, and
  optionally the lateral tyre law with the slip angle as a linear form of the state;
- the outputs it wants, as linear forms over ``[x, u, r, aux]`` (aux = damper
  velocity, tyre load >= 0 and slip angle per corner) plus a constant.

The residual forces (one definition for every model; :mod:`models.integrate`
explains why they are held over a step):

- ``r_s = (F_law(v) - F_law(0) - c0 v + k_bs max(travel - gap, 0)) / MR`` on the body
  at the wheel (``v`` damper velocity, ``travel = -s / MR``);
- ``r_t = max(-Fz, 0)`` on the wheel with ``Fz = Fz0 - kt d - ct (zu' - zr')``
  (lift-off: the tyre load never goes negative);
- with a lateral tyre law, ``r_y = Fy(alpha, max(Fz, 0)) - C0 alpha``.

The time loop is compiled (:mod:`models._compiled`, numba, cached on disk on first
use: :func:`warm`) and runs the batch in blocks of about :data:`BLOCK` members. A
batch of :data:`PARALLEL_MIN` members or more runs its blocks in parallel on
``numba.get_num_threads()`` threads (``NUMBA_NUM_THREADS``, all cores by default;
joblib's loky workers get ``cpu_count // n_jobs``, so workers and threads never
oversubscribe the cores); a smaller one runs in the calling thread. Outputs are
handed out chunk by chunk (or summed into the ride accumulator inside the loop), so
memory does not grow with the duration.

One divergence check: at the end of every chunk a state that is non-finite or
beyond ``limit`` raises :class:`~damperopt.errors.SimulationDiverged` with the time,
the step and one suggested step (:func:`suggested_step`).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np

from damperopt.errors import SimulationDiverged
from damperopt.models.metrics import RideAccumulator, uniform_edges

__all__ = ["Form", "sparse_form", "Corners", "Tyres", "Stepper", "run", "diverged", "suggested_step",
           "n_blocks", "BLOCK", "PARALLEL_MIN", "warm"]

#: Smallest batch run in parallel: a parallel region waits for its slowest thread, which on
#: a busy machine costs up to a scheduler time slice per call; below this the batch runs in
#: the calling thread.
PARALLEL_MIN = 128

#: Members per block of the compiled loop: a block's work arrays stay in the first- or
#: second-level cache, and each lane loop's fixed cost (numba's alias checks) is spread over
#: 128 lanes (measured on one thread: 64 slower on the quarter and the full car, 256 about
#: equal on the quarter car and slower on the full car); the blocks are shared out over the threads.
BLOCK = 128


@dataclass(frozen=True)
class Form:
    """Sparse linear forms ``y[row] += val * src[col]`` (``val`` (nnz, 1 or batch))."""

    row: np.ndarray
    col: np.ndarray
    val: np.ndarray
    rows: int

    @property
    def shared(self) -> bool:
        return self.val.shape[1] == 1


def sparse_form(mat, rows: int | None = None) -> Form:
    """Sparse form of a batch of matrices ``mat`` (batch or 1, R, C).

    The pattern is the union of the members' non-zeros; a batch whose members are all
    equal is stored once (shared)."""
    mat = np.asarray(mat, float)
    if mat.ndim == 2:
        mat = mat[None]
    if mat.shape[0] > 1 and np.array_equal(mat, np.broadcast_to(mat[:1], mat.shape)):
        mat = mat[:1]
    nz = np.any(mat != 0, axis=0)
    r, c = np.nonzero(nz)
    val = np.ascontiguousarray(mat[:, r, c].T) if r.size else np.zeros((0, mat.shape[0]))
    return Form(r.astype(np.int64), c.astype(np.int64), val, mat.shape[1] if rows is None else rows)


@dataclass(frozen=True)
class Tyres:
    """Lateral tyre law of the corners (:func:`models.tyres.lateral_force`), arrays (nc, batch)."""

    is_linear: np.ndarray
    nominal_load: np.ndarray
    peak_friction: np.ndarray
    friction_load_sensitivity: np.ndarray
    cornering_stiffness: np.ndarray
    cornering_stiffness_load_sensitivity: np.ndarray
    shape_factor: np.ndarray
    reference: np.ndarray
    """Linear reference C0 held in the state matrix [N/rad]."""
    slip: Form
    """Slip angle of each corner as a form over the state (rows 0..nc-1)."""
    mf: np.ndarray | None = None
    """(nc, batch, 16) Magic Formula rows of ``tir`` wheels (:func:`models.magic_formula.pack_lateral`,
    model code 0 elsewhere), or None."""


@dataclass(frozen=True)
class Corners:
    """Residual-force parameters of ``nc`` corners, arrays (nc, batch) [SI].

    ``s_index``, ``d_index``, ``zu_index``: state rows of the suspension extension at the
    wheel, the tyre extension and the wheel velocity; the road input of corner i is
    input i. ``velocity``: damper velocity (compression positive) as a form over the
    state. ``law_index`` (nc, batch): row of each damper in ``table``; ``offset``: the
    law at rest; ``c0``: the linear reference held in the state matrix. ``gap`` and
    ``kbs`` are zero where there is no bump stop. ``sanitise``: a non-finite damper
    velocity reads the law at rest (so a diverging run reaches the divergence check).
    """

    s_index: np.ndarray
    d_index: np.ndarray
    zu_index: np.ndarray
    velocity: Form
    inv_mr: np.ndarray
    c0: np.ndarray
    offset: np.ndarray
    gap: np.ndarray
    kbs: np.ndarray
    fz0: np.ndarray
    kt: np.ndarray
    ct: np.ndarray
    table: object = None
    law_index: np.ndarray | None = None
    tyres: Tyres | None = None
    sanitise: bool = False

    @property
    def n(self) -> int:
        return int(self.s_index.size)

    @property
    def n_resid(self) -> int:
        return (3 if self.tyres is not None else 2) * self.n


@dataclass(frozen=True)
class Stepper:
    """A discretised model ready to step: ``x <- M [x; u; r]``."""

    step: float
    M: Form
    n_states: int
    n_inputs: int
    corners: Corners

    @property
    def width(self) -> int:
        """Length of ``[x, u, r]``."""
        return self.n_states + self.n_inputs + self.corners.n_resid

    def aux(self, kind: str, i: int) -> int:
        """Column of an auxiliary quantity (``velocity``, ``fz``, ``slip``) of corner i in ``[x, u, r, aux]``."""
        return self.width + ("velocity", "fz", "slip").index(kind) * self.corners.n + i


def suggested_step(step: float, recommended: float | None) -> float:
    """The one step suggested after a divergence [s]: the step rule's recommendation
    when it is below the step used, otherwise half the step used (never larger)."""
    if recommended is not None and np.isfinite(recommended) and 0 < recommended < step:
        return float(recommended)
    return 0.5 * float(step)


def diverged(time: float, step: float, recommended: float | None) -> SimulationDiverged:
    """The divergence outcome of a run (one message for every model)."""
    sug = suggested_step(step, recommended)
    return SimulationDiverged(
        f"simulation diverged (non-finite or unbounded state) before t = {time:.3g} s with step = {step:.3g} s: "
        f"the step is too large for the stiffest mode; use step <= {sug:.3g} s", time, step, sug)


@contextlib.contextmanager
def _scheduling(parallel: bool):
    """Threads for one run of the loop. Parallel: the blocks are handed out one at a time
    (dynamic scheduling), so on a busy machine a thread that loses its core delays one
    block, not its whole static share. Otherwise one thread (this one): a parallel region
    waits for its slowest thread, which for a small batch costs more than it saves. One
    compiled loop serves both (one compile, one cache to load)."""
    import numba
    if parallel:
        with numba.parallel_chunksize(1):
            yield
        return
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def _threads() -> int:
    import numba
    return numba.get_num_threads()


def n_blocks(batch: int) -> int:
    """Blocks of about :data:`BLOCK` members, at least one per numba thread (when the batch allows)."""
    return max(1, min(batch, max(-(-batch // BLOCK), _threads())))


#: A shared form with at least this share of non-zeros (and this many) is applied as a
#: dense matrix product (BLAS) instead of entry by entry.
DENSE_SHARE, DENSE_MIN = 0.25, 200


def _dense(form: Form, rows: int, cols: int):
    """``(matrix, True)`` when ``form`` is better applied densely, else a placeholder."""
    if form.shared and form.row.size >= max(DENSE_MIN, DENSE_SHARE * rows * cols):
        D = np.zeros((rows, cols))
        D[form.row, form.col] = form.val[:, 0]
        return D, True
    return np.zeros((1, 1)), False


def _c(a, dtype=float):
    """Contiguous and writable (a read-only array would compile another specialisation)."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()


def run(stepper: Stepper, x0, inputs, outputs: Form | None = None, const=None, on_chunk=None,
        sums=None, sum_cols=None, sum_from: int = 0, chunk: int = 500,
        limit: float = 1.0e3, recommended: float | None = None, max_buffer: int = 1 << 22):
    """Step a batch through ``inputs`` with the compiled loop.

    Parameters
    ----------
    stepper : Stepper
    x0 : ndarray (batch, n)
    inputs : ndarray (steps, m) or (steps, batch, m)
        Inputs held over each step.
    outputs : Form, optional
        Output forms over ``[x, u, r, aux]`` (rows = outputs), with ``const`` (p, 1 or batch).
    on_chunk : callable, optional
        ``on_chunk(k0, Y)`` with ``Y`` (T, p, batch) the outputs at the start of steps
        ``k0 .. k0+T-1``; a view of a buffer the next chunk overwrites.
    sums, sum_cols, sum_from : optional
        Ride accumulator (:class:`models.metrics.RideAccumulator`) fed inside the loop
        from output rows ``sum_cols`` (4, nw) (tyre
        load, body acceleration, travel, damper velocity) for steps >= ``sum_from``.
    chunk : int
        Steps between divergence checks (fewer when the output buffer would exceed
        ``max_buffer`` values).
    limit : float
        A state beyond this magnitude counts as divergence.
    recommended : float, optional
        The step rule's recommended step, for the suggestion on divergence [s].

    Returns
    -------
    ndarray (batch, n)
        The final state.

    Raises
    ------
    SimulationDiverged
    """
    from damperopt.models._compiled import step_chunk

    cr = stepper.corners
    x = _c(np.asarray(x0, float).T)
    n, B = x.shape
    U = np.asarray(inputs, float)
    U = _c(U[:, :, None] if U.ndim == 2 else np.swapaxes(U, 1, 2))  # (steps, m, 1 or B)
    steps = U.shape[0]
    nc = cr.n
    if outputs is None:
        outputs = Form(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 1)), 0)
    p = outputs.rows
    const = np.zeros((p, 1)) if (const is None or p == 0) else _c(np.asarray(const, float).reshape(p, -1))
    keep_y = on_chunk is not None and p > 0
    T_chunk = int(chunk)
    if keep_y:
        T_chunk = max(1, min(T_chunk, max_buffer // max(p * B, 1)))
    Y = np.empty((T_chunk, p, B)) if keep_y else np.empty((1, 1, 1))
    acc_on = sums is not None
    if acc_on:
        cols = _c(sum_cols, np.int64)
        S = sums
    else:
        cols = np.zeros((4, 0), np.int64)
        S = RideAccumulator(1, (), np.zeros((1, 0)))
    e0, inv_de = uniform_edges(S.edges)
    tab = cr.table
    has_damper = tab is not None
    if has_damper:
        tabf, law_idx, npts, inv_vs, umax = _c(tab.force), _c(cr.law_index, np.int64), int(tab.points), \
            1.0 / tab.v_s, float(tab.u_max)
    else:
        tabf, law_idx, npts, inv_vs, umax = np.zeros(2), np.zeros((nc, B), np.int64), 2, 1.0, 1.0
    ty = cr.tyres
    if ty is not None:
        tyre_args = (True, _c(ty.is_linear, np.bool_), _c(ty.nominal_load), _c(ty.peak_friction),
                     _c(ty.friction_load_sensitivity), _c(ty.cornering_stiffness),
                     _c(ty.cornering_stiffness_load_sensitivity), _c(ty.shape_factor),
                     _c(ty.mf) if ty.mf is not None else np.zeros((nc, B, 1)), _c(ty.reference))
        slip = ty.slip
    else:
        z = np.zeros((nc, B))
        tyre_args = (False, np.zeros((nc, B), np.bool_), z, z, z, z, z, z, np.zeros((nc, B, 1)), z)
        slip = Form(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 1)), nc)
    nblk = n_blocks(B)
    status = np.zeros(nblk, np.int64)
    parallel = nblk > 1 and B >= PARALLEL_MIN and _threads() > 1
    M, V = stepper.M, cr.velocity
    corner_args = (_c(cr.s_index, np.int64), _c(cr.d_index, np.int64), _c(cr.zu_index, np.int64),
                   _c(cr.inv_mr), _c(cr.c0), _c(cr.offset), _c(cr.gap), _c(cr.kbs), _c(cr.fz0), _c(cr.kt),
                   _c(cr.ct))
    Md, dense_m = _dense(M, n, stepper.width)
    Od, dense_o = _dense(outputs, p, stepper.width + 3 * nc)
    with _scheduling(parallel):
        for k0 in range(0, steps, T_chunk):
            T = min(T_chunk, steps - k0)
            step_chunk(x, U, k0, T, nblk, M.row, M.col, M.val, Md, dense_m, V.row, V.col, V.val, slip.row, slip.col,
                   slip.val, *corner_args, has_damper, tabf, law_idx, npts, inv_vs, umax, bool(cr.sanitise), *tyre_args,
                   outputs.row, outputs.col, outputs.val, Od, dense_o, const, keep_y, Y,
                   acc_on, int(sum_from), cols, S.static, S.s, S.ss, S.lift, S.peak, S.hist, S.edges,
                   e0, inv_de, float(limit), status)
            if status.any():
                raise diverged((k0 + T) * stepper.step, stepper.step, recommended)
            if acc_on:
                S.n += max(0, k0 + T - max(k0, sum_from))
            if keep_y:
                on_chunk(k0, Y[:T])
    return _c(x.T)


def warm() -> None:
    """Compile (or load from the on-disk cache) every loop of the core: a tiny quarter car
    with a damper law and a tiny full car. The first call after install compiles (see the
    README for the measured time); later processes load the cache in well under a second."""
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.quarter_car import quarter_car, reference_damping
    from damperopt.models.ride import simulate

    for n in (1, PARALLEL_MIN):  # one thread and all threads
        d = DamperBatch.from_dual_rate(c=np.full(n, 2000.0), e_d=0.3, knee=0.05, c_high=1500.0)
        model = quarter_car(70.0, 8.5, 61000.0, 2.0, reference_damping(d, n), 124000.0, damper=d)
        simulate(model, np.zeros((11, 1)), 1e-3, keep_traces=True)
    RideAccumulator(1, ("w",), np.ones((1, 1))).add(*(np.zeros((1, 1, 1)),) * 4)
