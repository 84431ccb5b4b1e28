"""The controllers know the plant only through their own nominal models: no controller module
imports, directly or through another module of the project, a mock device, a plant or a
mock node (issue: plants the controllers do not know)."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ('esd_robot', 'delta_robot', 'urchin_robot', 'nodekit', 'console')
# every module that computes a command from a model of the plant
CONTROLLERS = ('esd_robot.controller', 'esd_robot.nodes.feedback_controller',
               'esd_robot.nodes.servo_drive', 'esd_robot.nodes.ik', 'esd_robot.nodes.teleop',
               'delta_robot.controller', 'delta_robot.nodes.servo_drive',
               'delta_robot.nodes.ik', 'urchin_robot.controller',
               'urchin_robot.nodes.controller', 'urchin_robot.nodes.ik', 'urchin_robot.gait')


# the master console is the operator's input, not the plant: the teleop reads its published
# range (the gripper's), as a driver reads a sensor's datasheet
INPUT_DEVICES = ('console.omega7',)


def is_plant(module: str) -> bool:
    parts = module.split('.')
    return module not in INPUT_DEVICES and (
        'devices' in parts or parts[-1] in ('plant', 'spike_step')
        or parts[-1].startswith('mock_'))


def imports(module: str) -> set[str]:
    """The project modules ``module`` imports (module-level and inside functions)."""
    path = ROOT.joinpath(*module.split('.'))
    path = path / '__init__.py' if path.is_dir() else path.with_suffix('.py')
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                pkg = module.split('.')[:-node.level] if not path.name == '__init__.py' \
                    else module.split('.')[:len(module.split('.')) - node.level + 1]
                base = '.'.join([*pkg, base] if base else pkg)
            names = [base] + [f'{base}.{a.name}' for a in node.names]
        else:
            continue
        for n in names:
            if n.split('.')[0] in PACKAGES and _exists(n):
                out.add(n)
    return out


def _exists(module: str) -> bool:
    p = ROOT.joinpath(*module.split('.'))
    return p.with_suffix('.py').exists() or (p / '__init__.py').exists()


def test_no_controller_reaches_a_plant_or_a_mock():
    for start in CONTROLLERS:
        seen, todo, parent = {start}, [start], {start: None}
        while todo:
            m = todo.pop()
            for n in imports(m):
                if n not in seen:
                    seen.add(n)
                    parent[n] = m
                    todo.append(n)
        bad = sorted(m for m in seen if is_plant(m))
        chains = []
        for m in bad:
            chain = [m]
            while parent[chain[-1]] is not None:
                chain.append(parent[chain[-1]])
            chains.append(' <- '.join(chain))
        assert not bad, f'{start} reaches the plant: ' + '; '.join(chains)


def test_the_check_sees_an_import():
    """The walk finds a real import chain (so the test above can fail)."""
    assert 'esd_robot.plant' in imports('esd_robot.nodes.mock_arm')
    assert is_plant('delta_robot.devices.muscle') and not is_plant('delta_robot.muscle_model')


def test_the_models_are_the_identified_ones():
    """The values in the code are the fits in results/: the ESD mock's transmission identified
    to Table 1's open loop (esd_robot.identification), the Delta servo's muscle model
    identified from a recorded run (delta_robot.identification; a rerun with the model it
    produced moves its coefficients a little: compared as the tension it predicts)."""
    import json

    import numpy as np

    from delta_robot.controller import NOMINAL_MUSCLE
    from delta_robot.muscle_model import MuscleModel, static_force
    from esd_robot.devices.tendon_sheath import TendonSheathParams
    fit = json.loads((ROOT / 'results' / 'esd_tendon_fit.json').read_text())
    assert {k: fit['params'][k] for k in fit['free']} == \
        {k: getattr(TendonSheathParams(), k) for k in fit['free']}
    m = json.loads((ROOT / 'results' / 'delta_muscle_fit.json').read_text())['model']
    fitted = MuscleModel(m['c0'], m['c1'], m['c2'], m['friction_n'], m['friction_per_bar'],
                         NOMINAL_MUSCLE.dahl_stiffness_n_per_m)
    eps, pressure = np.linspace(0.05, 0.2, 16), 3e5
    np.testing.assert_allclose(static_force(NOMINAL_MUSCLE, pressure, eps),
                               static_force(fitted, pressure, eps), rtol=0.02)
    for model in (NOMINAL_MUSCLE, fitted):
        assert model.friction_n + 3.0 * model.friction_per_bar > 0.0
    np.testing.assert_allclose(NOMINAL_MUSCLE.friction_n + 3.0 * NOMINAL_MUSCLE.friction_per_bar,
                               fitted.friction_n + 3.0 * fitted.friction_per_bar, rtol=0.1)
