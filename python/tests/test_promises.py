"""The promises from Python: max_contact_error_cm=, joint_error=, joint_angle= (the CLI's
--max-contact-error, --joint-error, --joint-angle), Extraction.contacts and .foot_slide."""

import json

import pytest

import keypose


@pytest.fixture(scope="module")
def run_path(data):
    return str(data / "cmu" / "09_02.bvh")  # a run, 131 frames: the smallest CMU file


@pytest.fixture(scope="module")
def run(run_path):
    return keypose.read(run_path)


def test_joint_promises_are_the_cli_json(run, run_path, cli):
    ex = keypose.extract(run, method="greedy", max_error_cm=4, joint_error={"*Hand*": 1.0, "LeftHand": 0.5},
                         joint_angle={"*Leg": 3})
    d = ex.to_dict()
    rules = d["promises"]["joints"]
    assert [r["pattern"] for r in rules] == ["*Hand*", "LeftHand", "*Leg"]
    assert rules[0]["joints"] == ["LeftHand", "LeftHandIndex1", "RightHand", "RightHandIndex1"]
    assert rules[0]["measured_max_cm"] <= 1.0 and rules[1]["measured_max_cm"] <= 0.5
    assert rules[2]["measured_max_deg"] <= 3.0 and rules[2]["max_error_cm"] is None
    assert all(r["met"] for r in rules)
    # the same keys and numbers as the command line
    p = cli("extract", run_path, "--method", "greedy", "--max-error", "4", "--joint-error", "*Hand*=1",
            "--joint-error", "LeftHand=0.5", "--joint-angle", "*Leg=3", "--json")
    c = json.loads(p.stdout)
    assert c["keys"] == d["keys"]
    assert c["promises"] == d["promises"]


def test_contact_promise_contacts_and_slide(run):
    ex = keypose.extract(run, method="optimal", max_contact_error_cm=0.5, joint_error={"*Foot": 2})
    d = ex.to_dict()
    assert d["promises"]["contact"]["max_cm"] == 0.5
    assert d["promises"]["contact"]["met"]
    assert ex.foot_slide == d["error"]["foot_slide"]
    assert ex.foot_slide["max_contact_error_cm"] <= 0.5
    assert ex.contacts == d["contacts"] and len(ex.contacts) > 0
    first = ex.contacts[0]
    assert set(first) == {"joint", "first", "last"} and first["first"] <= first["last"]
    assert {c["joint"] for c in ex.contacts} >= {"LeftFoot", "RightFoot"}
    # the tighter the promise, the more keys
    loose = keypose.extract(run, method="optimal", max_contact_error_cm=3.0, joint_error={"*Foot": 2})
    assert len(loose.keys) < len(ex.keys)


@pytest.mark.parametrize("kwargs, error, text", [
    ({"joint_error": {"*hand*": 1.0}}, keypose.Error, '"*hand*" matches no joint'),
    ({"joint_error": {"x": -1.0}}, keypose.Error, "max_error_cm must be a finite number"),
    ({"joint_error": {"Hips": float("nan")}}, keypose.Error, "max_error_cm must be a finite number"),
    ({"joint_angle": {"Hips": float("inf")}}, keypose.Error, "max_angle_deg must be a finite number"),
    ({"joint_error": {"": 1.0}}, keypose.Error, "the pattern is empty"),
    ({"joint_error": {"Hips": 1.0}, "keys": 5}, ValueError, "without keys/ratio"),
    ({"joint_error": ["Hips"]}, TypeError, "expected a dict"),
    ({"joint_angle": {"Hips": "3"}}, TypeError, "expected a number"),
    ({"max_contact_error_cm": -1}, ValueError, "must be positive"),
])
def test_refusals(run, kwargs, error, text):
    with pytest.raises(error, match=None) as info:
        keypose.extract(run, method="greedy", **kwargs)
    assert text in str(info.value)
