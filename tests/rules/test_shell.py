"""Each rule file runs from a shell on an example facts file, with ``hypograph-clingo``."""

from __future__ import annotations

import subprocess
import sys

from reasoner.resources import rules_dir


def _clingo(*args: str) -> str:
    done = subprocess.run([sys.executable, "-m", "reasoner.clingo_command", *args],
                          capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode in (10, 20, 30), done.stderr   # clingo's SAT / UNSAT / OPTIMUM codes
    return done.stdout


def test_association_prints_both_optimal_hypotheses_from_a_shell() -> None:
    rules = rules_dir()
    out = _clingo(str(rules / "association.lp"), str(rules / "examples" / "three_truss_two_detections.lp"),
                  "--opt-mode=optN", "0", "--quiet=1")
    assert "OPTIMUM FOUND" in out
    assert "assign(d1,truss1) assign(d2,truss2)" in out
    assert "assign(d1,truss2) assign(d2,truss3)" in out


def test_decide_plans_a_targeted_look_per_open_hypothesis_from_a_shell() -> None:
    rules = rules_dir()
    out = _clingo(str(rules / "decide.lp"), str(rules / "examples" / "decide_after_scan.lp"))
    assert "plan(skill_b,h1,truss3)" in out and "plan(skill_b,h2,truss1)" in out
    assert "next(skill_b,h2,truss1)" in out
