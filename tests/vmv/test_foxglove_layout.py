"""The Foxglove layout plots what its labels say: paths name real topics and the right joints."""

import json
import re
from pathlib import Path

from bags import TOPICS
from vmv.messages import ESTIMATE_JOINTS, TRACK_JOINTS, WHEELSET_JOINTS

LAYOUT = Path(__file__).resolve().parents[2] / 'config' / 'foxglove_layout.json'
JOINTS = {
    '/track/truth': TRACK_JOINTS,
    '/track/estimate': ESTIMATE_JOINTS,
    '/vehicle/measurement': WHEELSET_JOINTS,
}


def _panels(node: object) -> list[str]:
    if isinstance(node, str):
        return [node]
    assert isinstance(node, dict)
    return _panels(node['first']) + _panels(node['second'])


def test_layout_paths_point_at_the_joints_their_labels_name() -> None:
    layout = json.loads(LAYOUT.read_text())
    assert sorted(_panels(layout['layout'])) == sorted(layout['configById'])
    topics = {t.name for t in TOPICS}
    checked = 0
    for panel, config in layout['configById'].items():
        for path in config.get('paths', []):
            match = re.fullmatch(r'(/[\w/]+)\.position\[(\d+)\]', path['value'])
            assert match, path['value']
            topic, index = match.group(1), int(match.group(2))
            assert topic in topics, (panel, topic)
            joint = JOINTS[topic][index]
            # the label ends with the joint's name, e.g. 'estimated level' -> 'level'
            assert path['label'].split()[-1].split('/')[-1] == joint.split('/')[-1], path
            assert path['timestampMethod'] == 'headerStamp'  # delayed estimates line up
            checked += 1
    assert checked == 8
    # panel titles under the key Foxglove reads today ('title' is deprecated)
    titled = [c for c in layout['configById'].values() if 'foxglovePanelTitle' in c]
    assert len(titled) == 3
    assert all('title' not in c for c in layout['configById'].values())
    assert layout['configById']['DiagnosticSummary!vmv']['topicToRender'] == '/diagnostics'
