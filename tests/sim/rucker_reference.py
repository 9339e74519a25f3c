"""An independent reference for the Cosserat tests: Rucker & Webster's derivative form (the
"CR" model of TDCR-Modeling) — strains ``v, u`` as ODE states with the 6x6 linear system per
point, adaptive ``scipy.integrate.solve_ivp`` (rtol 1e-10), jump conditions where tendons end,
and 6 shooting unknowns (base strains) solved by a damped Newton iteration.

Where tendons end while others pass, ``termination="rod_jump"`` (TDCR-Modeling's CR model:
the rod's strains jump by the ending tendons' wrench alone) or ``"continuous"`` (the wrench
of rod and tendons together is continuous; the new strains are solved with ``fsolve`` at the
junction), the two conventions of ``rod.tendon_termination``.

Shares no code with ``fuzzydsl.sim.cosserat`` (which integrates the combined rod+tendon wrench
with fixed-step RK4 and 3 unknowns). No gravity; tip force/moment in the base frame.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

E3 = np.array([0.0, 0.0, 1.0])


def _hat(x: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def _segment_ode(kse, kbt, r, tau):
    e3 = np.array([0.0, 0.0, 1.0])

    def f(_s, y):
        rot = y[3:12].reshape(3, 3)
        v, u = y[12:15], y[15:18]
        uh = _hat(u)
        a_t = np.zeros((3, 3))
        b_t = np.zeros((3, 3))
        g_t = np.zeros((3, 3))
        h_t = np.zeros((3, 3))
        a_v = np.zeros(3)
        b_v = np.zeros(3)
        for ri, ti in zip(r, tau, strict=True):
            if ti == 0.0:
                continue
            pb = uh @ ri + v
            pbh = _hat(pb)
            ai = -ti / np.linalg.norm(pb) ** 3 * pbh @ pbh
            rh = _hat(ri)
            bi = rh @ ai
            a_t += ai
            b_t += bi
            g_t -= ai @ rh
            h_t -= bi @ rh
            av = ai @ (uh @ pb)
            a_v += av
            b_v += rh @ av
        c = -uh @ kbt @ u - _hat(v) @ kse @ (v - e3) - b_v
        d = -uh @ kse @ (v - e3) - a_v
        mat = np.block([[kse + a_t, g_t], [b_t, kbt + h_t]])
        vu_dot = np.linalg.solve(mat, np.concatenate([d, c]))
        return np.concatenate([rot @ v, (rot @ uh).ravel(), vu_dot])

    return f


def _tendon_wrench(rot, v, u, r, tau):
    force = np.zeros(3)
    moment = np.zeros(3)
    for ri, ti in zip(r, tau, strict=True):
        pd = rot @ (np.cross(u, ri) + v)
        force -= ti * pd / np.linalg.norm(pd)
        moment -= ti * np.cross(rot @ ri, pd) / np.linalg.norm(pd)
    return force, moment


def solve(lengths, kse, kbt, r, end_section, tau, f_tip, l_tip, guess,
          termination="rod_jump", rtol=1e-10):
    """Tip position, tip frame and the boundary residual for tendons ``r`` ``(nt, 3)``
    ending at section ``end_section`` with tensions ``tau``."""
    kse, kbt = np.diag(kse), np.diag(kbt)
    r = np.asarray(r, dtype=float)
    tau = np.asarray(tau, dtype=float)
    end_section = np.asarray(end_section)
    n_sec = len(lengths)

    def shoot(x, full=False):
        y = np.concatenate([np.zeros(3), np.eye(3).ravel(), x])
        for s in range(n_sec):
            act = end_section >= s
            sol = solve_ivp(_segment_ode(kse, kbt, r[act], tau[act]), (0.0, lengths[s]), y,
                            rtol=rtol, atol=1e-12, method="DOP853")
            y = sol.y[:, -1].copy()
            ends = end_section == s
            rot, v, u = y[3:12].reshape(3, 3), y[12:15], y[15:18]
            if s < n_sec - 1 and termination == "continuous":
                nxt = end_section > s
                f_a, l_a = _tendon_wrench(rot, v, u, r[act], tau[act])
                n_tot = rot @ kse @ (v - E3) - f_a
                m_tot = rot @ kbt @ u - l_a

                def junction(vu, rot=rot, nxt=nxt, n_tot=n_tot, m_tot=m_tot):
                    f_p, l_p = _tendon_wrench(rot, vu[:3], vu[3:], r[nxt], tau[nxt])
                    return np.concatenate([rot @ kse @ (vu[:3] - E3) - f_p - n_tot,
                                           rot @ kbt @ vu[3:] - l_p - m_tot])

                y[12:18] = fsolve(junction, y[12:18], xtol=1e-13)
            elif s < n_sec - 1:
                f_e, l_e = _tendon_wrench(rot, v, u, r[ends], tau[ends])
                y[12:15] = v - np.linalg.solve(kse, rot.T @ f_e)
                y[15:18] = u - np.linalg.solve(kbt, rot.T @ l_e)
            else:
                f_e, l_e = _tendon_wrench(rot, v, u, r[ends], tau[ends])
                n_end = rot @ kse @ (v - np.array([0.0, 0.0, 1.0]))
                m_end = rot @ kbt @ u
                res = np.concatenate([n_end - f_e - f_tip, m_end - l_e - l_tip])
        return (res, y) if full else res

    x = _newton(shoot, np.asarray(guess, dtype=float))
    res, y = shoot(x, full=True)
    return y[0:3], y[3:12].reshape(3, 3), float(np.abs(res).max())


def _newton(fun, x, res_tol=1e-10, max_iter=40):
    """Damped Newton with a forward-difference Jacobian, stopped on the residual itself
    (N, N mm): fsolve's relative step test never passes on unknowns that are exactly zero by
    symmetry and then runs to its evaluation limit (minutes per case)."""
    f = fun(x)
    for _ in range(max_iter):
        if np.abs(f).max() < res_tol:
            break
        jac = np.empty((f.size, x.size))
        for j in range(x.size):
            dx = 1e-7 * max(abs(x[j]), 1e-2)
            xj = x.copy()
            xj[j] += dx
            jac[:, j] = (fun(xj) - f) / dx
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]
        lam = 1.0
        while lam > 1e-4:
            xn = x + lam * step
            fn = fun(xn)
            if np.all(np.isfinite(fn)) and np.linalg.norm(fn) < np.linalg.norm(f):
                break
            lam *= 0.5
        else:
            break   # no descent: the caller sees the residual
        x, f = xn, fn
    return x
