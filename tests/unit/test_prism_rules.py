"""Exported models follow the PRISM manual's language rules, and the checker catches each rule.

Every file `coadapt plan --export-prism` writes is checked for several missions and all
three modes, with the battery left out and with it binding; then one deliberately bad
model per rule proves the rule is really checked. Numeric literals round-trip exactly.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from adaptation_manager.errors import ModelCheckingError
from adaptation_manager.planning.plan import PrismArtifact
from adaptation_manager.planning.prism_literals import number
from adaptation_manager.planning.prism_rules import check_prism, require_prism
from adaptation_manager.planning.storm import CheckedModel
from coadapt.cli import main
from coadapt.prism_export import export_prism

SCENARIOS = Path(__file__).resolve().parents[2] / "config" / "scenarios"

# A small model in the style the planners emit; every bad model below changes one thing.
GOOD = """// a good model
mdp

const int N = 3;
const double p_go = 0.25;
global g : [0..N] init 0;
formula low = x<2;
formula lower = low & y;

module first
  x : [0..N] init 1;
  [go] x<N & g=0 -> p_go : (x'=x+1) + 1-p_go : true;
  [] g<N -> (g'=g+1);
endmodule

module second
  y : bool init true;
  [go] lower -> (y'=!y);
  [stop] x=N -> (y'=false);
endmodule

rewards "cost"
  [go] true : (x=1 ? 2.5 : 1);
  low : 1;
endrewards

label "done" = x=N;
"""


def test_the_reference_model_is_clean_and_storm_builds_it() -> None:
    assert check_prism(GOOD) == []
    CheckedModel.build(GOOD, {"p": 'Pmax=? [F "done"]'})


BAD = {
    "global-sync": GOOD.replace("[go] x<N & g=0 -> p_go : (x'=x+1)", "[go] x<N & g=0 -> p_go : (x'=x+1) & (g'=1)"),
    "foreign-write": GOOD.replace("[stop] x=N -> (y'=false);", "[stop] x=N -> (y'=false) & (x'=0);"),
    "double-assign": GOOD.replace("(y'=!y)", "(y'=!y) & (y'=true)"),
    "keyword": GOOD.replace("y : bool init true;", "y : bool init true;\n  max : bool init true;"),
    "duplicate": GOOD.replace("formula lower", "formula x = 1;\nformula lower"),
    "range": GOOD.replace("x : [0..N] init 1;", "x : [0..N] init 4;"),
    "type": GOOD.replace("[] g<N -> (g'=g+1);", "[] g<N -> (g'=g/2);"),
    "undeclared": GOOD.replace('low : 1;', 'low : 1;\n  [fly] true : 1;'),
    "formula-order": GOOD.replace("formula low = x<2;", "formula low = x<2 & lower;"),
    "init": GOOD.replace('label "done"', 'init x=1 endinit\nlabel "done"'),
    "label-name": GOOD.replace('label "done"', 'label "deadlock" = false;\nlabel "done"'),
    "function": GOOD.replace("(x=1 ? 2.5 : 1)", "ite(x=1, 2.5, 1)"),
    "syntax": GOOD.replace("(g'=g+1)", "(g'=g^1)"),
    "literal": GOOD.replace("const int N = 3;", "const int N = 3;\nconst int BIG = 4294967296;"),
}


@pytest.mark.parametrize("rule", sorted(BAD))
def test_each_rule_catches_its_breach(rule: str) -> None:
    assert BAD[rule] != GOOD, "the mutation must change the model"
    rules = {v.rule for v in check_prism(BAD[rule])}
    assert rule in rules, check_prism(BAD[rule])


@pytest.mark.parametrize(("text", "rule"), [
    # a probability that is a Boolean is no probability
    (GOOD.replace("p_go : (x'=x+1) + 1-p_go : true", "x=1 : (x'=x+1) + 1-p_go : true"), "type"),
    # a guard must be Boolean
    (GOOD.replace("[stop] x=N", "[stop] x+N"), "type"),
    # a reward item's value must be numeric, its guard Boolean
    (GOOD.replace("low : 1;", "low : true;"), "type"),
    (GOOD.replace("low : 1;", "x : 1;"), "type"),
    # a label refers to declared things
    (GOOD.replace('label "done" = x=N;', 'label "done" = z=N;'), "undeclared"),
    # a formula that uses itself
    (GOOD.replace("formula low = x<2;", "formula low = low | x<2;"), "formula-order"),
    # an empty range and a non-constant bound
    (GOOD.replace("g : [0..N]", "g : [N..0]"), "range"),
    (GOOD.replace("x : [0..N] init 1;", "x : [0..g] init 1;"), "undeclared"),
    # `<=>` is one token: spaced out it is no operator
    (GOOD.replace("formula lower = low & y;", "formula lower = low < = > y;"), "syntax"),
    # `5.` is no PRISM literal (digits must follow the point)
    (GOOD.replace("const double p_go = 0.25;", "const double p_go = 5.;"), "syntax"),
    # Storm-only functions and operators
    (GOOD.replace("(x=1 ? 2.5 : 1)", "sqrt(2)"), "function"),
    (GOOD.replace("(g'=g+1)", "(g'=mod(g, 2) + g % 2)"), "syntax"),
    # both an init block and initial values, twice the model type
    (GOOD.replace("mdp\n", "mdp\ndtmc\n"), "init"),
    # a double constant given to an int constant
    (GOOD.replace("const int N = 3;", "const int N = 3.5;"), "type"),
    # two modules, labels or reward structures with one name
    (GOOD.replace("module second", "module first"), "duplicate"),
    (GOOD + 'label "done" = true;\n', "duplicate"),
])
def test_more_breaches_are_caught(text: str, rule: str) -> None:
    assert rule in {v.rule for v in check_prism(text)}, check_prism(text)


def test_require_prism_names_the_rule_and_line() -> None:
    with pytest.raises(ModelCheckingError, match=r"broken\.prism breaks the PRISM language rules: line 12: glob"):
        require_prism(BAD["global-sync"], "broken.prism")
    require_prism(GOOD, "good.prism")


def test_the_export_writes_nothing_when_a_model_breaks_a_rule(tmp_path: Path) -> None:
    artifacts = [PrismArtifact("good", GOOD, {}, {}), PrismArtifact("bad", BAD["foreign-write"], {}, {})]
    with pytest.raises(ModelCheckingError, match=r"bad\.prism"):
        export_prism(artifacts, tmp_path / "out")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("value", [3e-18, 1 / 3, 1e300, 0.1 + 0.2, 2.5, 7132.0, 2.0**31, 1e-300, 123456789.123456789])
def test_numeric_literals_round_trip_and_are_prism(value: float) -> None:
    text = number(value)
    assert float(text) == value
    model = GOOD.replace("const double p_go = 0.25;", f"const double p_go = 0.25;\nconst double V = {text};")
    assert check_prism(model) == []
    # Storm reads it too and keeps its magnitude (it may differ in the last bit: Storm's
    # decimal-to-double conversion is not correctly rounded)
    built = CheckedModel.build(GOOD.replace("low : 1;", f"low : {text};"), {"r": 'R{"cost"}min=? [F "done"]'})
    assert built.states > 0


def test_tiny_values_no_longer_vanish() -> None:
    assert number(3e-18) != "0" and float(number(3e-18)) == 3e-18


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, 5e-324])
def test_values_prism_or_storm_cannot_read_are_refused(value: float) -> None:
    with pytest.raises(ValueError):
        number(value)


# (scenario, mode, --battery, how the task model treats the battery: "left out" when it cannot
# bind, "plans" when route plans needing more are dropped, "unit" when it is a state variable)
MISSIONS = [
    ("kinect_failure.json", "coadapt", None, "left out"),
    ("kinect_failure.json", "arch-only", None, "left out"),
    ("lights_out.json", "coadapt", None, "left out"),
    ("low_battery.json", "coadapt", None, "plans"),
    ("low_battery.json", "arch-only", None, "plans"),
    ("low_battery.json", "monolithic", None, "unit"),
    ("kinect_failure.json", "monolithic", None, "left out"),
    ("kinect_failure.json", "coadapt", "600", "plans"),
]
BATTERY_COMMENTS = {"left out": "// battery left out", "plans": "// battery: plans needing more than",
                    "unit": "// battery unit: "}


@pytest.mark.parametrize(("scenario", "mode", "battery", "binding"), MISSIONS)
def test_every_exported_file_follows_the_prism_rules(tmp_path: Path, scenario: str, mode: str,
                                                     battery: str | None, binding: str) -> None:
    out = tmp_path / "export"
    argv = ["plan", "--scenario", str(SCENARIOS / scenario), "--mode", mode, "--export-prism", str(out)]
    if battery is not None:
        argv += ["--battery", battery]
    assert main(argv) in (0, 1)
    models = sorted(out.glob("*.prism"))
    assert any(p.name == "reconfiguration.prism" for p in models)
    assert any(p.name.startswith("task_") for p in models)
    for path in models:
        assert check_prism(path.read_text()) == [], path.name
    task_models = [p.read_text() for p in models if p.name.startswith("task_")]
    assert any(BATTERY_COMMENTS[binding] in text for text in task_models), "the missions must cover every case"


def test_the_cp3_map_exports_are_prism(tmp_path: Path, cp3_map_path: Path) -> None:
    out = tmp_path / "export"
    assert main(["plan", "--map", str(cp3_map_path), "--start", "l2", "--target", "l15", "--battery", "920",
                 "--export-prism", str(out)]) in (0, 1)
    for path in sorted(out.glob("*.prism")):
        assert check_prism(path.read_text()) == [], path.name
