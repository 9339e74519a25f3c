"""Pure-Python kernel of :class:`fuzzydsl.sim.plant.Plant` for a batch of one robot.

The same arithmetic as :func:`fuzzydsl.sim.mechanics.equilibrium`, ``Plant.step`` and
``Plant._observe`` (tests compare both paths step by step, noise included), written with floats
and lists because numpy's per-call overhead dominates on 12-element arrays. Stiffness matrices
for slack-cable sets are computed with numpy once and cached.
"""

from __future__ import annotations

import math
from operator import add, mul, sub

import numpy as np
from numpy.typing import ArrayLike

from fuzzydsl.errors import FzError
from fuzzydsl.robot.kinematics import SMALL_ANGLE, arc_coefficients_scalar
from fuzzydsl.sim.mechanics import (
    CHORD_REFRESH_ITER,
    CHORD_STEP_RAD,
    EQUILIBRIUM_MAX_ITER,
    EQUILIBRIUM_TOL_RAD,
)
from fuzzydsl.sim.params import PlantParams, stiffness
from fuzzydsl.sim.plant import Measurement, TrueState

NOISE_BLOCK = 512
_ALL_TAUT = (True,) * 12
_ZERO6 = [0.0] * 6
_DEG = 180.0 / math.pi


def _forward(w: list[float], lengths: list[float]) -> tuple[list[tuple[float, float, float]],
                                                             list[tuple[float, ...]]]:
    """Section ends and end frames (row-major 9-tuples) of the chain, as in ``forward``."""
    ends = []
    frames = []
    px = py = pz = 0.0
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    for s in range(3):
        a, b = w[2 * s], w[2 * s + 1]
        t2 = a * a + b * b
        if t2 < SMALL_ANGLE * SMALL_ANGLE:
            ca = 1 - t2 / 6 + t2 * t2 / 120
            cb = 0.5 - t2 / 24 + t2 * t2 / 720
        else:
            t = math.sqrt(t2)
            ca = math.sin(t) / t
            sh = math.sin(0.5 * t)
            cb = 2 * sh * sh / t2
        length = lengths[s]
        lx, ly, lz = length * cb * a, length * cb * b, length * ca
        q00, q01, q02 = 1 - cb * a * a, -cb * a * b, ca * a
        q11, q12 = 1 - cb * b * b, ca * b
        q20, q21, q22 = -ca * a, -ca * b, 1 - cb * t2
        if s == 0:  # the base frame is the identity
            px, py, pz = lx, ly, lz
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = (q00, q01, q02, q01, q11, q12,
                                                           q20, q21, q22)
            ends.append((px, py, pz))
            frames.append((r00, r01, r02, r10, r11, r12, r20, r21, r22))
            continue
        px += r00 * lx + r01 * ly + r02 * lz
        py += r10 * lx + r11 * ly + r12 * lz
        pz += r20 * lx + r21 * ly + r22 * lz
        r00, r01, r02 = (r00 * q00 + r01 * q01 + r02 * q20, r00 * q01 + r01 * q11 + r02 * q21,
                         r00 * q02 + r01 * q12 + r02 * q22)
        r10, r11, r12 = (r10 * q00 + r11 * q01 + r12 * q20, r10 * q01 + r11 * q11 + r12 * q21,
                         r10 * q02 + r11 * q12 + r12 * q22)
        r20, r21, r22 = (r20 * q00 + r21 * q01 + r22 * q20, r20 * q01 + r21 * q11 + r22 * q21,
                         r20 * q02 + r21 * q12 + r22 * q22)
        ends.append((px, py, pz))
        frames.append((r00, r01, r02, r10, r11, r12, r20, r21, r22))
    return ends, frames


def _tip_force(w: list[float], lengths: list[float], f: tuple[float, float, float]) -> list[float]:
    """``Q = J_tip^T F`` as in :func:`fuzzydsl.sim.mechanics.tip_generalized_force`."""
    ends, frames = _forward(w, lengths)
    tx, ty, tz = ends[2]
    q = []
    for s in range(3):
        ex, ey, ez = ends[s]
        dx, dy, dz = tx - ex, ty - ey, tz - ez
        if s == 0:
            fx, fy, fz = f
        else:
            r = frames[s - 1]
            fx = r[0] * f[0] + r[3] * f[1] + r[6] * f[2]
            fy = r[1] * f[0] + r[4] * f[1] + r[7] * f[2]
            fz = r[2] * f[0] + r[5] * f[1] + r[8] * f[2]
            dx, dy, dz = (r[0] * dx + r[3] * dy + r[6] * dz, r[1] * dx + r[4] * dy + r[7] * dz,
                          r[2] * dx + r[5] * dy + r[8] * dz)
        mx, my, mz = dy * fz - dz * fy, dz * fx - dx * fz, dx * fy - dy * fx
        a, b = w[2 * s], w[2 * s + 1]
        ca, cb, cc, da, db = arc_coefficients_scalar(a * a + b * b)
        length = lengths[s]
        sm = a * mx + b * my
        jx = mx - cb * a * mz - cc * a * sm
        jy = my - cb * b * mz - cc * b * sm
        q.append(length * ((cb + db * a * a) * fx + db * a * b * fy + da * a * fz) + jy)
        q.append(length * (db * a * b * fx + (cb + db * b * b) * fy + da * b * fz) - jx)
    return q


def _matvec(m: list[list[float]], v: list[float]) -> list[float]:
    return [sum(map(mul, row, v)) for row in m]


class ScalarKernel:
    """Stateful single-robot plant (the ``Plant`` delegates to it when ``batch == 1``)."""

    def __init__(self, params: PlantParams, rng: np.random.Generator) -> None:
        p = params
        self.params = p
        self.rng = rng
        self.lengths = p.lengths[0].tolist()
        self.e_pre = p.e_pre[0].tolist()
        self.k = p.k_cable[0].tolist()
        self.rigid = bool(p.rigid[0])
        self.pretension = p.pretension[0].tolist()
        self.gx = p.gw[0, :, 0].tolist()  # gw row j = (gx_j, gy_j) in columns of s <= k(j)
        self.gy = p.gw[0, :, 1].tolist()
        self.m_full = p.m_full[0].tolist()
        self.w_pre = (p.m_full[0] @ p.e_pre[0]).tolist()  # w = M (y - e_pre) = M y - w_pre
        self.hinv_full = p.hinv_full[0].tolist()
        self.half_backlash = 0.5 * float(p.backlash[0])
        self.friction_per_k = (p.friction[0] / p.k_cable[0]).tolist()
        self.wrap0 = float(p.wrap0[0])
        self.gravity = p.gravity[0].tolist()
        self.sigma_pos = float(p.sigma_pos[0])
        self.sigma_ang = float(p.sigma_ang[0])
        self.payload = float(p.payload[0])
        self.set_events(p.events[0])
        self._cache: dict[tuple[bool, ...], tuple[list[list[float]], list[list[float]]]] = {}
        self._noise: list[list[float]] = []
        self._noise_at = 0

    def set_events(self, events: np.ndarray) -> None:
        """Replace the tip-load schedule (rows of mass, t_on, t_off)."""
        self.events = [tuple(e) for e in np.asarray(events).tolist() if e[0] > 0]

    def mass(self, t: float) -> float:
        """Tip mass at time ``t``."""
        if not self.events:
            return self.payload
        return self.payload + sum(m for m, on, off in self.events if on <= t < off)

    # ------------------------------------------------------------- mechanics
    def _strains(self, w: list[float], y: list[float]) -> list[float]:
        """Cable stretch ``e = e_pre + Gw w - y``, using that row ``j`` of ``Gw`` repeats
        ``(gx_j, gy_j)`` over the sections the cable runs through."""
        cx0, cy0 = w[0], w[1]
        cx1, cy1 = cx0 + w[2], cy0 + w[3]
        cx2, cy2 = cx1 + w[4], cy1 + w[5]
        cx = (cx0, cx0, cx0, cx0, cx1, cx1, cx1, cx1, cx2, cx2, cx2, cx2)
        cy = (cy0, cy0, cy0, cy0, cy1, cy1, cy1, cy1, cy2, cy2, cy2, cy2)
        return [ep + gx * a + gy * b - yj for ep, gx, a, gy, b, yj
                in zip(self.e_pre, self.gx, cx, self.gy, cy, y, strict=True)]

    def _maps(self, taut: tuple[bool, ...]) -> tuple[list[list[float]], list[list[float]]]:
        if all(taut):
            return self.m_full, self.hinv_full
        maps = self._cache.get(taut)
        if maps is None:
            h = stiffness(self.params, np.array([0]), np.array([taut]))[0]
            hinv = np.linalg.inv(h)
            m = hinv @ self.params.gw[0].T * (self.params.k_cable[0] * np.array(taut))
            maps = (m.tolist(), hinv.tolist())
            if len(self._cache) > 4096:
                self._cache.clear()
            self._cache[taut] = maps
        return maps

    def _refresh_chord(self, w: list[float], taut: tuple[bool, ...],
                       force: tuple[float, float, float]) -> None:
        """As :func:`fuzzydsl.sim.mechanics.residual_jacobian` for this robot."""
        q0 = _tip_force(w, self.lengths, force)
        dq = np.empty((6, 6))
        for k in range(6):
            wk = list(w)
            wk[k] += CHORD_STEP_RAD
            dq[:, k] = np.subtract(_tip_force(wk, self.lengths, force), q0) / CHORD_STEP_RAD
        hinv = np.array(self._maps(taut)[1])
        self.chord = np.linalg.inv(np.eye(6) - hinv @ dq).tolist()
        self.chord_taut = taut

    def equilibrium(self, y: list[float], mass: float) -> None:
        """Settle for effective displacements ``y`` and tip ``mass``; updates w, tension, taut."""
        w = list(map(sub, _matvec(self.m_full, y), self.w_pre))
        if self.rigid:
            self.w, self.tension, self.taut = w, self.pretension, _ALL_TAUT
            return
        e = self._strains(w, y)
        loaded = mass > 0
        if not loaded and min(e) > 0:
            self.w, self.taut, self.dw, self.w_taut = w, _ALL_TAUT, _ZERO6, w
            self.tension = list(map(mul, self.k, e))
            return
        w_taut = w
        rhs0 = list(map(sub, y, self.e_pre))
        taut = tuple(x > 0 for x in e)
        if loaded:
            w = list(map(add, w_taut, self.dw))
            taut = tuple(x > 0 for x in self._strains(w, y))
            if self.chord is not None and self.chord_taut == taut:
                move = list(map(sub, w_taut, self.w_taut))
                w = list(map(add, map(add, self.w_taut, self.dw), _matvec(self.chord, move)))
            g = self.gravity
            force = (mass * g[0], mass * g[1], mass * g[2])
        maps_for = None
        chord = self.chord if loaded and self.chord_taut == taut else None
        count = 0
        for _ in range(EQUILIBRIUM_MAX_ITER):
            if taut != maps_for:
                m, hinv = self._maps(taut)
                w_unloaded = w_taut if m is self.m_full else _matvec(m, rhs0)
                maps_for = taut
                chord = self.chord if loaded and self.chord_taut == taut else None
            if loaded:
                w_new = list(map(add, w_unloaded,
                                 _matvec(hinv, _tip_force(w, self.lengths, force))))
                if chord is not None:
                    w_new = list(map(add, w, _matvec(chord, list(map(sub, w_new, w)))))
            else:
                w_new = w_unloaded
            e = self._strains(w_new, y)
            taut_new = tuple(x > 0 for x in e)
            change = max(map(abs, map(sub, w_new, w)))
            w = w_new
            count += 1
            if taut_new == taut and change < EQUILIBRIUM_TOL_RAD:
                break
            taut = taut_new
        if loaded and (count > CHORD_REFRESH_ITER or self.chord is None
                       or self.chord_taut != taut):
            self._refresh_chord(w, taut, force)
        self.dw = list(map(sub, w, w_taut))
        self.w_taut = w_taut
        self.w = w
        self.taut = taut
        self.tension = [k * x if (x > 0 and t) else 0.0
                        for k, x, t in zip(self.k, e, taut, strict=True)]

    # ------------------------------------------------------------- plant API
    def reset(self) -> tuple[Measurement, TrueState]:
        """As ``Plant.reset``."""
        self.y = [0.0] * 12
        self.w = [0.0] * 6
        self.dw = _ZERO6
        self.w_taut = _ZERO6
        self.chord: list[list[float]] | None = None
        self.chord_taut: tuple[bool, ...] | None = None
        self.t = 0.0
        m = self.mass(0.0)
        self.equilibrium(self.y, m)
        return self.observe(m)

    def step(self, motor_mm: ArrayLike, t: float) -> tuple[Measurement, TrueState]:
        """As ``Plant.step``."""
        if isinstance(motor_mm, np.ndarray):
            if motor_mm.shape not in ((12,), (1, 12)):
                raise FzError(f"motor displacements must have shape (12,) or (1, 12), "
                              f"got {motor_mm.shape}")
            u = motor_mm.reshape(12).tolist()
        else:
            u = [float(x) for x in motor_mm]
            if len(u) != 12:
                raise FzError(f"motor displacements must have 12 values, got {len(u)}")
        w = self.w
        th0 = math.hypot(w[0], w[1])
        th1 = th0 + math.hypot(w[2], w[3])
        th2 = th1 + math.hypot(w[4], w[5])
        w0 = self.wrap0
        wraps = (w0 + th0,) * 4 + (w0 + th1,) * 4 + (w0 + th2,) * 4
        hb = self.half_backlash
        y = []
        for uj, vj, tj, fj, wj in zip(u, self.y, self.tension, self.friction_per_k, wraps,
                                      strict=True):
            h = hb + fj * wj * tj
            if vj < uj - h:
                vj = uj - h
            elif vj > uj + h:
                vj = uj + h
            y.append(vj)
        self.y = y
        self.t = t
        m = self.mass(t)
        self.equilibrium(y, m)
        return self.observe(m)

    def observe(self, mass: float) -> tuple[Measurement, TrueState]:
        """Measurement and true state of the current configuration (one noise draw)."""
        ends, frames = _forward(self.w, self.lengths)
        r = frames[2]
        nx, ny, nz = r[2], r[5], r[8]
        yaw = math.atan2(nx, nz) * _DEG
        pitch = math.atan2(-ny, math.hypot(nx, nz)) * _DEG
        roll = math.atan2(r[3], r[4]) * _DEG
        if self._noise_at >= len(self._noise):
            self._noise = self.rng.standard_normal((NOISE_BLOCK, 14)).tolist()
            self._noise_at = 0
        z = self._noise[self._noise_at]
        self._noise_at += 1
        sp = self.sigma_pos
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = ends
        markers = (sp * z[0], sp * z[1], sp * z[2],
                   ax + sp * z[3], ay + sp * z[4], az + sp * z[5],
                   bx + sp * z[6], by + sp * z[7], bz + sp * z[8],
                   cx + sp * z[9], cy + sp * z[10], cz + sp * z[11])
        so = self.sigma_ang
        meas = Measurement._lazy(self.t, (markers, pitch + so * z[12], yaw + so * z[13]))
        state = TrueState._lazy(self.t, (self.w, ends, r, pitch, yaw, roll, self.tension,
                                         self.y, self.taut, mass))
        return meas, state
