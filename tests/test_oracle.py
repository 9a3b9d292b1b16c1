"""The Fast Downward log parser (reference logs) and the bundled Fast Downward oracle."""
from conftest import reference_or_skip
from planner.oracle import parse_fd_log, run_fast_downward


def log(name):
    return (reference_or_skip() / "scorpion" / "logs" / f"{name}.log").read_text()


def test_parses_a_solved_log():
    run = parse_fd_log(log("bw-05-00.astar-lmcut"))
    assert run.solved and run.status == "solved" and run.plan_length == 10
    assert (run.expanded, run.evaluated, run.generated, run.initial_h) == (22, 43, 62, 7)
    assert run.plan[0] == "(unstack b5 b1)" and run.search_time == 0.000723


def test_parses_a_timed_out_log_with_partial_counts():
    run = parse_fd_log(log("bw-13-07.astar-lmcut"))
    assert not run.solved and run.status == "timeout" and run.plan == []
    assert (run.expanded, run.evaluated, run.initial_h) == (628050, 1857930, 23)


def test_summary_agrees_with_the_logs(summary):
    for (problem, config), row in list(summary.items())[::17]:
        run = parse_fd_log(log(f"{problem}.{config}"))
        assert run.solved == (row["solved"] == "1"), (problem, config)
        if run.solved:
            assert run.plan_length == int(row["plan_length"]) and run.expanded == int(row["expanded"])


def test_bundled_fast_downward_is_optimal(optimal):
    ref = reference_or_skip() / "problems"
    run = run_fast_downward(ref / "domain.pddl", ref / "bw-07-03.pddl", "astar-lmcut", time_limit=60)
    assert run.status == "solved" and run.plan_length == optimal["bw-07-03"]
    lama = run_fast_downward(ref / "domain.pddl", ref / "bw-07-03.pddl", "lama-first", time_limit=60)
    assert lama.solved and lama.plan_length >= optimal["bw-07-03"]
