"""numpydoc docstrings of the node layer's public API, checked as test/test_docstrings.py
checks the core (every parameter of a public function, class or method documented)."""

from __future__ import annotations

import pytest
from test_docstrings import problems, public_api

#: The node modules whose public API is checked (bag_player and bag_recorder are not yet).
NODE_MODULES = [
    'planetary_monitor.nodes.monitor',
    'planetary_monitor.nodes.opcua_bridge',
    'planetary_monitor.nodes.param_docs',
    'planetary_monitor.nodes.param_tables',
    'planetary_monitor.nodes.params',
    'planetary_monitor.nodes.qos',
    'planetary_monitor.nodes.runtime',
    'planetary_monitor.nodes.sensor_node',
    'planetary_monitor.nodes.simulator_node',
    'planetary_monitor.nodes.spectral_comparison_node',
]


@pytest.mark.parametrize('module_name', NODE_MODULES)
def test_node_api_documents_its_parameters(module_name):
    found = [p for q, o, k in public_api(module_name) for p in problems(q, o, k)]
    assert found == [], '\n'.join(found)
