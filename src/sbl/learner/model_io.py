"""Saving and loading a learner's config and state as versioned JSON (never pickle).

The file is one JSON object, ``{"format": "sbl-model", "version": 1, "config": …, "state": …,
"rules": [...]}``, written with one rule per line so that an error can name the line it is on.
Everything a learner needs to continue exactly as before is saved: its
:class:`~sbl.learner.state.LearnerState` (ids, counters, base scenes, effects, the relevance
table, the observed feature ranges) and its :class:`~sbl.learner.config.LearnerConfig`. This
module knows nothing of :class:`~sbl.learner.Learner` itself, which imports it.

A model is refused (:class:`~sbl.errors.ModelError`, naming the file and line, or ``where``)
unless every number is finite and within ±:data:`sbl.io.MAX_MAGNITUDE`, every count is an
integer below 2**63, every name is one :func:`sbl.percepts.name_problem` accepts, and the state
keeps :meth:`~sbl.learner.state.LearnerState.problems`' invariants.

Why more than 400 lines: encoding and decoding of the one format stay side by side, so that a
field cannot be added to one without the other in sight; the decoder is most of it, one small
validating function per kind of value.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import replace
from typing import Any, Final

from sbl.errors import ConfigError, ModelError, SceneError
from sbl.io import (
    MAX_MAGNITUDE,
    atomic_write_text,
    check_depth,
    gc_paused,
    loads_json,
    read_text,
    shown,
)
from sbl.learner.config import LearnerConfig
from sbl.learner.expressions import (
    CondAnd,
    Condition,
    ConditionExpr,
    CondNot,
    CondOr,
    PredAnd,
    Prediction,
    PredictionExpr,
    PredNot,
    PredOr,
)
from sbl.learner.operators import Op, Tolerance
from sbl.learner.relevance import RelevanceRow, RelevanceTable
from sbl.learner.rules import ChangeStats, OwnFit, Rule
from sbl.learner.state import LearnerState
from sbl.percepts import ATTRIBUTES, Feature, Scene, name_problem

__all__ = ["FORMAT", "MAX_MODEL_BYTES", "VERSION", "dumps", "from_json", "load", "save", "to_json"]

MAX_MODEL_BYTES: Final = 64 << 20
"""Largest model (and agent state) file ``sbl`` reads: 64 MiB (about 50,000 rules)."""

FORMAT: Final = "sbl-model"
VERSION: Final = 1
_OPS: Final = {op.value: op for op in Op}
_KINDS: Final = ("single", "a", "b")
_MAX_COUNT: Final = 2**63 - 1
# The effects' second moments are sums of squares (and of products) of changes: over fewer than
# 2**63 observations of values within ±MAX_MAGNITUDE they stay below 4e43, far past 1e12.
_MAX_MOMENT: Final = 1e50


class _InvalidModelError(Exception):
    """A malformed part of a model; ``needles`` are texts that locate it in the file, best first."""

    def __init__(self, message: str, *needles: str) -> None:
        super().__init__(message)
        self.needles = needles


# -- encoding ---------------------------------------------------------------------------------


def _feature_json(feature: Feature) -> list[str]:
    return [feature.percept, feature.attr]


def _condition_json(expr: ConditionExpr) -> dict[str, Any]:
    if isinstance(expr, Condition):
        return {"feature": _feature_json(expr.feature), "op": expr.op.value, "value": expr.value}
    if isinstance(expr, CondNot):
        return {"not": _condition_json(expr.term)}
    tag = "and" if isinstance(expr, CondAnd) else "or"
    return {tag: [_condition_json(term) for term in expr.terms]}


def _prediction_json(expr: PredictionExpr) -> dict[str, Any]:
    if isinstance(expr, Prediction):
        return {"feature": _feature_json(expr.feature), "op": expr.op.value}
    if isinstance(expr, PredNot):
        return {"not": _prediction_json(expr.term)}
    tag = "and" if isinstance(expr, PredAnd) else "or"
    return {tag: [_prediction_json(term) for term in expr.terms]}


def rule_to_json(rule: Rule) -> dict[str, Any]:
    """One rule as a JSON object (``outcomes`` only where the learner records them)."""
    raw = {
        "id": rule.id,
        "action": rule.action,
        "kind": rule.kind,
        "sibling": rule.sibling,
        "conditions": [_condition_json(condition) for condition in rule.conditions],
        "predictions": _prediction_json(rule.predictions),
        "p0": _prediction_json(rule.p0),
        "px": None if rule.px is None else _prediction_json(rule.px),
        "successes": rule.successes,
        "failures": rule.failures,
        "consecutive_failures": rule.consecutive_failures,
        "untested": rule.untested,
        "refinements": rule.refinements,
        "effects": [
            [
                feat.percept,
                feat.attr,
                stats.n,
                stats.mean_delta,
                stats.mean_after,
                stats.n_delta,
                stats.mean_before,
                stats.m2_before,
                stats.co_moment,
                *_outcomes_json(stats),
            ]
            for feat, stats in sorted(rule.effects.items())
        ],
        "base_condition_scene": rule.base_condition_scene.to_json(),
        "base_consequence_scene": rule.base_consequence_scene.to_json(),
        # What the action did wherever the rule matched (Rule.outcomes): entries of the same
        # shape as the effects', their tenth item the outcome fields.
        "outcomes": [
            [feat.percept, feat.attr, 0, 0.0, 0.0, 0, 0.0, 0.0, 0.0, *_outcomes_json(stats)]
            for feat, stats in sorted(rule.outcomes.items())
            if stats.moved.n or stats.appeared_n
        ],
    }
    if not raw["outcomes"]:
        del raw["outcomes"]  # a model without them reads the same bytes as before they existed
    return raw


def _outcomes_json(stats: ChangeStats) -> list[dict[str, Any]]:
    # The outcome fields (what the action did wherever the rule matched) as a tenth item, only
    # where there are any: a model without them reads as before.
    if not stats.moved.n and not stats.appeared_n:
        return []
    return [{"moved": stats.moved.to_list(), "appeared": [stats.appeared_n, stats.appeared_mean]}]


def to_json(config: LearnerConfig, state: LearnerState) -> dict[str, Any]:
    """The model as a JSON object; equal states give equal objects (everything sorted)."""
    relevance = state.relevance
    return {
        "format": FORMAT,
        "version": VERSION,
        "config": config.to_json(),
        "state": {
            "steps": state.steps,
            "next_id": state.next_id,
            "rejected": state.rejected_count,
            "surprises": state.surprise_count,
            # Written only once the cap has bitten: models that never met it read as before.
            **({"capped": state.capped_count} if state.capped_count else {}),
            "actions": list(state.actions),
            "ranges": [[f.percept, f.attr, lo, hi] for f, (lo, hi) in sorted(state.ranges.items())],
            "changed": [_feature_json(feat) for feat in sorted(relevance.changed)],
            "quiet": dict(sorted(relevance.quiet.items())),
            "relevance": [
                [feat.percept, feat.attr, action, row.relevant, row.rejected, row.contradictions]
                for (feat, action), row in sorted(relevance.rows.items())
            ],
        },
        "rules": [rule_to_json(rule) for rule in state.rules],
    }


def dumps(config: LearnerConfig, state: LearnerState) -> str:
    """The saved text: the JSON object with each rule on a line of its own."""
    obj = to_json(config, state)
    head = ",\n".join(
        f"{json.dumps(key)}: {json.dumps(obj[key], allow_nan=False)}"
        for key in ("format", "version", "config", "state")
    )
    rules = ",\n".join(
        json.dumps(rule, ensure_ascii=False, allow_nan=False) for rule in obj["rules"]
    )
    return "{" + head + ',\n"rules": [\n' + rules + ("\n" if rules else "") + "]}\n"


# -- decoding ---------------------------------------------------------------------------------


def _get(raw: Mapping[str, Any], key: str, what: str) -> Any:
    if key not in raw:
        raise _InvalidModelError(f"{what}: missing {key!r}")
    return raw[key]


def _shown(raw: Any) -> str:
    """``raw`` for a message: its repr, cut short (an integer of thousands of digits, say)."""
    if isinstance(raw, int) and not isinstance(raw, bool) and abs(raw) > _MAX_COUNT:
        return "an integer of more than 19 digits"
    text = repr(raw)
    return text if len(text) <= 60 else text[:57] + "..."


def _int(raw: Any, what: str) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int) or not 0 <= raw <= _MAX_COUNT:
        raise _InvalidModelError(
            f"{what}: expected a non-negative integer below 2**63, got {_shown(raw)}"
        )
    return raw


def _float(raw: Any, what: str, *, limit: float = MAX_MAGNITUDE) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise _InvalidModelError(f"{what}: expected a number, got {_shown(raw)}")
    if isinstance(raw, int) and abs(raw) > limit:
        raise _InvalidModelError(f"{what}: {_shown(raw)} is beyond ±{limit:g}")
    value = float(raw)
    if not abs(value) <= limit:  # NaN fails this too
        raise _InvalidModelError(
            f"{what}: expected a finite number within ±{limit:g}, got {value!r}"
        )
    return value


def _bool(raw: Any, what: str) -> bool:
    if not isinstance(raw, bool):
        raise _InvalidModelError(f"{what}: expected true or false, got {_shown(raw)}")
    return raw


def _str(raw: Any, what: str) -> str:
    problem = name_problem(raw)
    if problem is not None:
        raise _InvalidModelError(f"{what}: {_shown(raw)}: {problem}")
    assert isinstance(raw, str)
    return raw


def _object(raw: Any, what: str) -> Mapping[str, Any]:
    if not isinstance(raw, Mapping):
        raise _InvalidModelError(f"{what}: expected an object, got {_shown(raw)}")
    return raw


def _list(raw: Any, what: str) -> list[Any]:
    if not isinstance(raw, list):
        raise _InvalidModelError(f"{what}: expected a list, got {_shown(raw)}")
    return raw


def _feature(percept: Any, attr: Any, what: str) -> Feature:
    if attr not in ATTRIBUTES:
        raise _InvalidModelError(f"{what}: unknown attribute {_shown(attr)}", json.dumps(attr))
    return Feature(_str(percept, what), attr)


def _feature_pair(raw: Any, what: str) -> Feature:
    pair = _list(raw, what)
    if len(pair) != 2:
        raise _InvalidModelError(f"{what}: expected [percept, attribute], got {_shown(raw)}")
    return _feature(pair[0], pair[1], what)


def _op(raw: Any, what: str) -> Op:
    op = _OPS.get(raw) if isinstance(raw, str) else None
    if op is None:
        known = ", ".join(_OPS)
        raise _InvalidModelError(
            f"{what}: unknown operator {_shown(raw)} (known: {known})",
            f'"op": {json.dumps(raw)}',
            json.dumps(raw),
        )
    return op


def _atom_parts(raw: Mapping[str, Any], what: str) -> tuple[Feature, Op]:
    feat = _feature_pair(_get(raw, "feature", what), what)
    op = _op(_get(raw, "op", what), what)
    if (feat.attr == "exists") != (op in (Op.PRESENT, Op.ABSENT)):
        raise _InvalidModelError(f"{what}: operator {op.value!r} does not apply to {feat}")
    return feat, op


def _condition(raw: Any, what: str) -> ConditionExpr:
    obj = _object(raw, what)
    if "not" in obj:
        return CondNot(_condition(obj["not"], what))
    if "and" in obj:
        return CondAnd(tuple(_condition(term, what) for term in _list(obj["and"], what)))
    if "or" in obj:
        return CondOr(tuple(_condition(term, what) for term in _list(obj["or"], what)))
    feat, op = _atom_parts(obj, what)
    return Condition(feat, op, _float(_get(obj, "value", what), what))


def _prediction(raw: Any, what: str) -> PredictionExpr:
    obj = _object(raw, what)
    if "not" in obj:
        return PredNot(_prediction(obj["not"], what))
    if "and" in obj:
        return PredAnd(tuple(_prediction(term, what) for term in _list(obj["and"], what)))
    if "or" in obj:
        return PredOr(tuple(_prediction(term, what) for term in _list(obj["or"], what)))
    return Prediction(*_atom_parts(obj, what))


def _atom(raw: Any, what: str) -> Prediction:
    expr = _prediction(raw, what)
    if not isinstance(expr, Prediction):
        raise _InvalidModelError(f"{what}: expected a single prediction")
    return expr


def _scene(raw: Any, what: str) -> Scene:
    try:
        return Scene.from_json(raw, where=what)
    except SceneError as exc:
        raise _InvalidModelError(str(exc)) from exc


def _with_outcomes(stats: ChangeStats, raw: Any, what: str) -> ChangeStats:
    obj = _object(raw, f"{what} outcomes")
    values = [
        _float(v, f"{what} outcomes", limit=_MAX_MOMENT)
        for v in _list(_get(obj, "moved", f"{what} outcomes"), f"{what} outcomes")
    ]
    moved = OwnFit.from_list(values) if values else None
    if moved is None or moved.n != values[0] or moved.n < 0:
        raise _InvalidModelError(f"{what} outcomes: moved is not [n, means, co-moments] of a fit")
    appeared = _list(_get(obj, "appeared", f"{what} outcomes"), f"{what} outcomes")
    if len(appeared) != 2:
        raise _InvalidModelError(f"{what} outcomes: appeared must be [n, mean]")
    return replace(
        stats,
        moved=moved,
        appeared_n=_int(appeared[0], f"{what} outcomes"),
        appeared_mean=_float(appeared[1], f"{what} outcomes"),
    )


def _rule(raw: Any, index: int, tolerance: Tolerance) -> Rule:
    obj = _object(raw, f"rule #{index + 1}")
    rule_id = _int(_get(obj, "id", f"rule #{index + 1}"), f"rule #{index + 1} id")
    what = f"rule {rule_id}"
    try:
        conditions = tuple(_condition(c, what) for c in _list(_get(obj, "conditions", what), what))
        if not conditions or not isinstance(conditions[0], Condition):
            raise _InvalidModelError(f"{what}: the first condition must be a single condition (C0)")
        kind = _get(obj, "kind", what)
        if kind not in _KINDS:
            raise _InvalidModelError(
                f"{what}: unknown kind {_shown(kind)} (known: {', '.join(_KINDS)})"
            )
        sibling = _get(obj, "sibling", what)
        if (sibling is None) != (kind == "single"):
            raise _InvalidModelError(
                f"{what}: a {kind} rule {'has no' if kind == 'single' else 'needs a'} sibling"
            )
        px_raw = _get(obj, "px", what)
        effects: dict[Feature, ChangeStats] = {}
        for item in _list(_get(obj, "effects", what), what):
            entry = _list(item, f"{what} effects")
            if len(entry) not in (6, 9, 10):
                raise _InvalidModelError(
                    f"{what} effects: expected [percept, attr, n, mean_delta, mean_after, n_delta"
                    ", mean_before, m2_before, co_moment, outcomes] (the last four optional)"
                )
            n, n_delta = _int(entry[2], f"{what} effects"), _int(entry[5], f"{what} effects")
            if n_delta > n:
                raise _InvalidModelError(f"{what} effects: n_delta {n_delta} exceeds n {n}")
            here = f"{what} effects"
            moments = [_float(value, here, limit=_MAX_MOMENT) for value in entry[7:9]]
            mean_before, m2_before, co_moment = (
                (_float(entry[6], here), *moments) if len(entry) > 6 else (0.0, 0.0, 0.0)
            )
            stats = ChangeStats(
                n,
                _float(entry[3], here, limit=2 * MAX_MAGNITUDE),  # a change spans twice
                _float(entry[4], here),
                n_delta,
                mean_before,
                m2_before,
                co_moment,
            )
            if len(entry) == 10:
                stats = _with_outcomes(stats, entry[9], here)
            effects[_feature(entry[0], entry[1], here)] = stats
        outcomes: dict[Feature, ChangeStats] = {}
        for item in _list(obj.get("outcomes", []), what):  # absent from older models
            entry = _list(item, f"{what} outcomes")
            if len(entry) != 10:
                raise _InvalidModelError(f"{what} outcomes: expected 10 items an entry")
            feat = _feature(entry[0], entry[1], f"{what} outcomes")
            outcomes[feat] = _with_outcomes(ChangeStats(0, 0.0, 0.0, 0), entry[9], what)
        return Rule(
            id=rule_id,
            action=_str(_get(obj, "action", what), f"{what} action"),
            conditions=conditions,
            predictions=_prediction(_get(obj, "predictions", what), what),
            p0=_atom(_get(obj, "p0", what), what),
            px=None if px_raw is None else _atom(px_raw, what),
            kind=kind,
            sibling=None if sibling is None else _int(sibling, f"{what} sibling"),
            base_condition_scene=_scene(_get(obj, "base_condition_scene", what), what),
            base_consequence_scene=_scene(_get(obj, "base_consequence_scene", what), what),
            tolerance=tolerance,
            successes=_int(_get(obj, "successes", what), f"{what} successes"),
            failures=_int(_get(obj, "failures", what), f"{what} failures"),
            consecutive_failures=_int(
                _get(obj, "consecutive_failures", what), f"{what} consecutive_failures"
            ),
            untested=_bool(_get(obj, "untested", what), f"{what} untested"),
            refinements=_int(_get(obj, "refinements", what), f"{what} refinements"),
            effects=effects,
            outcomes=outcomes,
        )
    except _InvalidModelError as exc:
        # Locate by the offending text if possible, else by the rule's own line.
        raise _InvalidModelError(str(exc), *exc.needles, f'{{"id": {rule_id},') from exc


def _decode(raw: Any) -> tuple[LearnerConfig, LearnerState]:
    obj = _object(raw, "model")
    if obj.get("format") != FORMAT:
        raise _InvalidModelError(
            f"not an sbl model (format {_shown(obj.get('format'))}, expected {FORMAT!r})"
        )
    if obj.get("version") != VERSION:
        raise _InvalidModelError(
            f"unsupported model version {_shown(obj.get('version'))} (this is {VERSION})"
        )
    try:
        config = LearnerConfig.from_json(_get(obj, "config", "model"), where="config")
    except ConfigError as exc:
        raise _InvalidModelError(str(exc), '"config":') from exc
    state = _object(_get(obj, "state", "model"), "state")
    actions = tuple(
        _str(action, "state actions")
        for action in _list(_get(state, "actions", "state"), "state actions")
    )
    ranges: dict[Feature, tuple[float, float]] = {}
    for entry in _list(_get(state, "ranges", "state"), "state ranges"):
        item = _list(entry, "state ranges")
        if len(item) != 4:
            raise _InvalidModelError("state ranges: expected [percept, attr, low, high]")
        ranges[_feature(item[0], item[1], "state ranges")] = (
            _float(item[2], "state ranges"),
            _float(item[3], "state ranges"),
        )
    relevance = RelevanceTable()
    for entry in _list(_get(state, "changed", "state"), "state changed"):
        relevance.changed.add(_feature_pair(entry, "state changed"))
    for action, count in _object(_get(state, "quiet", "state"), "state quiet").items():
        relevance.quiet[_str(action, "state quiet")] = _int(count, "state quiet")
    for entry in _list(_get(state, "relevance", "state"), "state relevance"):
        item = _list(entry, "state relevance")
        if len(item) != 6:
            raise _InvalidModelError(
                "state relevance: expected [percept, attr, action, relevant, rej, contr]"
            )
        row_key = (
            _feature(item[0], item[1], "state relevance"),
            _str(item[2], "state relevance"),
        )
        relevance.rows[row_key] = RelevanceRow(
            _bool(item[3], "state relevance"),
            _int(item[4], "state relevance"),
            _int(item[5], "state relevance"),
        )
    tolerance = config.tolerance
    rules = tuple(
        _rule(raw_rule, i, tolerance)
        for i, raw_rule in enumerate(_list(_get(obj, "rules", "model"), "rules"))
    )
    learner_state = LearnerState(
        steps=_int(_get(state, "steps", "state"), "state steps"),
        next_id=_int(_get(state, "next_id", "state"), "state next_id"),
        rejected_count=_int(_get(state, "rejected", "state"), "state rejected"),
        surprise_count=_int(_get(state, "surprises", "state"), "state surprises"),
        capped_count=_int(state.get("capped", 0), "state capped"),
        actions=actions,
        ranges=ranges,
        relevance=relevance,
        rules=rules,
    )
    for rule_id, message in learner_state.problems()[:1]:
        raise _InvalidModelError(message, *([] if rule_id is None else [f'{{"id": {rule_id},']))
    return config, learner_state


def from_json(obj: Any, *, where: str = "model") -> tuple[LearnerConfig, LearnerState]:
    """Validate a model object (:func:`to_json`'s) and return its config and state.

    Raises:
        ModelError: naming ``where`` and what is wrong.
    """
    try:
        check_depth(obj, where=where, error=ModelError)
        with gc_paused():
            return _decode(obj)
    except _InvalidModelError as exc:
        raise ModelError(f"{where}: {exc}") from None


def save(path: str | os.PathLike[str], config: LearnerConfig, state: LearnerState) -> None:
    """Write the model to ``path`` atomically.

    Raises:
        ModelError: when the file cannot be written (naming it).
    """
    try:
        atomic_write_text(path, dumps(config, state))
    except OSError as exc:
        raise ModelError(
            f"{shown(os.fspath(path))}: cannot write the model ({exc.strerror or exc})"
        ) from None


def load(path: str | os.PathLike[str]) -> tuple[LearnerConfig, LearnerState]:
    """Read the config and state of a model saved by :func:`save`.

    Raises:
        ModelError: naming the file (and the line, where one is to blame) of a file that is not
            UTF-8 JSON within :func:`sbl.io.loads_json`'s limits, a truncation, an unknown
            operator or any other malformed part.
    """
    name = shown(os.fspath(path))
    text = read_text(path, what="model", error=ModelError, limit=MAX_MODEL_BYTES)
    with gc_paused():  # time in proportion to the size (sbl.io.gc_paused)
        return _load_text(name, text)


def _load_text(name: str, text: str) -> tuple[LearnerConfig, LearnerState]:
    # Parsed leniently first, so that a NaN, an infinity or a number out of range is refused
    # by the decoder, which names its line (the rule's) and key; what the plain parser cannot
    # survive (nesting thousands deep, integers of thousands of digits) is left to loads_json.
    try:
        raw = json.loads(text, object_pairs_hook=_unique_pairs)
    except _DuplicateKeyError as exc:
        needle = json.dumps(exc.key, ensure_ascii=False) + ":"
        raise ModelError(
            f"{name}{_locate(text, (needle,), nth=2)}: the key {shown(repr(exc.key))} is given "
            "twice in one object"
        ) from None
    except json.JSONDecodeError as exc:
        raise ModelError(
            f"{name}:{exc.lineno}: not valid JSON, truncated? ({exc.msg}, column {exc.colno})"
        ) from None
    except (RecursionError, ValueError):
        loads_json(text, where=name, error=ModelError)  # raises, naming the file
        raise ModelError(f"{name}: the model cannot be read as JSON") from None
    check_depth(raw, where=name, error=ModelError)
    try:
        return _decode(raw)
    except _InvalidModelError as exc:
        raise ModelError(f"{name}{_locate(text, exc.needles)}: {exc}") from None


class _DuplicateKeyError(Exception):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    # A hand-merged model with a second "rules": [] must not load with no rules.
    obj = dict(pairs)
    if len(obj) < len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _DuplicateKeyError(key)
            seen.add(key)
    return obj


def _locate(text: str, needles: tuple[str, ...], *, nth: int = 1) -> str:
    # ":LINE" of the nth line holding a needle (the last one found if fewer), best needle first.
    lines = text.split("\n")  # as JSON counts lines: U+2028 inside a string is no line break
    for needle in needles:
        found = [number for number, line in enumerate(lines, start=1) if needle in line]
        if found:
            return f":{found[min(nth, len(found)) - 1]}"
    return ""
