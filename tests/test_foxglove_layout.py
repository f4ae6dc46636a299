"""The Foxglove layout of the live view (ros2_ws/config/foxglove/apcs.json, docs/LIVE.md):
in the layout format of foxglove-sdk's own model (``foxglove.layouts``, which Foxglove's docs
name as the way to write a layout outside the app), and every topic and field it plots or
shows is one of the contract (``apcs_bags.topics``, docs/INTERFACES.md), with its type's
fields as rosbags' typestore defines them."""

from __future__ import annotations

import json
import re

import pytest

from apcs_bags.bag import TYPESTORE
from apcs_bags.tfstream import TF_TOPICS
from apcs_bags.topics import CONTRACT_TOPICS, absolute
from apcs_viewer.layout import DEFAULT_NAMESPACE, DEFAULT_PLANT, layout_json, mode_labels
from launching import REPO

LAYOUT = REPO / 'ros2_ws/config/foxglove/apcs.json'
TOPICS = {absolute(topic, DEFAULT_NAMESPACE): msgtype
          for topic, msgtype in {**CONTRACT_TOPICS, **TF_TOPICS}.items()}
CONTAINERS = {'split': 'items', 'tabs': 'tabs', 'stack': 'items'}
SCALARS = {'float64', 'float32', 'int8', 'int16', 'int32', 'int64', 'uint8', 'uint16',
           'uint32', 'uint64'}


@pytest.fixture(scope='module')
def layout() -> dict:
    return json.loads(LAYOUT.read_text())


def panels(content: dict) -> list[dict]:
    """Every panel of a layout's content, through its split, tab and stack containers."""
    if content['type'] == 'panel':
        return [content]
    found = []
    for item in content[CONTAINERS[content['type']]]:
        found += panels(item['content'])
    return found


def field_type(msgtype: str, path: str) -> str:
    """The type at ``path`` ('.vector.x', '.position[1]') of a message type (rosbags'
    field definitions); raises KeyError for a field the type does not have."""
    kind: object = msgtype
    for name, index in re.findall(r'\.([a-z][a-z0-9_]*)(\[\d+\])?', path):
        fields = dict(TYPESTORE.fielddefs[kind][1])
        node, detail = fields[name]
        if index:                                   # a sequence or array element
            assert node.name in ('SEQUENCE', 'ARRAY'), (path, name)
            node, detail = detail[0]
        kind = detail if node.name == 'NAME' else detail[0]
    assert re.fullmatch(r'(\.[a-z][a-z0-9_]*(\[\d+\])?)+', path), path
    return kind


def test_the_file_is_what_the_foxglove_sdk_layout_model_writes():
    assert LAYOUT.read_text() == layout_json(DEFAULT_PLANT, DEFAULT_NAMESPACE), \
        'regenerate it: python -m apcs_viewer.layout > ros2_ws/config/foxglove/apcs.json'


def test_the_layout_has_the_plots_and_the_diagnostics_the_live_view_promises(layout):
    assert layout['version'] == 1
    found = panels(layout['content'])
    titles = {p.get('title'): p['panelType'] for p in found}
    assert {titles[t] for t in ('Beam pointing error vs command', 'APM drive angles',
                                'Body rates', 'Modal coordinates')} == {'Plot'}
    assert 'DiagnosticsSummary' in titles.values() and 'Parameters' in titles.values()


def test_every_plotted_path_is_a_numeric_field_of_a_contract_topic(layout):
    plotted = 0
    for panel in panels(layout['content']):
        for series in panel.get('config', {}).get('paths', []):
            value = series['value']
            topic = max((t for t in TOPICS if value.startswith(t + '.')), key=len, default=None)
            assert topic is not None, f'{value}: not a field of a contract topic'
            assert field_type(TOPICS[topic], value[len(topic):]) in SCALARS, value
            plotted += 1
    assert plotted >= 4 + 4 + 3 + 1


def test_every_topic_a_panel_renders_is_a_contract_topic(layout):
    rendered = [p['config']['topicToRender'] for p in panels(layout['content'])
                if 'topicToRender' in p.get('config', {})]
    assert rendered and set(rendered) <= set(TOPICS)
    assert all(TOPICS[t] == 'diagnostic_msgs/msg/DiagnosticArray' for t in rendered)


def test_the_modal_plot_has_one_series_per_modal_coordinate_of_the_plant(layout):
    modal = next(p for p in panels(layout['content']) if p.get('title') == 'Modal coordinates')
    indices = [int(re.search(r'\.data\[(\d+)\]$', s['value']).group(1))
               for s in modal['config']['paths']]
    labels = mode_labels(DEFAULT_PLANT)
    assert indices == list(range(len(labels))) and len(labels) > 0
    assert [s['label'] for s in modal['config']['paths']] == labels


def test_a_field_the_type_does_not_have_is_found():
    with pytest.raises(KeyError):
        field_type('geometry_msgs/msg/Vector3Stamped', '.vector.w')
