"""A pre-pass over a domain's text that accepts what Fast Downward accepts and the `pddl` package
does not, each fix announced by one PlanningWarning (line numbers stay as written):

- a type declared twice in `(:types ...)` (IPC storage: `area - object ... area crate - surface`)
  keeps its most specific parent (one other than `object`);
- the root type `object` declared as a type (IPC tidybot) is dropped from the list;
- a `total-cost` function without `:action-costs` among the requirements (IPC floortile), or an
  equality atom `(= ...)` without `:equality` (IPC snake), gets the requirement.

And, silently (valid PDDL that `pddl` 0.5 refuses): a parameter, constant or object typed
`- object` is written untyped, which means the same (`root_type_untyped`, for problems too); an
action without `:precondition` or `:effect` gets an empty one, `(and)`.

(`:adl` is accepted by `planner.pddl` itself, which judges it by the constructs a domain uses.)
"""
from __future__ import annotations

import re
import warnings

from planner.errors import PlanningWarning

ROOT_TYPE = "object"


def lenient_domain(text: str, file: str) -> str:
    """`text` (lower-cased domain) with the fixes above applied."""
    text = _fix_types(text, file)
    text = _add_requirement(text, file, ":action-costs", r"(?<![\w-])total-cost(?![\w-])", "the total-cost function")
    # an equality atom's first argument is a term, a numeric comparison's a function: (= (f ?x) 0)
    text = _add_requirement(text, file, ":equality", r"\(\s*=\s+[?\w]", "an equality atom (= ...)")
    return _complete_actions(root_type_untyped(text))


def _complete_actions(text: str) -> str:
    """Each `(:action ...)` with an empty `:precondition (and)` / `:effect (and)` where it has none."""
    out, start, bare_text = [], 0, strip_comments(text)
    for m in re.finditer(r"\(\s*:action(?![\w-])", bare_text):
        span = _section(bare_text[m.start():], ":action")
        if span is None or m.start() < start:
            continue
        body = text[m.start():m.start() + span[1]]
        bare = bare_text[m.start():m.start() + span[1]]
        if ":effect" not in bare:
            body = body[:-1] + " :effect (and))"
        if ":precondition" not in bare:
            at = strip_comments(body).index(":effect")
            body = body[:at] + ":precondition (and) " + body[at:]
        out.append(text[start:m.start()] + body)
        start = m.start() + span[1]
    return "".join(out) + text[start:]


def root_type_untyped(text: str) -> str:
    """`text` with each `- object` outside the `(:types ...)` section blanked (same length)."""
    span = _section(strip_comments(text), ":types") or (0, 0)
    blank = lambda m: " " * len(m.group(0))
    pattern = r"(?<![\w-])-\s*object(?![\w-])"
    return re.sub(pattern, blank, text[:span[0]]) + text[span[0]:span[1]] + re.sub(pattern, blank, text[span[1]:])


def _section(text: str, keyword: str) -> tuple[int, int] | None:
    """(start, end) of the parenthesised section opened by `(keyword`, or None."""
    m = re.search(r"\(\s*" + re.escape(keyword) + r"(?![\w-])", text)
    if m is None:
        return None
    depth = 0
    for i in range(m.start(), len(text)):
        depth += {"(": 1, ")": -1}.get(text[i], 0)
        if depth == 0:
            return m.start(), i + 1
    return None


def strip_comments(text: str) -> str:
    """`text` with each `;` comment blanked (same length: positions stay)."""
    return re.sub(r";[^\n]*", lambda m: " " * len(m.group(0)), text)


def _fix_types(text: str, file: str) -> str:
    span = _section(strip_comments(text), ":types")
    if span is None:
        return text
    body = strip_comments(text)[span[0]:span[1]]
    tokens = body.strip()[1:-1].split()[1:]  # drop "(" ")" and ":types"
    if "(" in body[1:-1] or ")" in body[1:-1]:
        return text  # `either` in a type list: left to the parser
    declared: list[tuple[str, str]] = []  # (name, parent) in order
    pending: list[str] = []
    i = 0
    while i < len(tokens):
        if tokens[i] == "-" and i + 1 < len(tokens):
            declared += [(n, tokens[i + 1]) for n in pending]
            pending, i = [], i + 2
        else:
            pending.append(tokens[i])
            i += 1
    declared += [(n, ROOT_TYPE) for n in pending]
    parents: dict[str, str] = {}
    for name, parent in declared:
        if name == ROOT_TYPE:
            warnings.warn(PlanningWarning(f"{file}: the root type 'object' is declared as a type; ignored"))
        elif name in parents and parents[name] != parent:
            keep = parent if parent != ROOT_TYPE else parents[name]
            warnings.warn(PlanningWarning(f"{file}: type '{name}' is declared twice (parents '{parents[name]}' and "
                                          f"'{parent}'); using '{keep}'"))
            parents[name] = keep
        else:
            parents.setdefault(name, parent)
    if len(parents) == len(declared):
        return text
    rebuilt = "(:types " + " ".join(f"{n} - {p}" for n, p in parents.items()) + ")"
    rebuilt += "\n" * body.count("\n")  # later lines keep their numbers
    return text[:span[0]] + rebuilt + text[span[1]:]


BUNDLED_IN = {":equality": {":adl"}}  # requirements declared by a bundle


def _add_requirement(text: str, file: str, requirement: str, used: str, what: str) -> str:
    """`text` with `requirement` declared, and a warning, where the construct matching `used` occurs
    (outside comments) and no declared requirement covers it."""
    bare = strip_comments(text)
    span = _section(bare, ":requirements")
    declared = set(bare[span[0]:span[1]].replace("(", " ").replace(")", " ").split()) if span else set()
    if not re.search(used, bare) or declared & ({requirement} | BUNDLED_IN.get(requirement, set())):
        return text
    if span is None:  # no requirements section: add one after the domain's name
        m = re.search(r"\(\s*domain\s+[^\s()]+\s*\)", text)
        if m is None:
            return text  # no domain header: left to the parser's error
        text = text[:m.end()] + f" (:requirements {requirement})" + text[m.end():]
    else:
        text = text[:span[1] - 1] + f" {requirement}" + text[span[1] - 1:]
    warnings.warn(PlanningWarning(f"{file}: {what} is used without {requirement} among the requirements; "
                                  "assuming it"))
    return text
