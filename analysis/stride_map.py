"""Stride maps and Floquet multipliers: the machinery, on any return map.

A gait is a periodic orbit; sampled once a cycle at a fixed phase it is a
fixed point x* = P(x*) of the return (stride) map P, and its stability is
that of the map's Jacobian there: its eigenvalues are the orbit's Floquet
multipliers (the eigenvalues of the monodromy matrix). Directions the
dynamics do not depend on (a walking robot's x, y and yaw) are neutral:
moving along them moves the fixed point with them, a multiplier of exactly
1 that says nothing about stability, so they are taken out (the map is
restricted to the other coordinates, the neutral ones left free).

This module knows nothing of robots: P is any function of a state vector
(for a gait, one cycle of the full closed-loop simulation from a state at
the cycle's phase). It finds the fixed point (Newton's method on x - P(x),
with the Jacobian by central differences at the guess, kept while the
iterates converge: a chord method, one map evaluation an iteration instead
of a Jacobian's two a coordinate) and the multipliers, from the Jacobian at
the fixed point (taken again there when the fixed point lies more than a
difference step from the guess).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np


@dataclasses.dataclass(frozen=True)
class StrideMap:
    """The fixed point of a return map, its Jacobian there on the
    non-neutral coordinates (`kept`, indices into the state), and the
    Floquet multipliers (eigenvalues of that Jacobian, largest modulus
    first) with their eigenvectors (columns, on the kept coordinates)."""

    fixed_point: np.ndarray
    jacobian: np.ndarray
    kept: np.ndarray
    multipliers: np.ndarray
    modes: np.ndarray

    @property
    def dominant(self) -> complex:
        """The multiplier of largest modulus: above 1 the orbit is unstable,
        a perturbation along its mode growing by that factor a cycle."""
        return complex(self.multipliers[0])

    @property
    def second_index(self) -> int:
        """Where the largest multiplier of another mode than the dominant's
        lies: past the dominant's conjugate when the dominant is one of a
        complex pair (the same mode, turning)."""
        dominant = self.multipliers[0]
        pair = dominant.imag != 0.0 and np.isclose(self.multipliers[1], np.conj(dominant))
        return 2 if pair and len(self.multipliers) > 2 else 1


def return_map_jacobian(
    return_map: Callable[[np.ndarray], np.ndarray],
    state: np.ndarray,
    kept: Sequence[int],
    step: float | Sequence[float] = 1e-6,
    plausible: Callable[[np.ndarray, int], bool] | None = None,
) -> np.ndarray:
    """d P_kept / d x_kept at `state` by central differences (step per kept
    coordinate, or one for all); the neutral coordinates are held. A map
    that is smooth only piecewise (a hybrid system's: a decision within a
    step of the state) makes a column a jump over 2 h: where `plausible`
    (of a column and its place among the kept) says no, the column is taken
    again at h / 4 and 4 h and one-sided on either side, and the smallest
    kept (a jump between h / 4 and h, or beyond h, leaves a central one out;
    one at the state itself, a one-sided one: the derivative of one of the
    map's smooth pieces)."""
    state = np.asarray(state, dtype=float)
    kept = np.asarray(kept, dtype=int)
    steps = np.broadcast_to(np.asarray(step, dtype=float), kept.shape)

    def column_at(index: int, h: float) -> np.ndarray:
        ahead, behind = state.copy(), state.copy()
        ahead[index] += h
        behind[index] -= h
        return (np.asarray(return_map(ahead))[kept] - np.asarray(return_map(behind))[kept]) / (2 * h)

    def one_sided(index: int, h: float) -> np.ndarray:
        moved = state.copy()
        moved[index] += h
        return (np.asarray(return_map(moved))[kept] - here) / h

    jacobian = np.zeros((len(kept), len(kept)))
    here = None
    for column, (index, h) in enumerate(zip(kept, steps)):
        jacobian[:, column] = column_at(index, h)
        if plausible is not None and not plausible(jacobian[:, column], column):
            here = np.asarray(return_map(state))[kept] if here is None else here
            candidates = [jacobian[:, column], column_at(index, h / 4), column_at(index, 4 * h)]
            candidates += [one_sided(index, h), one_sided(index, -h)]
            jacobian[:, column] = min(candidates, key=lambda values: float(np.max(np.abs(values))))
    return jacobian


def stride_map(
    return_map: Callable[[np.ndarray], np.ndarray],
    guess: np.ndarray,
    neutral: Sequence[int] = (),
    step: float | Sequence[float] = 1e-6,
    tolerance: float | Sequence[float] = 1e-9,
    iterations: int = 20,
    newton: bool = False,
    plausible: Callable[[np.ndarray, int], bool] | None = None,
    max_step: float | Sequence[float] = np.inf,
) -> StrideMap:
    """The fixed point of `return_map` on the non-neutral coordinates
    (the chord method from `guess`, until the kept coordinates return within
    `tolerance` (one for all, or one a kept coordinate); the neutral ones drift as they will and are not asked to
    return), its Jacobian there and the Floquet multipliers. ValueError when
    the iterations do not converge in `iterations`. With `newton` the
    Jacobian is taken again at every iterate (Newton's method: for a guess
    far from the fixed point, where the chord's first Jacobian misleads).
    `plausible`: see return_map_jacobian. `max_step` (one for all, or one a
    kept coordinate): ValueError, before the map is run there, when a chord
    step would move a kept coordinate further (or is not finite): far from a
    fixed point the step can propose states no simulation can start from
    (the trot's at a 55 ms MPC step, which has no orbit: joint speeds of
    5e3 rad/s, torques of 1e5 N m)."""
    state = np.asarray(guess, dtype=float).copy()
    neutral_set = set(int(i) for i in neutral)
    kept = np.array([i for i in range(len(state)) if i not in neutral_set], dtype=int)
    steps = np.broadcast_to(np.asarray(step, dtype=float), kept.shape)
    max_steps = np.broadcast_to(np.asarray(max_step, dtype=float), kept.shape)
    jacobian_at = state.copy()
    jacobian = return_map_jacobian(return_map, state, kept, steps, plausible)
    for _ in range(iterations):
        residual = np.asarray(return_map(state))[kept] - state[kept]
        if np.all(np.abs(residual) <= tolerance):
            break
        if newton and not np.array_equal(state, jacobian_at):
            jacobian_at = state.copy()
            jacobian = return_map_jacobian(return_map, state, kept, steps, plausible)
        chord_step = np.linalg.solve(jacobian - np.eye(len(kept)), residual)
        if not np.all(np.abs(chord_step) <= max_steps):
            raise ValueError(
                f"the return map's chord step left the guess's region ({np.max(np.abs(chord_step) / max_steps):.3g} "
                "times its largest step): no fixed point near it"
            )
        state[kept] -= chord_step
    else:
        raise ValueError(f"the return map's fixed point did not converge in {iterations} iterations")
    if np.any(np.abs(state[kept] - jacobian_at[kept]) > steps):
        jacobian = return_map_jacobian(return_map, state, kept, steps, plausible)
    multipliers, modes = np.linalg.eig(jacobian)
    order = np.argsort(-np.abs(multipliers))
    return StrideMap(state, jacobian, kept, multipliers[order], modes[:, order])
