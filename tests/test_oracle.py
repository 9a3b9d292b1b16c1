"""The Fast Downward log parser (reference logs), the bundled Fast Downward oracle, the vendored subset."""
import csv

import pytest

from conftest import VENDORED_REFERENCE, full_reference, ref_problem, reference
from planner.oracle import parse_fd_log, run_fast_downward


def log(name, root=None):
    return ((root or reference()) / "scorpion" / "logs" / f"{name}.log").read_text()


def test_parses_a_solved_log():
    run = parse_fd_log(log("bw-05-00.astar-lmcut"))
    assert run.solved and run.status == "solved" and run.plan_length == 10
    assert (run.expanded, run.evaluated, run.generated, run.initial_h) == (22, 43, 62, 7)
    assert run.expanded_until_last_jump == 10
    assert run.plan[0] == "(unstack b5 b1)" and run.search_time == 0.000723


def test_parses_a_timed_out_log_with_partial_counts():
    run = parse_fd_log(log("bw-13-07.astar-lmcut"))
    assert not run.solved and run.status == "timeout" and run.plan == []
    assert (run.expanded, run.evaluated, run.initial_h) == (628050, 1857930, 23)


def check_summary_agrees_with_logs(rows, root):
    for (problem, config), row in rows:
        run = parse_fd_log(log(f"{problem}.{config}", root))
        assert run.solved == (row["solved"] == "1"), (problem, config)
        if run.solved:
            assert run.plan_length == int(row["plan_length"]) and run.expanded == int(row["expanded"])


def test_summary_agrees_with_the_vendored_logs():
    rows = list(csv.DictReader(open(VENDORED_REFERENCE / "scorpion" / "summary.csv")))
    keyed = {(r["problem"], r["config"]): r for r in rows}
    logs = sorted(p.stem.partition(".") for p in (VENDORED_REFERENCE / "scorpion" / "logs").glob("*.log"))
    assert len(logs) == 5
    check_summary_agrees_with_logs([((p, c), keyed[(p, c)]) for p, _, c in logs], VENDORED_REFERENCE)


def test_summary_agrees_with_the_logs(summary):
    ref = full_reference()
    check_summary_agrees_with_logs(list(summary.items())[::17], ref)


def test_vendored_subset_is_a_copy_of_the_full_reference():
    """tests/data/make_subset.py copies problems and logs unchanged, and the csv rows of the vendored
    problems (the summary with fewer columns): check the vendored data still says what the full set says."""
    full = full_reference()
    files = sorted(p.relative_to(VENDORED_REFERENCE) for p in VENDORED_REFERENCE.rglob("*")
                   if p.is_file() and p.suffix != ".csv")
    assert len(files) >= 20
    for rel in files:
        assert (VENDORED_REFERENCE / rel).read_bytes() == (full / rel).read_bytes(), rel
    problems = {p.stem for p in (VENDORED_REFERENCE / "problems").glob("bw-*.pddl")}
    for table, key in (("optimal.csv", ("problem",)), ("scorpion/summary.csv", ("problem", "config"))):
        ours = list(csv.DictReader(open(VENDORED_REFERENCE / table)))
        theirs = {tuple(r[k] for k in key): r for r in csv.DictReader(open(full / table))}
        assert {tuple(r[k] for k in key) for r in ours} == {k for k in theirs if k[0] in problems}, table
        for r in ours:
            assert all(theirs[tuple(r[k] for k in key)][c] == v for c, v in r.items()), (table, r)


def test_bundled_fast_downward_is_optimal(optimal):
    dom, prob = ref_problem("bw-07-03")
    run = run_fast_downward(dom, prob, "astar-lmcut", time_limit=60)
    assert run.status == "solved" and run.plan_length == optimal["bw-07-03"]
    lama = run_fast_downward(dom, prob, "lama-first", time_limit=60)
    assert lama.solved and lama.plan_length >= optimal["bw-07-03"]


def test_fast_downwards_translation_reads_as_our_task_and_plans_as_fast_downward_does(optimal):
    """benchmarks/ipc/sas_task.py: Fast Downward's output.sas as our Task. A* + LM-cut on it finds
    the optimal plan (valid on our own grounding) with Fast Downward's expansion count."""
    from benchmarks.ipc.sas_task import sas_task
    from planner import load_task
    from planner.oracle import translate
    from planner.heuristics import make_heuristic
    from planner.search import search
    from planner.validate import validate

    dom, prob = ref_problem("bw-07-03")
    task = sas_task(translate(dom, prob))
    ours = load_task(dom, prob).op_names  # the translator drops (stack b b) and (unstack b b): their
    # preconditions are mutex by its invariants (holding b / clear b; on b b never holds); we keep them
    args = lambda o: o.strip("()").split()[1:]
    assert set(task.op_names) == {o for o in ours if len(set(args(o))) == len(args(o))}
    r = search(task, make_heuristic("lmcut", task), "astar")
    assert r.solved and r.plan_cost == optimal["bw-07-03"]
    assert validate(load_task(dom, prob), r.plan).valid
    fd = run_fast_downward(dom, prob, "astar-lmcut", time_limit=60)
    assert (r.expanded, r.expanded_until_last_jump) == (fd.expanded, fd.expanded_until_last_jump)


# A hand-written output.sas: a two-valued and a three-valued variable, one mutex group, action costs.
SAS = """begin_version\n3\nend_version\nbegin_metric\n1\nend_metric\n2
begin_variable\nvar0\n-1\n2\nAtom p()\nNegatedAtom p()\nend_variable
begin_variable\nvar1\n-1\n3\nAtom at(a)\nAtom at(b)\nAtom at(c)\nend_variable
1\nbegin_mutex_group\n2\n1 0\n1 1\nend_mutex_group
begin_state\n1\n0\nend_state\nbegin_goal\n2\n0 0\n1 2\nend_goal\n2
begin_operator\nmove a c\n1\n0 1\n1\n0 1 0 2\n5\nend_operator
begin_operator\nset p\n0\n1\n0 0 -1 0\n2\nend_operator\n0\n"""


def test_an_output_sas_reads_as_our_task_with_its_costs_and_refuses_what_we_do_not_support():
    from benchmarks.ipc.sas_task import sas_task

    task = sas_task(SAS)
    assert task.facts == ("(var0=Atom p())", "(var0=NegatedAtom p())", "(var1=Atom at(a))", "(var1=Atom at(b))",
                          "(var1=Atom at(c))")
    assert task.init.tolist() == [1, 2] and task.goal.tolist() == [0, 4] and task.cost.tolist() == [5, 2]
    facts = lambda part, o: [task.facts[i] for i in getattr(task, f"{part}_idx")[
        getattr(task, f"{part}_ptr")[o]:getattr(task, f"{part}_ptr")[o + 1]]]
    assert task.op_names == ("(move a c)", "(set p)")
    assert facts("pre", 0) == ["(var0=NegatedAtom p())", "(var1=Atom at(a))"] and facts("pre", 1) == []
    assert facts("add", 0) == ["(var1=Atom at(c))"] and facts("add", 1) == ["(var0=Atom p())"]
    assert facts("del", 0) == ["(var1=Atom at(a))"]  # the value the effect requires
    assert facts("del", 1) == ["(var0=NegatedAtom p())"]  # none required: every other value
    assert sas_task(SAS.replace("begin_metric\n1", "begin_metric\n0")).cost.tolist() == [1, 1]
    with pytest.raises(ValueError, match="conditional effect"):
        sas_task(SAS.replace("0 1 0 2\n5", "1 0 0 1 0 2\n5"))
    with pytest.raises(ValueError, match="axioms"):
        sas_task(SAS.replace("end_operator\n0\n", "end_operator\n1\n"))
    with pytest.raises(ValueError, match="expected end_state"):
        sas_task(SAS.replace("begin_state\n1\n0\n", "begin_state\n1\n0\n0\n"))
