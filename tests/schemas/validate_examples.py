#!/usr/bin/python3
"""Checks the JSON schemas against example files with the reference validator (jsonschema, draft-07).

Usage: /usr/bin/python3 tests/schemas/validate_examples.py <source_dir> <path-to-tactex-binary>

1. every configs/scenes/*.yaml and tests/fixtures/scenes/good/*.yaml is valid against
   schemas/tactex-scene-1.schema.json, or tactex-scene-2.schema.json when it declares that format
   (and there is at least one file of each);
2. every tests/fixtures/scenes/schema_bad/*.yaml is rejected by that schema;
3. `tactex render` writes a capture whose capture.yaml is valid against
   schemas/tactex-capture-1.schema.json, and hand-made bad capture documents are rejected;
4. every tests/fixtures/actions/good/*.yaml is valid against schemas/tactex-actions-1.schema.json
   (and there is at least one), every tests/fixtures/actions/schema_bad/*.yaml is rejected; the
   same for configs/sweeps/*.yaml and tests/fixtures/sweeps/schema_bad/*.yaml against
   schemas/sweep.schema.json;
5. `tactex explore` on tests/fixtures/scenes/good/one_box.yaml writes a summary.json valid against
   schemas/summary.schema.json, and hand-broken copies of it are rejected; `tactex refine` on that
   run's capture writes one valid against the same schema.

Prints one line per check and a final line "schemas: N passed, M failed"; exits non-zero on any
failure. Needs Debian's python3-jsonschema and python3-yaml (hence /usr/bin/python3).
"""

import copy
import glob
import json
import os
import subprocess
import sys
import tempfile

import jsonschema
import yaml

RENDER_TIMEOUT_S = 600


class Results:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def ok(self, what, detail):
        self.passed += 1
        print(f"ok   {what}: {detail}")

    def fail(self, what, detail):
        self.failed += 1
        print(f"FAIL {what}: {detail}")


def one_line(text):
    return " ".join(str(text).split())


def load_schema(path, results):
    """The schema's validator, or None (a failure) when the schema is missing or not a draft-07 schema."""
    if not os.path.isfile(path):
        results.fail(path, "schema file not found")
        return None
    try:
        with open(path, encoding="utf-8") as f:
            schema = json.load(f)
        jsonschema.Draft7Validator.check_schema(schema)
    except (OSError, ValueError, jsonschema.exceptions.SchemaError) as e:
        results.fail(path, "not a valid draft-07 schema: " + one_line(getattr(e, "message", e)))
        return None
    results.ok(path, "valid draft-07 schema")
    return jsonschema.Draft7Validator(schema)


def load_yaml(path):
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def first_error(validator, document):
    """One-line description of the first schema violation, or None when the document is valid."""
    errors = sorted(validator.iter_errors(document), key=lambda e: list(e.absolute_path))
    if not errors:
        return None
    e = errors[0]
    where = "/".join(str(p) for p in e.absolute_path) or "(top level)"
    return f"{where}: {one_line(e.message)}"


def check_valid(validator, path, results):
    try:
        document = load_yaml(path)
    except (OSError, yaml.YAMLError) as e:
        results.fail(path, "cannot read YAML: " + one_line(e))
        return None
    error = first_error(validator, document)
    if error is None:
        results.ok(path, "valid")
    else:
        results.fail(path, "rejected by the schema, expected valid: " + error)
    return document


def check_rejected(validator, path, results):
    try:
        document = load_yaml(path)
    except (OSError, yaml.YAMLError) as e:
        results.fail(path, "not well-formed YAML (schema_bad files must parse and be rejected by the schema): "
                     + one_line(e))
        return
    error = first_error(validator, document)
    if error is None:
        results.fail(path, "accepted by the schema, expected rejected")
    else:
        results.ok(path, "rejected as expected (" + error + ")")


def declared_format(path):
    """The file's top-level `format` value, or None (unreadable files are reported by the checks)."""
    try:
        document = load_yaml(path)
    except (OSError, yaml.YAMLError):
        return None
    return document.get("format") if isinstance(document, dict) else None


def check_examples(source, schema, good_globs, bad_glob, what, results, keep=lambda path: True):
    """Every file matching good_globs (paths relative to source) and `keep` validates against
    schema; every file matching bad_glob (and `keep`) is rejected; finding no good example is itself
    a failure."""
    validator = load_schema(os.path.join(source, "schemas", schema), results)
    good = sorted(p for p in sum((glob.glob(os.path.join(source, g)) for g in good_globs), []) if keep(p))
    bad = sorted(p for p in glob.glob(os.path.join(source, bad_glob)) if keep(p))
    if not good:
        results.fail(what + " examples", "no " + " or ".join(good_globs) + " found")
    if validator is None:
        return
    for path in good:
        check_valid(validator, path, results)
    for path in bad:
        check_rejected(validator, path, results)


def check_scenes(source, results):
    """Table-top scenes (tactex-scene/1, the format key optional) and terrain scenes (tactex-scene/2)
    of the same folders, each against its own schema."""
    good = ["configs/scenes/*.yaml", "tests/fixtures/scenes/good/*.yaml"]
    bad = "tests/fixtures/scenes/schema_bad/*.yaml"
    terrain = lambda path: declared_format(path) == "tactex-scene/2"
    check_examples(source, "tactex-scene-1.schema.json", good, bad, "scene", results,
                   keep=lambda path: not terrain(path))
    check_examples(source, "tactex-scene-2.schema.json", good, bad, "terrain scene", results, keep=terrain)


def check_actions(source, results):
    check_examples(source, "tactex-actions-1.schema.json",
                   ["configs/actions/*.yaml", "tests/fixtures/actions/good/*.yaml"],
                   "tests/fixtures/actions/schema_bad/*.yaml", "actions", results)


def check_sweeps(source, results):
    check_examples(source, "sweep.schema.json", ["configs/sweeps/*.yaml"],
                   "tests/fixtures/sweeps/schema_bad/*.yaml", "sweep", results)


def minimal_capture():
    """A small valid capture document (the base the bad documents below break)."""
    return {
        "format": "tactex-capture/1",
        "camera": {"width": 4, "height": 3, "fx": 5.0, "fy": 5.0, "cx": 1.5, "cy": 1.0, "depth_scale": 0.001},
        "T_world_camera": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
        "frames": [
            {"index": 0, "state": 0, "depth": "depth/000000.png", "color": "color/000000.png", "time": 0.0},
            {"index": 1, "state": 1, "depth": "depth/000001.png", "mask": "masks/000001.png", "time": 0.5},
        ],
        "actions": [{"after_state": 0, "type": "push", "start": [0.1, 0.0, 0.02], "force": 5.0, "object": "mug"}],
        "objects": [{"id": "mug", "mask_value": 1, "symmetric": False}],
        "ground_truth": {"poses": {"mug": [[0.1, 0, 0.05, 0, 0, 0, 1], [0.2, 0, 0.05, 0, 0, 0, 1]]}},
    }


def bad_captures(base):
    """(name, document) pairs the capture schema must reject."""
    def changed(edit):
        document = copy.deepcopy(base)
        edit(document)
        return document

    return [
        ("unknown format version", changed(lambda d: d.update(format="tactex-capture/2"))),
        ("missing format", changed(lambda d: d.pop("format"))),
        ("missing frames", changed(lambda d: d.pop("frames"))),
        ("empty frames", changed(lambda d: d.update(frames=[]))),
        ("unknown top-level key", changed(lambda d: d.update(extra=1))),
        ("unknown camera key", changed(lambda d: d["camera"].update(skew=0.0))),
        ("missing depth_scale", changed(lambda d: d["camera"].pop("depth_scale"))),
        ("zero width", changed(lambda d: d["camera"].update(width=0))),
        ("frame without depth", changed(lambda d: d["frames"][0].pop("depth"))),
        ("unknown frame key", changed(lambda d: d["frames"][0].update(exposure=3))),
        ("T_world_camera of 15 numbers", changed(lambda d: d["T_world_camera"].pop())),
        ("action value that is a mapping", changed(lambda d: d["actions"][0].update(force={"x": 1}))),
        ("mask_value 0", changed(lambda d: d["objects"][0].update(mask_value=0))),
        ("pose of 6 numbers", changed(lambda d: d["ground_truth"]["poses"]["mug"][0].pop())),
    ]


def render_capture(source, tactex, results):
    """Runs `tactex render` into a temporary folder; returns (tmpdir, capture.yaml path) or None."""
    scene = os.path.join(source, "configs", "scenes", "tabletop.yaml")
    tmp = tempfile.TemporaryDirectory(prefix="tactex-schemas-")
    out = os.path.join(tmp.name, "cap")
    command = [tactex, "render", "--scene", scene, "--out", out, "--frames", "2", "--seed", "3"]
    what = "tactex render"
    try:
        run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             timeout=RENDER_TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired) as e:
        results.fail(what, "cannot run " + " ".join(command) + ": " + one_line(e))
        tmp.cleanup()
        return None
    if run.returncode != 0:
        tail = one_line((run.stderr or run.stdout)[-400:])
        results.fail(what, f"exit status {run.returncode}: {tail}")
        tmp.cleanup()
        return None
    path = os.path.join(out, "capture.yaml")
    if not os.path.isfile(path):
        results.fail(what, "exited 0 but wrote no " + path)
        tmp.cleanup()
        return None
    results.ok(what, "wrote " + path)
    return tmp, path


def check_captures(source, tactex, results):
    validator = load_schema(os.path.join(source, "schemas", "tactex-capture-1.schema.json"), results)
    rendered = render_capture(source, tactex, results)
    if validator is None:
        if rendered:
            rendered[0].cleanup()
        return
    if rendered:
        tmp, path = rendered
        document = check_valid(validator, path, results)
        if isinstance(document, dict):
            root = os.path.dirname(path)
            frames = document.get("frames") or []
            missing = [f.get(key) for f in frames if isinstance(f, dict) for key in ("depth", "color", "mask")
                       if isinstance(f.get(key), str) and not os.path.isfile(os.path.join(root, f[key]))]
            if missing:
                results.fail(path, "referenced image files missing: " + ", ".join(missing[:5]))
            else:
                results.ok(path, f"all images of {len(frames)} frames present")
        tmp.cleanup()

    base = minimal_capture()
    error = first_error(validator, base)
    if error is None:
        results.ok("capture (hand-made minimal)", "valid")
    else:
        results.fail("capture (hand-made minimal)", "rejected by the schema, expected valid: " + error)
    for name, document in bad_captures(base):
        error = first_error(validator, document)
        if error is None:
            results.fail(f"capture (bad: {name})", "accepted by the schema, expected rejected")
        else:
            results.ok(f"capture (bad: {name})", "rejected as expected (" + error + ")")


def check_summary(source, tactex, results):
    validator = load_schema(os.path.join(source, "schemas", "summary.schema.json"), results)
    if validator is None:
        return
    scene = os.path.join(source, "tests", "fixtures", "scenes", "good", "one_box.yaml")
    with tempfile.TemporaryDirectory(prefix="tactex-schemas-") as tmp:
        out = os.path.join(tmp, "run")
        command = [tactex, "explore", "--scene", scene, "--out", out, "--no-pictures"]
        try:
            run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 timeout=RENDER_TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired) as e:
            results.fail("tactex explore", "cannot run " + " ".join(command) + ": " + one_line(e))
            return
        if run.returncode != 0:
            results.fail("tactex explore", f"exit status {run.returncode}: " + one_line((run.stderr or run.stdout)[-400:]))
            return
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        refined = os.path.join(tmp, "refined")
        command = [tactex, "refine", os.path.join(out, "capture"), "--scene", scene, "--out", refined, "--no-pictures"]
        try:
            run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 timeout=RENDER_TIMEOUT_S)
            if run.returncode != 0:
                results.fail("tactex refine", f"exit status {run.returncode}: " + one_line((run.stderr or run.stdout)[-400:]))
            else:
                with open(os.path.join(refined, "summary.json"), encoding="utf-8") as f:
                    error = first_error(validator, json.load(f))
                if error is None:
                    results.ok("summary.json (tactex refine, one box)", "valid")
                else:
                    results.fail("summary.json (tactex refine, one box)", "rejected by the schema: " + error)
        except (OSError, subprocess.TimeoutExpired) as e:
            results.fail("tactex refine", "cannot run " + " ".join(command) + ": " + one_line(e))
    error = first_error(validator, summary)
    if error is None:
        results.ok("summary.json (tactex explore, one box)", "valid")
    else:
        results.fail("summary.json (tactex explore, one box)", "rejected by the schema: " + error)
    if not summary.get("objects") or not summary["objects"][0].get("steps"):
        results.fail("summary.json (tactex explore, one box)", "no object or no steps to break")
        return
    broken = []
    d = copy.deepcopy(summary); del d["time_split_s"]; broken.append(("no time_split_s", d))
    d = copy.deepcopy(summary); d["objects"][0]["stop_reason"] = "bored"; broken.append(("unknown stop_reason", d))
    d = copy.deepcopy(summary); d["objects"][0]["steps"][0]["planned"] = {"dx_m": 0.0}; broken.append(("partial motion", d))
    d = copy.deepcopy(summary); d["objects"][0]["movable"] = "yes"; broken.append(("movable not boolean", d))
    if "pose_error" in summary["objects"][0]:
        d = copy.deepcopy(summary); d["objects"][0]["pose_error"]["refined"] = "better"; broken.append(("pose_error.refined a string", d))
    else:
        results.fail("summary.json (tactex explore, one box)", "no pose_error for the box")
    for name, document in broken:
        error = first_error(validator, document)
        if error is None:
            results.fail(f"summary.json (bad: {name})", "accepted by the schema, expected rejected")
        else:
            results.ok(f"summary.json (bad: {name})", "rejected as expected (" + error + ")")


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    source, tactex = os.path.abspath(argv[1]), argv[2]
    results = Results()
    check_scenes(source, results)
    check_captures(source, tactex, results)
    check_actions(source, results)
    check_sweeps(source, results)
    check_summary(source, tactex, results)
    print(f"schemas: {results.passed} passed, {results.failed} failed")
    return 0 if results.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
