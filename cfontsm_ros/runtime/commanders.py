"""Who may command the arm and call its services: allow-lists of ROS node names, judged
against what the ROS graph says. No ROS here: the nodes hand in node names and counts.

rclpy 7.1 (Jazzy) tells a callback neither who published a message (its message info has no
publisher GID) nor who called a service (the request header's client GUID is not exposed), so
both are judged by the graph, failing closed:

- commands (:class:`Commanders`) are used only while every publisher the graph names on the
  command topic is an allowed commander, and while the subscription still has as many
  publishers matched as that graph check named (a publisher that matched since, or left and
  was replaced, is not checked yet: its commands are dropped until the next check);
- a service call (:meth:`AllowList.refusal`) is answered only while every client of that
  service belongs to an allowed node.

Node names are not authenticated: any process may call itself ``/controller``. These lists
keep out mistakes (a stray tool, another stack in the domain); against impostors, DDS
security (SROS2 enclaves) is the answer (docs/security.md).
"""

from __future__ import annotations

import math
import re

_NODE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")
CALL_AGAIN = "call again"  # how a refusal that may pass on a later call ends


class AllowList:
    """Fully qualified node names (``/name``, ``/namespace/name``), from the parameter
    ``parameter``; an empty list is an error, never "anyone"."""

    def __init__(self, names, parameter: str):
        self.names = [str(n) for n in names]
        self.parameter = parameter
        if not self.names:
            raise ValueError(f"parameter '{parameter}' is empty: name at least one node, fully qualified "
                             "(e.g. /controller); an empty list does not mean anyone")
        bad = [n for n in self.names if not _NODE.fullmatch(n)]
        if bad:
            raise ValueError(f"parameter '{parameter}' = {self.names}: {bad} not fully qualified node "
                             "names (/name or /namespace/name)")
        self._set = frozenset(self.names)

    def __contains__(self, node) -> bool:
        return node in self._set

    def __str__(self) -> str:
        return f"parameter '{self.parameter}' {self.names}"

    def refusal(self, service: str, clients) -> str:
        """Why a call of ``service`` is refused, or "" to answer it. ``clients``: the node of
        each client of the service in the graph, None for one whose node it does not name yet.
        The caller is one of them, but which one is unknown: a call is answered only while
        every client belongs to an allowed node."""
        clients = list(clients)
        others = sorted({c for c in clients if c is not None and c not in self})
        if others:
            return (f"refused: {others} have a client of {service} and are not in {self} "
                    "(which client called cannot be told, so no call is answered while one has)")
        if None in clients:
            return f"refused: a client of {service} belongs to a node the graph does not name yet; {CALL_AGAIN}"
        if not clients:
            return f"refused: no client of {service} in the graph, so the caller is unknown"
        return ""


class Commanders(AllowList):
    """Whether the commands on ``topic`` may be used now, from graph checks (:meth:`observe`,
    the nodes run one every 0.1 s, and every :attr:`RECHECK` s while commands are dropped) and
    the subscription's matched publisher count (:meth:`trusted`, cheap, for every command and
    cycle). Counts the dropped commands; a bridge faults with :attr:`fault` once more than
    ``limit`` of them came while a foreign publisher was named (since start or :meth:`forgive`).
    Times ``now`` in s, any steady clock."""

    GRACE = 5.0     # s a publisher may stay unnamed (its node's name comes later, up to about 1 s) before it is foreign
    RECHECK = 0.02  # s between graph checks while commands are dropped

    def __init__(self, names, topic: str, limit: int = 10):
        super().__init__(names, "commanders")
        self.topic, self.limit = topic, limit
        self.issue = "no graph check yet"   # why commands are dropped now; "" while they are used
        self.foreign: list[str] = []         # foreign publishers at the last check
        self.seen_foreign: set[str] = set()  # every one since start
        self.dropped = 0                     # commands dropped since start
        self.strikes = 0                     # of them, while a foreign publisher was named
        self._matched = -1                   # matched publishers at the last check
        self._checked = -math.inf
        self._unnamed_since: float | None = None

    def observe(self, publishers, matched: int, now: float) -> list[str]:
        """A graph check: ``publishers``, the node of each publisher on the topic (None: not
        named yet), and ``matched``, the subscription's matched count read just after.
        Returns the foreign publishers not seen before (for the caller's log)."""
        publishers = list(publishers)
        self._checked, self._matched = now, matched
        unnamed = publishers.count(None)
        if not unnamed:
            self._unnamed_since = None
        elif self._unnamed_since is None:
            self._unnamed_since = now
        foreign = sorted({p for p in publishers if p is not None and p not in self})
        if unnamed and now - self._unnamed_since >= self.GRACE:
            foreign.append(f"{unnamed} publisher(s) of no ROS node")
        new = [f for f in foreign if f not in self.seen_foreign]
        self.foreign = foreign
        self.seen_foreign.update(foreign)
        if foreign:
            self.issue = f"foreign publisher(s) {foreign} on {self.topic}, not in {self}: commands dropped"
        elif unnamed:
            self.issue = f"{unnamed} publisher(s) on {self.topic} whose node the graph does not name yet"
        elif len(publishers) != matched:
            self.issue = (f"the graph names {len(publishers)} publisher(s) on {self.topic}, "
                          f"{matched} matched: commands dropped until they agree")
        else:
            self.issue = ""
        return new

    def trusted(self, matched: int) -> bool:
        """Whether commands may be used now, given the subscription's matched count."""
        if not self.issue and matched != self._matched:
            self.issue = (f"{matched} publisher(s) matched on {self.topic}, {self._matched} at the last "
                          "graph check: commands dropped until the next")
        return not self.issue

    def admit(self, matched: int) -> bool:
        """:meth:`trusted`, for one arriving command: if not, it is counted as dropped."""
        if self.trusted(matched):
            return True
        self.dropped += 1
        self.strikes += bool(self.foreign)
        return False

    def check_due(self, now: float) -> bool:
        """Whether the caller should check the graph now: commands are dropped, and the last
        check is :attr:`RECHECK` s old."""
        return bool(self.issue) and now - self._checked >= self.RECHECK

    @property
    def fault(self) -> str:
        """The cause to latch a fault with, or "" (while at most ``limit`` strikes)."""
        if self.strikes <= self.limit:
            return ""
        who = self.foreign or sorted(self.seen_foreign)
        return (f"{self.strikes} commands on {self.topic} while foreign publisher(s) {who} published there "
                f"(not in {self})")

    def forgive(self) -> None:
        """Start counting strikes afresh (after a reset of the fault)."""
        self.strikes = 0
