"""Two plans of one scenario compared, with borderline decisions set aside.

The same input gives the same bytes on one machine; on another (other SIMD paths, another BLAS,
another order of a sum) a decision taken within rounding of its threshold may go the other way
(:mod:`grasp_cli.search.borderline`). A plan reports those placements in
``search.borderline.placements``, each with its share of every count and the grasps found there.
:func:`compare_plans` takes the placements that are borderline in either plan, subtracts their
shares from each side's counts and leaves their grasps out; everything else must agree: counts
exactly, qualities, joints and lengths to the stated :data:`TOLERANCE`. A placement borderline in
one plan but not in the other is a change (its value moved further than rounding does), and so is
anything else that moved; each is named by its path.

Use it on two plan.json documents, ``compare_plans(plan_summary(a), plan_summary(b), "name")``
(the project's golden results store the summaries).
"""

from __future__ import annotations

from typing import Any

#: stated tolerances, by the kind of value (a quality's is relative to max(1, |Q|): a grasp that
#: needs 20 times its force limit is a worse-conditioned program than one that needs half)
TOLERANCE = {"quality": 1e-9, "joint": 1e-10, "length": 1e-9, "count": 0}

#: a value's kind by its key
_KINDS = {
    "quality": "quality",
    "cross": "quality",
    "qualities": "quality",
    "joints": "joint",
    "point": "length",
    "normal": "length",
    "placement": "joint",
}


def plan_summary(doc: dict[str, Any]) -> dict[str, Any]:
    """The values a comparison guards, from a plan.json document: the search's counts (with its
    borderline placements), each task's optimum (its placement, joints, contacts and qualities)
    and every grasp's quality per task."""
    by_id = {g["id"]: g for g in doc["grasps"]}
    tasks = {}
    for task, entry in doc["tasks"].items():
        g = by_id[entry["optimal"]] if entry["optimal"] is not None else None
        tasks[task] = {
            "optimal": entry["optimal"],
            "quality": entry["quality"],
            "placement": None if g is None else g["placement"],
            "joints": None if g is None else g["joints"],
            "contacts": None
            if g is None
            else [
                {"body": c["body"], "point": c["point"], "normal": c["normal"]}
                for c in g["contacts"]
            ],
            "cross": None if g is None else g["quality"],
        }
    return {
        "counts": doc["search"],
        "tasks": tasks,
        "qualities": {t: [g["quality"][t] for g in doc["grasps"]] for t in doc["tasks"]},
        "ids": [g["id"] for g in doc["grasps"]],
    }


def compare_plans(expected: dict[str, Any], actual: dict[str, Any], name: str) -> list[str]:
    """Every difference between two plan summaries (:func:`plan_summary`) that borderline
    decisions do not explain, as 'path: what moved'."""
    problems: list[str] = []
    before, after = _borderline(expected), _borderline(actual)
    aside = before.keys() | after.keys()
    for key in sorted(aside):
        if key not in before or key not in after:
            side = "current" if key in after else "golden"
            problems.append(
                f"{name}.search.borderline: placement {key} is borderline in the {side} results "
                "only (its decision moved by more than rounding)"
            )
    if problems:
        return problems
    problems += _compare_counts(expected["counts"], actual["counts"], before, after, name)
    skipped_e = {i for b in before.values() for i in b.get("grasps", ())}
    skipped_a = {i for b in after.values() for i in b.get("grasps", ())}
    kept_e = [i for i in expected["ids"] if i not in skipped_e]
    kept_a = [i for i in actual["ids"] if i not in skipped_a]
    if len(kept_e) != len(kept_a):
        return problems + [
            f"{name}.grasps: {len(kept_e)} grasps away from borderline placements, "
            f"now {len(kept_a)}"
        ]
    same = dict(zip(kept_e, kept_a, strict=True))  # golden id -> current id
    pos_e = {i: k for k, i in enumerate(expected["ids"])}
    pos_a = {i: k for k, i in enumerate(actual["ids"])}
    for task in expected["qualities"].keys() | actual["qualities"].keys():
        if task not in expected["qualities"] or task not in actual["qualities"]:
            problems.append(f"{name}.tasks.{task}: present in only one of the results")
            continue
        for i in kept_e:
            problems += compare_values(
                expected["qualities"][task][pos_e[i]],
                actual["qualities"][task][pos_a[same[i]]],
                f"{name}.qualities.{task}[grasp {i}]",
                "quality",
            )
        problems += _compare_optimum(
            expected["tasks"][task], actual["tasks"][task], same, skipped_e | skipped_a,
            skipped_a, actual, pos_a, f"{name}.tasks.{task}",
        )  # fmt: skip
    return problems


def _borderline(summary: dict[str, Any]) -> dict[tuple[int, int], dict[str, Any]]:
    entries = summary["counts"].get("borderline", {}).get("placements", [])
    return {(int(b["family"]), int(b["index"])): b for b in entries}


def _compare_counts(
    expected: dict[str, Any],
    actual: dict[str, Any],
    before: dict[tuple[int, int], dict[str, Any]],
    after: dict[tuple[int, int], dict[str, Any]],
    name: str,
) -> list[str]:
    """Each count less the borderline placements' shares, exactly."""
    problems = []
    for key in sorted(expected.keys() | actual.keys()):
        if key == "borderline":
            continue
        if key not in expected or key not in actual:
            problems.append(f"{name}.counts.{key}: present in only one of the results")
            continue
        e, a = expected[key], actual[key]
        if isinstance(e, dict) and isinstance(a, dict):  # collisions by body
            for body in sorted(e.keys() | a.keys()):
                e_rest = e.get(body, 0) - _share(before, key, body)
                a_rest = a.get(body, 0) - _share(after, key, body)
                if e_rest != a_rest:
                    problems.append(
                        f"{name}.counts.{key}.{body}: changed from {e.get(body, 0)} to "
                        f"{a.get(body, 0)} (away from borderline placements: {e_rest} → {a_rest})"
                    )
            continue
        e_rest, a_rest = e - _share(before, key), a - _share(after, key)
        if e_rest != a_rest:
            problems.append(
                f"{name}.counts.{key}: changed from {e} to {a} "
                f"(away from borderline placements: {e_rest} → {a_rest})"
            )
    return problems


def _share(entries: dict[tuple[int, int], dict[str, Any]], key: str, body: str = "") -> int:
    """What the borderline placements added to a count (or to a body's collisions)."""
    total = 0
    for b in entries.values():
        value = b["counts"].get(key, 0)
        total += int(value.get(body, 0)) if isinstance(value, dict) else int(value)
    return total


def _compare_optimum(
    expected: dict[str, Any],
    actual: dict[str, Any],
    same: dict[int, int],
    borderline: set[int],
    borderline_now: set[int],
    summary: dict[str, Any],
    pos_a: dict[int, int],
    path: str,
) -> list[str]:
    """A task's optimum: the same grasp (then its values agree), or a borderline grasp on
    either side, or a tie (the golden optimum's quality now equals the new optimum's)."""
    e_id, a_id = expected["optimal"], actual["optimal"]
    if e_id is None or a_id is None or same.get(e_id) == a_id:
        if (e_id is None) != (a_id is None):
            return [f"{path}.optimal: changed from {e_id} to {a_id}"]
        detail = {k: v for k, v in expected.items() if k != "optimal"}
        now = {k: v for k, v in actual.items() if k != "optimal"}
        return compare_values(detail, now, path)
    if e_id in borderline or a_id in borderline_now:
        return []  # a grasp of a borderline placement won, or lost, on one side
    task = path.rsplit(".", 1)[-1]
    old_now = summary["qualities"][task][pos_a[same[e_id]]] if e_id in same else None
    tie = TOLERANCE["quality"]
    if old_now is not None and abs(old_now - actual["quality"]) <= tie:
        return compare_values(expected["quality"], actual["quality"], f"{path}.quality", "quality")
    return [f"{path}.optimal: changed from grasp {e_id} to {a_id} (not a tie)"]


def compare_values(expected: Any, actual: Any, path: str, kind: str = "") -> list[str]:
    """Every value that moved beyond its tolerance, as 'path: from A to B (by D, tolerance T)'."""
    kind = _KINDS.get(path.rsplit(".", 1)[-1], kind)
    if isinstance(expected, dict) and isinstance(actual, dict):
        problems = []
        for k in sorted(expected.keys() | actual.keys()):
            if k not in actual or k not in expected:
                problems.append(f"{path}.{k}: present in only one of the results")
                continue
            problems += compare_values(expected[k], actual[k], f"{path}.{k}", kind)
        return problems
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{path}: length changed from {len(expected)} to {len(actual)}"]
        out = []
        for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
            out += compare_values(e, a, f"{path}[{i}]", kind)
        return out
    if isinstance(expected, float) or isinstance(actual, float):
        if expected is None or actual is None:
            return [f"{path}: changed from {expected} to {actual}"]
        tolerance = TOLERANCE.get(kind, 1e-9)
        if kind == "quality":
            tolerance *= max(1.0, abs(expected))
        if abs(expected - actual) > tolerance:
            return [
                f"{path}: moved from {expected!r} to {actual!r} (by {actual - expected:+.3g}, "
                f"tolerance {tolerance:g})"
            ]
        return []
    return [] if expected == actual else [f"{path}: changed from {expected!r} to {actual!r}"]
