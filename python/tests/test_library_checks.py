"""The option rules keypose.extract and keypose.dask.batch apply are the library's
(check_extract_options, keypose/pipeline.h): Python passes the arguments, and the user sees the
library's message, its fields named as extract's keyword arguments."""

import pytest

import keypose


@pytest.fixture(scope="module")
def walk(data):
    return keypose.read(str(data / "cmu" / "02_01.bvh"))


@pytest.mark.parametrize("options,message", [
    # budget.max_deg with a method other than optimal: "max_deg" is extract's max_angle_deg.
    ({"method": "greedy", "max_angle_deg": 10.0}, "an angle budget (max_angle_deg) needs method optimal, not greedy"),
    ({"ratio": 150}, "ratio must be in (0, 100] percent, got 150"),
])
def test_refusals_are_the_library_message(walk, options, message):
    with pytest.raises(keypose.Error) as raised:
        keypose.extract(walk, **options)
    assert raised.value.message == message and raised.value.code == "invalid_argument"
    # The same refusal before any motion is read (what keypose.dask.batch runs before its tasks).
    with pytest.raises(keypose.Error) as checked:
        keypose._check_extract_options(options)
    assert checked.value.message == message
