r"""Piecewise-constant-curvature kinematics of the 3-section robot, with the real cable routing.

Every function is a pure function of numpy arrays and broadcasts over leading axes.

Configuration. Section ``s`` has bending angle :math:`\theta_s \ge 0` and direction
:math:`\varphi_s` (counter-clockwise from +X); the code uses the *bend vector*
:math:`w_s = \theta_s(\cos\varphi_s, \sin\varphi_s)`, shape ``(..., 3, 2)``. With
:math:`\omega = (-w_y, w_x, 0)`, :math:`A = \sin\theta/\theta`, :math:`B = (1-\cos\theta)/\theta^2`:

.. math::

    R_s = e^{[\omega]_\times} = I + A[\omega]_\times + B[\omega]_\times^2, \qquad
    p_s = L_s\,(B w_x,\; B w_y,\; A),

the end frame of a circular arc of length :math:`L_s` bent towards :math:`\varphi_s`, expressed in
the frame at its start (section frames are parallel-transported: no torsion). The tip pose is
:math:`T = T_1 T_2 T_3`.

Cables (numbering, signs and the paper's Eqs. 1-5: see ``fuzzydsl/robot/README.md``). A cable at
hole angle :math:`\beta_j`, radius :math:`r`, anchored at the end of section :math:`k(j)`, changes
length by

.. math:: \Delta l_j = -r\sum_{s \le k(j)} \theta_s\cos(\varphi_s - \beta_j)
          = \sum_{s\le k(j)} c_j\cdot v_s,\qquad c_j=(\cos\beta_j,\sin\beta_j),\; v_s=-r\,w_s,

(arc model: the cable runs parallel to the backbone at radius ``r``). ``v_s`` is the section's
*ideal displacement* ``(Δl_x, Δl_y)``: the change of the ideal X and Y cables that section
``s``'s own bending needs. The map is linear in ``v``, so the inverse is a least-squares solve.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from fuzzydsl.robot.config import RobotConfig

Array = NDArray[np.float64]

N_SECTIONS = 3
N_CABLES = 12
#: Below this bending angle the sinc-like coefficients are evaluated by their Taylor series.
SMALL_ANGLE = 1e-2
#: The paper's scheme (Section III.C): the middle section compensates the base's motion, the tip
#: section does not (its cables are held, which keeps the tip orientation nearly constant).
PAPER_COMPENSATION: tuple[bool, bool, bool] = (True, True, False)


# --------------------------------------------------------------------------- coefficients
def arc_coefficients(theta2: ArrayLike) -> tuple[Array, Array, Array, Array, Array]:
    r"""``A, B, C, A', B'`` of a bend with :math:`\theta^2 =` ``theta2``.

    :math:`A=\frac{\sin\theta}{\theta}`, :math:`B=\frac{1-\cos\theta}{\theta^2}`,
    :math:`C=\frac{\theta-\sin\theta}{\theta^3}` (left Jacobian of SO(3)), and the derivatives
    divided by :math:`\theta`: :math:`A'=\frac{dA/d\theta}{\theta}`,
    :math:`B'=\frac{dB/d\theta}{\theta}`; Taylor series below :data:`SMALL_ANGLE`.
    """
    t2 = np.asarray(theta2, dtype=float)
    small = t2 < SMALL_ANGLE**2
    t2s = np.where(small, 1.0, t2)
    t = np.sqrt(t2s)
    s, c = np.sin(t), np.cos(t)
    omc = 2 * np.sin(t / 2) ** 2  # 1 - cos t without cancellation
    a = np.where(small, 1 - t2 / 6 + t2**2 / 120, s / t)
    b = np.where(small, 0.5 - t2 / 24 + t2**2 / 720, omc / t2s)
    cc = np.where(small, 1 / 6 - t2 / 120 + t2**2 / 5040, (t - s) / (t2s * t))
    da = np.where(small, -1 / 3 + t2 / 30 - t2**2 / 840, (t * c - s) / (t2s * t))
    db = np.where(small, -1 / 12 + t2 / 180 - t2**2 / 6720, (t * s - 2 * omc) / (t2s * t2s))
    return a, b, cc, da, db


def _sinc_pair(theta2: Array) -> tuple[Array, Array]:
    """Only ``A`` and ``B`` of :func:`arc_coefficients` (all that the forward map needs)."""
    small = theta2 < SMALL_ANGLE**2
    t2s = np.where(small, 1.0, theta2)
    t = np.sqrt(t2s)
    a = np.where(small, 1 - theta2 / 6 + theta2**2 / 120, np.sin(t) / t)
    b = np.where(small, 0.5 - theta2 / 24 + theta2**2 / 720, 2 * np.sin(t / 2) ** 2 / t2s)
    return a, b


def arc_coefficients_scalar(theta2: float) -> tuple[float, float, float, float, float]:
    """:func:`arc_coefficients` for one Python float (no numpy; used by the fast plant path)."""
    if theta2 < SMALL_ANGLE * SMALL_ANGLE:
        return (1 - theta2 / 6 + theta2 * theta2 / 120,
                0.5 - theta2 / 24 + theta2 * theta2 / 720,
                1 / 6 - theta2 / 120 + theta2 * theta2 / 5040,
                -1 / 3 + theta2 / 30 - theta2 * theta2 / 840,
                -1 / 12 + theta2 / 180 - theta2 * theta2 / 6720)
    t = math.sqrt(theta2)
    s, c = math.sin(t), math.cos(t)
    omc = 2 * math.sin(t / 2) ** 2
    return (s / t, omc / theta2, (t - s) / (theta2 * t), (t * c - s) / (theta2 * t),
            (t * s - 2 * omc) / (theta2 * theta2))


def atan2(y: ArrayLike, x: ArrayLike) -> Array:
    """``np.arctan2`` on contiguous copies of its arguments.

    NumPy's AVX-512 arctan2 and its scalar loop differ in the last bit, and which of the two a
    strided argument (``m[..., 1]``) gets varies from call to call with the heap (measured: the
    PCC baseline's plan differed between identical runs, so a Monte-Carlo chunk did). Contiguous
    arguments always take the same loop.
    """
    return np.arctan2(np.array(y, dtype=float, order="C"), np.array(x, dtype=float, order="C"))


# --------------------------------------------------------------------------- configuration
def bend_from_theta_phi(theta: ArrayLike, phi: ArrayLike) -> Array:
    r"""Bend vector :math:`w = \theta(\cos\varphi, \sin\varphi)`, shape ``(..., 2)``."""
    theta = np.asarray(theta, dtype=float)
    phi = np.asarray(phi, dtype=float)
    return np.stack([theta * np.cos(phi), theta * np.sin(phi)], axis=-1)


def theta_phi_from_bend(w: ArrayLike) -> tuple[Array, Array]:
    r"""``(theta, phi)`` of bend vectors, :math:`\varphi \in [0, 2\pi)` (0 when straight)."""
    w = np.asarray(w, dtype=float)
    theta = np.hypot(w[..., 0], w[..., 1])
    phi = np.mod(atan2(w[..., 1], w[..., 0]), 2 * np.pi)
    return theta, phi


def section_transform(w: ArrayLike, length: ArrayLike) -> tuple[Array, Array]:
    """Rotation ``(..., 3, 3)`` and end position ``(..., 3)`` of one arc (module docstring)."""
    w = np.asarray(w, dtype=float)
    a, b = w[..., 0], w[..., 1]
    ca, cb = _sinc_pair(a * a + b * b)
    length = np.asarray(length, dtype=float)
    rot = np.empty(w.shape[:-1] + (3, 3))
    rot[..., 0, 0] = 1 - cb * a * a
    rot[..., 0, 1] = -cb * a * b
    rot[..., 0, 2] = ca * a
    rot[..., 1, 0] = -cb * a * b
    rot[..., 1, 1] = 1 - cb * b * b
    rot[..., 1, 2] = ca * b
    rot[..., 2, 0] = -ca * a
    rot[..., 2, 1] = -ca * b
    rot[..., 2, 2] = 1 - cb * (a * a + b * b)
    pos = np.stack([length * cb * a, length * cb * b, length * ca + 0 * a], axis=-1)
    return rot, pos


@dataclass(frozen=True)
class Pose:
    """Forward kinematics result; ``frames[..., s]`` is the frame at the end of section ``s``."""

    section_ends: Array
    frames: Array

    @property
    def tip_position(self) -> Array:
        """Tip position ``(..., 3)``, mm."""
        return self.section_ends[..., -1, :]

    @property
    def tip_rotation(self) -> Array:
        """Tip rotation ``(..., 3, 3)`` (columns: tip axes in the base frame)."""
        return self.frames[..., -1, :, :]


def forward(w: ArrayLike, lengths: ArrayLike) -> Pose:
    """Section-end positions and frames of the chain :math:`T_1 T_2 T_3` for bends ``(..., 3, 2)``
    and arc lengths ``(3,)`` or ``(..., 3)``."""
    w = np.asarray(w, dtype=float)
    lengths = np.broadcast_to(np.asarray(lengths, dtype=float), w.shape[:-1])
    rots, poss = section_transform(w, lengths)
    n = w.shape[-2]
    ends = np.empty(w.shape[:-1] + (3,))
    frames = np.empty(w.shape[:-1] + (3, 3))
    rot_acc = pos_acc = None
    for s in range(n):
        if s == 0:
            pos_acc = poss[..., 0, :]
            rot_acc = rots[..., 0, :, :]
        else:
            pos_acc = pos_acc + (rot_acc @ poss[..., s, :, None])[..., 0]
            rot_acc = rot_acc @ rots[..., s, :, :]
        ends[..., s, :] = pos_acc
        frames[..., s, :, :] = rot_acc
    return Pose(ends, frames)


def backbone(w: ArrayLike, lengths: ArrayLike, points_per_section: int = 20) -> Array:
    """Points along the backbone, ``(..., n_sections * points_per_section + 1, 3)``, base first."""
    w = np.asarray(w, dtype=float)
    lengths = np.broadcast_to(np.asarray(lengths, dtype=float), w.shape[:-1])
    frac = np.arange(1, points_per_section + 1) / points_per_section
    points = [np.zeros(w.shape[:-2] + (1, 3))]
    rot_acc = np.broadcast_to(np.eye(3), w.shape[:-2] + (3, 3))
    pos_acc = np.zeros(w.shape[:-2] + (3,))
    for s in range(w.shape[-2]):
        rot_f, pos_f = section_transform(w[..., s, None, :] * frac[:, None],
                                         lengths[..., s, None] * frac)
        points.append(pos_acc[..., None, :] + np.einsum("...ij,...nj->...ni", rot_acc, pos_f))
        pos_acc = points[-1][..., -1, :]
        rot_acc = np.einsum("...ij,...jk->...ik", rot_acc, rot_f[..., -1, :, :])
    return np.concatenate(points, axis=-2)


# --------------------------------------------------------------------------- orientation
def pitch_yaw_roll(rotation: ArrayLike) -> tuple[Array, Array, Array]:
    r"""Angles (rad) of :math:`R = R_y(\mathrm{yaw})\,R_x(\mathrm{pitch})\,R_z(\mathrm{roll})`.

    With the tip axis :math:`n = R e_z = (\cos P \sin Y, -\sin P, \cos P \cos Y)`:
    :math:`Y = \operatorname{atan2}(n_x, n_z)`, :math:`P = \operatorname{atan2}(-n_y,
    \sqrt{n_x^2+n_z^2})`, roll :math:`=\operatorname{atan2}(R_{10}, R_{11})`. Yaw is the rotation
    about Y (``l9``/``l11``), pitch about X (``l10``/``l12``).
    """
    r = np.asarray(rotation, dtype=float)
    nx, ny, nz = r[..., 0, 2], r[..., 1, 2], r[..., 2, 2]
    yaw = atan2(nx, nz)
    pitch = atan2(-ny, np.hypot(nx, nz))
    roll = atan2(r[..., 1, 0], r[..., 1, 1])
    return pitch, yaw, roll


# --------------------------------------------------------------------------- cables
def _alphas(robot_or_alphas: RobotConfig | ArrayLike) -> Array:
    geometry = getattr(robot_or_alphas, "geometry", None)
    if geometry is not None:
        return np.asarray(geometry.hole_offsets_rad)
    return np.asarray(robot_or_alphas, dtype=float)


def hole_angles(robot_or_alphas: RobotConfig | ArrayLike) -> Array:
    r"""Nominal angles :math:`\beta_j = \alpha_s + (i-1)\pi/2` of the 12 actual holes, ``(12,)``."""
    alphas = _alphas(robot_or_alphas)
    return (alphas[..., :, None] + np.arange(4) * (np.pi / 2)).reshape(alphas.shape[:-1] + (12,))


def routing_matrix(beta: ArrayLike) -> Array:
    """``G`` with ``Δl = G @ v.reshape(..., 6)`` (the routed arc model), shape ``(..., 12, 6)``.

    Row ``j`` holds :math:`c_j` in the columns of every section the cable passes (``s <= k(j)``).
    """
    beta = np.asarray(beta, dtype=float)
    g = np.zeros(beta.shape[:-1] + (N_CABLES, 2 * N_SECTIONS))
    for j in range(N_CABLES):
        for s in range(j // 4 + 1):
            g[..., j, 2 * s] = np.cos(beta[..., j])
            g[..., j, 2 * s + 1] = np.sin(beta[..., j])
    return g


def ideal_from_bend(w: ArrayLike, radius: float) -> Array:
    r"""Ideal displacements :math:`v = -r\,w` (mm) of bends ``w`` (rad)."""
    return -float(radius) * np.asarray(w, dtype=float)


def bend_from_ideal(v: ArrayLike, radius: float) -> Array:
    r"""Bends :math:`w = -v/r` of ideal displacements ``v``."""
    return -np.asarray(v, dtype=float) / float(radius)


def cable_displacements(
    w: ArrayLike, robot: RobotConfig, beta: ArrayLike | None = None
) -> Array:
    """Length change of the 12 actual cables ``(..., 12)`` for bends ``(..., 3, 2)``.

    ``beta`` overrides the hole angles (e.g. the plant's misaligned holes).
    """
    w = np.asarray(w, dtype=float)
    g = routing_matrix(hole_angles(robot) if beta is None else beta)
    v = ideal_from_bend(w, robot.geometry.cable_hole_radius_mm).reshape(w.shape[:-2] + (6,))
    return np.einsum("...jk,...k->...j", g, v)


def bend_from_cable_displacements(
    dl: ArrayLike, robot: RobotConfig, beta: ArrayLike | None = None
) -> Array:
    """Least-squares inverse of :func:`cable_displacements` (exact for consistent lengths)."""
    dl = np.asarray(dl, dtype=float)
    g = routing_matrix(hole_angles(robot) if beta is None else beta)
    pinv = np.linalg.pinv(g)
    v = np.einsum("...kj,...j->...k", pinv, dl).reshape(dl.shape[:-1] + (3, 2))
    return bend_from_ideal(v, robot.geometry.cable_hole_radius_mm)


def ideal_to_actual(v: ArrayLike, alpha: ArrayLike) -> Array:
    r"""One section's ideal displacements ``(..., 2)`` -> its 4 actual cables ``(..., 4)``.

    Eqs. (3)-(5) with the sign of Eq. (4) fixed:
    :math:`\Delta l'_i = -\theta r\cos(\varphi - (i-1)\pi/2 - \alpha)
    = \Delta l_x\cos\beta_i + \Delta l_y\sin\beta_i`, :math:`\beta_i = \alpha + (i-1)\pi/2`.
    """
    v = np.asarray(v, dtype=float)
    beta = np.asarray(alpha, dtype=float)[..., None] + np.arange(4) * (np.pi / 2)
    return v[..., 0, None] * np.cos(beta) + v[..., 1, None] * np.sin(beta)


def actual_to_ideal(dl: ArrayLike, alpha: ArrayLike) -> Array:
    r"""Inverse of :func:`ideal_to_actual`: :math:`v = \tfrac12\sum_i \Delta l'_i c_i`
    (the least-squares fit when the four lengths are not antagonistic)."""
    dl = np.asarray(dl, dtype=float)
    beta = np.asarray(alpha, dtype=float)[..., None] + np.arange(4) * (np.pi / 2)
    return 0.5 * np.stack([(dl * np.cos(beta)).sum(-1), (dl * np.sin(beta)).sum(-1)], axis=-1)


def section_angles_from_cables(lengths: ArrayLike, radius: float) -> tuple[Array, Array]:
    r"""Eqs. (1)-(2) for the ideal cables ``l1..l4`` of a section, ``(..., 4)`` (lengths or
    displacements): :math:`\varphi = \operatorname{atan2}(l_4 - l_2, l_3 - l_1)`,
    :math:`\theta = \sqrt{(l_3-l_1)^2 + (l_4-l_2)^2}/(2r)`."""
    lengths = np.asarray(lengths, dtype=float)
    dx = lengths[..., 2] - lengths[..., 0]
    dy = lengths[..., 3] - lengths[..., 1]
    return np.hypot(dx, dy) / (2 * radius), np.mod(atan2(dy, dx), 2 * np.pi)


def motor_from_ideal(
    v: ArrayLike, robot: RobotConfig, compensate: Sequence[bool] = PAPER_COMPENSATION
) -> Array:
    """The 12 motor displacements ``(..., 12)`` from per-section ideal displacements
    ``(..., 3, 2)``.

    Cable ``j`` of section ``k`` gets :math:`c_j\\cdot v_k`, plus
    :math:`c_j\\cdot\\sum_{s<k} v_s` when ``compensate[k]`` (it then follows the length change the
    proximal sections impose, so section ``k`` bends by ``v_k`` alone). Without compensation
    section ``k`` bends by :math:`v_k - \\sum_{s<k} v_s`, which keeps the tip direction (III.C).
    """
    v = np.asarray(v, dtype=float)
    alphas = _alphas(robot)
    out = []
    below = np.zeros(v.shape[:-2] + (2,))
    for k in range(N_SECTIONS):
        target = v[..., k, :] + (below if compensate[k] else 0.0)
        out.append(ideal_to_actual(target, alphas[k]))
        below = below + v[..., k, :]
    return np.concatenate(out, axis=-1)


def ideal_from_motor(
    dl: ArrayLike, robot: RobotConfig, compensate: Sequence[bool] = PAPER_COMPENSATION
) -> Array:
    """Inverse of :func:`motor_from_ideal` (least squares per section), ``(..., 3, 2)``."""
    dl = np.asarray(dl, dtype=float)
    alphas = _alphas(robot)
    out = []
    below = np.zeros(dl.shape[:-1] + (2,))
    for k in range(N_SECTIONS):
        x = actual_to_ideal(dl[..., 4 * k: 4 * k + 4], alphas[k])
        vk = x - (below if compensate[k] else 0.0)
        out.append(vk)
        below = below + vk
    return np.stack(out, axis=-2)


# --------------------------------------------------------------------------- inverse / workspace
def pcc_inverse(section_ends: ArrayLike) -> tuple[Array, Array]:
    r"""Bends ``(..., 3, 2)`` and arc lengths ``(..., 3)`` of the PCC chain through the given
    section-end positions ``(..., 3, 3)`` (base at the origin, base axis +Z).

    Each arc starts tangent to the previous one; its end ``q`` in the start frame gives
    :math:`\varphi=\operatorname{atan2}(q_y,q_x)`, :math:`\theta = 2\operatorname{atan2}(\rho, q_z)`
    (:math:`\rho=\sqrt{q_x^2+q_y^2}`; the chord makes :math:`\theta/2` with the start tangent),
    :math:`L = |q|\,(\theta/2)/\sin(\theta/2)`. This is what a PCC baseline with four markers uses.
    """
    ends = np.asarray(section_ends, dtype=float)
    n = ends.shape[-2]
    w = np.empty(ends.shape[:-1] + (2,))
    lengths = np.empty(ends.shape[:-1])
    rot_acc = np.broadcast_to(np.eye(3), ends.shape[:-2] + (3, 3))
    start = np.zeros(ends.shape[:-2] + (3,))
    for s in range(n):
        q = np.einsum("...ji,...j->...i", rot_acc, ends[..., s, :] - start)
        rho = np.hypot(q[..., 0], q[..., 1])
        theta = 2 * atan2(rho, q[..., 2])
        scale = np.where(rho > 0, theta / np.where(rho > 0, rho, 1.0), 0.0)
        w[..., s, 0] = q[..., 0] * scale
        w[..., s, 1] = q[..., 1] * scale
        half = theta / 2
        ratio = np.where(half > 1e-6, half / np.sin(np.where(half > 1e-6, half, 1.0)),
                         1 + half**2 / 6)
        lengths[..., s] = np.linalg.norm(q, axis=-1) * ratio
        rot, _ = section_transform(w[..., s, :], lengths[..., s])
        rot_acc = np.einsum("...ij,...jk->...ik", rot_acc, rot)
        start = ends[..., s, :]
    return w, lengths


def upright_tip_bend(w: ArrayLike) -> Array:
    """The tip bend ``(..., 2)`` that makes the tip axis +Z (pitch = yaw = 0) after base and
    middle bends ``(..., 2, 2)``: ``R_3 e_z = (R_1 R_2)^T e_z``."""
    w = np.asarray(w, dtype=float)
    r1, _ = section_transform(w[..., 0, :], 1.0)
    r2, _ = section_transform(w[..., 1, :], 1.0)
    n = np.einsum("...ji,...j->...i", r1 @ r2, np.array([0.0, 0.0, 1.0]))
    theta = np.arccos(np.clip(n[..., 2], -1.0, 1.0))
    phi = atan2(n[..., 1], n[..., 0])
    return bend_from_theta_phi(theta, phi)


def upright_workspace(robot: RobotConfig, n_theta: int = 13, n_phi: int = 24) -> tuple[
        Array, Array]:
    """Tip positions ``(N, 3)`` and bends ``(N, 3, 2)`` over a polar grid of base and middle
    bends within their limits, the tip section keeping the tip upright (within its limit)."""
    sec = robot.geometry.sections
    grids = []
    for s in range(2):
        th = np.linspace(0.0, math.radians(sec[s].max_bending_deg), n_theta)
        ph = np.linspace(0.0, 2 * np.pi, n_phi, endpoint=False)
        tt, pp = np.meshgrid(th[1:], ph, indexing="ij")
        grid = np.concatenate([[[0.0, 0.0]], bend_from_theta_phi(tt.ravel(), pp.ravel())])
        grids.append(grid)
    w01 = np.stack(np.broadcast_arrays(grids[0][:, None, :], grids[1][None, :, :]), axis=-2)
    w01 = w01.reshape(-1, 2, 2)
    w2 = upright_tip_bend(w01)
    ok = np.hypot(w2[:, 0], w2[:, 1]) <= math.radians(sec[2].max_bending_deg) + 1e-12
    w = np.concatenate([w01, w2[:, None, :]], axis=1)[ok]
    return forward(w, robot.geometry.lengths_mm).tip_position, w


def reachable_height(
    robot: RobotConfig, rho: ArrayLike, tolerance_mm: float = 1.0, n_theta: int = 13,
    n_phi: int = 24,
) -> tuple[Array, Array]:
    """Lowest and highest tip height (mm) at horizontal distance ``rho`` from the base axis with
    the tip kept upright, estimated from :func:`upright_workspace` samples within
    ``tolerance_mm`` of ``rho`` (NaN where no sample is that close: outside the workspace).

    At ``rho = 0`` the highest point is the straight robot (its full length), the paper's
    "fully straightened at maximum Z".
    """
    tips, _ = upright_workspace(robot, n_theta, n_phi)
    rr = np.hypot(tips[:, 0], tips[:, 1])
    rho = np.atleast_1d(np.asarray(rho, dtype=float))
    zmin = np.full(rho.shape, np.nan)
    zmax = np.full(rho.shape, np.nan)
    for i, target in enumerate(rho.ravel()):
        near = np.abs(rr - target) <= tolerance_mm
        if near.any():
            zmin.flat[i] = tips[near, 2].min()
            zmax.flat[i] = tips[near, 2].max()
    return zmin, zmax
