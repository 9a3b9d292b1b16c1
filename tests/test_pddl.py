"""Parsing and grounding: fact and operator sets, static facts, negative preconditions, errors."""
import pytest

from conftest import domain_files, ref_task
from planner import PlanningInputError, UnsupportedFeatureError, load_task


def test_blocksworld_grounding_counts_and_facts():
    task = ref_task("bw-05-00")
    # on: 5*5 (self-stacking is relaxed-reachable), on-table, clear, holding: 5 each, handempty
    assert task.n_facts == 25 + 5 + 5 + 5 + 1
    assert task.n_ops == 5 + 5 + 25 + 25
    assert [task.facts[i] for i in task.goal] == ["(on b2 b4)", "(on b3 b2)", "(on b5 b1)",
                                                   "(on-table b1)", "(on-table b4)"]
    stack = task.op_index()["(stack b1 b2)"]
    assert [task.facts[i] for i in task.pre(stack)] == ["(clear b2)", "(holding b1)"]
    assert sorted(task.facts[i] for i in task.add(stack)) == ["(clear b1)", "(handempty)", "(on b1 b2)"]
    assert sorted(task.facts[i] for i in task.delete(stack)) == ["(clear b2)", "(holding b1)"]


def test_upper_case_untyped_equals_lower_case():
    upper = load_task(*domain_files("gripper", "p04"))
    assert "(at ball1 rooma)" in upper.facts and "(pick ball1 rooma left)" in upper.op_names
    # static type predicates (room, ball, gripper) are compiled away
    assert not any(f.startswith(("(room", "(ball", "(gripper")) for f in upper.facts)
    # move rooma rooma is grounded (no inequality), pick only with balls in rooms with grippers
    assert upper.n_ops == 4 + 2 * (4 * 2 * 2)


def test_type_hierarchy_restricts_parameters():
    task = load_task(*domain_files("logistics", "p01"))
    names = set(task.op_names)
    assert "(fly-airplane apn1 apt2 apt1)" in names
    assert not any(n.startswith("(fly-airplane apn1 pos") for n in names)  # pos1 is not an airport
    assert "(drive-truck tru1 pos1 apt1 cit1)" in names
    assert "(drive-truck tru1 pos1 pos2 cit1)" not in names  # pos2 is not in cit1 (static)
    assert "(load-truck obj11 tru1 pos1)" in names
    assert not any("(in-city" in f for f in task.facts)


def test_negative_preconditions_equality_and_costs():
    task = load_task(*domain_files("parking", "p01"))
    drive = task.op_index()["(drive red b1 b4)"]
    pre = {task.facts[i] for i in task.pre(drive)}
    assert pre == {"(parked red b1)", "(not-occupied b4)"}
    assert "(not-occupied b4)" in {task.facts[i] for i in task.add(task.op_index()["(drive red b4 b2)"])}
    assert "(drive red b1 b1)" not in task.op_index()  # (not (= ?from ?to))
    assert "(drive red b1 b3)" not in task.op_index()  # b3 is reserved (static negative literal)
    assert int(task.cost[drive]) == 3 and int(task.cost[task.op_index()["(valet-move red b1 b3)"]]) == 10
    assert "(not-occupied b3)" in {task.facts[i] for i in task.goal}
    assert "(not-occupied b4)" in {task.facts[i] for i in task.init}


def test_no_metric_means_unit_cost(tmp_path):
    dom, prob = domain_files("parking", "p01")
    text = prob.read_text().replace("(:metric minimize (total-cost))", "")
    (tmp_path / "p.pddl").write_text(text)
    task = load_task(dom, tmp_path / "p.pddl")
    assert task.unit_cost


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


DOMAIN_OK = """(define (domain d) (:requirements :strips)
  (:predicates (p ?x) (q ?x))
  (:action a :parameters (?x) :precondition (p ?x) :effect (q ?x)))"""
PROBLEM_OK = "(define (problem t) (:domain d) (:objects o) (:init (p o)) (:goal (q o)))"


def test_malformed_pddl_names_file_line_and_expected(tmp_path):
    bad = _write(tmp_path, "bad.pddl", "(define (domain d)\n  (:requirements :strips)\n"
                 "  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
                 "    :precondition (and (p ?x)\n    :effect (p ?x)))\n")
    prob = _write(tmp_path, "p.pddl", PROBLEM_OK)
    with pytest.raises(PlanningInputError) as e:
        load_task(bad, prob)
    msg = str(e.value)
    assert msg.startswith(f"{bad}:6:5: domain syntax error: unexpected ':effect'")
    assert "expected one of" in msg and "\n" not in msg


def test_unsupported_requirement_is_named(tmp_path):
    dom = _write(tmp_path, "d.pddl", DOMAIN_OK.replace(":strips", ":strips :conditional-effects"))
    with pytest.raises(UnsupportedFeatureError, match=r"unsupported requirement :conditional-effects"):
        load_task(dom, _write(tmp_path, "p.pddl", PROBLEM_OK))


def test_undeclared_feature_and_missing_file_and_domain_mismatch(tmp_path):
    prob = _write(tmp_path, "p.pddl", PROBLEM_OK)
    dom = _write(tmp_path, "d.pddl", DOMAIN_OK.replace("(p ?x) :effect", "(or (p ?x) (q ?x)) :effect"))
    with pytest.raises(PlanningInputError, match="undeclared requirement.*disjunctive-preconditions"):
        load_task(dom, prob)
    declared = _write(tmp_path, "d4.pddl", DOMAIN_OK.replace(":strips", ":strips :disjunctive-preconditions"))
    with pytest.raises(UnsupportedFeatureError, match="unsupported requirement :disjunctive-preconditions"):
        load_task(declared, prob)
    with pytest.raises(PlanningInputError, match="cannot read problem file: No such file"):
        load_task(_write(tmp_path, "d2.pddl", DOMAIN_OK), tmp_path / "missing.pddl")
    other = _write(tmp_path, "o.pddl", PROBLEM_OK.replace("(:domain d)", "(:domain other)"))
    with pytest.raises(PlanningInputError, match="problem is for domain 'other'"):
        load_task(_write(tmp_path, "d3.pddl", DOMAIN_OK), other)


def test_equality_used_without_its_requirement_is_assumed_with_a_warning(tmp_path):
    """As Fast Downward does (IPC snake uses (= ...) and declares only :strips)."""
    from planner.errors import PlanningWarning
    dom = _write(tmp_path, "d.pddl", DOMAIN_OK.replace("(p ?x) :effect", "(and (p ?x) (not (= ?x o))) :effect")
                 .replace("(:predicates", "(:constants o) (:predicates"))
    prob = _write(tmp_path, "p.pddl", "(define (problem t) (:domain d) (:objects k) (:init (p k) (p o)) (:goal (q k)))")
    with pytest.warns(PlanningWarning, match="an equality atom .* without :equality among the requirements"):
        task = load_task(dom, prob)
    assert task.op_names == ("(a k)",)  # (a o) is ruled out by the inequality
    import warnings
    for declared in (":strips :equality", ":adl"):
        text = dom.read_text().replace(":strips", declared)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # declared (or bundled in :adl): no warning
            assert load_task(_write(tmp_path, "d2.pddl", text), prob).op_names == ("(a k)",)
    commented = _write(tmp_path, "d3.pddl", dom.read_text().replace(":strips", ":strips ; :equality\n"))
    with pytest.warns(PlanningWarning, match="without :equality"):  # a comment declares nothing
        assert load_task(commented, prob).op_names == ("(a k)",)
    from planner.pddl_lenient import lenient_domain
    numeric = "(define (domain n) (:requirements :numeric-fluents) (:functions (f ?x)) (:action a :parameters (?x) " \
              ":precondition (= (f ?x) 0) :effect (and)))"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numeric comparison is no equality atom
        assert ":equality" not in lenient_domain(numeric, "n.pddl")


def test_unreachable_goal_is_kept_as_a_fact(tmp_path):
    dom = _write(tmp_path, "d.pddl", DOMAIN_OK)
    prob = _write(tmp_path, "p.pddl", PROBLEM_OK.replace("(:init (p o))", "(:init)"))
    task = load_task(dom, prob)
    assert task.n_ops == 0 and [task.facts[i] for i in task.goal] == ["(q o)"]


def test_actions_without_precondition_or_effect_ground(tmp_path):
    dom = _write(tmp_path, "d.pddl", """(define (domain d) (:requirements :strips) (:predicates (p) (q))
      ; an action with no effect, one with no precondition (both valid PDDL)
      (:action idle :parameters () :precondition (p))
      (:action make-q :parameters () :effect (q)))""")
    prob = _write(tmp_path, "p.pddl", "(define (problem t) (:domain d) (:init (p)) (:goal (q)))")
    task = load_task(dom, prob)
    ops = task.op_index()
    assert sorted(ops) == ["(idle)", "(make-q)"]
    assert len(task.pre(ops["(make-q)"])) == 0 and len(task.add(ops["(idle)"])) == len(task.delete(ops["(idle)"])) == 0


def test_a_commented_out_action_is_no_duplicate(tmp_path):
    text = DOMAIN_OK.replace("(:action a", "; (:action a :parameters (?x) :effect (q ?x))\n  (:action a")
    assert load_task(_write(tmp_path, "d.pddl", text), _write(tmp_path, "p.pddl", PROBLEM_OK)).n_ops == 1
