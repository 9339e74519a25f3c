"""Per-robot random streams keyed by ``(seed, robot index)``, for studies over many plants.

Robot ``i`` of a study owns three independent generators, from ``numpy.random.SeedSequence``
with entropy ``seed`` and spawn key ``(i, purpose)``: its sampled parameters
(:data:`PARAMETERS`), its hole errors (:data:`HOLES`) and its sensor noise (:data:`NOISE`).
Nothing a robot draws depends on which other robots share its batch, how a study is chunked, or
which process runs it: a batch of any size gives every robot the numbers it would get alone.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

PARAMETERS, HOLES, NOISE = 0, 1, 2
#: Sensor noise is drawn per robot in blocks of this many steps (one generator call per robot
#: per block, not per step); the block size does not change the numbers.
NOISE_BLOCK_STEPS = 128


def generator(seed: int, index: int, purpose: int) -> np.random.Generator:
    """The generator of robot ``index`` for ``purpose`` in the study ``seed``."""
    if seed < 0 or index < 0:
        raise ValueError(f"seeds and robot indices must be >= 0, got seed={seed}, index={index}")
    return np.random.Generator(np.random.PCG64(
        np.random.SeedSequence(int(seed), spawn_key=(int(index), purpose))))


class KeyedNormals:
    """Standard normals ``(B, width)`` per call, row ``b`` from robot ``keys[b]``'s own stream.

    Row ``b`` of successive calls is that robot's generator's sequence in order (drawn
    ``NOISE_BLOCK_STEPS`` calls at a time), the same whatever ``B`` is.
    """

    def __init__(self, seed: int, keys: Sequence[int], width: int, purpose: int = NOISE) -> None:
        self.gens = [generator(seed, k, purpose) for k in keys]
        self.width = width
        self._block = np.empty((len(self.gens), 0, width))
        self._at = 0

    def next(self) -> np.ndarray:
        """The next ``(B, width)`` numbers."""
        if self._at >= self._block.shape[1]:
            self._block = np.stack([g.standard_normal((NOISE_BLOCK_STEPS, self.width))
                                    for g in self.gens])
            self._at = 0
        z = self._block[:, self._at]
        self._at += 1
        return z


def hole_normals(seed: int, keys: Sequence[int], n: int = 12) -> np.ndarray:
    """``(B, n)`` standard normals for the hole errors of robots ``keys``."""
    return np.stack([generator(seed, k, HOLES).standard_normal(n) for k in keys])
