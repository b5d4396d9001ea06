"""BDF for the tethered chain: reduced banded Newton solve, filtered error estimate.

See :class:`BandedBDF`. The step is scipy's (1.17) with the changes listed
there; the helpers ``change_D``, ``solve_bdf_system`` and the constants
come from scipy's own BDF module.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import BDF
from scipy.integrate._ivp.bdf import (
    MAX_FACTOR,
    MIN_FACTOR,
    NEWTON_MAXITER,
    change_D,
    solve_bdf_system,
)
from scipy.integrate._ivp.common import norm
from scipy.linalg.blas import dgbmv
from scipy.linalg.lapack import dgbtrf, dgbtrs

MAX_ORDER = 2  # highest BDF order used: BDF1-2 are A-stable (see BandedBDF)


class BandedBDF(BDF):
    """BDF of order at most 2 with a reduced, banded Newton solve.

    Two changes to :class:`scipy.integrate.BDF`, for a second-order system
    whose state is interleaved per node as ``[x (3), v (3)]``:

    - The Newton matrix ``I - c J``, with ``J = [[0, I], [A, B]]``, is
      solved through its Schur complement on the velocities,
      ``S = I - c B - c^2 A`` (half the size), factorised with LAPACK's
      banded LU (``dgbtrf``/``dgbtrs``): ``S dv = r_v + c A r_x``,
      ``dx = r_x + c dv``. ``A``, ``B`` are block-banded for a chain.
    - The local error estimate (and those of the neighbouring orders that
      choose the next order) is filtered through the Newton matrix,
      ``(I - c J)^-1 err`` (Shampine 1980, SIAM J. Sci. Stat. Comput. 1,
      103-118; the same device Radau uses, Hairer & Wanner 1996, IV.8).
      Unfiltered, the estimate sees the tether's stiff, nearly undamped
      axial ringing: on the reference gust at 100 segments the run needed
      470 or 150,000 right-hand sides depending on a 2 % change of
      ``max_step``; filtered, 560-610 for the same changes.
    - The order is capped (``max_order``, default 2). The tether's axial
      modes are nearly undamped, so their eigenvalues sit next to the
      imaginary axis, where BDF3-5 are unstable (they are only
      A(alpha)-stable, alpha = 86, 73, 52 deg; Hairer & Wanner 1996,
      *Solving ODEs II*, table V.2.3). At orders 4-5 the step size
      collapsed to ~1e-3 s on the reference design as those modes grew;
      capped at 2 (A-stable) the cost grows smoothly as tolerances tighten.

    Parameters beyond :class:`scipy.integrate.BDF`'s: ``max_order``.
    """

    def __init__(self, fun, t0, y0, t_bound, max_order=MAX_ORDER, **options):
        super().__init__(fun, t0, y0, t_bound, **options)
        self.max_order = max_order
        self._schur_cache = {}
        self.solve_lu = _schur_solve

    def _newton_factor(self, c, jac):
        """LU of ``I - c J`` from the Jacobian directly (no sparse ``I - c J`` is formed)."""
        self.nlu += 1
        return _schur_factor(jac, c, self._schur_cache)

    def _step_impl(self):
        # scipy 1.17 BDF._step_impl (BSD-3-Clause, (c) the SciPy developers) with
        # the error estimates filtered through the Newton matrix and the order capped.
        t = self.t
        D = self.D

        max_step = self.max_step
        min_step = 10 * np.abs(np.nextafter(t, self.direction * np.inf) - t)
        if self.h_abs > max_step:
            h_abs = max_step
            change_D(D, self.order, max_step / self.h_abs)
            self.n_equal_steps = 0
        elif self.h_abs < min_step:
            h_abs = min_step
            change_D(D, self.order, min_step / self.h_abs)
            self.n_equal_steps = 0
        else:
            h_abs = self.h_abs

        atol, rtol, order = self.atol, self.rtol, self.order
        alpha, gamma, error_const = self.alpha, self.gamma, self.error_const
        J = self.J
        LU = self.LU
        current_jac = self.jac is None

        step_accepted = False
        while not step_accepted:
            if h_abs < min_step:
                return False, self.TOO_SMALL_STEP
            h = h_abs * self.direction
            t_new = t + h
            if self.direction * (t_new - self.t_bound) > 0:
                t_new = self.t_bound
                change_D(D, order, np.abs(t_new - t) / h_abs)
                self.n_equal_steps = 0
                LU = None
            h = t_new - t
            h_abs = np.abs(h)

            y_predict = np.sum(D[: order + 1], axis=0)
            scale = atol + rtol * np.abs(y_predict)
            psi = gamma[1 : order + 1] @ D[1 : order + 1] / alpha[order]  # (avoids a strided gemv)

            converged = False
            c = h / alpha[order]
            while not converged:
                if LU is None:
                    LU = self._newton_factor(c, J)
                converged, n_iter, y_new, d = solve_bdf_system(
                    self.fun, t_new, y_predict, c, psi, LU, self.solve_lu, scale, self.newton_tol
                )
                if not converged:
                    if current_jac:
                        break
                    J = self.jac(t_new, y_predict)
                    LU = None
                    current_jac = True

            if not converged:
                factor = 0.5
                h_abs *= factor
                change_D(D, order, factor)
                self.n_equal_steps = 0
                LU = None
                continue

            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            scale = atol + rtol * np.abs(y_new)
            error = self.solve_lu(LU, error_const[order] * d)  # filtered
            error_norm = norm(error / scale)

            if error_norm > 1:
                factor = max(MIN_FACTOR, safety * error_norm ** (-1 / (order + 1)))
                h_abs *= factor
                change_D(D, order, factor)
                self.n_equal_steps = 0
            else:
                step_accepted = True

        self.n_equal_steps += 1
        self.t = t_new
        self.y = y_new
        self.h_abs = h_abs
        self.J = J
        self.LU = LU

        D[order + 2] = d - D[order + 1]
        D[order + 1] = d
        for i in reversed(range(order + 1)):
            D[i] += D[i + 1]

        if self.n_equal_steps < order + 1:
            return True, None

        if order > 1:
            error_m = self.solve_lu(LU, error_const[order - 1] * D[order])
            error_m_norm = norm(error_m / scale)
        else:
            error_m_norm = np.inf
        if order < self.max_order:
            error_p = self.solve_lu(LU, error_const[order + 1] * D[order + 2])
            error_p_norm = norm(error_p / scale)
        else:
            error_p_norm = np.inf

        error_norms = np.array([error_m_norm, error_norm, error_p_norm])
        with np.errstate(divide="ignore"):
            factors = error_norms ** (-1 / np.arange(order, order + 3))

        order += np.argmax(factors) - 1
        self.order = order
        factor = min(MAX_FACTOR, safety * np.max(factors))
        self.h_abs *= factor
        change_D(D, order, factor)
        self.n_equal_steps = 0
        self.LU = None
        return True, None


class _SchurMap:
    """Where each stored entry of the Jacobian goes in the Schur complement's band.

    Built once per sparsity structure of ``J`` (fixed for a chain). The
    bands are held in LAPACK's storage, column-major, so that ``dgbtrf``
    and ``dgbmv`` take them without a copy: ``band[ku + i - j, j]`` at flat
    index ``(ku + i - j) + j * rows``.
    """

    def __init__(self, jac):
        coo = jac.tocoo()
        node_r, k_r = np.divmod(coo.row, 6)
        node_c, k_c = np.divmod(coo.col, 6)
        accel = np.flatnonzero(k_r >= 3)  # acceleration rows; position rows are [0, I]
        i = 3 * node_r[accel] + (k_r[accel] - 3)
        j = 3 * node_c[accel] + (k_c[accel] % 3)
        self.kl = kl = int(max(np.max(i - j), 0))
        self.ku = ku = int(max(np.max(j - i), 0))
        self.size = 3 * (jac.shape[0] // 6)
        on_velocity = k_c[accel] >= 3
        self.velocity_entries = accel[on_velocity]  # B = d(acceleration)/dv
        self.position_entries = accel[~on_velocity]  # A = d(acceleration)/dx
        # S = I - c B - c^2 A in the (2 kl + ku + 1, size) band dgbtrf wants,
        # L = -c A in a plain (kl + ku + 1, size) band
        self.s_rows, self.l_rows = 2 * kl + ku + 1, kl + ku + 1
        s_flat = (kl + ku + i - j) + j * self.s_rows
        self.s_velocity = s_flat[on_velocity]
        self.s_position = s_flat[~on_velocity]
        self.l_position = ((ku + i - j) + j * self.l_rows)[~on_velocity]
        for name in ("s_velocity", "s_position", "l_position"):
            index = getattr(self, name)
            if np.unique(index).size != index.size:
                raise ValueError("the Jacobian has duplicate entries: call sum_duplicates()")
        self.key = (jac.indptr.tobytes(), jac.indices.tobytes())

    def band(self, rows, index, values):
        """A column-major band (rows, size) with ``values`` at the flat ``index``."""
        flat = np.zeros(rows * self.size)
        flat[index] = values
        return flat.reshape(self.size, rows).T

    def bands(self, jac):
        """``A`` and ``B`` of ``J`` in the layout of ``S``, and ``A`` in that of ``L``."""
        data = jac.data
        a_s = self.band(self.s_rows, self.s_position, data[self.position_entries])
        b_s = self.band(self.s_rows, self.s_velocity, data[self.velocity_entries])
        a_l = self.band(self.l_rows, self.l_position, data[self.position_entries])
        return a_s, b_s, a_l


def _schur_factor(jac, c, cache):
    """Factor the Newton matrix ``I - c J`` of an interleaved second-order system.

    With ``J = [[0, I], [A, B]]`` the Schur complement on the velocities is
    ``S = I - c B - c^2 A``; ``L = -c A`` is kept for the back substitution.
    ``A`` and ``B`` are laid out as bands once per Jacobian (``cache``):
    BDF refactors for every new step size, with the same ``J`` (which is
    never modified in place).
    """
    key = (jac.indptr.tobytes(), jac.indices.tobytes())
    m = cache.get("map")
    if m is None or m.key != key:
        m = cache["map"] = _SchurMap(jac)
    if cache.get("jac") is not jac or cache.get("data") is not jac.data:
        cache["jac"], cache["data"] = jac, jac.data
        cache["bands"] = m.bands(jac)
    a_s, b_s, a_l = cache["bands"]
    s_band = np.asfortranarray((-c * c) * a_s)
    s_band -= c * b_s
    s_band[m.kl + m.ku] += 1.0  # the identity on the diagonal
    l_band = (-c) * a_l
    factor, pivots, info = dgbtrf(s_band, m.kl, m.ku, overwrite_ab=1)
    if info < 0:
        raise ValueError(f"dgbtrf: illegal argument {-info}")
    return factor, pivots, l_band, m.kl, m.ku, c


def _band_matvec(band, kl, ku, x):
    """``A @ x`` for ``A`` in LAPACK band storage, ``band[ku + i - j, j] = A[i, j]``."""
    n = x.size
    y = np.zeros(n)
    for row in range(kl + ku + 1):
        offset = row - ku  # i - j
        if offset >= 0:
            y[offset:] += band[row, : n - offset] * x[: n - offset]
        else:
            y[:offset] += band[row, -offset:] * x[-offset:]
    return y


def _schur_solve(factors, b):
    """Solve ``(I - c J) y = b`` with the factors of :func:`_schur_factor`.

    ``S dv = r_v - L r_x`` (``dgbmv``, then ``dgbtrs``), ``dx = r_x + c dv``.
    """
    factor, pivots, l_band, kl, ku, c = factors
    b6 = b.reshape(-1, 6)
    r_x = b6[:, :3].ravel()
    n = r_x.size
    if n > kl + ku:
        rhs = dgbmv(n, n, kl, ku, -1.0, l_band, r_x, beta=1.0, y=b6[:, 3:].ravel(), overwrite_y=1)
    else:  # scipy's dgbmv wrapper wants at least kl + ku + 1 rows
        rhs = b6[:, 3:].ravel() - _band_matvec(l_band, kl, ku, r_x)
    dv, _ = dgbtrs(factor, kl, ku, rhs, pivots, overwrite_b=1)
    out = np.empty_like(b6)
    dv3 = dv.reshape(-1, 3)
    out[:, 3:] = dv3
    np.multiply(dv3, c, out=out[:, :3])
    out[:, :3] += r_x.reshape(-1, 3)
    return out.ravel()
