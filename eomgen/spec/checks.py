"""The `checks` section: runs, closed forms, modes and the agreement settings."""

from __future__ import annotations

from eomgen.choices import METHODS
from eomgen.errors import SpecError
from eomgen.spec.limits import MAX_AGREEMENT_STATES, MAX_SAMPLES
from eomgen.spec.readers import (
    as_mapping,
    as_scalar,
    check_keys,
    named_sources,
    number,
    source,
    sources,
    state_sources,
    usable_name,
    whole_number,
)
from eomgen.spec.schema import (
    Bound,
    Checks,
    Expectation,
    Modes,
    Run,
    Source,
)
from eomgen.spec.yamlnodes import Mapping, Node, Sequence


def read_checks(node: Node | None) -> Checks:
    if node is None:
        return Checks()
    top = as_mapping(node, "'checks'")
    allowed = {
        "runs": False,
        "accelerations": False,
        "modes": False,
        "agreement": False,
        "agree_forms": False,
        "agree_tol": False,
        "let": False,
    }
    check_keys(top, allowed, "'checks'")
    runs_node = top.get("runs")
    runs: list[Run] = []
    if runs_node is not None:
        if not isinstance(runs_node, Sequence):
            raise SpecError(
                runs_node.location,
                "'checks.runs' must be a list of runs",
                "start each run with '- name: ...'",
            )
        runs = [_run(item, i) for i, item in enumerate(runs_node.items)]
    agreement = top.get("agreement")
    states, tol = 16, 1e-12
    if agreement is not None:
        am = as_mapping(agreement, "'checks.agreement'")
        check_keys(am, {"states": False, "tol": False}, "'checks.agreement'")
        if am.get("states") is not None:
            states = whole_number(am.get("states"), "agreement.states", 1, MAX_AGREEMENT_STATES)
        tol = number(am.get("tol"), "agreement.tol", 0) if am.get("tol") else tol
    forms_node = top.get("agree_forms")
    forms: tuple[str, ...] = ()
    if forms_node is not None:
        if not isinstance(forms_node, Sequence) or len(forms_node.items) < 2:
            raise SpecError(
                forms_node.location,
                "'agree_forms' must list at least two formulations",
                "e.g. agree_forms: [multipliers, minimal, quasi]",
            )
        forms = tuple(as_scalar(item, "agree_forms").text for item in forms_node.items)
    agree_tol = number(top.get("agree_tol"), "agree_tol", 0) if top.get("agree_tol") else 1e-8
    return Checks(
        tuple(runs),
        state_sources(top.get("accelerations"), "checks.accelerations", "the acceleration of"),
        _modes(top.get("modes")),
        states,
        tol,
        forms,
        agree_tol,
        forms_node.location if forms_node is not None else None,
        named_sources(top.get("let"), "let"),
    )


def _modes(node: Node | None) -> Modes | None:
    if node is None:
        return None
    mm = as_mapping(node, "'checks.modes'")
    check_keys(mm, {"index": True, "frequency": True, "tol": False}, "'checks.modes'")
    tol = number(mm.get("tol"), "modes.tol", 0) if mm.get("tol") else 1e-9
    index = usable_name(as_scalar(mm.get("index"), "modes.index")).text
    return Modes(index, source(mm.get("frequency"), "modes.frequency"), tol, mm.location)


RUN_KEYS = {
    "name": True,
    "t_end": True,
    "samples": False,
    "parameters": False,
    "initial": False,
    "inputs": False,
    "expect": False,
    "conserved": False,
    "decreasing": False,
    "bounded": False,
    "plot": False,
    "method": False,
    "agree_tol": False,
}


def _run(node: Node, position: int) -> Run:
    rm = as_mapping(node, f"run {position + 1}")
    check_keys(rm, RUN_KEYS, f"run {position + 1}")
    samples = 201
    if rm.get("samples") is not None:
        samples = whole_number(rm.get("samples"), "samples", 2, MAX_SAMPLES)
    t_end = number(rm.get("t_end"), "t_end")
    if t_end <= 0:
        raise SpecError(rm.key_location("t_end"), "'t_end' must be positive", "runs start at t = 0")
    method = "DOP853"
    if rm.get("method") is not None:
        node = as_scalar(rm.get("method"), "method")
        method = node.text
        if method not in METHODS:
            raise SpecError(
                node.text_location,
                f"unknown integration method '{method}'",
                f"methods: {', '.join(METHODS)}",
            )
    agree_tol = number(rm.get("agree_tol"), "agree_tol", 0) if rm.get("agree_tol") else None
    return Run(
        name=as_scalar(rm.get("name"), "name").text,
        t_end=t_end,
        samples=samples,
        parameters=sources(rm.get("parameters"), "parameters"),
        initial=state_sources(rm.get("initial"), "initial", "the initial value of"),
        inputs=sources(rm.get("inputs"), "inputs"),
        expect=tuple(_expectations(rm.get("expect"))),
        conserved=tuple(_bounds(rm.get("conserved"), "conserved")),
        decreasing=tuple(_bounds(rm.get("decreasing"), "decreasing")),
        location=rm.location,
        bounded=tuple(_expectations(rm.get("bounded"))),
        plot=_plot_pairs(rm.get("plot")),
        method=method,
        agree_tol=agree_tol,
    )


def _plot_pairs(node: Node | None) -> tuple[tuple[Source, Source], ...]:
    """`plot: [[x, y], [x_C, y_C]]`: paths drawn by `eomgen check --plot`, one curve per pair."""
    if node is None:
        return ()
    hint = "e.g. plot: [[x, y]] draws y against x"
    if not isinstance(node, Sequence) or not node.items:
        raise SpecError(
            node.location, "'plot' must be a list of [horizontal, vertical] pairs", hint
        )
    pairs = []
    for item in node.items:
        if not isinstance(item, Sequence) or len(item.items) != 2:
            raise SpecError(
                item.location, "each entry of 'plot' is a pair [horizontal, vertical]", hint
            )
        first, second = (source(entry, "plot") for entry in item.items)
        pairs.append((first, second))
    return tuple(pairs)


def _expectations(node: Node | None) -> list[Expectation]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in as_mapping(node, "'expect'").entries.items():
        where = key_node.text_location  # the key is an expression: where its text starts
        if isinstance(value, Mapping):
            check_keys(
                value, {"value": True, "tol": False, "from": False, "to": False}, f"expect.{key}"
            )
            tol = number(value.get("tol"), "tol", 0) if value.get("tol") else 1e-8
            start = number(value.get("from"), "from") if value.get("from") else None
            stop = number(value.get("to"), "to") if value.get("to") else None
            result.append(
                Expectation(key, source(value.get("value"), "value"), tol, start, stop, where)
            )
        else:
            result.append(Expectation(key, source(value, key), 1e-8, None, None, where))
    return result


def _bounds(node: Node | None, what: str) -> list[Bound]:
    if node is None:
        return []
    return [
        Bound(key, number(value, f"{what}.{key}", 0), key_node.text_location)
        for key, (key_node, value) in as_mapping(node, f"'{what}'").entries.items()
    ]
