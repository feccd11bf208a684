"""The safe expression compiler: values, derivatives, and the refusal of everything else."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.errors import ExpressionError
from ltlplan.systems import expr as E
from tiers import examples

NAMES = ["x1", "x2"]
PAPER_F = ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
PAPER_G = [["0"], ["cos(2*x1) + 2"]]


def paper_f(x):
    x1, x2 = x[..., 0], x[..., 1]
    return np.stack([-x1 + x2, -0.5 * x1 - 0.5 * x2 * (1 - (np.cos(2 * x1) + 2) ** 2)], axis=-1)


def test_grammar_loads():
    from ltlplan._resources import read_grammar

    text = read_grammar("expr.lark")
    assert "?power" in text and "right" in text


def test_paper_plant_values_single_and_batch():
    f = E.compile_vector(PAPER_F, NAMES)
    g = E.compile_matrix(PAPER_G, NAMES)
    rng = np.random.default_rng(1)
    X = rng.uniform(-3, 3, size=(50, 2))
    np.testing.assert_allclose(f(X), paper_f(X), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(f(X[7]), paper_f(X[7]), rtol=1e-14)
    assert f(X).shape == (50, 2) and f(X[0]).shape == (2,)
    assert g(X).shape == (50, 2, 1) and g(X[0]).shape == (2, 1)
    np.testing.assert_allclose(g(X)[:, 1, 0], np.cos(2 * X[:, 0]) + 2)
    np.testing.assert_array_equal(g(X)[:, 0, 0], 0.0)


def test_paper_jacobians_exact():
    f = E.compile_vector(PAPER_F, NAMES)
    g = E.compile_matrix(PAPER_G, NAMES)
    x = np.array([0.3, -0.7])
    x1, x2 = x
    c = np.cos(2 * x1) + 2
    # hand-derived
    df2dx1 = -0.5 + 0.5 * x2 * 2 * c * (-2 * np.sin(2 * x1))
    df2dx2 = -0.5 * (1 - c ** 2)
    np.testing.assert_allclose(f.jacobian()(x), [[-1, 1], [df2dx1, df2dx2]], rtol=1e-13)
    jg = g.jacobian()(x)
    assert jg.shape == (2, 2, 1)  # [i, l, j] = d g_ij / d x_l
    np.testing.assert_allclose(jg[:, :, 0], [[0, 0], [-2 * np.sin(2 * x1), 0]], rtol=1e-13)
    assert f.jacobian()(np.zeros((4, 2))).shape == (4, 2, 2)


@pytest.mark.parametrize("text,value", [
    ("-2**2", -4.0),            # ** binds tighter than unary minus
    ("2**-1", 0.5),
    ("2**3**2", 512.0),         # right-associative
    ("(2**3)**2", 64.0),
    ("10 - 4 - 3", 3.0),        # left-associative
    ("12 / 3 / 2", 2.0),
    ("1e-3", 0.001),
    ("2.5E+2", 250.0),
    (".5 + 5.", 5.5),
    ("pi", math.pi),
    ("e", math.e),
    ("atan2(1, -1)", math.atan2(1, -1)),
    ("min(3, 1, 2) + max(-1, -5)", 0.0),
    ("clip(5, -1, 2) + clip(-3, -1, 2)", 1.0),
    ("sign(-3) + abs(-2)", 1.0),
    ("log10(1000) + log(e) + sqrt(16)", 8.0),
    ("--3", 3.0),
    ("+3", 3.0),
])
def test_constant_values(text, value):
    assert E.evaluate_constant(text) == pytest.approx(value, rel=1e-15)


def test_parameters_are_substituted():
    f = E.compile_vector(["-k*x1", "k**2"], NAMES, {"k": 3.0})
    np.testing.assert_allclose(f(np.array([2.0, 0.0])), [-6.0, 9.0])


ALL_FUNCTIONS = ["sin(x1)", "cos(x1*x2)", "tan(0.3*x1)", "asin(0.2*x1)", "acos(0.2*x2)",
                 "atan(x1 - x2)", "atan2(x1, x2 + 3)", "sinh(x1)", "cosh(x2)", "tanh(x1*x2)",
                 "exp(-x1**2)", "log(x1**2 + 1)", "log10(x2**2 + 2)", "sqrt(x1**2 + 1)",
                 "abs(x1) * x2", "sign(x1) * x2**2", "min(x1, x2**2)", "max(x1, 2*x2)",
                 "clip(x1, -0.5, x2)", "(x1**2 + 1)**x2 + 2**x1", "x1 / (x2**2 + 1)", "(x1 + 2)**1.5"]


@pytest.mark.parametrize("text", ALL_FUNCTIONS)
def test_jacobian_matches_finite_differences(text):
    f = E.compile_vector([text], NAMES)
    J = f.jacobian()
    for x in ([0.37, 0.81], [1.1, -0.43], [-0.6, 1.7]):
        x = np.array(x)
        h = 1e-6
        fd = [(f(x + h * np.eye(2)[l])[0] - f(x - h * np.eye(2)[l])[0]) / (2 * h) for l in range(2)]
        np.testing.assert_allclose(J(x)[0], fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("text,fragment,column", [
    ("__import__('os').system('ls')", "names starting with `__`", 1),
    ("x1.real", "attribute access is not allowed", 3),
    ("(x1).real", "attribute access is not allowed", 5),
    ("x1[0]", "subscripts", 3),
    ("lambda x1: x1", "keyword `lambda`", 1),
    ("'abc'", "strings are not allowed", 1),
    ('x1 + "a"', "strings are not allowed", 6),
    ("x1 + xx2", "unknown name `xx2`; did you mean `x2`?", 6),
    ("x1 + sine(x2)", "unknown function `sine`; did you mean `sin`?", 6),
    ("atan2(x1)", "atan2 takes 2 arguments, got 1", 1),
    ("sin(x1, x2)", "sin takes 1 argument, got 2", 1),
    ("min(x1)", "min takes at least 2 arguments", 1),
    ("x1 + sin", "`sin` is a function", 6),
    ("x1(2)", "`x1` is not a function", 1),
    ("2 x1", "missing operator before `x1`", 3),
    ("(x1 + 1", "unclosed parenthesis", 1),
    ("x1 + 1)", "unmatched `)`", 7),
    ("x1 +", "missing operand after `+`", 4),
    ("x1 ^ 2", "write `**`", 4),
    ("x1 == 2", "comparisons", 4),
    ("x1, x2", "one expression per entry", 3),
    ("", "empty expression", 1),
    ("   ", "empty expression", 1),
    ("1/0", "evaluates to inf", 1),
    ("1e999", "too large", 1),
    ("x1 % 2", "operator `%` is not supported", 4),
    ("t + x1", "unknown name `t`", 1),
    ("import os", "keyword `import`", 1),
])
def test_rejected_with_column(text, fragment, column):
    with pytest.raises(ExpressionError) as info:
        E.compile_vector([text], NAMES)
    assert fragment in str(info.value)
    assert info.value.column == column
    assert info.value.entry == 0


def test_time_hint():
    with pytest.raises(ExpressionError, match="time-invariant"):
        E.parse_expression("t", ["a"])


def test_too_long_and_too_deep():
    with pytest.raises(ExpressionError, match="too long"):
        E.parse_expression("x1+" * 5000 + "x1", NAMES)
    with pytest.raises(ExpressionError, match="nested too deeply") as info:
        E.parse_expression("(" * 500 + "x1" + ")" * 500, NAMES)
    assert info.value.column == E.MAX_DEPTH + 1
    with pytest.raises(ExpressionError, match="nested too deeply"):
        E.parse_expression("-" * 1000 + "x1", NAMES)
    with pytest.raises(ExpressionError, match="nested too deeply"):
        E.parse_expression("**".join(["x1"] * 400), NAMES)
    # a long flat sum is fine: chains do not nest
    f = E.compile_vector(["+".join(["x1"] * 2000)], NAMES)
    assert f(np.array([1.0, 0.0]))[0] == 2000.0
    # and 100 levels of parentheses are accepted
    assert E.evaluate_constant("(" * E.MAX_DEPTH + "1" + ")" * E.MAX_DEPTH) == 1.0


def test_reserved_variable_names():
    for bad in ["pi", "sin", "lambda", "__x", "1x", "x-y"]:
        with pytest.raises(ExpressionError):
            E.compile_vector(["1"], [bad])


def test_no_eval_in_module():
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(E))
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert not called & {"eval", "exec", "compile", "__import__"}


# --- property: compiled value equals an independent recursive evaluation with math ---------

def _eval_tree(node, x):
    if isinstance(node, E.Num):
        return node.value
    if isinstance(node, E.Var):
        return x[node.index]
    a = [_eval_tree(c, x) for c in node.args]
    ops = {"add": lambda *v: math.fsum(v), "mul": lambda *v: math.prod(v), "neg": lambda v: -v,
           "div": lambda u, v: u / v, "pow": lambda u, v: u ** v, "sin": math.sin, "cos": math.cos,
           "exp": math.exp, "tanh": math.tanh, "atan": math.atan}
    return ops[node.op](*a)


_leaf = st.sampled_from(["x1", "x2", "0.5", "2", "1e-1"])


def _combine(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*"]), children).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(["sin", "cos", "tanh", "atan"]), children).map(lambda t: f"{t[0]}({t[1]})"),
        children.map(lambda c: f"-{c}"),
        children.map(lambda c: f"({c})**2"),
    )


@settings(max_examples=examples(60), deadline=None, derandomize=True)
@given(st.recursive(_leaf, _combine, max_leaves=12))
def test_compiled_matches_reference_evaluation(text):
    f = E.compile_vector([text], NAMES)
    node = E.parse_expression(text, NAMES)
    for x in ([0.3, -1.2], [1.5, 0.25]):
        expected = _eval_tree(node, x)
        assert f(np.array(x))[0] == pytest.approx(expected, rel=1e-12, abs=1e-12)
    # round trip through the printer
    again = E.parse_expression(E.to_string(node), NAMES)
    for x in ([0.3, -1.2], [1.5, 0.25]):
        assert _eval_tree(again, x) == pytest.approx(_eval_tree(node, x), rel=1e-12, abs=1e-12)


@pytest.mark.slow
def test_long_chains_are_linear_and_long_errors_are_windowed():
    assert E.evaluate_constant("+".join(["2"] * 4999)) == 9998.0
    f = E.compile_vector(["*".join(["x1"] * 50) + " - " + "-".join(["x2"] * 3000)], NAMES)
    assert f(np.array([1.0, 1.0]))[0] == 1.0 - 3000
    with pytest.raises(ExpressionError) as info:
        E.parse_expression("x1+" * 3000 + "y", NAMES)
    assert info.value.column == 9001 and info.value.offset == 9000
    assert "(column 9001)" in str(info.value) and len(str(info.value)) < 400


@pytest.mark.parametrize("text", ALL_FUNCTIONS)
def test_single_state_path_equals_batch_path(text):
    f = E.compile_vector([text, "x1 + x2 + 1", "x1 * x2 * 2"], NAMES)
    X = np.random.default_rng(3).uniform(-1.5, 1.5, size=(25, 2))
    with np.errstate(all="ignore"):
        single = np.stack([f(x) for x in X])
        np.testing.assert_allclose(single, f(X), rtol=1e-14, atol=1e-15, equal_nan=True)


def test_single_state_domain_errors_give_numpy_values():
    f = E.compile_vector(["sqrt(x1)", "log(x2)", "exp(1000*x2 + 1000)", "x1/x2", "x1**0.5",
                          "sign(x1)", "min(x1, x2)", "max(x2, x1)"], NAMES)
    with np.errstate(all="ignore"):
        for p in ([-1.0, 0.0], [np.nan, 1.0], [2.0, np.nan]):
            x = np.array(p)
            np.testing.assert_array_equal(f(x), f(x[None, :])[0])
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(f(np.array([-1.0, 0.0]))[:4], [np.nan, -np.inf, np.exp(1000.0), -np.inf])
