"""The Fast Downward log parser (reference logs), the bundled Fast Downward oracle, the vendored subset."""
import csv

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
    from benchmarks.ipc.sas_task import sas_task, translate
    from planner import load_task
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
    assert r.expanded == run_fast_downward(dom, prob, "astar-lmcut", time_limit=60).expanded
