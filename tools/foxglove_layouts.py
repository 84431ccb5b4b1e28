"""Write the Foxglove layouts of the three robots (config/foxglove/<robot>.json): a 3-D panel
with the robot's markers and TF, plots of setpoint against measured, the operating states
and the diagnostics. Import one in Foxglove (Layouts -> Import from file) and connect to a
graph started with ``--view`` (ws://localhost:8765), or open a recorded bag with it.

    python tools/foxglove_layouts.py      # rewrites config/foxglove/*.json
"""
from __future__ import annotations

import json
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / 'config' / 'foxglove'


def _three_d(root: str, markers: str, distance: float) -> dict:
    return {'followTf': root, 'followMode': 'follow-pose',
            'cameraState': {'distance': distance, 'perspective': True, 'phi': 60.0,
                            'thetaOffset': 45.0, 'targetOffset': [0, 0, 0], 'fovy': 45.0,
                            'near': 0.001, 'far': 100.0},
            'scene': {'enableStats': False},
            'transforms': {'showLabel': True, 'axisScale': 0.3 * distance},
            'topics': {markers: {'visible': True}, '/tf': {'visible': True}},
            'layers': {'grid': {'visible': True, 'layerId': 'foxglove.Grid', 'frameId': root,
                                'size': 4 * distance, 'divisions': 20}}}


def _plot(title: str, pairs: list[tuple[str, str]]) -> dict:
    return {'title': title, 'showLegend': True, 'xAxisVal': 'timestamp', 'paths': [
        {'value': path, 'label': label, 'enabled': True, 'timestampMethod': 'headerStamp'}
        for path, label in pairs]}


def _states(topics: list[str]) -> dict:
    return {'paths': [{'value': f'{t}.state', 'timestampMethod': 'receiveTime'}
                      for t in topics], 'isSynced': True}


def layout(name: str, root: str, distance: float, plot: dict, states: list[str]) -> dict:
    ids = {'3d': f'3D!{name}', 'plot': f'Plot!{name}',
           'states': f'StateTransitions!{name}', 'diag': f'DiagnosticSummary!{name}'}
    ns = f'/{name}'
    return {
        'configById': {
            ids['3d']: _three_d(root, f'{ns}/markers', distance),
            ids['plot']: plot,
            ids['states']: _states([f'{ns}/{n}/operating_state' for n in states]),
            ids['diag']: {'topicToRender': '/diagnostics', 'sortByLevel': True,
                          'minLevel': 0, 'pinnedIds': [], 'hardwareIdFilter': ''},
        },
        'globalVariables': {}, 'userNodes': {}, 'playbackConfig': {'speed': 1.0},
        'layout': {'direction': 'row', 'splitPercentage': 55, 'first': ids['3d'],
                   'second': {'direction': 'column', 'splitPercentage': 45,
                              'first': ids['plot'],
                              'second': {'direction': 'column', 'first': ids['states'],
                                         'second': ids['diag']}}},
    }


def layouts() -> dict[str, dict]:
    pos = '.pose.position'
    esd = _plot('lifter tip: setpoint vs measured (m)', [
        (f'/esd/lifter/setpoint_cp{pos}.{a}', f'setpoint {a}') for a in 'xyz'] + [
        (f'/esd/lifter/measured_cp{pos}.{a}', f'measured {a}') for a in 'xyz'])
    delta = _plot('platform: setpoint vs measured (m)', [
        (f'/delta/setpoint_cp{pos}.{a}', f'setpoint {a}') for a in 'xyz'] + [
        (f'/delta/measured_cp{pos}.{a}', f'measured {a}') for a in 'xyz'])
    urchin = _plot('spike lower1: setpoint vs measured (rad, m)', [
        (f'/urchin/{k}_js.position[{i}]', f'{k} {j}') for k in ('setpoint', 'measured')
        for i, j in enumerate(('theta_1', 'theta_2', 'd_3'))])
    return {
        'esd': layout('esd', 'esd_base', 0.08, esd,
                      ['master_console', 'feedback_controller', 'servo_drive', 'mock_arm']),
        'delta': layout('delta', 'delta_base', 1.5, delta,
                        ['servo_drive', 'mock_delta', 'master_console']),
        'urchin': layout('urchin', 'urchin_body', 0.5, urchin, ['controller', 'mock_urchin']),
    }


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    for robot, lay in layouts().items():
        (OUT / f'{robot}.json').write_text(json.dumps(lay, indent=2) + '\n')
        print(f'wrote {OUT / robot}.json')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
