"""numpydoc docstrings of the node layer's public API, checked as test/test_docstrings.py
checks the core (every parameter of a public function, class or method documented)."""

from __future__ import annotations

import pytest
from test_docstrings import problems, public_api

#: The node modules whose public API is checked: all of them.
NODE_MODULES = [
    'planetary_monitor.nodes.bag_player',
    'planetary_monitor.nodes.bag_recorder',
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


def test_every_node_module_is_checked():
    import pkgutil

    import planetary_monitor.nodes

    prefix = 'planetary_monitor.nodes.'
    found = {
        info.name
        for info in pkgutil.iter_modules(planetary_monitor.nodes.__path__, prefix)
        if not info.name.removeprefix(prefix).startswith('_')
    }
    assert sorted(found - set(NODE_MODULES)) == []
