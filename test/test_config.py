"""config/*.yaml: one source per number. Every entry names a parameter its node declares
(a misspelt key would be ignored by ROS without a word), passes the node's checks, and
differs from the node's default (the default is written once, in the code); a /<robot>/**
block holds only parameters some node of the robot declares, and no node block repeats
one of them."""
import importlib
import pkgutil
from pathlib import Path

import pytest
import yaml

from nodekit.container import node_class
from nodekit.node import BASE_PARAMS

CONFIG = Path(__file__).resolve().parent.parent / 'config'
# the node packages of each robot's graph (the ESD's and the Delta's console is its own)
PACKAGES = {'esd': ('esd_robot.nodes', 'console.nodes'),
            'delta': ('delta_robot.nodes', 'console.nodes'),
            'urchin': ('urchin_robot.nodes',), 'demo': ('nodekit.demo',)}


def _specs(robot: str) -> dict[str, dict]:
    """node name as launched -> its parameter table."""
    out = {}
    for package in PACKAGES[robot]:
        for m in pkgutil.iter_modules(importlib.import_module(package).__path__):
            try:
                cls = node_class(f'{package}.{m.name}')
            except LookupError:
                continue                        # launch scripts, helpers
            out[m.name] = {**BASE_PARAMS, **cls.PARAMS}
    return out


@pytest.mark.parametrize('robot', sorted(PACKAGES))
def test_config_entries_are_declared_valid_and_not_defaults(robot):
    path = CONFIG / f'{robot}.yaml'
    data = yaml.safe_load(path.read_text()) or {}
    specs = _specs(robot)
    shared = set()
    for key, block in data.items():
        ns, node = key.rsplit('/', 1)
        assert ns == f'/{robot}', f'{path.name}: {key} is not in /{robot}'
        entries = block['ros__parameters']
        if node == '**':
            shared |= set(entries)
            tables = list(specs.values())
        else:
            assert node in specs, f'{path.name}: no node {node!r} in {PACKAGES[robot]}'
            tables = [specs[node]]
        for name, value in entries.items():
            owners = [t[name] for t in tables if name in t]
            assert owners, f'{path.name}: {key} {name} is declared by no node'
            for p in owners:
                p.check(name, value)
            assert any(p.default != value for p in owners), \
                f'{path.name}: {key} {name}: {value!r} is the default (written in the code)'
    for key, block in data.items():
        if not key.endswith('/**'):
            again = shared & set(block['ros__parameters'])
            assert not again, f'{path.name}: {key} repeats the shared {sorted(again)}'
