"""Who may command and call, without ROS: the allow-lists against what a graph check says."""

import pytest

from cfontsm_ros.runtime.commanders import AllowList, Commanders

TOPIC = "/motor_torque_cmd"


def commanders(limit=10):
    c = Commanders(["/controller"], TOPIC, limit)
    c.observe([], 0, 0.0)
    return c


@pytest.mark.parametrize("names,words", [
    ([], "parameter 'commanders' is empty: name at least one node"),
    (["controller"], "['controller'] not fully qualified"),
    (["/ns/"], "['/ns/'] not fully qualified"),
    (["/2ctrl"], "['/2ctrl'] not fully qualified"),
    (["/a//b"], "not fully qualified"),
])
def test_an_empty_or_unqualified_list_is_an_error(names, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
        Commanders(names, TOPIC)


def test_the_allowed_commander_alone_is_obeyed():
    c = commanders()
    c.observe(["/controller"], 1, 0.1)
    assert c.issue == "" and all(c.admit(1) for _ in range(100)) and c.dropped == 0


def test_nothing_is_used_before_the_first_graph_check():
    c = Commanders(["/controller"], TOPIC)
    assert not c.admit(0) and c.issue == "no graph check yet" and c.dropped == 1 and c.strikes == 0


def test_a_foreign_publisher_alone_is_dropped_named_and_faults_after_the_limit():
    c = commanders(limit=3)
    assert c.observe(["/lab/ceo_fuzzer"], 1, 0.1) == ["/lab/ceo_fuzzer"]
    assert c.observe(["/lab/ceo_fuzzer"], 1, 0.2) == []          # named once, for the log
    assert "foreign publisher(s) ['/lab/ceo_fuzzer'] on /motor_torque_cmd" in c.issue
    for _ in range(3):
        assert not c.admit(1)
    assert c.fault == ""                                           # three tolerated
    assert not c.admit(1)
    assert c.fault.startswith("4 commands on /motor_torque_cmd while foreign publisher(s) ['/lab/ceo_fuzzer']")
    assert "not in parameter 'commanders' ['/controller']" in c.fault
    c.forgive()
    assert c.fault == "" and c.dropped == 4 and c.seen_foreign == {"/lab/ceo_fuzzer"}


def test_a_foreign_publisher_beside_the_controller_stops_its_commands_too():
    """Which message came from which publisher is unknown: while a foreign one is there,
    none is used."""
    c = commanders()
    c.observe(["/controller"], 1, 0.1)
    c.observe(["/controller", "/ceo_fuzzer"], 2, 0.2)
    assert not c.admit(2) and c.strikes == 1
    c.observe(["/controller"], 1, 0.3)                             # it left
    assert c.admit(1) and c.issue == ""


def test_a_publisher_that_matched_since_the_last_check_is_not_trusted_until_the_next():
    c = commanders()
    c.observe(["/controller"], 1, 0.1)
    assert not c.admit(2) and "2 publisher(s) matched on /motor_torque_cmd, 1 at the last graph check" in c.issue
    assert c.strikes == 0                     # no foreign one named yet: dropped, not a strike
    assert not c.check_due(0.11) and c.check_due(0.1 + Commanders.RECHECK)
    c.observe(["/controller", "/ceo_fuzzer"], 2, 0.2)
    assert not c.admit(2) and "'/ceo_fuzzer'" in c.issue


def test_a_replaced_publisher_is_caught_by_the_count_between_checks():
    """The controller leaves and a foreign node starts between two graph checks: the cycle's
    own look at the matched count (0) stops trusting before the newcomer's first command."""
    c = commanders()
    c.observe(["/controller"], 1, 0.1)
    assert not c.trusted(0)                   # a cycle sees the controller gone
    assert not c.admit(1)                     # the newcomer's command, before any new check


def test_an_unnamed_publisher_is_dropped_and_foreign_after_the_grace():
    c = commanders()
    c.observe([None], 1, 1.0)
    assert not c.admit(1) and c.strikes == 0 and "whose node the graph does not name yet" in c.issue
    c.observe(["/controller"], 1, 1.1)        # its name arrived: the controller
    assert c.admit(1)
    c.observe([None], 1, 2.0)
    c.observe([None], 1, 2.0 + Commanders.GRACE)
    assert not c.admit(1) and c.strikes == 1 and c.foreign == ["1 publisher(s) of no ROS node"]


def test_graph_and_matched_count_disagreeing_drop_commands():
    c = commanders()
    c.observe(["/controller"], 0, 0.1)        # named, not matched yet (or of another type)
    assert not c.admit(0) and "the graph names 1 publisher(s)" in c.issue


def test_a_service_is_answered_only_while_every_client_is_an_operator():
    ops = AllowList(["/cfontsm_demo"], "operators")
    assert ops.refusal("/bridge/enable", ["/cfontsm_demo"]) == ""
    why = ops.refusal("/bridge/enable", ["/cfontsm_demo", "/lab/ceo_fuzzer"])
    assert why.startswith("refused: ['/lab/ceo_fuzzer'] have a client of /bridge/enable and are not in "
                          "parameter 'operators' ['/cfontsm_demo']"), why
    assert "does not name yet" in ops.refusal("/bridge/enable", ["/cfontsm_demo", None])
    assert "no client of /bridge/enable in the graph" in ops.refusal("/bridge/enable", [])
