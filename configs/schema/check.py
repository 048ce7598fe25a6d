#!/usr/bin/python3
"""Validate configs/robots/*.json and configs/scenarios/*.json against the JSON Schemas here.

Usage: /usr/bin/python3 configs/schema/check.py [--loader PATH/TO/hs-tool] [FILE ...]

Prints one line per file ("ok: FILE" or "FAIL: FILE: reason") and exits 1 if any file fails.
Files are told apart by their "format" (robot or scenario); with no FILE arguments every
configs/robots/*.json and configs/scenarios/*.json is checked.

A self-test runs first: a few deliberately bad documents must fail against the schemas and a few
good ones must pass. With --loader, each self-test document is also given to `hs-tool validate`
and the loader's verdict must agree with the schema's.

Needs the Debian python3-jsonschema module (4.10; draft 2020-12).
"""
import copy
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import jsonschema
from jsonschema import Draft202012Validator, RefResolver

HERE = Path(__file__).resolve().parent
CONFIGS = HERE.parent
ROBOT_FORMAT = "hs-tool/robot/1"
SCENARIO_FORMAT = "hs-tool/scenario/1"


def load_validators():
    robot_path = HERE / "robot.schema.json"
    scen_path = HERE / "scenario.schema.json"
    robot_schema = json.loads(robot_path.read_text())
    scen_schema = json.loads(scen_path.read_text())
    for s in (robot_schema, scen_schema):
        Draft202012Validator.check_schema(s)
    # The scenario schema refers to "robot.schema.json" relative to its own location.
    store = {robot_path.as_uri(): robot_schema, scen_path.as_uri(): scen_schema}
    robot_v = Draft202012Validator(
        robot_schema, resolver=RefResolver(base_uri=robot_path.as_uri(), referrer=robot_schema, store=store))
    scen_v = Draft202012Validator(
        scen_schema, resolver=RefResolver(base_uri=scen_path.as_uri(), referrer=scen_schema, store=store))
    return robot_v, scen_v


def first_error(validator, doc):
    errors = sorted(validator.iter_errors(doc), key=lambda e: (len(list(e.absolute_path)), str(e.absolute_path)))
    if not errors:
        return None
    best = jsonschema.exceptions.best_match(errors)
    where = "/" + "/".join(str(p) for p in best.absolute_path)
    return f"{where}: {best.message}"


def check_doc(robot_v, scen_v, doc):
    """Returns None when valid, else a one-line reason."""
    if not isinstance(doc, dict):
        return "/: expected a JSON object"
    fmt = doc.get("format")
    if fmt == SCENARIO_FORMAT:
        return first_error(scen_v, doc)
    if fmt == ROBOT_FORMAT:
        return first_error(robot_v, doc)
    return f"/format: expected \"{ROBOT_FORMAT}\" or \"{SCENARIO_FORMAT}\", got {json.dumps(fmt)}"


# ---------------------------------------------------------------- self-test documents

GOOD_ROBOT = {
    "format": ROBOT_FORMAT,
    "name": "selftest",
    "base": {"type": "fixed"},
    "links": [{"name": "l1", "mass": 1, "shape": {"type": "rod", "length": 1}}],
    "joints": [{"name": "j1", "parent": "base", "child": "l1", "axis": [0, 0, 1]}],
    "tool": {"link": "l1", "xyz": [1, 0, 0]},
}


DELETE = object()


def robot_with(path, value):
    """GOOD_ROBOT with the value at a path (list of keys/indices) set; value DELETE removes it."""
    doc = copy.deepcopy(GOOD_ROBOT)
    cur = doc
    for k in path[:-1]:
        cur = cur[k]
    if value is DELETE:
        del cur[path[-1]]
    else:
        cur[path[-1]] = value
    return doc


DH_ROBOT = {
    "format": ROBOT_FORMAT,
    "name": "selftest-dh",
    "links": [{"name": "l1", "mass": 1}, {"name": "l2", "mass": 1}],
    "joints": [
        {"name": "j1", "parent": "base", "child": "l1"},
        {"name": "j2", "parent": "l1", "child": "l2", "type": "prismatic", "limits": {"lower": 0, "upper": 0.5, "force": 10}},
    ],
    "dh": {"convention": "modified", "rows": [{"a": 0, "d": 0.1}, {"a": 0.2, "d": 0, "alpha_deg": 90}]},
}

SCENARIO = {"format": SCENARIO_FORMAT, "robot": "../robots/ur3e.json", "q_deg": [0, -120, -90, -150, -90, 0]}


def scen_with(**kw):
    doc = copy.deepcopy(SCENARIO)
    doc.update(kw)
    return doc


# (label, document, expected valid?)
SELF_TESTS = [
    ("good robot", GOOD_ROBOT, True),
    ("good DH robot with a prismatic joint", DH_ROBOT, True),
    ("good robot, hybrid joint with clutch",
     robot_with(["joints", 0], {"name": "j1", "parent": "base", "child": "l1", "mode": "hybrid", "clutch": {"release_time": 0.045}}), True),
    ("good robot, compliant joint",
     robot_with(["joints", 0], {"name": "j1", "parent": "base", "child": "l1", "mode": "compliant", "stiffness": 500, "damping": 1}), True),
    ("good robot, free-floating base with a wheel",
     robot_with(["base"], {"type": "free-floating", "mass": 500, "inertia": {"izz": 100, "ixx": 50, "iyy": 50},
                           "reaction_wheels": [{"name": "rw", "mass": 1, "spin_inertia": 0.1}]}), True),
    ("good robot, limits in degrees",
     robot_with(["joints", 0, "limits"], {"lower_deg": -90, "upper_deg": 90, "velocity_deg": 180, "torque": 5}), True),
    ("good scenario, robot by path", SCENARIO, True),
    ("good scenario, robot inline without format",
     {"format": SCENARIO_FORMAT, "robot": {k: v for k, v in GOOD_ROBOT.items() if k != "format"}, "q": [0.1]}, True),
    # ---- bad robots
    ("robot: unknown top-level key", robot_with(["colour"], "red"), False),
    ("robot: missing format", robot_with(["format"], DELETE), False),
    ("robot: wrong format", robot_with(["format"], "hs-tool/robot/2"), False),
    ("robot: bad joint mode enum", robot_with(["joints", 0, "mode"], "floppy"), False),
    ("robot: bad joint type enum", robot_with(["joints", 0, "type"], "spherical"), False),
    ("robot: bad base type enum", robot_with(["base", "type"], "tracked"), False),
    ("robot: bad shape type enum", robot_with(["links", 0, "shape"], {"type": "cone", "length": 1}), False),
    ("robot: unknown link key", robot_with(["links", 0, "colour"], "red"), False),
    ("robot: link named base", robot_with(["links", 0, "name"], "base"), False),
    ("robot: bad characters in a name", robot_with(["links", 0, "name"], "link 1"), False),
    ("robot: zero mass", robot_with(["links", 0, "mass"], 0), False),
    ("robot: hybrid joint without clutch", robot_with(["joints", 0, "mode"], "hybrid"), False),
    ("robot: clutch on an active joint", robot_with(["joints", 0, "clutch"], {"release_time": 0.045}), False),
    ("robot: compliant joint without stiffness", robot_with(["joints", 0, "mode"], "compliant"), False),
    ("robot: stiffness on a passive joint",
     robot_with(["joints", 0], {"name": "j1", "parent": "base", "child": "l1", "mode": "passive", "stiffness": 10}), False),
    ("robot: rpy and rpy_deg both", robot_with(["joints", 0, "origin"], {"rpy": [0, 0, 0], "rpy_deg": [0, 0, 0]}), False),
    ("robot: axis of two numbers", robot_with(["joints", 0, "axis"], [0, 1]), False),
    ("robot: lower and lower_deg both", robot_with(["joints", 0, "limits"], {"lower": -1, "lower_deg": -60}), False),
    ("robot: torque limit on a prismatic joint",
     robot_with(["joints", 0], {"name": "j1", "type": "prismatic", "parent": "base", "child": "l1", "limits": {"torque": 5}}), False),
    ("robot: cylinder with radius and diameter",
     robot_with(["links", 0, "shape"], {"type": "cylinder", "length": 1, "radius": 0.1, "diameter": 0.2}), False),
    ("robot: rod with a radius", robot_with(["links", 0, "shape"], {"type": "rod", "length": 1, "radius": 0.1}), False),
    ("robot: box with a non-positive edge", robot_with(["links", 0, "shape"], {"type": "box", "size": [1, 0, 1]}), False),
    ("robot: cover without damping", robot_with(["links", 0, "cover"], {"thickness": 0.06, "stiffness": 800}), False),
    ("robot: mass on a fixed base", robot_with(["base"], {"type": "fixed", "mass": 20}), False),
    ("robot: mass on a base without type (fixed)", robot_with(["base"], {"mass": 20}), False),
    ("robot: moving base without mass", robot_with(["base"], {"type": "omni"}), False),
    ("robot: diff-drive without track", robot_with(["base"], {"type": "diff-drive", "mass": 20, "wheel_radius": 0.1}), False),
    ("robot: wheel_radius on an omni base", robot_with(["base"], {"type": "omni", "mass": 20, "wheel_radius": 0.1}), False),
    ("robot: axis on a non-slider base", robot_with(["base"], {"type": "omni", "mass": 20, "axis": [1, 0, 0]}), False),
    ("robot: reaction wheels on a diff-drive base",
     robot_with(["base"], {"type": "diff-drive", "mass": 20, "wheel_radius": 0.1, "track": 0.4,
                           "reaction_wheels": [{"name": "rw", "mass": 1, "spin_inertia": 0.1}]}), False),
    ("robot: joint origin with dh",
     {**DH_ROBOT, "joints": [dict(DH_ROBOT["joints"][0], origin={"xyz": [0, 0, 0]}), DH_ROBOT["joints"][1]]}, False),
    ("robot: bad dh convention", {**DH_ROBOT, "dh": {"convention": "craig", "rows": DH_ROBOT["dh"]["rows"]}}, False),
    ("robot: dh row without d", {**DH_ROBOT, "dh": {"convention": "standard", "rows": [{"a": 0}, {"a": 0, "d": 0}]}}, False),
    ("robot: empty links", robot_with(["links"], []), False),
    ("robot: tool without link", robot_with(["tool"], {"xyz": [1, 0, 0]}), False),
    ("robot: negative inertia", robot_with(["links", 0, "inertia"], {"ixx": -1}), False),
    # ---- bad scenarios
    ("scenario: unknown key", scen_with(colour="red"), False),
    ("scenario: q and q_deg both", scen_with(q=[0] * 6), False),
    ("scenario: robot is a number", scen_with(robot=3), False),
    ("scenario: inline robot with a bad mode",
     scen_with(robot=robot_with(["joints", 0, "mode"], "floppy"), q_deg=[0]), False),
    ("scenario: yaw and yaw_deg both", scen_with(base={"yaw": 0, "yaw_deg": 0}), False),
    ("scenario: unknown base key", scen_with(base={"z": 1}), False),
    ("scenario: missing robot", {"format": SCENARIO_FORMAT}, False),
]

def loader_verdict(loader, doc):
    """(accepted?, message) from `hs-tool validate` on the document, written to a temporary file
    (a relative robot path is first made absolute, as seen from configs/scenarios)."""
    doc = copy.deepcopy(doc)
    if doc.get("format") == SCENARIO_FORMAT and isinstance(doc.get("robot"), str):
        doc["robot"] = str((CONFIGS / "scenarios" / doc["robot"]).resolve())
    with tempfile.TemporaryDirectory() as tmp:
        name = os.path.join(tmp, "selftest.json")
        with open(name, "w") as f:
            json.dump(doc, f)
        r = subprocess.run([loader, "validate", name], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return r.returncode == 0, r.stdout.strip().replace(name, "<doc>")


def self_test(robot_v, scen_v, loader):
    failures = 0
    for label, doc, expect_ok in SELF_TESTS:
        reason = check_doc(robot_v, scen_v, doc)
        ok = reason is None
        if ok != expect_ok:
            failures += 1
            print(f"FAIL: self-test '{label}': schema says {'valid' if ok else 'invalid (' + reason + ')'}, expected {'valid' if expect_ok else 'invalid'}")
        if loader:
            lok, msg = loader_verdict(loader, doc)
            if lok != expect_ok:
                failures += 1
                print(f"FAIL: self-test '{label}': hs-tool validate says {'valid' if lok else 'invalid'} ({msg}), expected {'valid' if expect_ok else 'invalid'}")
    n = len(SELF_TESTS)
    print(f"{'ok' if failures == 0 else 'FAIL'}: self-test: {n} documents, {failures} misjudged"
          + (" (schema and loader)" if loader else " (schema)"))
    return failures == 0


def display(path):
    """The path relative to the working directory when it lies below it."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def main(argv):
    loader = None
    files = []
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--loader":
            if not args:
                print("usage: check.py [--loader PATH] [FILE ...]", file=sys.stderr)
                return 2
            loader = args.pop(0)
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            files.append(Path(a))
    robot_v, scen_v = load_validators()
    all_ok = self_test(robot_v, scen_v, loader)
    if not files:
        files = sorted((CONFIGS / "robots").glob("*.json")) + sorted((CONFIGS / "scenarios").glob("*.json"))
    for f in files:
        try:
            doc = json.loads(Path(f).read_text())
        except (OSError, ValueError) as e:
            print(f"FAIL: {display(f)}: {e}")
            all_ok = False
            continue
        reason = check_doc(robot_v, scen_v, doc)
        if reason is None:
            print(f"ok: {display(f)}")
        else:
            print(f"FAIL: {display(f)}: {reason}")
            all_ok = False
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
