"""Validate located YAML nodes into a `Spec`: every key, type and name is checked here."""

from __future__ import annotations

import difflib
import hashlib
import itertools
import math
import re
from pathlib import Path

from eomgen.errors import Location, SpecError
from eomgen.spec.schema import (
    AnalysisDecl,
    Baumgarte,
    BodyDecl,
    Bound,
    Checks,
    ConstraintDecl,
    CoordinateDecl,
    Expectation,
    Input,
    Modes,
    OrientationDecl,
    Parameter,
    Run,
    Source,
    Spec,
)
from eomgen.spec.yamlnodes import Mapping, Node, Scalar, Sequence, read_yaml

IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
FAMILY = re.compile(r"\s*([A-Za-z][A-Za-z0-9_]*)\s*\[(.+)\.\.(.+)\]\s*\Z")
TOP_KEYS = {
    "name": True,
    "description": False,
    "parameters": False,
    "coordinates": True,
    "inputs": False,
    "lagrangian": False,
    "kinetic": False,
    "potential": False,
    "bodies": False,
    "gravity": False,
    "forces": False,
    "outputs": False,
    "quasi_velocities": False,
    "constraints": False,
    "independent_speeds": False,
    "baumgarte": False,
    "checks": False,
    "analysis": False,
    "first_order": False,
}
CONSTRAINT_KINDS = ("holonomic", "nonholonomic", "quasi")


def load_spec(path: str | Path) -> Spec:
    """Read and validate one system file; raises SpecError with file:line:col on any mistake."""
    shown = _display_path(Path(path))
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise SpecError(None, f"cannot read '{shown}': {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError(Location(shown, 1, 1), "the file is not UTF-8 text") from None
    root = read_yaml(shown, text)
    return _spec(shown, hashlib.sha256(raw).hexdigest(), _mapping(root, "the system file"))


def _display_path(path: Path) -> str:
    """The path as generated files record it: relative to the working folder when inside it,
    so `systems/x.yaml` and its absolute spelling give the same bytes."""
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except (ValueError, OSError):
        return path.as_posix()


def _spec(path: str, digest: str, top: Mapping) -> Spec:
    _keys(top, TOP_KEYS, "a system file")
    name = _identifier(_scalar(top.get("name"), "name"))
    _energy_keys(top)
    description = _text(top.get("description"), "description")
    parameters = tuple(_parameters(top.get("parameters")))
    coordinates = tuple(_coordinates(top))
    inputs = tuple(_inputs(top.get("inputs")))
    _force_keys(top.get("forces"), coordinates)
    _output_keys(top.get("outputs"), parameters, coordinates, inputs)
    return Spec(
        path=path,
        text_hash=digest,
        name=name.text,
        description=description,
        parameters=parameters,
        coordinates=coordinates,
        inputs=inputs,
        lagrangian=_optional_source(top.get("lagrangian"), "lagrangian"),
        kinetic=_optional_source(top.get("kinetic"), "kinetic"),
        potential=_optional_source(top.get("potential"), "potential"),
        forces=_sources(top.get("forces"), "forces"),
        outputs=_named_sources(top.get("outputs"), "outputs"),
        checks=_checks(top.get("checks")),
        location=top.location,
        constraints=tuple(_constraints(top.get("constraints"))),
        quasi_velocities=_named_sources(top.get("quasi_velocities"), "quasi_velocities"),
        quasi_location=top.key_location("quasi_velocities")
        if top.get("quasi_velocities")
        else None,
        independent_speeds=_speed_list(top.get("independent_speeds")),
        baumgarte=_baumgarte(top.get("baumgarte")),
        bodies=tuple(_bodies(top.get("bodies"))),
        gravity=_vector(top.get("gravity"), "gravity") if top.get("gravity") is not None else (),
        bodies_location=top.key_location("bodies") if "bodies" in top.entries else None,
        analysis=_analysis(top.get("analysis")),
        first_order=_sources(top.get("first_order"), "first_order"),
        first_order_location=top.key_location("first_order")
        if "first_order" in top.entries
        else None,
    )


def _energy_keys(top: Mapping) -> None:
    """L is given as `lagrangian`, or as `kinetic` (and `potential`) and/or `bodies`; or the
    file is a first-order system ẋ = f(x, t) (`first_order`), which has none of these."""
    if "first_order" in top.entries:
        mechanical = (
            "lagrangian",
            "kinetic",
            "potential",
            "bodies",
            "gravity",
            "forces",
            "constraints",
            "quasi_velocities",
            "independent_speeds",
            "baumgarte",
        )
        clash = [key for key in top.entries if key in mechanical]
        if clash:
            raise SpecError(
                top.key_location(clash[0]),
                f"'{clash[0]}' cannot be given beside 'first_order'",
                "a first-order system gives the rates of its coordinates directly",
            )
        return
    has_l = top.get("lagrangian") is not None
    has_tv = top.get("kinetic") is not None or top.get("potential") is not None
    has_bodies = top.get("bodies") is not None
    keys = list(top.entries)
    if has_l and (has_tv or has_bodies):  # point at the later of the two keys
        other = next(key for key in keys if key in ("kinetic", "potential", "bodies"))
        later = max("lagrangian", other, key=keys.index)
        raise SpecError(
            top.key_location(later),
            f"give either 'lagrangian' or '{other}', not both",
            "with 'bodies', write further energy terms in 'kinetic' and 'potential'"
            if other == "bodies"
            else "e.g. kinetic: m/2*q_dot**2 and potential: k/2*q**2",
        )
    if not (has_l or has_tv or has_bodies):
        raise SpecError(
            top.location,
            "give 'lagrangian', 'kinetic' (and optionally 'potential') or 'bodies'",
            "e.g. kinetic: m/2*q_dot**2 and potential: k/2*q**2",
        )
    if top.get("potential") is not None and top.get("kinetic") is None and not has_bodies:
        raise SpecError(top.key_location("potential"), "'potential' needs a 'kinetic' beside it")
    if top.get("gravity") is not None and not has_bodies:
        raise SpecError(
            top.key_location("gravity"),
            "'gravity' acts on 'bodies', and this file declares none",
            "declare the bodies, or write the gravitational energy in 'potential'",
        )


def _bodies(node: Node | None) -> list[BodyDecl]:
    if node is None:
        return []
    result = []
    bodies = _mapping(node, "'bodies'")
    if not bodies.entries:
        raise SpecError(bodies.location, "'bodies' is empty", "list at least one body")
    for key, (key_node, value) in bodies.entries.items():
        _identifier(key_node)
        where = f"bodies.{key}"
        bm = _mapping(value, f"'{where}'")
        _keys(
            bm,
            {"mass": True, "position": True, "inertia": False, "orientation": False},
            f"body '{key}'",
        )
        inertia = _inertia(bm.get("inertia"), f"{where}.inertia")
        orientation = _orientation(bm.get("orientation"), f"{where}.orientation")
        if (inertia is None) != (orientation is None):
            given, missing = ("inertia", "orientation") if inertia else ("orientation", "inertia")
            raise SpecError(
                bm.key_location(given),
                f"body '{key}' has {given} but no {missing}",
                "a rigid body needs both (J_G in body axes and the rotation to inertial axes); "
                "a particle needs neither",
            )
        result.append(
            BodyDecl(
                key,
                _source(bm.get("mass"), f"{where}.mass"),
                _vector(bm.get("position"), f"{where}.position"),
                inertia,
                orientation,
                key_node.location,
            )
        )
    return result


def _vector(node: Node | None, what: str) -> tuple[Source, ...]:
    """Three expressions, the components in the inertial axes."""
    if not isinstance(node, Sequence) or len(node.items) != 3:
        loc = node.location if node is not None else None
        raise SpecError(loc, f"'{what}' must be a list of 3 components", "e.g. [x, y, 0]")
    return tuple(_source(item, what) for item in node.items)


def _inertia(node: Node | None, what: str) -> tuple[tuple[Source, ...], ...] | None:
    """[J1, J2, J3] (principal body axes) or a 3×3 list of rows."""
    if node is None:
        return None
    hint = "principal moments [J1, J2, J3], or three rows [[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], ...]"
    if not isinstance(node, Sequence) or len(node.items) != 3:
        raise SpecError(node.location, f"'{what}' must be 3 moments or a 3×3 matrix", hint)
    if all(isinstance(item, Scalar) for item in node.items):
        zero = Source("0", node.location)
        diagonal = [_source(item, what) for item in node.items]
        return tuple(tuple(diagonal[i] if i == j else zero for j in range(3)) for i in range(3))
    rows = []
    for item in node.items:
        if not isinstance(item, Sequence) or len(item.items) != 3:
            raise SpecError(item.location, f"'{what}' must be 3 moments or a 3×3 matrix", hint)
        rows.append(tuple(_source(entry, what) for entry in item.items))
    return tuple(rows)


def _orientation(node: Node | None, what: str) -> OrientationDecl | None:
    """{sequence: zxz, angles: [psi, phi, theta]} or {matrix: [[...], [...], [...]]}."""
    if node is None:
        return None
    om = _mapping(node, f"'{what}'")
    _keys(om, {"sequence": False, "angles": False, "matrix": False}, f"'{what}'")
    if om.get("matrix") is not None:
        if om.get("sequence") is not None or om.get("angles") is not None:
            raise SpecError(
                om.location,
                f"'{what}' has both a matrix and a rotation sequence",
                "give one: {sequence: zxz, angles: [psi, phi, theta]} or {matrix: [[...], ...]}",
            )
        matrix = om.get("matrix")
        if not isinstance(matrix, Sequence) or len(matrix.items) != 3:
            raise SpecError(
                om.key_location("matrix"), f"'{what}.matrix' must be 3 rows of 3 expressions"
            )
        rows = []
        for item in matrix.items:
            if not isinstance(item, Sequence) or len(item.items) != 3:
                raise SpecError(item.location, f"'{what}.matrix' must be 3 rows of 3 expressions")
            rows.append(tuple(_source(entry, f"{what}.matrix") for entry in item.items))
        return OrientationDecl(None, (), tuple(rows), om.location)
    if om.get("sequence") is None or om.get("angles") is None:
        raise SpecError(
            om.location,
            f"'{what}' needs 'sequence' and 'angles' (or 'matrix')",
            "e.g. {sequence: zxz, angles: [psi, phi, theta]} or {sequence: z, angles: [theta]}",
        )
    seq = _scalar(om.get("sequence"), f"{what}.sequence")
    axes = seq.text.strip()
    if not re.fullmatch(r"[xyz]{1,3}", axes) or any(a == b for a, b in itertools.pairwise(axes)):
        raise SpecError(
            seq.text_location,
            f"'{axes}' is not a rotation sequence",
            "1 to 3 body axes from x, y, z, no axis twice in a row: e.g. z, zx, zxz, zyx",
        )
    angles_node = om.get("angles")
    if not isinstance(angles_node, Sequence) or len(angles_node.items) != len(axes):
        loc = angles_node.location if angles_node is not None else om.location
        raise SpecError(
            loc,
            f"'{what}.angles' must list {len(axes)} angle(s), one per axis of '{axes}'",
            "the angles turn about the axes in order, each about the already turned axes",
        )
    angles = tuple(_source(item, f"{what}.angles") for item in angles_node.items)
    return OrientationDecl(axes, angles, None, om.location)


def _constraints(node: Node | None) -> list[ConstraintDecl]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in _mapping(node, "'constraints'").entries.items():
        _identifier(key_node)
        where = f"constraints.{key}"
        cm = _mapping(value, f"'{where}'")
        _keys(cm, dict.fromkeys(CONSTRAINT_KINDS, False), where)
        given = [k for k in CONSTRAINT_KINDS if k in cm.entries]
        if len(given) != 1:
            raise SpecError(
                cm.location,
                f"constraint '{key}' needs exactly one of {', '.join(CONSTRAINT_KINDS)}",
                "holonomic: f(q, t) = 0; nonholonomic: an expression linear in the speeds; "
                "quasi: the name of a quasi-velocity that is zero",
            )
        kind = given[0]
        if kind == "quasi":
            quasi = _identifier(_scalar(cm.get("quasi"), f"{where}.quasi")).text
            result.append(ConstraintDecl(key, kind, None, quasi, key_node.location))
        else:
            expr = _source(cm.get(kind), f"{where}.{kind}")
            result.append(ConstraintDecl(key, kind, expr, None, key_node.location))
    return result


def _speed_list(node: Node | None) -> tuple[Source, ...]:
    if node is None:
        return ()
    if not isinstance(node, Sequence) or not node.items:
        raise SpecError(
            node.location,
            "'independent_speeds' must be a non-empty list of speeds",
            "e.g. independent_speeds: [x_dot, y_dot]",
        )
    items = [_scalar(item, "independent_speeds") for item in node.items]
    return tuple(Source(item.text, item.text_location) for item in items)


def _baumgarte(node: Node | None) -> Baumgarte | None:
    if node is None:
        return None
    bm = _mapping(node, "'baumgarte'")
    _keys(bm, {"alpha": True, "beta": True}, "'baumgarte'")
    alpha, beta = (_source(bm.get(k), f"baumgarte.{k}") for k in ("alpha", "beta"))
    return Baumgarte(alpha, beta, bm.location)


def _analysis(node: Node | None) -> AnalysisDecl:
    """`analysis: {integrals: {name: F}, involution: {coordinate: phi}}`; names are checked
    against the coordinates when the analysis builds them (eomgen.analysis)."""
    if node is None:
        return AnalysisDecl()
    am = _mapping(node, "'analysis'")
    _keys(am, {"integrals": False, "involution": False}, "'analysis'")
    return AnalysisDecl(
        _named_sources(am.get("integrals"), "analysis.integrals"),
        _sources(am.get("involution"), "analysis.involution"),
        am.location,
    )


# -- small typed readers -------------------------------------------------------------------


def _mapping(node: Node | None, what: str) -> Mapping:
    if not isinstance(node, Mapping):
        loc = node.location if node is not None else None
        raise SpecError(loc, f"{what} must be a mapping of 'key: value' lines")
    return node


def _scalar(node: Node | None, what: str) -> Scalar:
    if isinstance(node, Scalar) and node.tag.endswith(":null"):
        raise SpecError(
            node.location,
            f"'{what}' has no value",
            f"write a value after '{what.rpartition('.')[2]}:'",
        )
    if not isinstance(node, Scalar):
        loc = node.location if node is not None else None
        raise SpecError(loc, f"'{what}' must be a single value, not a list or mapping")
    return node


def _keys(node: Mapping, allowed: dict[str, bool], what: str) -> None:
    for key, (key_node, _) in node.entries.items():
        if key not in allowed:
            close = difflib.get_close_matches(key, list(allowed), n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(allowed)}"
            raise SpecError(key_node.location, f"unknown key '{key}' in {what}", hint)
    for key, required in allowed.items():
        if required and key not in node.entries:
            raise SpecError(node.location, f"missing key '{key}' in {what}")


def _identifier(node: Scalar) -> Scalar:
    if not IDENT.match(node.text):
        raise SpecError(
            node.text_location,
            f"'{node.text}' is not a valid name",
            "names start with a letter and use letters, digits and '_'",
        )
    return node


def _text(node: Node | None, what: str) -> str:
    return "" if node is None else _scalar(node, what).text


def _source(node: Node | None, what: str) -> Source:
    scalar = _scalar(node, what)
    if scalar.tag.endswith(":bool"):
        raise SpecError(scalar.location, f"'{what}' must be an expression, got '{scalar.text}'")
    return Source(scalar.text, scalar.text_location)


def _optional_source(node: Node | None, what: str) -> Source | None:
    return None if node is None else _source(node, what)


def _float(node: Node | None, what: str) -> float:
    scalar = _scalar(node, what)
    try:
        value = float(scalar.text)
    except ValueError:
        raise SpecError(
            scalar.location, f"'{what}' must be a number, got '{scalar.text}'"
        ) from None
    if not math.isfinite(value):
        raise SpecError(scalar.location, f"'{what}' must be a finite number, got '{scalar.text}'")
    return value


def _int(node: Node | None, what: str) -> int:
    scalar = _scalar(node, what)
    if not re.fullmatch(r"[0-9]+", scalar.text):
        raise SpecError(scalar.location, f"'{what}' must be a whole number, got '{scalar.text}'")
    return int(scalar.text)


def _bool(node: Node | None, what: str) -> bool:
    scalar = _scalar(node, what)
    if not scalar.tag.endswith(":bool"):
        raise SpecError(scalar.location, f"'{what}' must be true or false, got '{scalar.text}'")
    return scalar.text.lower() in ("true", "yes", "on")


def _sources(node: Node | None, what: str) -> dict[str, Source]:
    if node is None:
        return {}
    mapping = _mapping(node, f"'{what}'")
    return {key: _source(value, f"{what}.{key}") for key, (_, value) in mapping.entries.items()}


def _named_sources(node: Node | None, what: str) -> dict[str, Source]:
    if node is None:
        return {}
    mapping = _mapping(node, f"'{what}'")
    for key_node, _ in mapping.entries.values():
        _identifier(key_node)
    return _sources(mapping, what)


# -- sections ------------------------------------------------------------------------------


def _parameters(node: Node | None) -> list[Parameter]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in _mapping(node, "'parameters'").entries.items():
        _identifier(key_node)
        where = f"parameters.{key}"
        if isinstance(value, Mapping):
            _keys(
                value,
                {"value": True, "integer": False, "units": False, "description": False},
                where,
            )
            result.append(
                Parameter(
                    key,
                    _source(value.get("value"), f"{where}.value"),
                    _bool(value.get("integer"), f"{where}.integer")
                    if value.get("integer")
                    else False,
                    _text(value.get("units"), f"{where}.units"),
                    _text(value.get("description"), f"{where}.description"),
                    key_node.location,
                )
            )
        else:
            result.append(Parameter(key, _source(value, where), False, "", "", key_node.location))
    return result


def _coordinates(top: Mapping) -> list[CoordinateDecl]:
    node = top.get("coordinates")
    if not isinstance(node, Sequence) or not node.items:
        loc = node.location if node is not None else top.location
        raise SpecError(
            loc, "'coordinates' must be a non-empty list", "e.g. coordinates: [r, theta]"
        )
    result = []
    for item in node.items:
        scalar = _scalar(item, "coordinates")
        family = FAMILY.match(scalar.text)
        loc = scalar.text_location
        if family:
            name, first, last = family.groups()
            bounds = (
                Source(first, loc.shifted(family.start(2))),
                Source(last, loc.shifted(family.start(3))),
            )
            result.append(CoordinateDecl(name, *bounds, loc.shifted(family.start(1))))
        else:
            _identifier(scalar)
            result.append(CoordinateDecl(scalar.text, None, None, loc))
    return result


def _force_keys(node: Node | None, coordinates: tuple[CoordinateDecl, ...]) -> None:
    """Force keys name a declared coordinate (q, or q[i] for a family); ranges are checked later."""
    if not isinstance(node, Mapping):
        return
    decls = {c.name: c for c in coordinates}
    for key, (key_node, _) in node.entries.items():
        base, bracket, _ = key.partition("[")
        base = base.strip()
        if base not in decls:
            names = [c.name if c.first is None else f"{c.name}[i]" for c in coordinates]
            close = difflib.get_close_matches(base, list(decls), n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"coordinates: {', '.join(names)}"
            raise SpecError(key_node.text_location, f"'{key}' in forces is not a coordinate", hint)
        decl = decls[base]
        if decl.first is not None and not bracket:
            raise SpecError(
                key_node.text_location,
                f"'{key}' in forces is an indexed family",
                f"give each element its own force: {base}[{decl.first.text.strip()}]: ...",
            )
        if decl.first is None and bracket:
            raise SpecError(
                key_node.text_location,
                f"'{key}' in forces: '{base}' is not an indexed family",
                f"write '{base}:'",
            )


def _output_keys(
    node: Node | None,
    parameters: tuple[Parameter, ...],
    coordinates: tuple[CoordinateDecl, ...],
    inputs: tuple[Input, ...],
) -> None:
    """An output may not reuse a declared name; checked here, where the key's location is known."""
    if not isinstance(node, Mapping):
        return
    taken = {"t": "the time", "energy": "the energy output"}
    taken |= {p.name: "a parameter" for p in parameters}
    taken |= {i.name: "an input" for i in inputs}
    for i in inputs:
        if i.expression is not None:  # an explicit input also brings u_dot and u_ddot
            taken |= {i.name + d: f"derived from input '{i.name}'" for d in ("_dot", "_ddot")}
    for c in coordinates:
        for pattern in ("{}", "{}_dot", "{}_ddot", "p_{}"):
            taken.setdefault(pattern.format(c.name), f"derived from coordinate '{c.name}'")
    for key, (key_node, _) in node.entries.items():
        if key in taken:
            raise SpecError(
                key_node.text_location,
                f"output '{key}' clashes with a declared name",
                f"'{key}' is {taken[key]}; pick another output name",
            )


def _inputs(node: Node | None) -> list[Input]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in _mapping(node, "'inputs'").entries.items():
        _identifier(key_node)
        where = f"inputs.{key}"
        if isinstance(value, Mapping):
            _keys(value, {"expression": False, "channel": False, "reaction": False}, where)
            channel = value.get("channel") is not None and _bool(
                value.get("channel"), f"{where}.channel"
            )
            expression = _optional_source(value.get("expression"), f"{where}.expression")
            if channel == (expression is not None):
                raise SpecError(
                    value.location,
                    f"input '{key}' needs exactly one of 'expression' or 'channel: true'",
                    "an explicit input is a function of t; a channel is passed at run time in u[]",
                )
            reaction = None
            if value.get("reaction") is not None:
                if channel:
                    raise SpecError(
                        value.key_location("reaction"), "only explicit inputs have a reaction"
                    )
                reaction = _identifier(_scalar(value.get("reaction"), f"{where}.reaction")).text
            result.append(Input(key, expression, reaction, key_node.location))
        else:
            result.append(Input(key, _source(value, where), None, key_node.location))
    return result


def _checks(node: Node | None) -> Checks:
    if node is None:
        return Checks()
    top = _mapping(node, "'checks'")
    allowed = {
        "runs": False,
        "accelerations": False,
        "modes": False,
        "agreement": False,
        "agree_forms": False,
        "agree_tol": False,
        "let": False,
    }
    _keys(top, allowed, "'checks'")
    runs_node = top.get("runs")
    runs: list[Run] = []
    if runs_node is not None:
        if not isinstance(runs_node, Sequence):
            raise SpecError(runs_node.location, "'checks.runs' must be a list of runs")
        runs = [_run(item, i) for i, item in enumerate(runs_node.items)]
    agreement = top.get("agreement")
    states, tol = 16, 1e-12
    if agreement is not None:
        am = _mapping(agreement, "'checks.agreement'")
        _keys(am, {"states": False, "tol": False}, "'checks.agreement'")
        states = _int(am.get("states"), "agreement.states") if am.get("states") else states
        if states < 1:
            raise SpecError(am.key_location("states"), "'agreement.states' must be at least 1")
        tol = _float(am.get("tol"), "agreement.tol") if am.get("tol") else tol
    forms_node = top.get("agree_forms")
    forms: tuple[str, ...] = ()
    if forms_node is not None:
        if not isinstance(forms_node, Sequence) or len(forms_node.items) < 2:
            raise SpecError(
                forms_node.location,
                "'agree_forms' must list at least two formulations",
                "e.g. agree_forms: [multipliers, minimal, quasi]",
            )
        forms = tuple(_scalar(item, "agree_forms").text for item in forms_node.items)
    agree_tol = _float(top.get("agree_tol"), "agree_tol") if top.get("agree_tol") else 1e-8
    return Checks(
        tuple(runs),
        _sources(top.get("accelerations"), "checks.accelerations"),
        _modes(top.get("modes")),
        states,
        tol,
        forms,
        agree_tol,
        forms_node.location if forms_node is not None else None,
        _named_sources(top.get("let"), "let"),
    )


def _modes(node: Node | None) -> Modes | None:
    if node is None:
        return None
    mm = _mapping(node, "'checks.modes'")
    _keys(mm, {"index": True, "frequency": True, "tol": False}, "'checks.modes'")
    tol = _float(mm.get("tol"), "modes.tol") if mm.get("tol") else 1e-9
    index = _identifier(_scalar(mm.get("index"), "modes.index")).text
    return Modes(index, _source(mm.get("frequency"), "modes.frequency"), tol, mm.location)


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
METHODS = ("DOP853", "LSODA", "Radau", "BDF")  # solve_ivp methods a run may choose


def _run(node: Node, position: int) -> Run:
    rm = _mapping(node, f"run {position + 1}")
    _keys(rm, RUN_KEYS, f"run {position + 1}")
    samples = _int(rm.get("samples"), "samples") if rm.get("samples") else 201
    if samples < 2:
        raise SpecError(rm.key_location("samples"), "'samples' must be at least 2")
    t_end = _float(rm.get("t_end"), "t_end")
    if t_end <= 0:
        raise SpecError(rm.key_location("t_end"), "'t_end' must be positive")
    method = "DOP853"
    if rm.get("method") is not None:
        node = _scalar(rm.get("method"), "method")
        method = node.text
        if method not in METHODS:
            raise SpecError(
                node.text_location,
                f"unknown integration method '{method}'",
                f"methods: {', '.join(METHODS)}",
            )
    agree_tol = _float(rm.get("agree_tol"), "agree_tol") if rm.get("agree_tol") else None
    return Run(
        name=_scalar(rm.get("name"), "name").text,
        t_end=t_end,
        samples=samples,
        parameters=_sources(rm.get("parameters"), "parameters"),
        initial=_sources(rm.get("initial"), "initial"),
        inputs=_sources(rm.get("inputs"), "inputs"),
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
        first, second = (_source(entry, "plot") for entry in item.items)
        pairs.append((first, second))
    return tuple(pairs)


def _expectations(node: Node | None) -> list[Expectation]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in _mapping(node, "'expect'").entries.items():
        if isinstance(value, Mapping):
            _keys(value, {"value": True, "tol": False, "from": False, "to": False}, f"expect.{key}")
            tol = _float(value.get("tol"), "tol") if value.get("tol") else 1e-8
            start = _float(value.get("from"), "from") if value.get("from") else None
            stop = _float(value.get("to"), "to") if value.get("to") else None
            result.append(
                Expectation(
                    key, _source(value.get("value"), "value"), tol, start, stop, key_node.location
                )
            )
        else:
            result.append(
                Expectation(key, _source(value, key), 1e-8, None, None, key_node.location)
            )
    return result


def _bounds(node: Node | None, what: str) -> list[Bound]:
    if node is None:
        return []
    return [
        Bound(key, _float(value, f"{what}.{key}"), key_node.location)
        for key, (key_node, value) in _mapping(node, f"'{what}'").entries.items()
    ]
