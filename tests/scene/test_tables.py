"""Table sizes, heights and layout validation."""

import dataclasses

import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.tables import TOP_THICKNESS, TableConfig, TableLayout


def test_tables_have_the_papers_sizes_and_heights(room, fresh_data):
    model, info = room
    expected = {"operating_table": (2.0, 0.6, 0.9), "handover_table": (0.8, 0.6, 0.8),
                "sterile_table": (1.2, 0.6, 0.8)}  # fmt: skip
    for name, (length, width, height) in expected.items():
        geom = model.geom(info.tables[name].top_geom)
        np.testing.assert_allclose(2 * geom.size[:2], (length, width))
        top_z = fresh_data.geom(info.tables[name].top_geom).xpos[2] + geom.size[2]
        assert top_z == pytest.approx(height)
        assert geom.size[2] == pytest.approx(TOP_THICKNESS / 2)


def test_tables_are_2_to_4_m_apart_along_the_robots_route():
    layout = TableLayout()
    sterile, handover, operating = (np.array(t.center) for t in (layout.sterile_table, layout.handover_table,
                                                                  layout.operating_table))  # fmt: skip
    assert 2.0 <= np.linalg.norm(sterile - handover) <= 4.0
    assert 2.0 <= np.linalg.norm(handover - operating) <= 4.0


def test_overlapping_tables_are_a_one_line_error_naming_the_table():
    layout = TableLayout()
    moved = dataclasses.replace(layout.handover_table, center=(-2.0, 0.3))
    with pytest.raises(
        ConfigError, match=r"tables\.sterile_table\.center|tables\.handover_table\.center"
    ) as err:
        TableLayout(handover_table=moved)
    assert "\n" not in str(err.value)


def test_a_turned_table_clear_of_the_others_is_accepted():
    layout = TableLayout()
    turned = dataclasses.replace(layout.handover_table, yaw=np.pi / 4)
    TableLayout(handover_table=turned)


def test_implausible_table_size_names_the_field():
    with pytest.raises(ConfigError, match=r"tables\.sterile_table\.height"):
        TableLayout(sterile_table=TableConfig(1.2, 0.6, 3.0, (-2.6, 0.0)))
