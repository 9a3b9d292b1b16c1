"""`tamp` command line: JSON output, FD-style text, exit codes, plan files, one-line errors."""
import json

import pytest

from conftest import REFERENCE, domain_files, reference_or_skip
from tamp.cli import main
from tamp import exitcodes


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def bw(problem):
    ref = reference_or_skip()
    return ref / "problems" / "domain.pddl", ref / "problems" / f"{problem}.pddl"


def test_json_output_has_the_documented_keys(capsys, optimal):
    code, out, _ = run(capsys, "plan", *bw("bw-06-02"), "--heuristic", "lmcut", "--json")
    r = json.loads(out)
    assert code == exitcodes.SUCCESS
    for key in ("solved", "status", "plan", "plan_length", "plan_cost", "expanded", "evaluated",
                "generated", "search_time", "total_time", "initial_h"):
        assert key in r, key
    assert r["solved"] and r["status"] == "solved" and r["plan_length"] == optimal["bw-06-02"]
    assert all(a.startswith("(") and a == a.lower() for a in r["plan"])
    assert isinstance(r["initial_h"], int)


def test_text_output_is_fast_downward_style(capsys):
    code, out, _ = run(capsys, "plan", *bw("bw-04-03"), "--heuristic", "hmax")
    lines = out.splitlines()
    assert code == 0
    assert "Initial heuristic value for hmax: 4" in lines  # reference log: 4
    assert "Plan length: 8 step(s)." in lines
    for prefix in ("Expanded ", "Evaluated ", "Generated ", "Search time: ", "Total time: "):
        assert any(l.startswith(prefix) for l in lines), prefix


def test_plan_file_is_written_and_validates(capsys, tmp_path):
    plan = tmp_path / "plan.txt"
    code, _, _ = run(capsys, "plan", *bw("bw-05-00"), "--plan-file", plan)
    assert code == 0 and plan.read_text().endswith("; cost = 10 (unit cost)\n")
    code, out, _ = run(capsys, "validate", *bw("bw-05-00"), plan)
    assert code == 0 and out.strip() == "Plan valid, cost 10."


def test_exit_codes_for_each_outcome(capsys, tmp_path):
    dom, prob = bw("bw-03-00")
    text = prob.read_text()
    (tmp_path / "unsolvable.pddl").write_text(text[:text.index("(:goal")] + "(:goal (on b1 b1)))")
    assert run(capsys, "plan", dom, tmp_path / "unsolvable.pddl")[0] == exitcodes.UNSOLVABLE
    code, out, _ = run(capsys, "plan", *bw("bw-12-00"), "--heuristic", "hmax", "--time-limit", "0.3", "--json")
    assert code == exitcodes.OUT_OF_TIME and json.loads(out)["status"] == "timeout"
    assert json.loads(out)["expanded"] > 0
    code, out, _ = run(capsys, "plan", *bw("bw-12-00"), "--heuristic", "hmax", "--memory-limit", "1", "--json")
    assert code == exitcodes.OUT_OF_MEMORY and json.loads(out)["status"] == "memory"


def test_bad_input_gives_one_line_and_a_distinct_code(capsys, tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain d)\n (:predicates (p))\n (:action a :parameters ()\n :effect (p))")
    code, out, err = run(capsys, "plan", bad, domain_files("gripper", "p04")[1])
    assert code == exitcodes.BAD_INPUT and out == ""
    assert err.count("\n") == 1 and f"{bad}:4:" in err and "expected" in err
    cond = tmp_path / "cond.pddl"
    cond.write_text("(define (domain d) (:requirements :strips :conditional-effects) (:predicates (p))"
                    " (:action a :parameters () :precondition (p) :effect (when (p) (p))))")
    code, _, err = run(capsys, "plan", cond, bad)
    assert code == exitcodes.UNSUPPORTED and "unsupported requirement :conditional-effects" in err


def test_existing_plan_file_survives_a_failed_run(capsys, tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("(pick-up b1)\n")
    dom, prob = bw("bw-12-00")
    code, _, _ = run(capsys, "plan", dom, prob, "--heuristic", "hmax", "--time-limit", "0.2", "--plan-file", plan)
    assert code == exitcodes.OUT_OF_TIME and plan.read_text() == "(pick-up b1)\n"


@pytest.mark.parametrize("argv", [["plan", "d", "p", "--time-limit", "-3"], ["plan", "d", "p", "--heuristic", "nope"],
                                  ["plan", "d", "p", "--search", "dfs"], ["plan", "d", "p", "--weight", "x"]])
def test_bad_cli_values_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == exitcodes.USAGE
    assert "error: argument" in capsys.readouterr().err


def test_plan_and_execute_plans_the_default_scene(capsys):
    code, out, _ = run(capsys, "plan-and-execute", "--plan-only")
    assert code == 0
    assert "Plan length: 8 step(s)." in out and "4 pick-and-place skill(s)" in out
    assert "1. pick red, place it on a free slot" in out and "4. pick yellow, place it on cube green" in out


def test_unwritable_plan_file_is_one_line(capsys, tmp_path):
    code, _, err = run(capsys, "plan", *bw("bw-03-01"), "--plan-file", tmp_path / "missing" / "plan.txt")
    assert code == exitcodes.BAD_INPUT and "cannot write plan file" in err and err.count("\n") == 1
