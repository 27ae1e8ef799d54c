"""Who may command and call a node: the ``commanders`` and ``operators`` parameters, the graph
queries behind them, and services answered only for operators. The rules, and why the graph
rather than each message's sender: :mod:`cfontsm_ros.runtime.commanders`."""

from __future__ import annotations

import time

from ..runtime.commanders import AllowList, Commanders
from .common import descriptor

# The demo's, tests' and benchmarks' observer, and `ros2 service call` (ros2cli names its node
# _ros2cli_requester_<package>_<type>): an operator's own tools on this machine
OPERATORS = ["/cfontsm_demo", "/_ros2cli_requester_std_srvs_SetBool", "/_ros2cli_requester_std_srvs_Trigger"]
_UNKNOWN = "_NODE_NAME_UNKNOWN_"  # the graph's name for a node whose name has not arrived yet


def declare_commanders(node, topic: str) -> Commanders:
    """``commanders``: whose commands on ``topic`` (resolved as the node's subscription will be) count."""
    names = node.declare_parameter("commanders", ["/controller"], descriptor(
        f"nodes whose {topic} is obeyed, fully qualified; any other publisher there stops the "
        "commands", read_only=True)).value
    return Commanders(names or [], node.resolve_topic_name(topic))  # [] arrives as None


def declare_operators(node) -> AllowList:
    names = node.declare_parameter("operators", OPERATORS, descriptor(
        "nodes whose calls of this node's services are answered, fully qualified", read_only=True)).value
    return AllowList(names or [], "operators")


def _node_of(info) -> str | None:
    if info.node_name == _UNKNOWN:
        return None
    return f"{info.node_namespace.rstrip('/')}/{info.node_name}"


def check_publishers(node, subscription, commanders: Commanders) -> list:
    """One graph check of ``subscription``'s topic (as remapped): its publishers' nodes, handed
    to ``commanders`` with the subscription's matched count, a warning for each foreign one
    not seen before. Returns the publishers' nodes (None: not named yet)."""
    publishers = [_node_of(i) for i in node.get_publishers_info_by_topic(subscription.topic_name)]
    for who in commanders.observe(publishers, subscription.get_publisher_count(), time.monotonic()):
        node.get_logger().warning(f"{subscription.topic_name}: {who} publishes there, not in {commanders}: "
                                  "its commands are dropped (so are all, while it does)")
    return publishers


def _clients(node, service: str) -> list:
    """The node of each client of ``service``: the readers of its replies (DDS middlewares
    name them rr<service>Reply; on another middleware none are found, and every call is refused)."""
    return [_node_of(i) for i in node.get_subscriptions_info_by_topic(f"rr{service}Reply", no_mangle=True)]


class Guard:
    """Creates a node's services so that only ``operators`` are answered; counts and keeps
    the refusals (each also a warning, and the response's message)."""

    def __init__(self, node, operators: AllowList):
        self.node, self.operators = node, operators
        self.refused, self.last_refusal = 0, ""

    def service(self, srv_type, name: str, callback):
        full = self.node.resolve_service_name(name)

        def guarded(request, response):
            why = self.operators.refusal(full, _clients(self.node, full))
            if not why:
                return callback(request, response)
            self.refused, self.last_refusal = self.refused + 1, why
            self.node.get_logger().warning(why)
            response.success, response.message = False, why
            return response

        return self.node.create_service(srv_type, name, guarded)


def diagnostics(commanders: Commanders | None, guard: Guard) -> dict:
    """Diagnostics values: who may command (if the node takes commands) and call, and what was refused."""
    values = {}
    if commanders is not None:
        values = dict(commanders=commanders.names, foreign_publishers=sorted(commanders.seen_foreign) or "none",
                      commands_dropped=commanders.dropped)
    return dict(values, operators=guard.operators.names, calls_refused=guard.refused,
                last_refused_call=guard.last_refusal or "none")
