"""Threshold criteria: an expression of a run's metrics that is true when the run fails.

A criterion is a metric name (``"contact"``) or an expression of metrics with numbers,
``+ - * /``, comparisons (``< <= > >= == !=``, chained), ``and``, ``or``, ``not`` and
``abs``/``min``/``max``, for example ``"min_clearance < 2e-9"`` or
``"contact or dimple_max_separation > 1e-5"``.  Names are checked when the study file
is read; nothing else (no attributes, subscripts, other calls) is accepted.

A metric without a value (``lift_off_time`` of a run without lift-off) is ``None``;
any comparison or arithmetic with ``None`` is false / ``None``, so a criterion on an
absent event is false.
"""
from __future__ import annotations

import ast
import operator

__all__ = ["Criterion", "CriterionError"]


class CriterionError(ValueError):
    """A criterion that does not parse or names an unknown metric."""


_CMP = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
        ast.Eq: operator.eq, ast.NotEq: operator.ne}
_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv}
_FUNCS = {"abs": abs, "min": min, "max": max}


class Criterion:
    """A compiled criterion over the metric names ``names``."""

    def __init__(self, text: str, names):
        self.text = str(text)
        self.names = frozenset(names)
        try:
            tree = ast.parse(self.text.strip(), mode="eval")
        except SyntaxError as exc:
            raise CriterionError(f"criterion {self.text!r} does not parse: {exc.msg}") from None
        self._check(tree.body)
        self._tree = tree.body

    def _check(self, node) -> None:
        if isinstance(node, ast.BoolOp):
            for v in node.values:
                self._check(v)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub, ast.UAdd)):
            self._check(node.operand)
        elif isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            self._check(node.left)
            self._check(node.right)
        elif isinstance(node, ast.Compare) and all(type(o) in _CMP for o in node.ops):
            self._check(node.left)
            for c in node.comparators:
                self._check(c)
        elif isinstance(node, ast.Name):
            if node.id not in self.names and node.id not in ("true", "false", "True", "False"):
                raise CriterionError(f"criterion {self.text!r}: unknown metric {node.id!r} "
                                     f"(metrics: {', '.join(sorted(self.names))})")
        elif isinstance(node, ast.Constant) and isinstance(node.value, (int, float, bool)):
            pass
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in _FUNCS and not node.keywords and node.args):
            for a in node.args:
                self._check(a)
        else:
            raise CriterionError(f"criterion {self.text!r}: {ast.unparse(node)!r} is not allowed "
                                 "(metric names, numbers, arithmetic, comparisons, and/or/not)")

    def decided_by_contact(self) -> bool:
        """Whether a run that touches the disk fails this criterion whatever its other
        metrics: the criterion is ``contact`` or an ``or`` with ``contact`` as one term.
        Such a run can stop at its first contact (the study's ``stop_at_contact``)."""
        node = self._tree
        if isinstance(node, ast.Name):
            return node.id == "contact"
        return (isinstance(node, ast.BoolOp) and isinstance(node.op, ast.Or)
                and any(isinstance(v, ast.Name) and v.id == "contact" for v in node.values))

    def __call__(self, metrics: dict) -> bool:
        """True when the run with these metrics fails the criterion (unsafe)."""
        return bool(self._eval(self._tree, metrics))

    def _eval(self, node, env):
        if isinstance(node, ast.BoolOp):
            vals = (self._eval(v, env) for v in node.values)
            return all(vals) if isinstance(node.op, ast.And) else any(vals)
        if isinstance(node, ast.UnaryOp):
            v = self._eval(node.operand, env)
            if isinstance(node.op, ast.Not):
                return not v
            if v is None:
                return None
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            a, b = self._eval(node.left, env), self._eval(node.right, env)
            if a is None or b is None:
                return None
            try:
                return _BIN[type(node.op)](a, b)
            except ZeroDivisionError:
                return None
        if isinstance(node, ast.Compare):
            left = self._eval(node.left, env)
            for op, comp in zip(node.ops, node.comparators):
                right = self._eval(comp, env)
                if left is None or right is None or not _CMP[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.Name):
            if node.id in ("true", "True"):
                return True
            if node.id in ("false", "False"):
                return False
            return env.get(node.id)
        if isinstance(node, ast.Call):
            args = [self._eval(a, env) for a in node.args]
            if any(a is None for a in args):
                return None
            return _FUNCS[node.func.id](*args)
        return node.value

    def __repr__(self) -> str:
        return f"Criterion({self.text!r})"
