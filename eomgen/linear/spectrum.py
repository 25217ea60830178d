"""The eigenvalues of a linearisation and the stability verdict drawn from them (Lyapunov's
indirect method, Section 2.6): decoupled states split off exactly, a tolerance for real
parts that counts as zero, modes, and each real part against its own rounding error."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ERROR_BOUNDS = 10.0  # a real part counts as positive beyond this many rounding error bounds

ROUNDING = 64 * np.finfo(float).eps  # of max |DAD⁻¹|: entries below are rounding, not coupling


def decoupled_states(a: np.ndarray) -> list[tuple[int, str]]:
    """The states split off before the eigenvalues are computed, each giving λ = 0 exactly:
    repeatedly, a state whose column of A (among the states kept) is zero, which nothing
    depends on (a cyclic coordinate), or whose row is zero, which nothing changes to first
    order (a conserved speed; a coordinate a holonomic constraint holds fixed about a
    symmetric point). det(A − λI) then factors as −λ det(A' − λI), A' without that state.
    "Zero" means below ROUNDING times the largest entry of the balanced A: the solves that
    form A leave 1e-15 where the equations give 0 (a bicycle's pitch row), and those would
    split a double zero eigenvalue into ±1e-11, far above the rounding of the others."""
    if not a.size:
        return []
    # imported when used: SciPy's import took 0.5 s of every `eomgen derive`
    from scipy.linalg import matrix_balance

    balanced = np.abs(matrix_balance(a, permute=False)[0])
    small = balanced <= ROUNDING * float(np.max(balanced))
    keep = list(range(a.shape[0]))
    split: list[tuple[int, str]] = []
    changed = True
    while changed and keep:
        changed = False
        for j in list(keep):
            column, row = bool(np.all(small[keep, j])), bool(np.all(small[j, keep]))
            if column or row:
                keep.remove(j)
                split.append((j, "cyclic" if column else "unchanged"))
                changed = True
    return split


def eigenvalues(a: np.ndarray) -> np.ndarray:
    """Eigenvalues of A, with the exact zeros of the decoupled states split off first, so that
    their multiplicity does not blur the others."""
    split = [j for j, _ in decoupled_states(a)]
    keep = [j for j in range(a.shape[0]) if j not in split]
    rest = np.linalg.eigvals(a[np.ix_(keep, keep)]) if keep else np.zeros(0, dtype=complex)
    values = np.concatenate([np.zeros(len(split), dtype=complex), rest.astype(complex)])
    return values[np.lexsort((values.imag, values.real))]


@dataclass(frozen=True)
class Mode:
    """One eigenvalue λ: natural frequency |λ| (rad/s), damping ratio −Re λ/|λ| and damped
    frequency |Im λ|/(2π) (Hz)."""

    value: complex
    natural: float
    damping: float | None
    frequency_hz: float


def modes(values: np.ndarray) -> list[Mode]:
    result = []
    for lam in values:
        natural = abs(lam)
        damping = -lam.real / natural if natural > 0 else None
        result.append(Mode(complex(lam), natural, damping, abs(lam.imag) / (2 * np.pi)))
    return result


def tolerance(a: np.ndarray) -> float:
    """Real parts below 1e-7 ‖DAD⁻¹‖∞ (at least 1e-9) count as zero: repeated zero
    eigenvalues (conserved quantities, cyclic coordinates) are perturbed by rounding far above
    1e-16. D balances A as the eigenvalue solver does, so that a badly scaled A (k/m = 1e20:
    ‖A‖ = 1e20, |λ| = 1e10) is judged by the size of its eigenvalue problem, not of its units."""
    if a.size == 0:
        return 1e-9
    from scipy.linalg import matrix_balance

    balanced, _ = matrix_balance(a, permute=False)
    return max(1e-9, 1e-7 * float(np.max(np.sum(np.abs(balanced), axis=1))))


STABILITY = ("unstable", "asymptotically stable", "marginal")


def stability(values: np.ndarray, tol: float) -> str:
    """Lyapunov's indirect method, one of STABILITY: any Re λ > tol is unstable; all
    Re λ < −tol asymptotically stable; otherwise marginal (the linearisation does not decide)."""
    if np.any(values.real > tol):
        return "unstable"
    if np.all(values.real < -tol):
        return "asymptotically stable"
    return "marginal"


def periodic_verdict(varies_with: tuple[str, ...]) -> str:
    """Why there is no verdict when A changes along the steady motion."""
    return (
        f"none: A changes along this steady motion (it depends on {', '.join(varies_with)}, "
        "which moves), so the eigenvalues of A at one instant do not decide stability; that "
        "needs Floquet analysis of the periodic A(t), or states in which A is constant (speeds "
        "in a frame that does not turn with the moving coordinate)"
    )


def verdict(values: np.ndarray, tol: float, decoupled: int = 0) -> str:
    """The verdict of `stability` in words; `decoupled` of the zero eigenvalues are those of
    states split off exactly (decoupled_states), which a marginal verdict names apart."""
    kind = stability(values, tol)
    if kind == "unstable":
        return "unstable (an eigenvalue has a positive real part)"
    if kind == "asymptotically stable":
        return "asymptotically stable (every eigenvalue has a negative real part)"
    on_axis = int(np.sum(np.abs(values.real) <= tol))
    others = values.size - decoupled
    if decoupled and on_axis == decoupled and others:
        return (
            f"marginal: the {decoupled} zero eigenvalues belong to the decoupled states; the "
            f"other {others} have negative real parts: the remaining states settle, while the "
            "decoupled ones may drift"
        )
    return (
        f"marginal: no eigenvalue in the right half-plane, {on_axis} on the imaginary axis; "
        "the linear model does not decide stability"
    )


def significantly_unstable(a: np.ndarray) -> bool:
    """Whether some eigenvalue λ of A (after the decoupled states are split off) has
    Re λ > ERROR_BOUNDS · ε ‖A‖ / s(λ), its first-order rounding error bound, with
    s(λ) = |yᴴx| / (‖y‖ ‖x‖) for its left and right eigenvectors y, x (Wilkinson's
    condition number): a simple eigenvalue is judged to within about ε ‖A‖, while the
    real parts of a nearly double pair (two real roots meeting before they leave the axis
    as a complex pair) are uncertain in proportion to 1/s."""
    split = {j for j, _ in decoupled_states(a)}
    keep = [j for j in range(a.shape[0]) if j not in split]
    if not keep:
        return False
    from scipy.linalg import eig, matrix_balance

    reduced, _ = matrix_balance(a[np.ix_(keep, keep)], permute=False)
    values, left, right = eig(reduced, left=True, right=True)
    overlap = np.abs(np.sum(np.conj(left) * right, axis=0))
    overlap /= np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0)
    bound = ERROR_BOUNDS * np.finfo(float).eps * np.linalg.norm(reduced, 2)
    with np.errstate(divide="ignore"):
        return bool(np.any(values.real > bound / overlap))
