"""docs/nodes.md's parameter tables are what the nodes declare: a parameter added, removed or
changed in a node without regenerating them fails here."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NODES_MD = ROOT / "docs" / "nodes.md"


@pytest.mark.ros
@pytest.mark.can
def test_the_parameter_tables_in_the_docs_are_the_declared_ones():
    from cfontsm_ros.tools import paramdoc

    tables = paramdoc.collect()
    assert set(tables) == set(paramdoc.NODES)
    names = {row[0] for row in tables["controller"]}
    assert {"state_timeout", "executor", "cfontsm.k1", "pid.ki", "record"} <= names, names
    assert "use_sim_time" not in names  # rclpy's own
    text = NODES_MD.read_text()
    regenerated = paramdoc._replace(text, paramdoc.render(tables), NODES_MD)
    assert regenerated == text, "stale: python -m cfontsm_ros.tools.paramdoc --write docs/nodes.md"


def test_a_table_cell_cannot_break_the_table():
    from cfontsm_ros.tools.paramdoc import _table

    row = _table([("x", "double", "1", "[0, 1]", "", "largest |q_d - q|\non a joint")])[-1]
    assert row.count("|") - row.count("\\|") == 7 and "\n" not in row
