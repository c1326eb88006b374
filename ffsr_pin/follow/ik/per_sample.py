"""Inverse kinematics at a path point for a given base attitude, with the system CM fixed (eq 28).

With zero linear momentum the CM stays at the inertial origin, so the end-effector position relative to the
CM is r_E = R0 p(q), where p(q) (base frame) depends on the joint angles only. Solving p(q) = R0ᵀ r_E is a
fixed-base problem; it is solved by Gauss–Newton from many starts, which returns every branch.

Each start descends monotonically: a damped Gauss–Newton step (:func:`gauss_newton_steps`) is taken only if it
lowers the residual |p(q) − target|, and halved otherwise (backtracking). Without it a start near a singular
configuration wandered in steps of several radians at a residual of metres for all its iterations; with it
such a start stops at its local minimum of the residual, where the step has shrunk below ``STALLED_STEP``.

A *branch* is chosen by conditions on the joint angles written as text, for example ``"q2 > 0"`` (Example 1)
or ``["q3 < 0", "cos(q2) + cos(q2 + q3) > 0"]`` (Example 2). They may use q1 … qN, numbers, + − * / **,
sin, cos, tan, abs, pi and comparisons.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from typing import cast

import numpy as np

from ffsr_pin.errors import AmbiguousBranch, BranchNotFound, ConfigError
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.reach import halton_joint_angles
from ffsr_pin.model.robot import ARM_Q
from ffsr_pin.quoting import quoted

POSITION_TOLERANCE = 1e-10  # [m]
ITERATIONS = 60
"""Evaluations of p(q) per start after the first (a rejected step costs one, as an accepted one does)."""
STALLED_STEP = 1e-12
"""[rad] A start whose step had to be halved below this is at a local minimum of the residual."""
DUPLICATE_RESIDUAL, DUPLICATE_ANGLE = 1e-3, 1e-2
"""[m], [rad]: a start this close to a solution already found converges onto it; it stops early."""


@dataclass(frozen=True)
class IKSolution:
    """One inverse-kinematics branch: joint angles [rad], wrapped to (−π, π]."""

    joint_angles: np.ndarray
    residual: float


def wrap_angles(angles: np.ndarray) -> np.ndarray:
    return np.mod(np.asarray(angles) + np.pi, 2.0 * np.pi) - np.pi


REGULAR_ROOT_RATIO = 1e-3
"""A root counts towards :func:`isolated_solution_bound` only where |det J| exceeds this fraction of the product
of J's column norms (Hadamard's bound); below it, two roots may be about to merge or a curve of roots pass."""


DISTINCT_ANGLE = 1e-6
"""[rad] Two converged solutions closer than this in every (wrapped) joint angle are the same one."""


def is_new(q: np.ndarray, known: list[np.ndarray]) -> bool:
    """Whether joint angles ``q`` [rad] are none of ``known`` (see ``DISTINCT_ANGLE``)."""
    return not any(np.max(np.abs(wrap_angles(q - other))) < DISTINCT_ANGLE for other in known)


def isolated_solution_bound(robot) -> int | None:
    """The most isolated solutions p(q) = target can have (None when there is no such bound).

    With the CM fixed, p(q) = r_E − r_CM = Σᵢ Rᵢ(q) wᵢ, with each wᵢ constant in link i: the position map of a
    serial chain with the same revolute axes, the *virtual manipulator* (Vafa & Dubowsky). A planar 2R chain
    has at most two inverse solutions (elbow up and down), and a 3R positioning chain at most four (its inverse
    kinematics reduces to a quartic). Once that many distinct regular roots are found, no other start can add
    one, so the search stops. It does not apply to a redundant arm, nor to an arm whose joints branch (a tree:
    the map is then no single chain's, and a 3-joint tree can have six roots).
    """
    if not robot.serial_arm:
        return None
    return {(2, 2): 2, (3, 3): 4}.get((robot.dof, robot.task_dimension))


def regular_roots(J: np.ndarray) -> np.ndarray:
    """Whether each square Jacobian of a stack (M, d, d) is safely regular (see ``REGULAR_ROOT_RATIO``). At a
    root where it is not (a double root at the edge of reach, or a curve of roots, along which J is singular),
    the count of distinct roots is not reliable, and the search for that target runs all its starts."""
    hadamard = np.prod(np.linalg.norm(J, axis=1), axis=1)
    return np.abs(np.linalg.det(J)) > REGULAR_ROOT_RATIO * hadamard


def solve_ik(
    mm: MomentumModel,
    target_base: np.ndarray,
    starts: int | None = None,
    extra_starts: list[np.ndarray] | None = None,
) -> tuple[list[IKSolution], float]:
    """All joint-angle solutions of p(q) = ``target_base`` (base frame, relative to the CM) [m].

    Returns the distinct solutions and the smallest residual [m] met (the distance by which the point is out
    of reach when there is no solution). For a planar robot only x and y are matched.
    """
    dims = [0, 1] if mm.robot.planar else [0, 1, 2]
    target = np.asarray(target_base, dtype=float)[dims]
    count = starts or (16 if mm.dof <= 2 else 24 if mm.dof == 3 else 48)
    candidates = list(extra_starts or []) + list(halton_joint_angles(mm.dof, count))
    solutions: list[IKSolution] = []
    roots: list[np.ndarray] = []  # every distinct regular root, within the joint limits or not
    bound = isolated_solution_bound(mm.robot)
    best_residual = np.inf
    lower, upper = mm.model.lowerPositionLimit[ARM_Q], mm.model.upperPositionLimit[ARM_Q]
    closest = None
    for q in candidates:
        if bound is not None and len(roots) >= bound:
            break  # every solution is found
        q = np.array(q, dtype=float)
        position, J = mm.end_effector_position_and_jacobian(q)
        error = target - position[dims]
        norm, step, duplicate = float(np.sqrt(error @ error)), None, False
        for _ in range(ITERATIONS):
            if norm < POSITION_TOLERANCE:
                break
            if norm < DUPLICATE_RESIDUAL and any(
                np.max(np.abs(wrap_angles(q - s.joint_angles))) < DUPLICATE_ANGLE for s in solutions
            ):
                duplicate = True  # converging onto a branch already found: stop early
                break
            if step is None:
                step = gauss_newton_steps(J[None, dims], error[None], np.array([norm]))[0]
            if np.sqrt(step @ step) < STALLED_STEP:
                break
            trial_position, trial_J = mm.end_effector_position_and_jacobian(q + step)
            trial_error = target - trial_position[dims]
            trial_norm = float(np.sqrt(trial_error @ trial_error))
            if trial_norm < norm:
                q, error, norm, J, step = q + step, trial_error, trial_norm, trial_J, None
            else:
                step = 0.5 * step
        if duplicate:
            continue
        residual = norm
        if residual < best_residual:
            best_residual, closest = residual, q
        if residual < 1e-9 and bound is not None:
            if not regular_roots(J[None, dims])[0]:
                bound = None  # a root where J is singular: run every start, as without a bound
            elif is_new(q, roots):
                roots.append(q)
        if residual < 1e-9:
            inside, fits = within_limits(q[None], lower, upper)
            if not fits[0]:
                continue  # a solution outside the joint limits
            q = inside[0]
            if is_new(q, [s.joint_angles for s in solutions]):
                solutions.append(IKSolution(joint_angles=q, residual=residual))
    if solutions:
        best_residual = min(s.residual for s in solutions)
    elif closest is not None:
        best_residual = _distance_to_reach(mm, target, dims, closest)
    solutions.sort(key=lambda s: tuple(np.round(s.joint_angles, 9)))
    return solutions, best_residual


def gauss_newton_steps(J: np.ndarray, error: np.ndarray, norm: np.ndarray) -> np.ndarray:
    """Damped Gauss–Newton steps Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e for a stack of starts: J (K, d, N), e (K, d) [m], |e| (K,).

    λ = 10⁻⁶ + 10⁻³ min(|e|, 1) keeps the step finite at a singular configuration and vanishes near a solution."""
    damping = 1e-6 + 1e-3 * np.minimum(norm, 1.0)
    JJt = J @ np.swapaxes(J, 1, 2) + damping[:, None, None] * np.eye(J.shape[1])
    return np.einsum("kji,kj->ki", J, np.linalg.solve(JJt, error[:, :, None])[:, :, 0])


def within_limits(Q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each row of joint angles (M, N) [rad], wrapped to (−π, π], the 2π-equivalent of every angle that lies
    within the URDF's joint limits (M, N), and whether each row has one for every joint (M,)."""
    candidates = wrap_angles(Q)[:, None, :] + np.array([0.0, -2.0 * np.pi, 2.0 * np.pi])[None, :, None]
    fits = (candidates >= lower - 1e-9) & (candidates <= upper + 1e-9)
    first = np.argmax(fits, axis=1)  # the wrapped angle itself where it fits
    return np.take_along_axis(candidates, first[:, None, :], axis=1)[:, 0], fits.any(axis=1).all(axis=1)


def _distance_to_reach(mm: MomentumModel, target: np.ndarray, dims: list[int], guess: np.ndarray) -> float:
    """The smallest distance [m] between ``target`` and the end-effector, polished by a trust-region solver
    (Gauss–Newton slows down at the stretched-arm singularity where the closest point usually lies)."""
    from scipy.optimize import least_squares

    fit = least_squares(
        lambda q: mm.end_effector_position(q)[dims] - target,
        guess,
        jac=lambda q: mm.end_effector_jacobian(q)[dims],
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
    )
    return float(np.linalg.norm(fit.fun))


# -- branch conditions --------------------------------------------------------------------------------------

_ALLOWED_FUNCTIONS = {"sin": np.sin, "cos": np.cos, "tan": np.tan, "abs": np.abs}
_OPERATORS = {
    ast.Add: np.add,
    ast.Sub: np.subtract,
    ast.Mult: np.multiply,
    ast.Div: np.divide,
    ast.Pow: np.power,
    ast.USub: np.negative,
    ast.UAdd: np.positive,
    ast.Lt: np.less,
    ast.LtE: np.less_equal,
    ast.Gt: np.greater,
    ast.GtE: np.greater_equal,
    ast.Eq: np.equal,
    ast.NotEq: np.not_equal,
}
_ALLOWED_NODES = (
    ast.Expression,
    ast.Compare,
    ast.BinOp,
    ast.UnaryOp,
    ast.BoolOp,
    ast.Name,
    ast.Load,
    ast.Constant,
    ast.Call,
    ast.And,
    ast.Or,
    ast.Not,
    *_OPERATORS,
)
MAX_CONDITION_LENGTH = 400
"""Longest condition [characters]: a branch condition is a line, not a program."""


@dataclass(frozen=True)
class BranchCondition:
    """A condition such as ``"q2 > 0"`` on the joint angles, parsed once and evaluated on float64 numbers.

    Only numbers, q1 … qN, pi, + − * / **, sin, cos, tan, abs, comparisons and ``and``/``or``/``not`` are
    accepted; anything else (text, names, attributes, …) is refused when parsed. Every value is a numpy float64,
    so each operation is bounded: an overflow gives ±inf (``9**9**9**9`` is inf), and a division by zero gives
    ±inf or nan (IEEE semantics), against which every comparison but ``!=`` is false.
    """

    text: str
    code: object

    @classmethod
    def parse(cls, text: str, dof: int) -> BranchCondition:
        where = f"initial.branch: the condition {quoted(text)}"
        if len(text) > MAX_CONDITION_LENGTH:
            raise ConfigError(
                f"{where} is {len(text)} characters long; write at most {MAX_CONDITION_LENGTH}, e.g. 'q2 > 0'"
            )
        try:
            tree = ast.parse(text, mode="eval")
        except (SyntaxError, RecursionError, MemoryError, ValueError):
            raise ConfigError(
                f"initial.branch: cannot read the condition {quoted(text)}; write e.g. 'q2 > 0'"
            ) from None
        names = {f"q{i + 1}" for i in range(dof)} | {"pi"}
        for node in ast.walk(tree):
            if not isinstance(node, _ALLOWED_NODES):
                raise ConfigError(
                    f"{where} uses {type(node).__name__}, which a condition may not use; use numbers, "
                    f"q1 … q{dof}, pi, + - * / **, sin, cos, tan, abs, comparisons, and, or, not"
                )
            if isinstance(node, ast.Constant) and (
                isinstance(node.value, bool) or not isinstance(node.value, (int, float))
            ):
                raise ConfigError(
                    f"{where} holds {quoted(node.value)}, which is not a number; a condition compares numbers"
                )
            if isinstance(node, ast.Call) and not (
                isinstance(node.func, ast.Name)
                and node.func.id in _ALLOWED_FUNCTIONS
                and len(node.args) == 1
                and not node.keywords
            ):
                raise ConfigError(f"{where} calls something other than sin, cos, tan or abs of one argument")
            if isinstance(node, ast.Name) and node.id not in names and node.id not in _ALLOWED_FUNCTIONS:
                raise ConfigError(f"{where} names {quoted(node.id)}; use q1 … q{dof}, sin, cos, tan, abs or pi")
            if isinstance(node, ast.Name) and node.id in _ALLOWED_FUNCTIONS and not _is_called(tree, node):
                raise ConfigError(f"{where} uses {node.id} without calling it; write e.g. {node.id}(q1)")
        if not (
            isinstance(tree.body, (ast.Compare, ast.BoolOp))
            or isinstance(tree.body, ast.UnaryOp)
            and isinstance(tree.body.op, ast.Not)
        ):
            raise ConfigError(f"{where} is not a comparison; write e.g. 'q2 > 0'")
        return cls(text=text, code=tree.body)

    def holds(self, joint_angles: np.ndarray) -> bool:
        scope = {f"q{i + 1}": np.float64(a) for i, a in enumerate(joint_angles)}
        scope["pi"] = np.float64(np.pi)
        with np.errstate(all="ignore"):
            return bool(_evaluate(self.code, scope))

    def holds_at(self, joint_angles: np.ndarray) -> np.ndarray:
        """:meth:`holds` at each row of joint angles (M, N) [rad] at once (M,): the same operations on arrays."""
        scope = {
            f"q{i + 1}": np.asarray(column, dtype=np.float64) for i, column in enumerate(np.asarray(joint_angles).T)
        }
        scope["pi"] = np.float64(np.pi)
        with np.errstate(all="ignore"):
            return np.broadcast_to(np.asarray(_evaluate(self.code, scope), dtype=bool), (len(joint_angles),))


def _is_called(tree: ast.AST, name: ast.Name) -> bool:
    return any(isinstance(node, ast.Call) and node.func is name for node in ast.walk(tree))


def _evaluate(node: ast.AST, scope: dict):
    """The value of a parsed condition's node: a numpy float64, or a bool for comparisons and ``and``/``or``/``not``
    (arrays of them, element by element, where the scope's angles are arrays)."""
    if isinstance(node, ast.Constant):
        return np.float64(node.value) if abs(node.value) < 1e308 else np.float64(np.inf if node.value > 0 else -np.inf)
    if isinstance(node, ast.Name):
        return scope[node.id]
    if isinstance(node, ast.BinOp):
        return np.float64(
            _OPERATORS[type(node.op)](np.float64(_evaluate(node.left, scope)), np.float64(_evaluate(node.right, scope)))
        )
    if isinstance(node, ast.UnaryOp):
        operand = _evaluate(node.operand, scope)
        return (
            np.logical_not(operand) if isinstance(node.op, ast.Not) else _OPERATORS[type(node.op)](np.float64(operand))
        )
    if isinstance(node, ast.Call):
        return np.float64(_ALLOWED_FUNCTIONS[cast(ast.Name, node.func).id](np.float64(_evaluate(node.args[0], scope))))
    if isinstance(node, ast.BoolOp):
        values = [np.asarray(_evaluate(value, scope), dtype=bool) for value in node.values]
        return np.logical_and.reduce(values) if isinstance(node.op, ast.And) else np.logical_or.reduce(values)
    if isinstance(node, ast.Compare):
        left = np.float64(_evaluate(node.left, scope))
        holds = np.True_
        for op, comparator in zip(node.ops, node.comparators):
            right = np.float64(_evaluate(comparator, scope))
            holds = holds & _OPERATORS[type(op)](left, right)
            left = right
        return holds
    raise ConfigError(f"initial.branch: cannot evaluate {type(node).__name__}")  # refused by parse()


def select_branch(
    solutions: list[IKSolution], conditions: list[BranchCondition], where: str, posture: np.ndarray | None = None
) -> IKSolution:
    """The solution that meets every condition; an error that lists the solutions otherwise.

    With a ``posture`` (``initial.q``) the matching solution nearest to it is chosen, which is how a redundant
    arm, with a whole family of solutions, is given its start.
    """
    matching = [s for s in solutions if all(c.holds(s.joint_angles) for c in conditions)]
    if matching and posture is not None:
        return min(matching, key=lambda s: float(np.linalg.norm(wrap_angles(s.joint_angles - posture))))
    if len(matching) == 1 or (matching and not conditions):
        return matching[0]
    shown = "; ".join(np.array2string(s.joint_angles, precision=4) for s in solutions[:6]) or "none"
    if len(solutions) > 6:
        shown += f"; … ({len(solutions)} in all)"
    wanted = " and ".join(c.text for c in conditions) or "no condition"
    if not matching:
        raise BranchNotFound(
            f"{where}: no inverse-kinematics branch satisfies {wanted} (branches: {shown}); change initial.branch"
        )
    raise AmbiguousBranch(
        f"{where}: {len(matching)} inverse-kinematics branches satisfy {wanted} (branches: {shown}); "
        "add a condition to initial.branch, or give initial.q, a posture to start near"
    )
