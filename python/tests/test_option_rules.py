"""Every capability of the selector table (pins, the angle budget, each control) is refused, or taken,
identically by keypose.extract and by the CLI, with the same library message in each front-end's
names: a rule that one front-end kept or lost on its own fails here. The rows come from the table
itself (keypose.selectors()), so a new selector is covered without a line here."""

import pathlib
import re

import pytest

import keypose

FIXTURE = pathlib.Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "bvh" / "canonical.bvh"

# One value of each capability as extract's keyword arguments and as the CLI's flags.
ASKED = {
    "objective": ({"objective": "position"}, ["--objective", "position"]),
    "max_segment": ({"objective": "position", "max_segment": 5}, ["--objective", "position", "--max-segment", "5"]),
    "saliency_threshold": ({"saliency_threshold": 0.5}, ["--saliency-threshold", "0.5"]),
    "swarm_size": ({"swarm_size": 3}, ["--swarm-size", "3"]),
    "iterations": ({"iterations": 3}, ["--iterations", "3"]),
    "pins": ({"pinned": [1]}, ["--pin", "1"]),
    "angle_budget": ({"max_angle_deg": 30.0}, ["--max-angle", "30"]),
}
# Python's keyword names in the library's messages, as the CLI writes them (docs/cli.md).
FLAG_OF = {"method": "--method", "objective": "--objective", "max_segment": "--max-segment",
           "saliency_threshold": "--saliency-threshold", "swarm_size": "--swarm-size",
           "iterations": "--iterations", "max_angle_deg": "--max-angle", "interp": "--interp"}


def as_flags(message: str) -> str:
    # "pinned" is also a word of the text ("pinned frames"): the argument is the one in brackets.
    message = message.replace("(pinned)", "(--pin)")
    return re.sub(r"(?<![\w.-])(" + "|".join(FLAG_OF) + r")(?![\w])", lambda m: FLAG_OF[m.group(1)], message)


def python_refusal(options):
    try:
        keypose._check_extract_options(options)
    except keypose.Error as e:
        return e.message
    return None


def cli_refusal(cli, method, flags):
    done = cli("extract", FIXTURE, "--method", method, *flags, "--json", check=False)
    if done.returncode != 1:  # 0, or 2 when the fixture is too small for the request: not an option rule
        return None
    line = done.stderr.strip()
    assert line.startswith("keypose: error: ") and line.endswith(" (run 'keypose extract --help' for usage)"), line
    return line[len("keypose: error: "):-len(" (run 'keypose extract --help' for usage)")]


def expected_refused(row, capability):
    if capability in ("pins", "angle_budget"):
        return not row[capability]
    return capability not in row["controls"] and not (capability == "max_segment" and "objective" in row["controls"])


@pytest.mark.parametrize("capability", sorted(ASKED))
def test_every_capability_is_one_rule_in_both_front_ends(cli, capability):
    rows = keypose.selectors()
    assert {c for row in rows for c in row["controls"]} <= set(ASKED), "a control of the table is not tested"
    options, flags = ASKED[capability]
    for row in rows:
        ours = python_refusal({"method": row["name"], **options})
        theirs = cli_refusal(cli, row["name"], flags)
        assert (ours is not None) == expected_refused(row, capability), (row["name"], capability, ours)
        assert (theirs is not None) == (ours is not None), (row["name"], capability, ours, theirs)
        if ours is not None:
            assert theirs == as_flags(ours), (row["name"], capability)
            assert row["name"] in ours


# compare's rules are the library's (compare_options_from): each request refused by keypose.compare
# and by `keypose compare` with the same message, in each front-end's names.
COMPARE_FLAG_OF = {"keys": "--keys", "methods": "--methods", "alpha": "--alpha", "interp": "--interp",
                   "objective": "--objective", "max_segment": "--max-segment", "unit_cm": "--unit-cm",
                   "threads": "--threads"}
COMPARE_REFUSED = [
    ({"alpha": 1.5}, ["--alpha", "1.5"], "alpha must be in (-1, 1), got 1.5"),
    ({"alpha": -1.0}, ["--alpha", "-1"], "alpha must be in (-1, 1), got -1"),
    ({"methods": ["uniform", "nosuch"]}, ["--methods", "uniform,nosuch"], 'unknown method "nosuch" (known: '),
    ({"max_segment": 5}, ["--max-segment", "5"], "max_segment applies to objective position only"),
    ({"objective": "e", "max_segment": 5}, ["--objective", "e", "--max-segment", "5"],
     "max_segment applies to objective position only"),
    ({"interp": "spline"}, ["--interp", "spline"], 'interp must be linear, slerp, cubic or nlerp, got "spline"'),
    ({"objective": "cm"}, ["--objective", "cm"], 'objective must be e or position, got "cm"'),
]


def compare_as_flags(message: str) -> str:
    return re.sub(r"(?<![\w.-])(" + "|".join(COMPARE_FLAG_OF) + r")(?![\w])",
                  lambda m: COMPARE_FLAG_OF[m.group(1)], message)


@pytest.mark.parametrize("arguments, flags, start", COMPARE_REFUSED, ids=[f" ".join(c[1]) for c in COMPARE_REFUSED])
def test_compare_refusals_are_the_librarys_in_both_front_ends(cli, arguments, flags, start):
    motion = keypose.read(FIXTURE)
    with pytest.raises(keypose.Error) as refused:
        keypose.compare(motion, **arguments)
    ours = refused.value.message
    assert ours.startswith(start), ours
    done = cli("compare", FIXTURE, *flags, "--json", check=False)
    assert done.returncode == 1, done.stderr
    line = done.stderr.strip()
    suffix = " (run 'keypose compare --help' for usage)"
    assert line.startswith("keypose: error: ") and line.endswith(suffix), line
    assert line[len("keypose: error: "):-len(suffix)] == compare_as_flags(ours)


@pytest.mark.parametrize("arguments, flags, message", [
    ({"interp": "spline"}, ["--interp", "spline"], 'interp must be linear, slerp, cubic or nlerp, got "spline"'),
    ({"method": "optimal", "objective": "cm"}, ["--method", "optimal", "--objective", "cm"],
     'objective must be e or position, got "cm"'),
])
def test_extract_names_are_the_librarys_in_both_front_ends(cli, arguments, flags, message):
    # --interp and --objective take the names the library knows: one check, the library's message.
    assert python_refusal(arguments) == message
    assert cli_refusal(cli, arguments.get("method", "cosine"),
                       [f for f in flags if f not in ("--method", "optimal")]) == as_flags(message)


def test_a_joint_pattern_that_matches_no_joint_names_its_keyword(cli):
    # Refused by the extraction, which has the skeleton; named as the keyword argument (the CLI: its
    # flag) that gave the rule, not as the library's budget.joints[i].
    motion = keypose.read(FIXTURE)
    joints = ' matches no joint (glob on joint names, case counts; the joints: Hips, Chest, Head (3 joints))'
    for keywords, flags, name in [
            ({"joint_error": {"Hips": 1, "Nosuch*": 1}}, ["--joint-error", "Hips=1", "--joint-error", "Nosuch*=1"],
             "joint_error"),
            ({"joint_error": {"Hips": 1}, "joint_angle": {"Nosuch*": 5}},
             ["--joint-error", "Hips=1", "--joint-angle", "Nosuch*=5"], "joint_angle")]:
        with pytest.raises(keypose.Error) as refused:
            keypose.extract(motion, **keywords)
        assert refused.value.message == name + ': the pattern "Nosuch*"' + joints
        done = cli("extract", FIXTURE, *flags, check=False)
        assert done.returncode == 2
        flag = "--" + name.replace("_", "-")
        assert done.stderr == f'keypose: error: {FIXTURE}: {flag}: the pattern "Nosuch*"{joints}\n'


# Every bad value is the library's refusal in both front-ends: Python passes it on as given, the CLI
# too (no CLI11 range check before the library's, no "not given" placeholder): the field of the
# error (keypose::Error::field) first, as the keyword argument and as the flag.
BAD_VALUES = [
    ({"keys": 1}, ["--keys", "1"], "keys: must be >= 2, got 1"),
    ({"keys": -1}, ["--keys", "-1"], "keys: must be >= 2, got -1"),
    ({"ratio": 0.0}, ["--ratio", "0"], "ratio must be in (0, 100] percent, got 0"),
    ({"max_error_cm": 0.0}, ["--max-error", "0"], "max_error_cm: must be positive and finite, got 0"),
    ({"max_error_cm": float("nan")}, ["--max-error", "nan"], "max_error_cm: must be positive and finite, got nan"),
    ({"method": "optimal", "max_angle_deg": 0.0}, ["--max-angle", "0"],
     "max_angle_deg: must be positive and finite, got 0"),
    ({"max_contact_error_cm": -1.0}, ["--max-contact-error", "-1"],
     "max_contact_error_cm: must be positive and finite, got -1"),
    ({"unit_cm": float("inf")}, ["--unit-cm", "inf"], "unit_cm: must be positive and finite, got inf"),
    ({"method": "optimal", "objective": "position", "max_segment": 0}, ["--objective", "position", "--max-segment", "0"],
     "max_segment: must be >= 1, got 0"),
    ({"method": "saliency", "saliency_threshold": -0.5}, ["--saliency-threshold", "-0.5"],
     "saliency_threshold: must be >= 0 and finite, got -0.5"),
    ({"method": "qpso", "swarm_size": 0}, ["--swarm-size", "0"], "swarm_size: must be >= 1, got 0"),
    ({"method": "afsa", "iterations": -3}, ["--iterations", "-3"], "iterations: must be >= 1, got -3"),
    ({"threads": 0}, ["--threads", "0"], "threads: must be >= 1, got 0"),
]
BAD_VALUE_FLAG_OF = {"keys": "--keys", "ratio": "--ratio", "max_error_cm": "--max-error",
                     "max_angle_deg": "--max-angle", "max_contact_error_cm": "--max-contact-error",
                     "unit_cm": "--unit-cm", "max_segment": "--max-segment",
                     "saliency_threshold": "--saliency-threshold", "swarm_size": "--swarm-size",
                     "iterations": "--iterations", "threads": "--threads"}


@pytest.mark.parametrize("keywords, flags, message", BAD_VALUES, ids=[" ".join(c[1]) for c in BAD_VALUES])
def test_every_bad_value_is_the_librarys_refusal_in_both_front_ends(cli, keywords, flags, message):
    assert python_refusal(keywords) == message
    field = list(keywords)[-1]  # the bad value is the last argument of each case
    flagged = BAD_VALUE_FLAG_OF[field] + message[len(field):]
    assert cli_refusal(cli, keywords.get("method", "cosine"), flags) == flagged
