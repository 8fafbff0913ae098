"""The function minimised by a recovery: W(x, p) compiled to a numba function of the rhs
signature (``out[0] = W``), so that the descent kernels call it like a model right-hand side.

Two sources:

* :func:`energy_expression`: the paper's eq. (5.1),
  W = 1/2 m V^2 (w_a alpha^2 + w_b beta^2) + 1/2 (w_p Jxx p^2 + w_q Jyy q^2 + w_r Jzz r^2),
  with optional weights per term (default 1);
* a user expression over state and parameter names.

Both become one Python expression which is parsed with :mod:`ast` and accepted only if it is
built from numbers, the given names, + - * / ** (unary too) and calls of a fixed list of
math functions (no attributes, subscripts, comprehensions, lambdas ...): a parsed tree, not
``eval`` of the raw text. The accepted tree is printed back with every name replaced by
``x[i]`` / ``p[k]`` and compiled by numba (``RHS_SIG``).
"""

from __future__ import annotations

import ast
import math

from numba import njit

from ..core.signatures import RHS_SIG

FUNCTIONS = {"sin": "math.sin", "cos": "math.cos", "tan": "math.tan", "exp": "math.exp", "log": "math.log",
             "sqrt": "math.sqrt", "abs": "abs", "atan": "math.atan", "asin": "math.asin", "acos": "math.acos",
             "tanh": "math.tanh", "atan2": "math.atan2", "min": "min", "max": "max"}
CONSTANTS = {"pi": repr(math.pi)}
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_UNOPS = {ast.UAdd: "+", ast.USub: "-"}


class ObjectiveError(ValueError):
    """The expression is not acceptable; ``col`` is the 0-based column of the offending part."""

    def __init__(self, message: str, col: int = 0):
        super().__init__(message)
        self.col = col


def energy_expression(state_names, param_names, weights=None, ref=None) -> str:
    """Eq. (5.1) as an expression over the model's names (``weights``: alpha, beta, p, q, r -> w).

    Needs the states alpha, beta, p, q, r and the parameters mass, Ixx, Iyy, Izz; V is the state
    V or, in a model with constant speed, the parameter V. ``ref``: name -> value subtracted
    from the state in its term (internal units), default 0.
    """
    w = {k: 1.0 for k in ("alpha", "beta", "p", "q", "r")}
    w.update(weights or {})
    ref = ref or {}
    names = set(state_names) | set(param_names)
    need = ["alpha", "beta", "p", "q", "r", "V", "mass", "Ixx", "Iyy", "Izz"]
    missing = [k for k in need if k not in names]
    if missing:
        raise ObjectiveError(f"eq. (5.1) needs {', '.join(need)}; the model lacks {', '.join(missing)}")

    def sq(k):
        return f"({k} - {float(ref[k])!r})**2" if k in ref else f"{k}**2"

    return (f"0.5*mass*V**2*({w['alpha']!r}*{sq('alpha')} + {w['beta']!r}*{sq('beta')})"
            f" + 0.5*({w['p']!r}*Ixx*{sq('p')} + {w['q']!r}*Iyy*{sq('q')} + {w['r']!r}*Izz*{sq('r')})")


def _translate(node, table) -> str:
    if isinstance(node, ast.Expression):
        return _translate(node.body, table)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return repr(float(node.value))
    if isinstance(node, ast.Name):
        if node.id in table:
            return table[node.id]
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        raise ObjectiveError(f"unknown name '{node.id}' (known: {', '.join(sorted(table))}, pi)", node.col_offset)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        return f"({_translate(node.left, table)} {_BINOPS[type(node.op)]} {_translate(node.right, table)})"
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
        return f"({_UNOPS[type(node.op)]}{_translate(node.operand, table)})"
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        if node.func.id not in FUNCTIONS:
            raise ObjectiveError(f"unknown function '{node.func.id}' (allowed: {', '.join(FUNCTIONS)})",
                                 node.col_offset)
        args = ", ".join(_translate(a, table) for a in node.args)
        return f"{FUNCTIONS[node.func.id]}({args})"
    col = getattr(node, "col_offset", 0)
    raise ObjectiveError(f"'{type(node).__name__}' is not allowed in an objective (numbers, names, + - * / **, "
                         "and calls of " + ", ".join(FUNCTIONS) + ")", col)


def _parse(text: str):
    if len(text) > 4000:
        raise ObjectiveError("expression longer than 4000 characters")
    try:
        return ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ObjectiveError(f"syntax error: {exc.msg}", max(0, (exc.offset or 1) - 1)) from None


def expression_names(text: str) -> set[str]:
    """The names an expression uses (after a syntax check); raises ObjectiveError."""
    tree = _parse(text)
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} - set(FUNCTIONS) - set(CONSTANTS)


def translate(text: str, state_names, param_names) -> str:
    """The expression with names replaced by x[i] / p[k] (states win over parameters)."""
    table = {f"{k}": f"p[{i}]" for i, k in enumerate(param_names)}
    table.update({f"{k}": f"x[{i}]" for i, k in enumerate(state_names)})
    return _translate(_parse(text), table)


def compile_objective(text: str, state_names, param_names):
    """numba function ``w(x, p, out)`` (RHS_SIG) writing out[0] = W; raises ObjectiveError."""
    body = translate(text, state_names, param_names)
    src = f"def _objective(x, p, out):\n    out[0] = {body}\n"
    scope = {"math": math}
    exec(compile(src, "<krit objective>", "exec"), scope)  # source built from the checked tree only
    return njit(RHS_SIG)(scope["_objective"])
