"""The layering of the code: the robots build on nodekit and the console, never the other way
round; the safety layer is pure; the drives' safety lives in one place (nodekit.mock_device,
nodekit.drive_node, nodekit.safety), not in each robot; no import cycle among nodekit's modules."""
import ast
import graphlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ROBOT_PACKAGES = ('esd_robot', 'delta_robot', 'urchin_robot')


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def _runtime_nodes(tree: ast.AST):
    """Every node of ``tree`` but those under ``if TYPE_CHECKING:`` (annotations only)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and \
                node.test.id == 'TYPE_CHECKING':
            continue
        yield node
        yield from _runtime_nodes(node)


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports when it runs, at module level or inside a function,
    absolute."""
    mod = _module(path)
    pkg = mod if path.name == '__init__.py' else mod.rpartition('.')[0]
    out = set()
    for node in _runtime_nodes(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                up = pkg.split('.')[:len(pkg.split('.')) - (node.level - 1)]
                base = '.'.join(up + ([base] if base else []))
            out.add(base)
            out.update(f'{base}.{a.name}' for a in node.names)
        elif isinstance(node, ast.Call) and getattr(node.func, 'attr', '') == 'import_module' \
                and node.args and isinstance(node.args[0], ast.Constant):
            out.add(str(node.args[0].value))
    return out


def _sources(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob('*.py'))


@pytest.mark.parametrize('name, base', [
    ('DriveWatchdog', 'nodekit.mock_device'), ('set_busy', 'nodekit.mock_device'),
    ('follow_devices', 'nodekit.mock_device'), ('stamp_plausible', 'nodekit.drive_node'),
    ('pause_after_gap', 'nodekit.drive_node'), ('FollowingError', 'nodekit.drive_node')])
def test_no_robot_package_runs_its_own_drive_safety(name, base):
    found = [str(p.relative_to(ROOT)) for pkg in ROBOT_PACKAGES for p in _sources(pkg)
             if name in p.read_text()]
    assert not found, f'{name} in {found}: the device and drive bases ({base}) own it'


@pytest.mark.parametrize('module, cls', [('esd_robot.nodes.servo_drive', 'ServoDrive'),
                                         ('delta_robot.nodes.servo_drive', 'ServoDrive'),
                                         ('urchin_robot.nodes.controller', 'Controller')])
def test_every_robots_drive_is_built_on_the_drive_base(module, cls):
    import importlib
    from nodekit.drive_node import DriveNode
    assert issubclass(getattr(importlib.import_module(module), cls), DriveNode)


@pytest.mark.parametrize('package', ['nodekit', 'console'])
def test_the_toolkit_and_the_console_import_no_robot_package(package):
    """nodekit is every robot's; the console serves the ESD and the Delta teleops alike
    (the arm its script is computed for is a parameter, console.script)."""
    found = {str(p.relative_to(ROOT)): sorted(m for m in _imports(p)
                                              if m.split('.')[0] in ROBOT_PACKAGES)
             for p in _sources(package)}
    assert _sources(package) and not {k: v for k, v in found.items() if v}


def test_the_safety_layer_is_pure():
    for p in _sources('nodekit/safety'):
        roots = {m.split('.')[0] for m in _imports(p)}
        assert not roots & {'rclpy', 'rosidl_runtime_py', 'lab_robots_msgs', 'numpy'}, p


def test_no_import_cycle_in_nodekit():
    files = {_module(p): p for p in _sources('nodekit')}
    graph = {m: {i for i in _imports(p) if i in files and i != m} for m, p in files.items()}
    graphlib.TopologicalSorter(graph).prepare()        # raises CycleError naming the cycle
    assert len(graph) > 40 and graph['nodekit.runtime'] >= {'nodekit.node', 'nodekit.lockstep'}
