r"""Compiled (numba) kernels of the Cosserat-rod statics: the rod ODE, RK4, and the shooting solve.

Model (Rucker & Webster 2011, the "CR" model of Rao et al. 2021). Reference arc length
:math:`s`; state :math:`p, R` (base frame), strains :math:`v = R^\top p'` (shear/extension),
:math:`u` with :math:`R' = R\hat u`. Linear elastic rod:
:math:`n_{rod} = R K_{se}(v - e_3)`, :math:`m_{rod} = R K_{bt} u`. Tendon :math:`i` runs at
the body-frame offset :math:`r_i` with local tension :math:`\tau_i(s)`; its direction is
:math:`t_i = R q_i/|q_i|`, :math:`q_i = v + u\times r_i`.

Instead of Rucker's derivative form (which integrates :math:`u, v` and needs 6 shooting
unknowns) we integrate the wrench of *rod and tendons together*,
:math:`n = n_{rod} + \sum_i \tau_i t_i`, :math:`m = m_{rod} + \sum_i R r_i \times \tau_i t_i`.
Tendon tension, its termination at a disk and friction between tendon and disks are internal to
that system, so

.. math:: n' = -f, \qquad m' = -p' \times n

with only the external distributed force :math:`f` (weights), and :math:`n, m` are continuous
at tendon terminations. :math:`n(s)` is known in closed form (tip force plus the weights distal
of :math:`s`); the unknown is :math:`m(0)` (3 numbers) and the boundary condition is
:math:`m(L) = l_{tip}`. At every RK4 stage the strains come from the algebraic equations

.. math:: K_{se}(v-e_3) + \sum_i \tau_i \frac{q_i}{|q_i|} = R^\top n, \qquad
          K_{bt}u + \sum_i \tau_i\, r_i \times \frac{q_i}{|q_i|} = R^\top m,

solved by Newton from the previous stage's strains (1-2 iterations). Tendon path lengths
:math:`\ell_i' = |q_i|` are integrated alongside (the cable displacements).

Shooting: unknowns ``x = [m(0), (tensions)]``; Newton with a finite-difference Jacobian that is
kept between calls and Broyden-updated (warm start: a slowly moving robot needs 1-3 rod
integrations per step). In displacement mode the motor tensions are unknowns too, with the
residual :math:`\tau_i - k_i[\ell_i - \ell_{0,i} - y_i + e_{pre,i}]_+` (slack cables carry
nothing; the kink of :math:`[\cdot]_+` is rounded over 1e-5 mm, :func:`_softplus`, or Newton
stalls whenever a cable goes slack). Steps are damped on the scaled sum of squares of the
residual; a load the solve cannot reach at once is walked to by load continuation
(:class:`~fuzzydsl.sim.cosserat.RodSolver`).

Friction: the local tension is :math:`\tau_i(s) = \tau_{0,i} e^{-\mu\sigma_i\psi(s)}` with
the wrap angle :math:`\psi' = |(u_x, u_y)|` integrated as one more state, so the capstan
law uses the wrap of the shape being solved (the continuous limit of a step at every disk;
the disks are closely spaced).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Every kernel is compiled with error_model="numpy": a division by zero gives inf/nan, which
# the finiteness checks turn into a failed integration (reported as not converged), never a
# ZeroDivisionError out of the solver.

#: Newton on the stage strains (dimensionless v, u in 1/mm) stops when the update is below
#: this; the error left is then of its square (quadratic convergence), ~1e-12.
STRAIN_TOL = 1e-6
STRAIN_MAX_IT = 30
#: Width over which the cable law ``T = k [stretch]_+`` is rounded (see :func:`_softplus`).
SLACK_SMOOTHING_MM = 1e-5
#: Backtracking of a shooting step: at most this many halvings (a step of 2^-16).
LINE_SEARCH_HALVINGS = 16


@njit(cache=True, error_model="numpy")
def _solve6(a: np.ndarray, b: np.ndarray) -> bool:
    """Gaussian elimination with partial pivoting, in place; the solution overwrites ``b``."""
    n = b.shape[0]
    for c in range(n):
        piv = c
        big = abs(a[c, c])
        for r in range(c + 1, n):
            if abs(a[r, c]) > big:
                big = abs(a[r, c])
                piv = r
        if big == 0.0 or not np.isfinite(big):
            return False
        if piv != c:
            for k in range(n):
                tmp = a[c, k]
                a[c, k] = a[piv, k]
                a[piv, k] = tmp
            tmp = b[c]
            b[c] = b[piv]
            b[piv] = tmp
        inv = 1.0 / a[c, c]
        for r in range(c + 1, n):
            f = a[r, c] * inv
            if f != 0.0:
                for k in range(c, n):
                    a[r, k] -= f * a[c, k]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for k in range(c + 1, n):
            acc -= a[c, k] * b[k]
        b[c] = acc / a[c, c]
    return True


@njit(cache=True, error_model="numpy")
def _strains(nb: np.ndarray, mb: np.ndarray, kse: np.ndarray, kbt: np.ndarray,
             tau: np.ndarray, r: np.ndarray, vu: np.ndarray) -> bool:
    """Solve the stage equations for ``vu = [v, u]`` (in place, starting from its value)."""
    nt = tau.shape[0]
    a = np.empty((6, 6))
    f = np.empty(6)
    am = np.empty((3, 3))
    ar = np.empty((3, 3))
    ra = np.empty((3, 3))
    rh = np.zeros((3, 3))
    for _ in range(STRAIN_MAX_IT):
        v0, v1, v2, u0, u1, u2 = vu[0], vu[1], vu[2], vu[3], vu[4], vu[5]
        a[:, :] = 0.0
        f[0] = kse[0] * v0 - nb[0]
        f[1] = kse[1] * v1 - nb[1]
        f[2] = kse[2] * (v2 - 1.0) - nb[2]
        f[3] = kbt[0] * u0 - mb[0]
        f[4] = kbt[1] * u1 - mb[1]
        f[5] = kbt[2] * u2 - mb[2]
        for k in range(3):
            a[k, k] = kse[k]
            a[3 + k, 3 + k] = kbt[k]
        for i in range(nt):
            ti = tau[i]
            if ti == 0.0:
                continue
            rx, ry, rz = r[i, 0], r[i, 1], r[i, 2]
            # q = v + u x r
            q0 = v0 + u1 * rz - u2 * ry
            q1 = v1 + u2 * rx - u0 * rz
            q2 = v2 + u0 * ry - u1 * rx
            nq = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
            t0, t1, t2 = q0 / nq, q1 / nq, q2 / nq
            f[0] += ti * t0
            f[1] += ti * t1
            f[2] += ti * t2
            f[3] += ti * (ry * t2 - rz * t1)
            f[4] += ti * (rz * t0 - rx * t2)
            f[5] += ti * (rx * t1 - ry * t0)
            # A = tau (I - t t^T) / |q| = dF1/dv; dq/du = -rhat: blocks A, -A rhat,
            # rhat A, -rhat A rhat (written out: numba's @ on 3x3 goes through BLAS)
            c = ti / nq
            for p in range(3):
                tp = t0 if p == 0 else (t1 if p == 1 else t2)
                for q in range(3):
                    tq = t0 if q == 0 else (t1 if q == 1 else t2)
                    am[p, q] = c * ((1.0 if p == q else 0.0) - tp * tq)
            rh[0, 1] = -rz
            rh[0, 2] = ry
            rh[1, 0] = rz
            rh[1, 2] = -rx
            rh[2, 0] = -ry
            rh[2, 1] = rx
            for p in range(3):
                for q in range(3):
                    acc_ar = 0.0
                    acc_ra = 0.0
                    for z in range(3):
                        acc_ar += am[p, z] * rh[z, q]
                        acc_ra += rh[p, z] * am[z, q]
                    ar[p, q] = acc_ar
                    ra[p, q] = acc_ra
            for p in range(3):
                for q in range(3):
                    acc = 0.0
                    for z in range(3):
                        acc += ra[p, z] * rh[z, q]
                    a[p, q] += am[p, q]
                    a[p, 3 + q] -= ar[p, q]
                    a[3 + p, q] += ra[p, q]
                    a[3 + p, 3 + q] -= acc
        for k in range(6):
            f[k] = -f[k]
        if not _solve6(a, f):
            return False
        big = 0.0
        for k in range(6):
            vu[k] += f[k]
            big = max(big, abs(f[k]))
        if not np.isfinite(big):
            return False
        # quadratic convergence: after an update of size d the error left is ~d^2
        if big < STRAIN_TOL:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _deriv(y: np.ndarray, n: np.ndarray, kse: np.ndarray, kbt: np.ndarray, tau: np.ndarray,
           act: np.ndarray, r: np.ndarray, vu: np.ndarray, dy: np.ndarray) -> bool:
    """``dy/ds`` of ``y = [p(3), R(9, rows), m(3), ell(nt), psi]`` (vu updated in place)."""
    nt = tau.shape[0]
    nb = np.empty(3)
    mb = np.empty(3)
    for c in range(3):  # R^T n, R^T m (R stored by rows)
        nb[c] = y[3 + c] * n[0] + y[6 + c] * n[1] + y[9 + c] * n[2]
        mb[c] = y[3 + c] * y[12] + y[6 + c] * y[13] + y[9 + c] * y[14]
    if not _strains(nb, mb, kse, kbt, tau, r, vu):
        return False
    v = vu[0:3]
    u = vu[3:6]
    for c in range(3):
        row = 3 + 3 * c
        # p' = R v; R' = R uhat, row c: (R_c x)... uhat columns: (0,u2,-u1),(-u2,0,u0),(u1,-u0,0)
        dy[c] = y[row] * v[0] + y[row + 1] * v[1] + y[row + 2] * v[2]
        dy[row] = y[row + 1] * u[2] - y[row + 2] * u[1]
        dy[row + 1] = -y[row] * u[2] + y[row + 2] * u[0]
        dy[row + 2] = y[row] * u[1] - y[row + 1] * u[0]
    pd0, pd1, pd2 = dy[0], dy[1], dy[2]
    dy[12] = -(pd1 * n[2] - pd2 * n[1])
    dy[13] = -(pd2 * n[0] - pd0 * n[2])
    dy[14] = -(pd0 * n[1] - pd1 * n[0])
    for i in range(nt):
        if act[i] != 0.0:
            q0 = v[0] + u[1] * r[i, 2] - u[2] * r[i, 1]
            q1 = v[1] + u[2] * r[i, 0] - u[0] * r[i, 2]
            q2 = v[2] + u[0] * r[i, 1] - u[1] * r[i, 0]
            dy[15 + i] = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
        else:
            dy[15 + i] = 0.0
    # wrap angle of the cables: the backbone's bending (torsion turns them about the axis
    # without wrapping them on the disks)
    dy[15 + nt] = np.sqrt(u[0] * u[0] + u[1] * u[1])
    return True


@njit(cache=True, error_model="numpy")
def integrate(m0: np.ndarray, h: np.ndarray, kse: np.ndarray, kbt: np.ndarray,
              nstart: np.ndarray, w: np.ndarray, tau0: np.ndarray, musig: np.ndarray,
              act: np.ndarray, r: np.ndarray, vu: np.ndarray, rec: np.ndarray,
              record: bool, jump_at: np.ndarray, dn_out: np.ndarray) -> bool:
    """RK4 from the base (p = 0, R = I, m = ``m0``) over the steps ``h``. ``tau0`` ``(nt)``
    the tensions entering the rod at its base; along the rod tendon ``i`` carries
    ``tau0_i exp(-musig_i psi(s))`` (capstan friction, ``musig = mu sigma``), ``psi`` the
    bending angle accumulated from the base, integrated with the state (so the wrap angle is
    that of the shape being solved). ``act`` ``(S, nt)`` 1 where the tendon is present,
    ``nstart`` ``(S, 3)`` the force just after each step's start, ``w`` ``(S, 3)`` distributed
    force per length. ``vu`` (6) is the strain guess in and the tip strains out. ``rec``
    ``(S+1, 15+nt+7)`` receives the state ``[p, R, m, ell]``, the strains and ``psi`` at each
    node; with ``record`` the strains are re-solved at the node itself (else they are the
    last RK stage's, within O(h) of it). ``jump_at`` ``(S+1,)``: at a node with
    ``jump_at >= 0`` the rod-jump termination (:func:`_rod_jump`) applies, its force jump goes
    to ``dn_out[jump_at]`` and ``rec`` keeps the proximal side's moment and strains."""
    ns = h.shape[0]
    nt = r.shape[0]
    dim = 16 + nt
    y = np.zeros(dim)
    y[3] = 1.0
    y[7] = 1.0
    y[11] = 1.0
    y[12:15] = m0
    k1 = np.empty(dim)
    k2 = np.empty(dim)
    k3 = np.empty(dim)
    k4 = np.empty(dim)
    yt = np.empty(dim)
    n = np.empty(3)
    tj = np.empty(nt)
    e = 15 + nt          # ell ends, psi is y[e]; rec: state, strains, psi
    rec[0, :e] = y[:e]
    rec[0, e + 6] = 0.0
    for j in range(ns):
        hj = h[j]
        aj = act[j]
        n[:] = nstart[j]
        _tensions(tau0, musig, y[e], aj, tj)
        if not _deriv(y, n, kse[j], kbt[j], tj, aj, r, vu, k1):
            return False
        if j == 0:
            rec[0, e:e + 6] = vu
        n[:] = nstart[j] - 0.5 * hj * w[j]
        yt[:] = y + 0.5 * hj * k1
        _tensions(tau0, musig, yt[e], aj, tj)
        if not _deriv(yt, n, kse[j], kbt[j], tj, aj, r, vu, k2):
            return False
        yt[:] = y + 0.5 * hj * k2
        _tensions(tau0, musig, yt[e], aj, tj)
        if not _deriv(yt, n, kse[j], kbt[j], tj, aj, r, vu, k3):
            return False
        n[:] = nstart[j] - hj * w[j]
        yt[:] = y + hj * k3
        _tensions(tau0, musig, yt[e], aj, tj)
        if not _deriv(yt, n, kse[j], kbt[j], tj, aj, r, vu, k4):
            return False
        y += hj / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        # strains consistent with the node's state (the last stage's are at y + h k3)
        kj = jump_at[j + 1]
        if record or kj >= 0:
            _tensions(tau0, musig, y[e], aj, tj)
            if not _deriv(y, n, kse[j], kbt[j], tj, aj, r, vu, yt):
                return False
        rec[j + 1, :e] = y[:e]
        rec[j + 1, e:e + 6] = vu
        rec[j + 1, e + 6] = y[e]
        if kj >= 0:
            _rod_jump(y, vu, kse[j], kbt[j], tj, aj, act[j + 1], r, dn_out[kj])
    if not np.all(np.isfinite(y)):
        return False
    return True


@njit(cache=True, error_model="numpy")
def _rod_jump(y: np.ndarray, vu: np.ndarray, kse: np.ndarray, kbt: np.ndarray,
              tau: np.ndarray, act: np.ndarray, act_next: np.ndarray, r: np.ndarray,
              dn: np.ndarray) -> None:
    """The termination of Rucker & Webster / TDCR-Modeling's CR model at a node where some
    tendons end and others pass: the *rod's* strains jump by the ending tendons' point wrench
    alone (``v+ = v + Kse^-1 sum tau t``, ``u+ = u + Kbt^-1 sum tau r x t``, body frame),
    which leaves the passing tendons with a kink whose force that model does not apply to the
    rod. In our total-wrench state that is a jump of ``n`` and ``m`` by the passing tendons'
    ``sum tau (t+ - t-)`` (and its moment): ``m`` (in ``y``) and the strains ``vu`` are
    updated in place, the force jump (base frame) goes to ``dn`` (a shooting unknown, the
    closed-form ``n`` cannot know it). ``vu`` holds the node's proximal strains on entry."""
    nt = tau.shape[0]
    fv = np.zeros(3)
    fu = np.zeros(3)
    for i in range(nt):
        if act[i] != 0.0 and act_next[i] == 0.0 and tau[i] != 0.0:
            q0 = vu[0] + vu[4] * r[i, 2] - vu[5] * r[i, 1]
            q1 = vu[1] + vu[5] * r[i, 0] - vu[3] * r[i, 2]
            q2 = vu[2] + vu[3] * r[i, 1] - vu[4] * r[i, 0]
            c = tau[i] / np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
            fv[0] += c * q0
            fv[1] += c * q1
            fv[2] += c * q2
            fu[0] += c * (r[i, 1] * q2 - r[i, 2] * q1)
            fu[1] += c * (r[i, 2] * q0 - r[i, 0] * q2)
            fu[2] += c * (r[i, 0] * q1 - r[i, 1] * q0)
    new = np.empty(6)
    for k in range(3):
        new[k] = vu[k] + fv[k] / kse[k]
        new[3 + k] = vu[3 + k] + fu[k] / kbt[k]
    dnb = np.zeros(3)
    dmb = np.zeros(3)
    for i in range(nt):
        if act_next[i] != 0.0 and tau[i] != 0.0:
            dt = np.empty(3)
            for side in range(2):
                w = vu if side == 0 else new
                q0 = w[0] + w[4] * r[i, 2] - w[5] * r[i, 1]
                q1 = w[1] + w[5] * r[i, 0] - w[3] * r[i, 2]
                q2 = w[2] + w[3] * r[i, 1] - w[4] * r[i, 0]
                nq = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
                sg = -1.0 if side == 0 else 1.0
                if side == 0:
                    dt[0] = sg * q0 / nq
                    dt[1] = sg * q1 / nq
                    dt[2] = sg * q2 / nq
                else:
                    dt[0] += q0 / nq
                    dt[1] += q1 / nq
                    dt[2] += q2 / nq
            for k in range(3):
                dnb[k] += tau[i] * dt[k]
            dmb[0] += tau[i] * (r[i, 1] * dt[2] - r[i, 2] * dt[1])
            dmb[1] += tau[i] * (r[i, 2] * dt[0] - r[i, 0] * dt[2])
            dmb[2] += tau[i] * (r[i, 0] * dt[1] - r[i, 1] * dt[0])
    for c in range(3):  # to the base frame (R stored by rows)
        row = 3 + 3 * c
        dn[c] = y[row] * dnb[0] + y[row + 1] * dnb[1] + y[row + 2] * dnb[2]
        y[12 + c] += y[row] * dmb[0] + y[row + 1] * dmb[1] + y[row + 2] * dmb[2]
    vu[:] = new


@njit(cache=True, error_model="numpy")
def _tensions(tau0: np.ndarray, musig: np.ndarray, psi: float, act: np.ndarray,
              out: np.ndarray) -> None:
    """Local tensions at wrap angle ``psi`` (capstan: ``tau0 exp(-mu sigma psi)``)."""
    for i in range(tau0.shape[0]):
        if act[i] == 0.0 or tau0[i] == 0.0:
            out[i] = 0.0
        elif musig[i] == 0.0:
            out[i] = tau0[i]
        else:
            out[i] = tau0[i] * np.exp(-musig[i] * psi)


@njit(cache=True, error_model="numpy")
def _loads(h: np.ndarray, w: np.ndarray, fpt: np.ndarray, ftip: np.ndarray,
           nstart: np.ndarray) -> None:
    """``nstart[j]`` = tip force + every weight distal of the start of step ``j``."""
    ns = h.shape[0]
    acc = ftip + fpt[ns]
    for j in range(ns - 1, -1, -1):
        acc = acc + w[j] * h[j]
        nstart[j] = acc
        acc = acc + fpt[j]


@njit(cache=True, error_model="numpy")
def _softplus(e: float) -> float:
    """``max(e, 0)`` rounded over :data:`SLACK_SMOOTHING_MM`: a cable's stretch that carries
    tension. The kink of the exact law stalls Newton when a cable goes slack; rounded it
    leaves a slack cable ``k * 0.69 * SLACK_SMOOTHING_MM`` at zero stretch, ~1e-4 N."""
    z = e / SLACK_SMOOTHING_MM
    if z > 30.0:
        return e
    return SLACK_SMOOTHING_MM * np.log1p(np.exp(z))


@njit(cache=True, error_model="numpy")
def _residual(x: np.ndarray, mode_disp: bool, h: np.ndarray, kse: np.ndarray,
              kbt: np.ndarray, nstart: np.ndarray, w: np.ndarray, tau_motor: np.ndarray,
              musig: np.ndarray, route: np.ndarray, act: np.ndarray, r: np.ndarray,
              ltip: np.ndarray,
              k: np.ndarray, stretch0: np.ndarray, ell0: np.ndarray, vu: np.ndarray,
              rec: np.ndarray, record: bool, out: np.ndarray, jump_at: np.ndarray,
              jump_nodes: np.ndarray) -> bool:
    """Boundary residual of the unknowns ``x`` (see the module docstring)."""
    nt = r.shape[0]
    tm = tau_motor.copy()
    if mode_disp:   # (negative only on the way: the solution is k softplus(.) > 0)
        for i in range(nt):
            tm[i] = x[3 + i]
    nj = jump_nodes.shape[0]
    off = 3 + nt if mode_disp else 3
    nst = nstart
    dn = np.zeros((nj, 3))
    if nj > 0:
        # the force proximal of a rod-jump node lacks that node's jump (a guess: unknowns)
        nst = nstart.copy()
        for q in range(nj):
            for j in range(jump_nodes[q]):
                for c in range(3):
                    nst[j, c] -= x[off + 3 * q + c]
    ok = integrate(x[0:3], h, kse, kbt, nst, w, tm * route, musig, act, r, vu, rec, record,
                   jump_at, dn)
    if not ok:
        return False
    for q in range(nj):
        for c in range(3):
            out[off + 3 * q + c] = x[off + 3 * q + c] - dn[q, c]
    last = rec[-1]
    out[0:3] = last[12:15] - ltip
    if mode_disp:
        for i in range(nt):
            e = last[15 + i] - ell0[i] + stretch0[i]
            out[3 + i] = x[3 + i] / k[i] - _softplus(e)
    return True


@njit(cache=True, error_model="numpy")
def solve_one(x: np.ndarray, jac: np.ndarray, jac_ok: bool, mode_disp: bool,
              h: np.ndarray, kse: np.ndarray, kbt: np.ndarray, w: np.ndarray,
              fpt: np.ndarray, ftip: np.ndarray, ltip: np.ndarray, tau_motor: np.ndarray,
              musig: np.ndarray, route: np.ndarray,
              act: np.ndarray, r: np.ndarray, k: np.ndarray,
              stretch0: np.ndarray, ell0: np.ndarray, scale: np.ndarray, tol: np.ndarray,
              max_iter: int, vu: np.ndarray, rec: np.ndarray,
              consistent: bool, jump_at: np.ndarray,
              jump_nodes: np.ndarray) -> tuple[int, int, float]:
    """Newton/Broyden shooting for one robot; ``x``, ``jac``, ``vu`` are updated in place
    (the warm start of the next call) and ``rec`` holds the solution's nodes (node strains
    re-solved exactly when ``consistent``). ``jump_at`` / ``jump_nodes``: the rod-jump
    terminations (:func:`_rod_jump`; ``jump_nodes`` their node indices, empty for none), whose
    force jumps are the last ``3 len(jump_nodes)`` unknowns.
    Returns (status: 0 converged / 1 not converged / 2 integration failed, rod integrations,
    scaled residual norm)."""
    nx = x.shape[0]
    nstart = np.empty((h.shape[0], 3))
    _loads(h, w, fpt, ftip, nstart)
    f = np.empty(nx)
    fn = np.empty(nx)
    ft = np.empty(nx)
    xt = np.empty(nx)
    vu_base = vu.copy()
    evals = 0
    vu[:] = vu_base
    if not _residual(x, mode_disp, h, kse, kbt, nstart, w, tau_motor, musig, route, act, r,
                     ltip, k, stretch0, ell0, vu, rec, False, f, jump_at,
                         jump_nodes):
        jac_ok = False
        # restart from the unloaded guess
        x[0:3] = 0.0
        vu[:] = 0.0
        vu[2] = 1.0
        vu_base[:] = vu
        if not _residual(x, mode_disp, h, kse, kbt, nstart, w, tau_motor, musig, route, act, r,
                         ltip, k, stretch0, ell0, vu, rec, False, f, jump_at,
                         jump_nodes):
            return 2, 2, np.inf
        evals += 1
    evals += 1
    status = 1
    fnorm = np.inf
    for _ in range(max_iter):
        fnorm = 0.0
        for i in range(nx):
            fnorm = max(fnorm, abs(f[i]) / tol[i])
        if fnorm <= 1.0:
            status = 0
            break
        fresh = False
        if not jac_ok:
            fresh = True
            # forward differences, one rod integration per unknown
            for c in range(nx):
                xt[:] = x
                dx = 1e-6 * max(abs(x[c]), scale[c])
                xt[c] += dx
                vu[:] = vu_base
                if not _residual(xt, mode_disp, h, kse, kbt, nstart, w, tau_motor, musig,
                                 route, act, r, ltip, k, stretch0, ell0, vu, rec, False, ft,
                                 jump_at, jump_nodes):
                    return 2, evals, np.inf
                evals += 1
                for i in range(nx):
                    jac[i, c] = (ft[i] - f[i]) / dx
            jac_ok = True
        a = jac.copy()
        step = -f.copy()
        if not _solve6(a, step):
            jac_ok = False
            continue
        # damped step: halve until the scaled sum of squares decreases (the Newton direction
        # is a descent direction of it; the max norm, the convergence test, need not drop)
        merit = 0.0
        for i in range(nx):
            merit += (f[i] / tol[i]) ** 2
        lam = 1.0
        accepted = False
        for _ in range(LINE_SEARCH_HALVINGS):
            xt[:] = x + lam * step
            vu[:] = vu_base
            good = _residual(xt, mode_disp, h, kse, kbt, nstart, w, tau_motor, musig, route,
                             act, r, ltip, k, stretch0, ell0, vu, rec, False, fn, jump_at,
                             jump_nodes)
            evals += 1
            if good:
                nn = 0.0
                mm = 0.0
                for i in range(nx):
                    nn = max(nn, abs(fn[i]) / tol[i])
                    mm += (fn[i] / tol[i]) ** 2
                if mm < (1.0 - 1e-4 * lam) * merit or nn <= 1.0:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            if not fresh:
                jac_ok = False   # stale Jacobian: rebuild it and try again
                continue
            return 1, evals, fnorm
        # Broyden update of the Jacobian with the step taken
        s = lam * step
        ss = 0.0
        for i in range(nx):
            ss += s[i] * s[i]
        if ss > 0.0:
            js = jac @ s
            for i in range(nx):
                d = (fn[i] - f[i] - js[i]) / ss
                for c in range(nx):
                    jac[i, c] += d * s[c]
        x[:] = xt
        f[:] = fn
    # ``rec`` holds the last evaluation, which is the accepted solution; a final pass only
    # when the node strains must be exactly consistent (statics output, residual checks)
    if consistent and status == 0:
        vu[:] = vu_base
        if not _residual(x, mode_disp, h, kse, kbt, nstart, w, tau_motor, musig, route, act, r,
                         ltip, k, stretch0, ell0, vu, rec, True, f, jump_at,
                         jump_nodes):
            return 2, evals, np.inf
        evals += 1
    # the base strains are the next call's guess
    vu[:] = rec[0, 15 + r.shape[0]:21 + r.shape[0]]
    return status, evals, fnorm


@njit(cache=True, error_model="numpy")
def solve_batch(x: np.ndarray, jac: np.ndarray, jac_ok: np.ndarray, x_older: np.ndarray,
                has_older: np.ndarray, h: np.ndarray, kse: np.ndarray, kbt: np.ndarray,
                mpl: np.ndarray, node_mass: np.ndarray, gravity: np.ndarray,
                ftip: np.ndarray, musig: np.ndarray, route: np.ndarray,
              act: np.ndarray, r: np.ndarray,
                k: np.ndarray, stretch0: np.ndarray, ell0: np.ndarray, scale: np.ndarray,
                tol: np.ndarray, max_iter: int, vu: np.ndarray, rec: np.ndarray,
                dead: np.ndarray, status: np.ndarray, evals: np.ndarray) -> None:
    """:func:`solve_one` in displacement mode for ``B`` robots of the same grid (leading axis
    ``b`` on every array; ``musig``/``route`` ``(B, nt)`` the friction inputs of
    :func:`integrate`, ``route = exp(-mu sigma psi_0)`` from the motor to the rod's base),
    with the linear-extrapolation predictor; a robot that fails keeps
    its previous warm start (``status[b] != 0``) for the caller's continuation; robots marked
    ``dead`` are skipped (``status`` 3)."""
    nb = x.shape[0]
    nt = r.shape[1]
    zeros3 = np.zeros(3)
    tau0 = np.zeros(nt)
    no_jump = np.full(h.shape[1] + 1, -1, dtype=np.int64)
    no_nodes = np.zeros(0, dtype=np.int64)
    for b in range(nb):
        if dead[b]:   # diverged before: not solved again
            status[b] = 3
            evals[b] = 0
            continue
        xp = x[b].copy()
        jp = jac[b].copy()
        vp = vu[b].copy()
        if has_older[b]:
            x[b] += xp - x_older[b]
        g = gravity[b]
        ns = h.shape[1]
        w = np.empty((ns, 3))
        for j in range(ns):
            w[j] = mpl[b, j] * g
        fpt = np.empty((ns + 1, 3))
        for j in range(ns + 1):
            fpt[j] = node_mass[b, j] * g
        st, ev, _ = solve_one(x[b], jac[b], jac_ok[b], True, h[b], kse[b], kbt[b], w, fpt,
                              ftip[b], zeros3, tau0, musig[b], route[b], act[b], r[b], k[b],
                              stretch0[b], ell0[b], scale[b], tol[b], max_iter, vu[b], rec[b],
                              False, no_jump, no_nodes)
        status[b] = st
        evals[b] = ev
        if st == 0:
            jac_ok[b] = True
            x_older[b] = xp
            has_older[b] = True
        else:
            x[b] = xp
            jac[b] = jp
            vu[b] = vp
            has_older[b] = False
