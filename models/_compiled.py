"""Compiled time loop of the stepping core (numba), see :mod:`models.core`.

Only loops live here; every matrix and parameter array is built in NumPy by
:mod:`models.core` and the models. Layout: batch last, ``(rows, batch)``; the batch
is cut into blocks that run in parallel (``prange``), each block carrying its own
small work arrays so that the lane loop (over batch members) is innermost and
contiguous.

Sparse linear forms are given as ``(row, col, val)`` with ``val`` shaped
``(nnz, 1)`` (shared by the batch) or ``(nnz, batch)`` (per member).

Indices that are never negative (member ``b0 + j``, table entry, histogram bin) are
cast to ``np.uint64``: numba wraps a signed index that may be negative per element,
which turns a contiguous lane load into a gather (or keeps the loop scalar); an
unsigned one is used as it is.
"""

from __future__ import annotations

import math
import os

# numba runs parallel regions on OpenMP when it is available; GNU OpenMP's threads spin
# after each region by default, which on a shared 2-core machine takes the core from the
# next chunk's own work. The regions here are milliseconds long, so passive waiting costs
# nothing measurable and frees the core (bench_full_car: 4,251 against 2,766 config-s per
# CPU-second). A value the user set is kept; it must be set before OpenMP loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import hashlib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit, prange  # noqa: E402

from damperopt.models.magic_formula import lateral_packed  # noqa: E402


def drop_stale_cache(module: Path, dependencies: tuple[Path, ...]) -> bool:
    """Delete this module's numba cache when a module compiled into it has changed.

    numba keys its on-disk cache on the source file of the decorated function alone,
    but the loop here also compiles (inlines) :func:`models.magic_formula.lateral_packed`:
    an edit to that file alone would leave a stale compiled loop. A digest of the
    dependencies is kept beside the cache; when it differs, the cache files
    (``<module>.*.nbi``, ``.nbc``) go and the next call recompiles.

    Parameters
    ----------
    module : Path
        This module's source file.
    dependencies : tuple of Path
        Source files compiled into its functions.

    Returns
    -------
    bool
        True when cache files were deleted. A cache folder that cannot be written
        (a read-only install, where numba uses its own user cache) is left alone.
    """
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in dependencies)).hexdigest()
    cache = module.parent / "__pycache__"
    stamp = cache / f"{module.stem}.deps"
    try:
        if stamp.read_text(encoding="ascii") == digest:
            return False
    except OSError:
        pass
    dropped = False
    try:
        for f in list(cache.glob(f"{module.stem}.*.nbi")) + list(cache.glob(f"{module.stem}.*.nbc")):
            f.unlink(missing_ok=True)
            dropped = True
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest, encoding="ascii")
    except OSError:  # pragma: no cover - read-only install
        return False
    return dropped


drop_stale_cache(Path(__file__).resolve(), (Path(__file__).resolve().with_name("magic_formula.py"),))

#: The Magic Formula lateral force of ``tyre.model: tir`` wheels, the same function as
#: :func:`models.magic_formula.lateral_packed`, compiled for one wheel.
_mf_lateral = njit(cache=True, inline="always")(lateral_packed)

__all__ = ["step_chunk", "accumulate_ride"]


@njit(cache=True, inline="always", error_model="numpy")
def _searchsorted_right(edges, v):
    """Number of edges <= v (``np.searchsorted(edges, v, side='right')``; NaN -> len)."""
    if v != v:
        return edges.size
    lo, hi = 0, edges.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if edges[mid] <= v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, inline="always", error_model="numpy")
def _acc_lanes(w, b0, L, src, t, rows, static, s, ss, lift, peak, hist, edges, e0, inv_de, bins):
    """Add one sample of wheel ``w`` for members ``b0 .. b0+L-1``: tyre load, body
    acceleration, travel and damper velocity are ``src[t, rows[q, w], j]`` (lane j).
    One loop per quantity (distinct arrays: the loops vectorise); plain indexing (a
    slice would cost a reference count). ``bins``: int64 scratch of length >= L."""
    rf, ra, rtr, rv = rows[0, w], rows[1, w], rows[2, w], rows[3, w]
    for j in range(L):
        b = np.uint64(b0 + j)
        fzd = src[t, rf, j] - static[w, b]
        s[0, w, b] += fzd
        ss[0, w, b] += fzd * fzd
    for j in range(L):
        b = np.uint64(b0 + j)
        a = src[t, ra, j]
        s[1, w, b] += a
        ss[1, w, b] += a * a
    for j in range(L):
        b = np.uint64(b0 + j)
        tr = src[t, rtr, j]
        s[2, w, b] += tr
        ss[2, w, b] += tr * tr
        at = abs(tr)
        peak[w, b] = at if at > peak[w, b] else peak[w, b]
    for j in range(L):
        b = np.uint64(b0 + j)
        v = src[t, rv, j]
        s[3, w, b] += v
        ss[3, w, b] += v * v
        lift[w, b] += 1.0 if src[t, rf, j] <= 0.0 else 0.0
    ne = edges.size
    if inv_de > 0.0:
        # uniform edges: the guess is within one bin (the edges are rounded by far less
        # than a bin), corrected against the edges themselves, in a loop that vectorises
        for j in range(L):
            v = src[t, rv, j]
            g = (v - e0) * inv_de + 1.0
            g = g if g >= 0.0 else 0.0
            g = g if g <= ne else float(ne)
            i = int(g)
            i = i - 1 if (i > 0 and edges[np.uint64(max(i - 1, 0))] > v) else i
            i = i + 1 if (i < ne and edges[np.uint64(min(i, ne - 1))] <= v) else i
            bins[j] = ne if v != v else i
    else:
        for j in range(L):
            bins[j] = _searchsorted_right(edges, src[t, rv, j])
    for j in range(L):
        hist[w, np.uint64(b0 + j), np.uint64(bins[j])] += 1.0


@njit(cache=True, error_model="numpy")
def accumulate_ride(fz, acc, travel, vel, static, s, ss, lift, peak, hist, edges, e0, inv_de):
    """Ride accumulator over arrays (T, nw, B) (:meth:`models.metrics.RideAccumulator.add`):
    the per-sample rule of the stepping core's loop, :func:`_acc_lanes`."""
    T, nw, B = fz.shape
    src = np.empty((1, 4 * nw, B))
    rows = np.arange(4 * nw).reshape(4, nw)
    bins = np.empty(B, np.int64)
    for t in range(T):
        for w in range(nw):
            for b in range(B):
                src[0, w, b] = fz[t, w, b]
                src[0, nw + w, b] = acc[t, w, b]
                src[0, 2 * nw + w, b] = travel[t, w, b]
                src[0, 3 * nw + w, b] = vel[t, w, b]
        for w in range(nw):
            _acc_lanes(w, 0, B, src, 0, rows, static, s, ss, lift, peak, hist, edges, e0, inv_de, bins)


@njit(cache=True)
def _form_block(row, col, val, src, dst, b0, L):
    """dst[row[e], :] += val[e] * src[col[e], :] over a block's L lanes from member b0.

    Entries are sorted by row (:func:`models.core.sparse_form`); up to four entries of
    one row are added in one pass over the lanes (fewer loads and stores of ``dst``), a
    row of 5 to 8 entries in one pass with the same sums as its passes of 4, 2 and 1.
    Plain 2-D indexing throughout: a slice would cost a reference count per entry."""
    nnz = row.size
    shared = val.shape[1] == 1
    e = 0
    while e < nnz:
        r = row[e]
        g = 1
        while g < 4 and e + g < nnz and row[e + g] == r:
            g += 1
        if g == 3:
            g = 2
        c0 = col[e]
        cnt = g
        while cnt < 8 and e + cnt < nnz and row[e + cnt] == r:
            cnt += 1
        if g == 4 and cnt > 4 and (e + cnt == nnz or row[e + cnt] != r):
            # a row of 5..8 entries in one pass, the same sums as the passes of 4, then 2,
            # then 1 entries below (one load and store of dst, one alias check)
            c1, c2, c3, c4 = col[e + 1], col[e + 2], col[e + 3], col[e + 4]
            c5 = col[e + 5] if cnt > 5 else c4
            c6 = col[e + 6] if cnt > 6 else c4
            c7 = col[e + 7] if cnt > 7 else c4
            e1, e2, e3, e4, e5, e6, e7 = e + 1, e + 2, e + 3, e + 4, e + 5, e + 6, e + 7
            if shared:
                v0, v1, v2, v3, v4 = val[e, 0], val[e1, 0], val[e2, 0], val[e3, 0], val[e4, 0]
                v5 = val[e5, 0] if cnt > 5 else 0.0
                v6 = val[e6, 0] if cnt > 6 else 0.0
                v7 = val[e7, 0] if cnt > 7 else 0.0
                if cnt == 5:
                    for j in range(L):
                        dst[r, j] = (dst[r, j] + ((v0 * src[c0, j] + v1 * src[c1, j])
                                                  + (v2 * src[c2, j] + v3 * src[c3, j]))) + v4 * src[c4, j]
                elif cnt == 6:
                    for j in range(L):
                        dst[r, j] = (dst[r, j] + ((v0 * src[c0, j] + v1 * src[c1, j])
                                                  + (v2 * src[c2, j] + v3 * src[c3, j]))) \
                            + (v4 * src[c4, j] + v5 * src[c5, j])
                elif cnt == 7:
                    for j in range(L):
                        dst[r, j] = ((dst[r, j] + ((v0 * src[c0, j] + v1 * src[c1, j])
                                                   + (v2 * src[c2, j] + v3 * src[c3, j])))
                                     + (v4 * src[c4, j] + v5 * src[c5, j])) + v6 * src[c6, j]
                else:
                    for j in range(L):
                        dst[r, j] = (dst[r, j] + ((v0 * src[c0, j] + v1 * src[c1, j])
                                                  + (v2 * src[c2, j] + v3 * src[c3, j]))) \
                            + ((v4 * src[c4, j] + v5 * src[c5, j]) + (v6 * src[c6, j] + v7 * src[c7, j]))
            elif cnt == 5:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] = (dst[r, j] + ((val[e, b] * src[c0, j] + val[e1, b] * src[c1, j])
                                              + (val[e2, b] * src[c2, j] + val[e3, b] * src[c3, j]))) \
                        + val[e4, b] * src[c4, j]
            elif cnt == 6:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] = (dst[r, j] + ((val[e, b] * src[c0, j] + val[e1, b] * src[c1, j])
                                              + (val[e2, b] * src[c2, j] + val[e3, b] * src[c3, j]))) \
                        + (val[e4, b] * src[c4, j] + val[e5, b] * src[c5, j])
            elif cnt == 7:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] = ((dst[r, j] + ((val[e, b] * src[c0, j] + val[e1, b] * src[c1, j])
                                               + (val[e2, b] * src[c2, j] + val[e3, b] * src[c3, j])))
                                 + (val[e4, b] * src[c4, j] + val[e5, b] * src[c5, j])) + val[e6, b] * src[c6, j]
            else:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] = (dst[r, j] + ((val[e, b] * src[c0, j] + val[e1, b] * src[c1, j])
                                              + (val[e2, b] * src[c2, j] + val[e3, b] * src[c3, j]))) \
                        + ((val[e4, b] * src[c4, j] + val[e5, b] * src[c5, j])
                           + (val[e6, b] * src[c6, j] + val[e7, b] * src[c7, j]))
            e += cnt
            continue
        if g == 4:
            c1, c2, c3 = col[e + 1], col[e + 2], col[e + 3]
            if shared:
                v0, v1, v2, v3 = val[e, 0], val[e + 1, 0], val[e + 2, 0], val[e + 3, 0]
                for j in range(L):
                    dst[r, j] += (v0 * src[c0, j] + v1 * src[c1, j]) + (v2 * src[c2, j] + v3 * src[c3, j])
            else:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] += (val[e, b] * src[c0, j] + val[e + 1, b] * src[c1, j]) \
                        + (val[e + 2, b] * src[c2, j] + val[e + 3, b] * src[c3, j])
        elif g == 2:
            c1 = col[e + 1]
            if shared:
                v0, v1 = val[e, 0], val[e + 1, 0]
                for j in range(L):
                    dst[r, j] += v0 * src[c0, j] + v1 * src[c1, j]
            else:
                for j in range(L):
                    b = np.uint64(b0 + j)
                    dst[r, j] += val[e, b] * src[c0, j] + val[e + 1, b] * src[c1, j]
        else:
            if shared:
                v0 = val[e, 0]
                for j in range(L):
                    dst[r, j] += v0 * src[c0, j]
            else:
                for j in range(L):
                    dst[r, j] += val[e, np.uint64(b0 + j)] * src[c0, j]
        e += g


# Cephes atan and sin (S. L. Moshier, Cephes Math Library 2.8, atan.c and sin.c): the same
# polynomials and range reductions, written branch-free over the lanes so that the loops
# vectorise. Error < 2 ulp over the slip and phase ranges of the tyre law (tested against
# numpy's libm in tests/models/test_core_agreement.py).
_AP = (-8.750608600031904122785e-01, -1.615753718733365076637e01, -7.500855792314704667340e01,
       -1.228866684490136173410e02, -6.485021904942025371773e01)
_AQ = (2.485846490142306297962e01, 1.650270098316988542046e02, 4.328810604912902668951e02,
       4.853903996359136964868e02, 1.945506571482613964425e02)
_T3P8, _MOREBITS = 2.41421356237309504880, 6.123233995736765886130e-17
_SC = (1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
       -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1)
_CC = (-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
       2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2)
_DP1, _DP2, _DP3 = 7.85398125648498535156e-1, 3.77489470793079817668e-8, 2.69515142907905952645e-15
_FOPI = 1.27323954473516268615


@njit(cache=True, inline="always", error_model="numpy")
def _atan_lanes(xin, out, L):
    """``out[j] = atan(xin[j])`` (Cephes atan, branch-free)."""
    for j in range(L):
        x0 = xin[j]
        x = abs(x0)
        big = x > _T3P8
        mid = (x > 0.66) and not big
        xb = -1.0 / (x if big else 1.0)
        xm = (x - 1.0) / (x + 1.0)
        xr = xb if big else (xm if mid else x)
        y = 1.5707963267948966 if big else (0.7853981633974483 if mid else 0.0)
        z = xr * xr
        pz = (((_AP[0] * z + _AP[1]) * z + _AP[2]) * z + _AP[3]) * z + _AP[4]
        qz = ((((z + _AQ[0]) * z + _AQ[1]) * z + _AQ[2]) * z + _AQ[3]) * z + _AQ[4]
        zz = xr * (z * pz / qz) + xr
        zz = zz + (_MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0))
        r = y + zz
        out[j] = -r if x0 < 0.0 else r


@njit(cache=True, inline="always", error_model="numpy")
def _sin_lanes(xin, out, L):
    """``out[j] = sin(xin[j])`` for |x| < 2**30 (Cephes sin, branch-free)."""
    for j in range(L):
        x0 = xin[j]
        x = abs(x0)
        y = math.floor(_FOPI * x)
        k = int(y)
        odd = (k & 1) == 1
        k = k + 1 if odd else k
        y = y + 1.0 if odd else y
        k = k & 7
        neg = x0 < 0.0
        if k > 3:
            neg = not neg
            k -= 4
        z = ((x - y * _DP1) - y * _DP2) - y * _DP3
        zz = z * z
        c = 1.0 - 0.5 * zz + zz * zz * (((((_CC[0] * zz + _CC[1]) * zz + _CC[2]) * zz + _CC[3]) * zz + _CC[4]) * zz
                                      + _CC[5])
        sv = z + z * zz * (((((_SC[0] * zz + _SC[1]) * zz + _SC[2]) * zz + _SC[3]) * zz + _SC[4]) * zz + _SC[5])
        r = c if (k == 1 or k == 2) else sv
        out[j] = -r if neg else r


_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5, _LG6 = 2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10


@njit(cache=True, inline="always", error_model="numpy")
def _asinh_lanes(xin, out, ib, fb, L):
    """``out[j] = asinh(xin[j])`` for j < L, in a loop the compiler vectorises.

    ``asinh(x) = sign(x) log(|x| + sqrt(x^2 + 1))`` with the logarithm of fdlibm
    (e_log.c: exponent from the bits, ``log(1+f)`` by its degree-14 polynomial in
    ``s = f / (2 + f)``, error < 1 ulp). Against ``np.arcsinh`` the absolute
    difference is below 3e-16 for |x| < 1e150 (tested), i.e. 1e-14 of a damper-table
    interval. ``ib``/``fb``: one scratch array seen as int64 and as float64."""
    for j in range(L):
        x = xin[j]
        ax = abs(x)
        fb[j] = ax + math.sqrt(ax * ax + 1.0)
    for j in range(L):
        bits = ib[j]
        hx = bits >> 32
        k = (hx >> 20) - 1023
        hm = hx & 0x000FFFFF
        i = (hm + 0x95F64) & 0x100000
        ib[j] = (bits & 0xFFFFFFFF) | ((hm | (i ^ 0x3FF00000)) << 32)
        out[j] = float(k + (i >> 20))
    for j in range(L):
        f = fb[j] - 1.0
        dk = out[j]
        sv = f / (2.0 + f)
        z = sv * sv
        w = z * z
        t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
        t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
        R = t2 + t1
        hfsq = 0.5 * f * f
        r = dk * _LN2_HI - ((hfsq - (sv * (hfsq + R) + dk * _LN2_LO)) - f)
        out[j] = r if xin[j] >= 0.0 else -r


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _block(b0, b1, x, U, k0, T, n_blocks,
               Mr, Mc, Mv, Md, dense_m,
               Vr, Vc, Vv, Ar, Ac, Av,
               sidx, didx, zuidx,
               inv_mr, c0, offset, gap, kbs, fz0, kt, ct,
               has_damper, tab, law_idx, npts, inv_vs, umax, sanitise,
               has_tyre, ty_lin, ty_fz0, ty_mu, ty_fls, ty_cs, ty_csls, ty_shape, ty_mf, C0,
               Or, Oc, Ov, Od, dense_o, Oconst, keep_y, Y,
               acc_on, acc_from, acc_cols, static, s, ss, lift, peak, hist, edges, e0, inv_de,
               limit):
    """One block (members b0..b1-1) of :func:`step_chunk`; 1 if it diverged."""
    n, B = x.shape
    m = U.shape[1]
    shared_u = U.shape[2] == 1
    nc = sidx.size
    q = 3 * nc if has_tyre else 2 * nc
    K = n + m + q
    p = Oconst.shape[0]
    shared_c = Oconst.shape[1] == 1
    nw = acc_cols.shape[1]
    hi = float(npts - 2)
    scale = (npts - 1) / (2.0 * umax)
    L = b1 - b0
    if L == 0:
        return 0
    ze = np.empty((K + 3 * nc, L))  # [x, u, r, v, fz >= 0, alpha]
    xn = np.empty((n, L))
    va = np.empty((2 * nc, L))
    y3 = np.empty((1, p, L))
    y = y3[0]
    xa = np.empty(L)
    fd = np.empty(L)
    rs = np.empty(L)
    rt = np.empty(L)
    fzp = np.empty(L)
    ua = np.empty(L)
    ib = np.empty(L, np.int64)
    bins = np.empty(L, np.int64)
    fb = ib.view(np.float64)
    for i in range(n):
        for j in range(L):
            ze[i, j] = x[i, np.uint64(b0 + j)]
    for t in range(T):
        k = k0 + t
        for i in range(m):
            if shared_u:
                uv = U[k, i, 0]
                for j in range(L):
                    ze[n + i, j] = uv
            else:
                for j in range(L):
                    ze[n + i, j] = U[k, i, np.uint64(b0 + j)]
        # damper velocities and slip angles, linear in the state
        va[:, :] = 0.0
        _form_block(Vr, Vc, Vv, ze, va, b0, L)
        if has_tyre:
            _form_block(Ar, Ac, Av, ze, va[nc:], b0, L)
        for i in range(nc):
            si, di, zi = sidx[i], didx[i], zuidx[i]
            ir = n + m + i
            if has_damper:
                for j in range(L):
                    v = va[i, j]
                    vt = v
                    if sanitise:
                        vt = v if abs(v) < math.inf else 0.0
                    xa[j] = vt * inv_vs
                _asinh_lanes(xa, ua, ib, fb, L)
                for j in range(L):
                    b = np.uint64(b0 + j)
                    fi = (ua[j] + umax) * scale
                    fc = fi if fi >= 0.0 else 0.0
                    fc = fc if fc <= hi else hi
                    i0 = int(fc)
                    w = fi - i0
                    jj = np.uint64(law_idx[i, b] * npts + i0)  # >= 0: unsigned, no wraparound
                    f0 = tab[jj]
                    fd[j] = (f0 + w * (tab[jj + np.uint64(1)] - f0)) - offset[i, b] - c0[i, b] * va[i, j]
            else:
                for j in range(L):
                    fd[j] = 0.0
            # reads of ze and writes to separate work arrays: the loop vectorises
            for j in range(L):
                b = np.uint64(b0 + j)
                bs = -ze[si, j] * inv_mr[i, b] - gap[i, b]
                f = fd[j] + kbs[i, b] * (bs if bs > 0.0 else 0.0)
                rs[j] = f * inv_mr[i, b]
                fz = fz0[i, b] - kt[i, b] * ze[di, j] - ct[i, b] * (ze[zi, j] - ze[n + i, j])
                rt[j] = -fz if fz < 0.0 else 0.0
                fzp[j] = fz if fz > 0.0 else 0.0
            for j in range(L):
                ze[ir, j] = rs[j]
                ze[ir + nc, j] = rt[j]
                ze[K + i, j] = va[i, j]
                ze[K + nc + i, j] = fzp[j]
            if has_tyre:
                # lateral tyre law (models.tyres.lateral_force, same operation order) in
                # three vectorised passes: coefficients, atan, sin
                for j in range(L):
                    b = np.uint64(b0 + j)
                    al = va[nc + i, j]
                    fzc = fzp[j]
                    dfz = (fzc - ty_fz0[i, b]) / ty_fz0[i, b]
                    coef = ty_cs[i, b] * (1.0 + ty_csls[i, b] * dfz)
                    coef = coef if coef > 0.0 else 0.0
                    Ca = coef * fzc
                    pf = ty_mu[i, b] * (1.0 + ty_fls[i, b] * dfz)
                    pf = pf if pf > 0.0 else 0.0
                    D = pf * fzc
                    sh = ty_shape[i, b]
                    Bc = Ca / (sh * (D if D > 0.0 else 1.0))
                    Bc = Bc if D > 0.0 else 0.0
                    rs[j] = Ca * al  # linear law
                    rt[j] = D
                    xa[j] = Bc * al
                _atan_lanes(xa, ua, L)
                for j in range(L):
                    xa[j] = ty_shape[i, np.uint64(b0 + j)] * ua[j]
                _sin_lanes(xa, ua, L)
                for j in range(L):
                    b = np.uint64(b0 + j)
                    al = va[nc + i, j]
                    fy = rs[j] if ty_lin[i, b] else rt[j] * ua[j]
                    if ty_mf[i, b, 0] > 0.0:  # a property file's Magic Formula (models.tyres, 'tir')
                        fy = _mf_lateral(ty_mf[i, b], al, fzp[j])
                    ze[K + 2 * nc + i, j] = al
                    ze[ir + 2 * nc, j] = fy - C0[i, b] * al
        # outputs at the start of the step
        if keep_y or (acc_on and k >= acc_from):
            if dense_o:
                np.dot(Od, ze, y)
                for o in range(p):
                    if shared_c:
                        c = Oconst[o, 0]
                        for j in range(L):
                            y[o, j] += c
                    else:
                        for j in range(L):
                            y[o, j] += Oconst[o, np.uint64(b0 + j)]
            else:
                for o in range(p):
                    if shared_c:
                        c = Oconst[o, 0]
                        for j in range(L):
                            y[o, j] = c
                    else:
                        for j in range(L):
                            y[o, j] = Oconst[o, np.uint64(b0 + j)]
                _form_block(Or, Oc, Ov, ze, y, b0, L)
            if keep_y:
                for o in range(p):
                    for j in range(L):
                        Y[t, o, np.uint64(b0 + j)] = y[o, j]
            if acc_on and k >= acc_from:
                for w in range(nw):
                    _acc_lanes(w, b0, L, y3, 0, acc_cols, static, s, ss, lift, peak, hist, edges, e0, inv_de,
                               bins)
        # the step
        if dense_m:
            np.dot(Md, ze[:K], xn)
        else:
            xn[:, :] = 0.0
            _form_block(Mr, Mc, Mv, ze, xn, b0, L)
        for i in range(n):
            for j in range(L):
                ze[i, j] = xn[i, j]
    bad = 0
    for i in range(n):
        for j in range(L):
            x[i, np.uint64(b0 + j)] = ze[i, j]
            if not abs(ze[i, j]) <= limit:
                bad = 1
    return bad


@njit(cache=True, parallel=True, error_model="numpy")
def step_chunk(x, U, k0, T, n_blocks,
               Mr, Mc, Mv, Md, dense_m,
               Vr, Vc, Vv, Ar, Ac, Av,
               sidx, didx, zuidx,
               inv_mr, c0, offset, gap, kbs, fz0, kt, ct,
               has_damper, tab, law_idx, npts, inv_vs, umax, sanitise,
               has_tyre, ty_lin, ty_fz0, ty_mu, ty_fls, ty_cs, ty_csls, ty_shape, ty_mf, C0,
               Or, Oc, Ov, Od, dense_o, Oconst, keep_y, Y,
               acc_on, acc_from, acc_cols, static, s, ss, lift, peak, hist, edges, e0, inv_de,
               limit, status):
    """Advance the batch state ``x`` (n, B) by ``T`` steps from step ``k0``.

    Per step and member: ``z = [x, u, r]`` with the residual forces ``r`` (q) of the
    ``nc`` corners (damper law through its table minus the reference and the law at
    rest, bump stop, tyre lift-off; optionally the tyre lateral force minus its
    linear reference), the outputs ``y = Oconst + O [z, aux]`` (aux = damper velocity,
    tyre load >= 0, slip angle per corner), then ``x <- M z``.

    Parameters (arrays batch last; see :mod:`models.core` for their meaning)
    ----------
    Md, dense_m ; Od, dense_o
        The step matrix and the output map as dense shared matrices, used (through
        BLAS, one small matrix product per block and step) instead of their sparse
        forms when the flag is set.
    U : (steps, m, 1 or B)
    keep_y : bool
        Write the outputs to ``Y`` (T, p, B).
    acc_on : bool
        Feed the ride accumulator from output columns ``acc_cols`` (4, nw): tyre load,
        body acceleration, travel, damper velocity, for steps >= ``acc_from``.
    status : (n_blocks,) int64
        Set to 1 for a block whose state is non-finite or beyond ``limit`` at the end.
    """
    B = x.shape[1]
    for blk in prange(n_blocks):
        status[blk] = _block((blk * B) // n_blocks, ((blk + 1) * B) // n_blocks, x, U, k0, T, n_blocks, Mr, Mc, Mv,
                             Md, dense_m, Vr, Vc, Vv, Ar, Ac, Av, sidx, didx, zuidx, inv_mr, c0, offset, gap, kbs,
                             fz0, kt, ct, has_damper, tab, law_idx, npts, inv_vs, umax, sanitise, has_tyre, ty_lin,
                             ty_fz0, ty_mu, ty_fls, ty_cs, ty_csls, ty_shape, ty_mf, C0, Or, Oc, Ov, Od, dense_o,
                             Oconst, keep_y, Y, acc_on, acc_from, acc_cols, static, s, ss, lift, peak, hist, edges,
                             e0, inv_de, limit)
