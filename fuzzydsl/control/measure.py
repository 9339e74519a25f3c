"""Sensor-side filters of the FLC's measured tip pose (issue 11; a deviation from the paper).

The paper's loop feeds the raw motion-capture pose into its errors every period. At the cr3
loop gain (about half of an error is corrected per period at small errors) nearly all of the
sensor noise then reaches the cables. The filters here act on the measurement only: no robot
model, no command; each keeps a state per robot of a batch and per channel (x, y, z, pitch,
yaw).

* :class:`RegressionFilter`: the least-squares line through the last ``n`` samples, read at
  the newest one. A ramp passes exactly (no lag at constant velocity); white noise of variance
  ``s^2`` comes out with ``s^2 (4n - 2) / (n (n + 1))`` (:func:`regression_variance_ratio`).
* :class:`AlphaBetaFilter`: the constant-velocity tracker (``alpha``, ``beta``): zero lag on a
  ramp in steady state, variance ratio :func:`alpha_beta_variance_ratio`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def regression_weights(n: int) -> np.ndarray:
    """Weights ``(n,)`` (oldest first) of the least-squares line through ``n`` equally spaced
    samples evaluated at the newest: ``w_i = 1/n + (i - m) (n - 1 - m) / S``, ``m`` the mean
    index, ``S`` the sum of squared deviations. They sum to 1 and ``sum(w_i i) = n - 1``
    (a ramp passes exactly)."""
    if n < 1:
        raise ValueError(f"a regression filter needs at least one sample, got {n}")
    if n == 1:
        return np.ones(1)
    i = np.arange(n, dtype=float)
    m = i.mean()
    return 1.0 / n + (i - m) * (n - 1 - m) / ((i - m) ** 2).sum()


def regression_variance_ratio(n: int) -> float:
    """Output over input variance of :class:`RegressionFilter` for white noise:
    ``sum(w^2) = (4n - 2) / (n (n + 1))``."""
    return (4.0 * n - 2.0) / (n * (n + 1.0))


def alpha_beta_variance_ratio(alpha: float, beta: float) -> float:
    """Steady-state output over input variance of :class:`AlphaBetaFilter` for white noise
    (the filtered position; Kalata's formula)."""
    return (2.0 * alpha ** 2 + 2.0 * beta - 3.0 * alpha * beta) / (
        alpha * (4.0 - 2.0 * alpha - beta))


@dataclass(frozen=True)
class FilterState:
    """A filter's memory for ``B`` robots and ``C`` channels: ``history (B, n, C)`` of the
    regression filter (oldest first) or ``estimate``/``rate`` ``(B, C)`` of the alpha-beta one;
    ``count`` how many samples it has seen (a regression over fewer than ``n`` uses those)."""

    history: np.ndarray | None = None
    estimate: np.ndarray | None = None
    rate: np.ndarray | None = None
    count: int = 0


class RegressionFilter:
    """Least-squares line through the last ``n`` samples, read at the newest."""

    def __init__(self, n: int) -> None:
        if int(n) < 1:
            raise ValueError(f"a regression filter needs at least one sample, got {n}")
        self.n = int(n)
        self._w = [regression_weights(k) for k in range(1, self.n + 1)]

    def update(self, state: FilterState | None, z: np.ndarray) -> tuple[FilterState, np.ndarray]:
        """Take the sample ``z (B, C)``; return the new state and the filtered ``(B, C)``."""
        z = np.asarray(z, dtype=float)
        if state is None or state.history is None:
            hist = np.repeat(z[:, None, :], self.n, axis=1)
            count = 1
        else:
            hist = np.concatenate([state.history[:, 1:], z[:, None, :]], axis=1)
            count = min(state.count + 1, self.n)
        # until n samples exist, the line through those seen (the older slots are copies)
        w = self._w[count - 1]
        out = np.einsum("i,bic->bc", w, hist[:, self.n - count:])
        return FilterState(history=hist, count=count), out


class AlphaBetaFilter:
    """Constant-velocity alpha-beta tracker (per sample; the rate is per sample too)."""

    def __init__(self, alpha: float, beta: float) -> None:
        if not (0.0 < alpha <= 1.0 and 0.0 <= beta < 4.0 - 2.0 * alpha):
            raise ValueError(f"alpha-beta filter unstable or undefined for alpha={alpha}, "
                             f"beta={beta}")
        self.alpha = float(alpha)
        self.beta = float(beta)

    def update(self, state: FilterState | None, z: np.ndarray) -> tuple[FilterState, np.ndarray]:
        """Take the sample ``z (B, C)``; return the new state and the filtered ``(B, C)``."""
        z = np.asarray(z, dtype=float)
        if state is None or state.estimate is None:
            return FilterState(estimate=z.copy(), rate=np.zeros_like(z), count=1), z.copy()
        pred = state.estimate + state.rate
        r = z - pred
        est = pred + self.alpha * r
        rate = state.rate + self.beta * r
        return FilterState(estimate=est, rate=rate, count=state.count + 1), est


@dataclass(frozen=True)
class HoldState:
    """:class:`HoldGate` memory for ``B`` robots: the last target ``(B, 5)`` (position mm,
    pitch, yaw deg), how many periods it has not moved ``(B,)``, the smoothed errors ``(B, 5)``
    and whether the gate is closed ``(B,)``."""

    target: np.ndarray
    still: np.ndarray
    smoothed: np.ndarray
    closed: np.ndarray


class HoldGate:
    """Error dead band with hysteresis at a hold: once the target has not moved for
    ``after`` periods and the smoothed position error (an exponential average with weight
    ``smoothing`` per period) is within ``enter_mm`` (and the orientation error within
    ``enter_deg``), the errors fed to the rules are scaled by ``gain`` (0: no cable moves;
    the cr3 loop keeps 0.5, :class:`~fuzzydsl.control.flc.FlcSettings`); the gate opens
    again when the smoothed error leaves ``leave_mm`` / ``leave_deg`` or the target moves."""

    def __init__(self, enter_mm: float, leave_mm: float, enter_deg: float, leave_deg: float,
                 after: int, smoothing: float, gain: float = 0.0) -> None:
        if not (0.0 < enter_mm <= leave_mm and 0.0 < enter_deg <= leave_deg):
            raise ValueError("a hold gate needs 0 < enter <= leave (mm and deg)")
        if not 0.0 < smoothing <= 1.0:
            raise ValueError(f"hold smoothing must be in (0, 1], got {smoothing}")
        self.enter = (enter_mm, enter_deg)
        self.leave = (leave_mm, leave_deg)
        self.after = int(after)
        self.smoothing = float(smoothing)
        self.gain = float(gain)

    def update(self, state: HoldState | None, target: np.ndarray, error: np.ndarray
               ) -> tuple[HoldState, np.ndarray]:
        """``target (B, 5)`` and the raw ``error (B, 5)`` of this period; return the new state
        and the errors to feed ``(B, 5)`` (scaled by ``gain`` where the gate is closed)."""
        if state is None:
            b = error.shape[0]
            # no target before the first period: it counts as a move
            state = HoldState(np.full_like(target, np.nan), np.zeros(b, dtype=int),
                              error.copy(), np.zeros(b, dtype=bool))
        moved = np.any(target != state.target, axis=1)
        still = np.where(moved, 0, state.still + 1)
        sm = state.smoothed + self.smoothing * (error - state.smoothed)
        sm = np.where(moved[:, None], error, sm)   # a new target: forget the old hold
        pos = np.linalg.norm(sm[:, :3], axis=1)
        ang = np.linalg.norm(sm[:, 3:], axis=1)
        inside = (pos < self.enter[0]) & (ang < self.enter[1])
        outside = (pos > self.leave[0]) | (ang > self.leave[1])
        closed = (still >= self.after) & np.where(state.closed, ~outside, inside)
        out = np.where(closed[:, None], self.gain * error, error)
        return HoldState(target.copy(), still, sm, closed), out
