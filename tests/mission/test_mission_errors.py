"""Bad mission files: a clear MissionError with file, line, column and key path; exit code 2.

Each case mutates a valid mission.  The expected position is found independently of the loader:
by searching the text for a marker (``marker``, plus ``shift`` characters).
"""

from __future__ import annotations

import pytest

import ltlplan
from ltlplan.cli import main
from ltlplan.errors import MissionError

BASE = """\
system:
  states: [x1, x2]
  inputs: [u]
  f: ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
  g: [["0"], ["cos(2*x1) + 2"]]
initial_state: [1.0, -1.0]
trajectories:
  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
  z2: {type: constant, point: [-1.5, -1.5]}
regions:
  box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}
predicates:
  p1: {track: z1, epsilon: 0.6}
  p2: {track: z2, epsilon: 0.6}
  p3: {inside: box}
specification:
  cosafe: "F p2 & (!p2 U p1)"
  safe: "G p3"
"""


def _sub(old: str, new: str, text: str = BASE) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def _pos(text: str, marker: str, shift: int = 0, occurrence: int = 1) -> tuple[int, int]:
    i = -1
    for _ in range(occurrence):
        i = text.index(marker, i + 1)
    i += shift
    line = text.count("\n", 0, i) + 1
    col = i - (text.rfind("\n", 0, i) + 1) + 1
    return line, col


# (id, text, message fragments, key path, marker or None for (1, 1), shift)
CASES = [
    ("unknown-key-top", BASE + "simulaton: {}\n", ["unknown key `simulaton`", "did you mean `simulation`?"],
     "simulaton", "simulaton", 0),
    ("unknown-key-nested", _sub("epsilon: 0.6}\n  p2", "epsilno: 0.6}\n  p2"),
     ["unknown key `epsilno`", "did you mean `epsilon`?"], "predicates.p1.epsilno", "epsilno", 0),
    ("wrong-type", _sub("epsilon: 0.6}\n  p2", "epsilon: [0.6]}\n  p2"),
     ["expected a number, found a list"], "predicates.p1.epsilon", "[0.6]", 0),
    ("wrong-type-string", _sub("epsilon: 0.6}\n  p2", "epsilon: small}\n  p2"),
     ["expected a number or a constant expression", "unknown name `small`"], "predicates.p1.epsilon", "small", 0),
    ("wrong-type-bool", _sub("safe: \"G p3\"", "safe: true"),
     ["expected a string, found the boolean true"], "specification.safe", "true", 0),
    ("missing-key-top", BASE.split("specification:")[0],
     ["missing key `specification` (the temporal-logic mission)"], None, None, 0),
    ("missing-key-nested", _sub('  cosafe: "F p2 & (!p2 U p1)"\n', ""),
     ["missing key `cosafe` in `specification`"], "specification", 'safe: "G p3"', 0),
    ("f-dimension", _sub('"-x1 + x2", ', '"-x1 + x2", "x1", '),
     ["f has 3 entries but there are 2 states"], "system.f", '["-x1', 0),
    ("g-rows", _sub('g: [["0"], ["cos(2*x1) + 2"]]', 'g: [["0"]]'),
     ["g has 1 row but there are 2 states"], "system.g", '[["0"]]', 0),
    ("g-columns", _sub('g: [["0"], ["cos(2*x1) + 2"]]', 'g: [["0"], ["cos(2*x1) + 2", "1"]]'),
     ["row 1 of g has 2 entries but there is 1 input (u)"], "system.g[1]", '["cos', 0),
    ("H-shape", _sub("H: [[0, 0.5], [-0.5, 0]]", "H: [[0, 0.5]]"),
     ["H must have 2 rows, found 1"], "trajectories.z1.H", "[[0, 0.5]]", 0),
    ("H-row", _sub("H: [[0, 0.5], [-0.5, 0]]", "H: [[0, 0.5], [-0.5]]"),
     ["row 1 of H has 1 entry, expected 2"], "trajectories.z1.H[1]", "[-0.5]", 0),
    ("initial-state-length", _sub("initial_state: [1.0, -1.0]", "initial_state: [1.0, -1.0, 0]"),
     ["expected 2 values (one per state: x1, x2), found 3"], "initial_state", "[1.0, -1.0, 0]", 0),
    ("initial-state-mapping", _sub("initial_state: [1.0, -1.0]", "initial_state: {x1: 1.0, y2: 0}"),
     ["unknown state `y2`", "did you mean `x2`?"], "initial_state.y2", "y2", 0),
    ("undefined-trajectory", _sub("track: z1", "track: z9"),
     ["undefined trajectory `z9`", "did you mean"], "predicates.p1.track", "z9", 0),
    ("undefined-region", _sub("inside: box", "inside: bx"),
     ["undefined region `bx`", "did you mean `box`?"], "predicates.p3.inside", "bx", 0),
    ("atom-not-predicate", _sub("(!p2 U p1)", "(!p2 U p4)"),
     ["`p4` in the co-safe formula is not a predicate"], "specification.cosafe", "p4", 0),
    ("atom-not-predicate-safe", _sub('safe: "G p3"', 'safe: "G p3 & G arena"'),
     ["`arena` in the safe formula is not a predicate"], "specification.safe", "arena", 0),
    ("formula-syntax", _sub('"F p2 & (!p2 U p1)"', '"F p2 & (!p2 U p1"'),
     ["formula syntax error", "missing closing parenthesis"], "specification.cosafe", 'p1"', 2),
    ("formula-syntax-operand", _sub('"F p2 & (!p2 U p1)"', '"F p2 & & p1"'),
     ["formula syntax error", "missing right operand"], "specification.cosafe", "& p1", 0),
    ("formula-syntax-block", _sub('  cosafe: "F p2 & (!p2 U p1)"\n', "  cosafe: |\n    F p2 &\n    (!p2 U U p1)\n"),
     ["formula syntax error"], "specification.cosafe", "U p1", 0),
    ("not-cosafe", _sub('"F p2 & (!p2 U p1)"', '"F p2 & G p1"'),
     ["not allowed in the co-safe part", "G is a safety operator", "\n    F p2 & G p1\n           ^^^^"], "specification.cosafe", "G p1", 0),
    ("not-safe", _sub('safe: "G p3"', 'safe: "G p3 & F p1"'),
     ["not allowed in the safe part", "F is a guarantee operator"], "specification.safe", "F p1", 0),
    ("polytope-empty-interior",
     _sub("box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}",
          "box: {type: polytope, A: [[1, 0], [1, 1], [0, 1]], lower: [0, 5, 0], upper: [1, 6, 1]}"),
     ["empty interior"], "regions.box", "{type: polytope", 0),
    ("box-lower-above-upper", _sub("x1: [-30, 30]", "x1: [30, -30]"),
     ["empty interior: lower bound 30 is not below upper bound -30"], "regions.box.bounds.x1", "[30, -30]", 0),
    ("polytope-zero-row",
     _sub("box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}",
          "box: {type: polytope, A: [[1, 0], [0, 0]], lower: [-1, -1], upper: [1, 1]}"),
     ["row 1 of A is zero"], "regions.box.A[1]", "[0, 0]", 0),
    ("polytope-parallel-rows",
     _sub("box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}",
          "box: {type: polytope, A: [[1, 0], [0, 1], [-2, 0]], lower: [-1, -1, -1], upper: [1, 1, 1]}"),
     ["row 2 of A is parallel to row 0"], "regions.box.A[2]", "[-2, 0]", 0),
    ("polytope-A-columns",
     _sub("box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}",
          "box: {type: polytope, A: [[1, 0, 0]], lower: [-1], upper: [1]}"),
     ["row 0 of A has 3 entries, expected 2"], "regions.box.A[0]", "[1, 0, 0]", 0),
    ("polytope-bounds-length",
     _sub("box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}",
          "box: {type: polytope, A: [[1, 0], [0, 1]], lower: [-1], upper: [1, 1]}"),
     ["lower has 1 entry but A has 2 rows"], "regions.box.lower", "[-1]", 0),
    ("box-unknown-state", _sub("x2: [-30, 30]", "x3: [-30, 30]"),
     ["unknown state `x3`"], "regions.box.bounds.x3", "x3", 0),
    ("epsilon-zero", _sub("epsilon: 0.6}\n  p2", "epsilon: 0}\n  p2"),
     ["must be > 0, got 0"], "predicates.p1.epsilon", "0}\n  p2", 0),
    ("epsilon-negative", _sub("epsilon: 0.6}\n  p2", "epsilon: -0.1}\n  p2"),
     ["must be > 0, got -0.1"], "predicates.p1.epsilon", "-0.1", 0),
    ("nan", _sub("epsilon: 0.6}\n  p2", "epsilon: .nan}\n  p2"),
     ["`.nan` is not a finite number"], "predicates.p1.epsilon", ".nan", 0),
    ("inf", _sub("initial_state: [1.0, -1.0]", "initial_state: [.inf, -1.0]"),
     ["`.inf` is not a finite number"], "initial_state[0]", ".inf", 0),
    ("python-tag", _sub("initial_state: [1.0, -1.0]", "initial_state: !!python/object/apply:os.system ['echo hi']"),
     ["YAML tag !!python/object/apply:os.system is not allowed"], "initial_state", "!!python", 0),
    ("python-name-tag", _sub("initial_state: [1.0, -1.0]", "initial_state: !!python/name:os.system ''"),
     ["YAML tag !!python/name:os.system is not allowed"], "initial_state", "!!python", 0),
    ("local-tag", _sub("epsilon: 0.6}\n  p2", "epsilon: !secret 0.6}\n  p2"),
     ["YAML tag !secret is not allowed"], "predicates.p1.epsilon", "!secret", 0),
    ("unquoted-negation", _sub('cosafe: "F p2 & (!p2 U p1)"', "cosafe: !p2 U p1"),
     ["YAML tag !p2 is not allowed", "YAML reads a leading `!` as a tag", "put it in quotes"],
     "specification.cosafe", "!p2", 0),
    ("unquoted-box", _sub('safe: "G p3"', "safe: [] p3"),
     ["YAML syntax error"], None, "p3\n", 0),
    ("formula-as-list", _sub('safe: "G p3"', "safe: [p3]"),
     ["expected a string, found a list", "put the text in quotes"], "specification.safe", "[p3]", 0),
    ("duplicate-key", _sub("  p3: {inside: box}\n", "  p3: {inside: box}\n  p1: {inside: box}\n"),
     ["duplicate key `p1` (first defined on line 13)"], "predicates.p1", "p1: {inside", 0),
    ("merge-key", _sub("  p3: {inside: box}\n", "  p3: {<<: {inside: box}}\n"),
     ["merge keys (<<) are not supported"], "predicates.p3", "<<", 0),
    ("recursive-alias", BASE + "controller: &c {name: barrier-actor-critic, params: {Q: *c}}\n",
     ["recursive alias"], "controller.params.Q", "&c", 0),
    ("non-mapping-top", "- system\n- predicates\n", ["top level of a mission file must be a mapping", "found a list"],
     None, None, 0),
    ("scalar-top", "just a string\n", ["must be a mapping", "found a single value"], None, None, 0),
    ("empty-file", "", ["the mission file is empty"], None, None, 0),
    ("comments-only", "# nothing here\n", ["the mission file is empty"], None, None, 0),
    ("yaml-syntax", _sub("  p3: {inside: box}\n", "  p3: {inside: box\n"), ["YAML syntax error", "while parsing a flow mapping"],
     None, "specification:", 13),
    ("two-documents", BASE + "---\nname: again\n", ["YAML syntax error", "expected a single document"],
     None, "---", 0),
    ("expr-import", _sub('"-x1 + x2", ', "\"__import__('os').system('ls')\", "),
     ["invalid expression", "names starting with `__`"], "system.f[0]", "__import__", 0),
    ("expr-unknown-name", _sub('"-x1 + x2", ', '"-x1 + x3", '),
     ["unknown name `x3`", "did you mean"], "system.f[0]", "x3", 0),
    ("expr-attribute", _sub('["cos(2*x1) + 2"]', '["x1.__class__"]'),
     ["attribute access is not allowed"], "system.g[1][0]", ".__class__", 0),
    ("expr-arity", _sub('["cos(2*x1) + 2"]', '["atan2(x1) + 2"]'),
     ["atan2 takes 2 arguments, got 1"], "system.g[1][0]", "atan2", 0),
    ("expr-unknown-function", _sub('["cos(2*x1) + 2"]', '["cosine(2*x1) + 2"]'),
     ["unknown function `cosine`; did you mean `cos`?"], "system.g[1][0]", "cosine", 0),
    ("expr-lambda", _sub('"-x1 + x2", ', '"lambda: x1", '),
     ["keyword `lambda`"], "system.f[0]", "lambda", 0),
    ("state-name-reserved", _sub("states: [x1, x2]", "states: [x1, pi]"),
     ["state name `pi` is reserved"], "system.states[1]", "pi]", 0),
    ("state-name-duplicate", _sub("states: [x1, x2]", "states: [x1, x1]"),
     ["duplicate state name `x1`"], "system.states[1]", "x1]", 0),
    ("system-two-forms", _sub("  inputs: [u]\n", "  inputs: [u]\n  model: paper\n"),
     ["`f` and `model` cannot be used together"], "system", "states:", 0),
    ("system-no-form", _sub("  f: [", "  ff: [").replace("  g: [[", "  gg: [["),
     ["expected one of the keys `f`, `model`, `entry_point`"], "system", "states:", 0),
    ("model-unknown", _sub(BASE.split("initial_state")[0], "system:\n  model: papr\n"),
     ["unknown model `papr`", "did you mean `paper`?"], "system.model", "papr", 0),
    ("model-unknown-param",
     _sub(BASE.split("initial_state")[0], "system:\n  model: double_integrator_2d\n  params: {dampin: 1}\n"),
     ["model `double_integrator_2d` has no parameter `dampin`", "did you mean `damping`?"],
     "system.params.dampin", "dampin", 0),
    ("entry-point-not-allowed",
     _sub(BASE.split("initial_state")[0],
          "system:\n  entry_point: ltlplan.systems.models:get_model\n  allow_python: false\n"),
     ["set `allow_python: true`"], "system.allow_python", "false", 0),
    ("entry-point-missing-function",
     _sub(BASE.split("initial_state")[0], "system:\n  entry_point: ltlplan.systems.models:nothing\n  allow_python: true\n"),
     ["has no function `nothing`"], "system.entry_point", "ltlplan.systems", 0),
    ("trajectory-unknown-type", _sub("type: constant", "type: konstant"),
     ["unknown type `konstant`", "did you mean `constant`?"], "trajectories.z2.type", "konstant", 0),
    ("predicate-two-kinds", _sub("p3: {inside: box}", "p3: {inside: box, track: z1}"),
     ["`track` and `inside` cannot be used together"], "predicates.p3", "{inside: box, track", 0),
    ("predicate-name", _sub("  p3: {inside: box}\n", "  P3: {inside: box}\n"),
     ["`P3` cannot be a predicate name"], "predicates.P3", "P3", 0),
    ("track-unknown-state", _sub("track: z1, epsilon: 0.6}", "track: z1, epsilon: 0.6, states: [x1, y]}"),
     ["unknown state `y`"], "predicates.p1.states[1]", "y]", 0),
    ("exclusive-unknown", BASE + "  exclusive: [[p1, q2]]\n",
     ["`q2` is not a predicate", "did you mean `p2`?"], "specification.exclusive[0][1]", "q2", 0),
    ("constraint-temporal", BASE + "  constraints: [\"!(p1 & G p2)\"]\n",
     ["constraints are propositional: `G` is a temporal operator"], "specification.constraints[0]", "G p2", 0),
    ("controller-unknown", BASE + "controller: {name: barrier-actor-critc}\n",
     ["unknown controller `barrier-actor-critc`", "did you mean `barrier-actor-critic`?"],
     "controller.name", "barrier-actor-critc", 0),
    ("controller-unknown-param", BASE + "controller: {params: {input_bnd: 5}}\n",
     ["has no parameter `input_bnd`", "did you mean `input_bound`?"], "controller.params.input_bnd", "input_bnd", 0),
    ("controller-check-params", BASE + "controller: {params: {input_bound: -1}}\n",
     ["input_bound (lambda) must be"], "controller.params.input_bound", "-1}", 0),
    ("simulation-negative", BASE + "simulation: {stage_time: -5}\n",
     ["must be > 0, got -5"], "simulation.stage_time", "-5", 0),
    ("simulation-seed", BASE + "simulation: {seed: 1.5}\n",
     ["expected an integer, found the number 1.5"], "simulation.seed", "1.5}", 0),
    ("circle-radius", _sub("z2: {type: constant, point: [-1.5, -1.5]}",
                           "z2: {type: circle, center: [0, 0], radius: 0, omega: 1}"),
     ["must be > 0, got 0"], "trajectories.z2.radius", "0, omega", 0),
    ("expression-trajectory-dimension", _sub("z2: {type: constant, point: [-1.5, -1.5]}",
                                             "z2: {type: expression, h: [\"x2\"], z0: [0, 1]}"),
     ["h has 1 entry but z has the state dimension 2"], "trajectories.z2.h", "[\"x2\"]", 0),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_mission(case, tmp_path, capsys):
    name, text, fragments, key, marker, shift = case
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    line, col = _pos(text, marker, shift) if marker is not None else (1, 1)
    with pytest.raises(MissionError) as info:
        ltlplan.load_mission(path)
    err = info.value
    for frag in fragments:
        assert frag in str(err), (frag, str(err))
    assert err.key == key
    assert (err.line, err.column) == (line, col), str(err)
    assert err.path == str(path)
    # the command line: exit code 2, the message with file:line:column, no traceback
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.startswith(f"ltlplan: error: {path}:{line}:{col}: ")
    assert (key or "") in out.err and "Traceback" not in out.err
    for frag in fragments:
        assert frag in out.err


def test_file_over_size_limit(tmp_path, capsys):
    path = tmp_path / "big.yaml"
    path.write_text(BASE + "# " + "x" * 1_100_000 + "\n")
    with pytest.raises(MissionError, match=r"file too large \(\d+ bytes; the limit is 1000000 bytes\)"):
        ltlplan.load_mission(path)
    assert main(["check", str(path)]) == 2
    assert "file too large" in capsys.readouterr().err


@pytest.mark.slow
def test_alias_bomb(tmp_path, capsys):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"a{i}: &a{i} [{refs}]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MissionError, match="alias bomb"):
        ltlplan.load_mission(path)
    assert main(["check", str(path)]) == 2


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(BASE.encode() + b"name: caf\xe9\n")
    with pytest.raises(MissionError, match="not valid UTF-8") as info:
        ltlplan.load_mission(path)
    assert info.value.line == BASE.count("\n") + 1


def test_missing_file(tmp_path):
    assert main(["check", str(tmp_path / "nope.yaml")]) == 2


def test_base_is_valid(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(BASE)
    m = ltlplan.load_mission(path)
    assert m.name == "ok"
    assert m.where("specification.cosafe") == _pos(BASE, '"F p2')


def test_aliases_are_allowed_when_small(tmp_path):
    text = _sub("  p2: {track: z2, epsilon: 0.6}", "  p2: {track: z2, epsilon: *eps}").replace(
        "epsilon: 0.6}\n  p2", "epsilon: &eps 0.6}\n  p2")
    path = tmp_path / "alias.yaml"
    path.write_text(text)
    assert ltlplan.load_mission(path).predicates["p2"].epsilon == 0.6


def test_formula_hint_is_printed_once(tmp_path, capsys):
    """The parser's hints carry their own `hint: ` prefix; the mission error printed
    `hint: hint: separate operators with spaces` (probe, session 4)."""
    path = tmp_path / "m.yaml"
    path.write_text(_sub('safe: "G p3"', 'safe: "GF p3"'))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "did you mean `G F`?" in err
    assert "hint: separate operators with spaces" in err and "hint: hint:" not in err


def test_a_file_name_that_is_no_mission_name_needs_a_name_key(tmp_path, capsys):
    # main: `ü名.yaml` without `name:` skipped the name rule (the file's name named the output
    # folder unchecked); with `name:` the same file is fine
    path = tmp_path / "ü名.yaml"
    path.write_text(BASE, encoding="utf-8")
    with pytest.raises(MissionError, match="its file's name `ü名` is no valid mission name") as exc:
        ltlplan.load_mission(path)
    assert exc.value.key == "name" and "add a line `name: my_mission`" in exc.value.hint
    assert main(["check", str(path)]) == 2
    assert "ü名.yaml" in capsys.readouterr().err
    path.write_text("name: named\n" + BASE, encoding="utf-8")
    assert ltlplan.load_mission(path).name == "named"
