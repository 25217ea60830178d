"""Rotations as chains of turns, and vectors as sums of parts in different frames' axes.

A frame's orientation is the chain of turns from the inertial axes to its own: elementary
rotations about x, y or z (2.156)–(2.158), or a general rotation owned by one frame. A
chain is kept merged: R_z(α) R_z(β) = R_z(α + β), and a turn followed by its inverse goes.
So the direction cosines between two frames, C_ab = R_aᵀ R_b, are the merged chain
inverse(chain_a) + chain_b, in which the common ancestry cancels and a planar chain leaves
one R_z(a_{j+1} + ⋯ + a_k): cos(a_2) rather than cos(a_1) cos(a_1 + a_2) + sin(…) sin(…).

A velocity is kept as Σ_f u_f, u_f a 3-vector in frame f's axes, and v·w = Σ u_aᵀ C_ab w_b.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import sympy

from eomgen.kinematics import rotation


@dataclass(frozen=True)
class Turn:
    """An elementary rotation (`axis` x, y or z by `angle`), or the general rotation `matrix`
    of the frame `owner` (`inverse`: its transpose)."""

    axis: str
    angle: sympy.Expr
    matrix: sympy.Matrix | None = None
    owner: str = ""
    inverse: bool = False

    def inverted(self) -> Turn:
        if self.matrix is None:
            return Turn(self.axis, -self.angle)
        return Turn("", sympy.Integer(0), self.matrix, self.owner, not self.inverse)

    def value(self) -> sympy.Matrix:
        if self.matrix is None:
            return rotation(self.axis, self.angle)
        return self.matrix.T if self.inverse else self.matrix


Chain = tuple[Turn, ...]


def merged(turns: Chain) -> Chain:
    """The chain with neighbouring turns about one axis added, and inverse pairs removed."""
    stack: list[Turn] = []
    for turn in turns:
        top = stack[-1] if stack else None
        if top is not None and turn.matrix is None and top.matrix is None and top.axis == turn.axis:
            stack.pop()
            angle = top.angle + turn.angle
            if angle != 0:
                stack.append(Turn(turn.axis, angle))
        elif (
            top is not None
            and turn.matrix is not None
            and top.owner == turn.owner
            and top.inverse != turn.inverse
        ):
            stack.pop()
        elif turn.matrix is not None or turn.angle != 0:
            stack.append(turn)
    return tuple(stack)


def product(turns: Chain) -> sympy.Matrix:
    """R = T_1 T_2 ⋯ T_n (the identity for no turns)."""
    if not turns:
        return sympy.eye(3)
    result = turns[0].value()
    for turn in turns[1:]:
        result = result * turn.value()
    return result


def cosines(chain_a: Chain, chain_b: Chain) -> sympy.Matrix:
    """C_ab = R_aᵀ R_b, which takes components in b's axes to a's."""
    return product(merged((*(t.inverted() for t in reversed(chain_a)), *chain_b)))


VectorSum = dict[str, sympy.Matrix]  # frame name -> part of the vector in that frame's axes


def plus(u: VectorSum, frame: str, part: sympy.Matrix) -> VectorSum:
    """u + part (given in `frame`'s axes)."""
    result = dict(u)
    result[frame] = result[frame] + part if frame in result else part
    return result


def square(u: VectorSum, chains: Mapping[str, Chain]) -> sympy.Expr:
    """u·u = Σ_a |u_a|² + 2 Σ_{a<b} u_aᵀ C_ab u_b."""
    parts = [(f, p) for f, p in u.items() if any(e != 0 for e in p)]
    total = sympy.Integer(0)
    for k, (fa, pa) in enumerate(parts):
        total += pa.dot(pa)
        for fb, pb in parts[k + 1 :]:
            total += 2 * (pa.T * cosines(chains[fa], chains[fb]) * pb)[0, 0]
    return total
