"""The Foxglove layout of a live view (``ros2_ws/config/foxglove/apcs.json``, docs/LIVE.md),
built with foxglove-sdk's own layout model (``foxglove.layouts``, the format the Foxglove app
imports), without ROS.

Panels: the beam pointing error against its command (truth/beam and adcs/command, x and y
[rad]), the APM drive angles (truth/apm, and their measurement sensors/apm), the body rates
(truth/rate [rad/s]), every modal coordinate (truth/modes, labelled as its ``layout.dim``), the
diagnostics (summary and detail of /diagnostics), the run's parameters and the tf tree.

    python -m apcs_viewer.layout [PLANT_FILE] [NAMESPACE] > ros2_ws/config/foxglove/apcs.json
"""

from __future__ import annotations

import sys

from apcs_bags.topics import absolute

DEFAULT_PLANT = 'package://apcs_dynamics/config/plants/ets6.yaml'
DEFAULT_NAMESPACE = '/apcs'


def mode_labels(plant_file: str = DEFAULT_PLANT) -> list[str]:
    """The labels of truth/modes' data, in order (``xi.<appendage>.<mode>``)."""
    from apcs_dynamics.plant import Plant
    blocks = Plant.from_file(plant_file).assembly.modal_blocks
    return [f'xi.{name}.{i}' for name, block in blocks.items()
            for i in range(block.stop - block.start)]


def layout(modes: list[str], namespace: str = DEFAULT_NAMESPACE):
    """The layout (``foxglove.layouts.Layout``) for a run in ``namespace`` whose truth/modes
    holds ``modes``."""
    import foxglove.layouts as fl

    def topic(name: str) -> str:
        return absolute(name, namespace)

    def plot(title: str, series: list[tuple[str, str]], unit: str):
        return fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=value, label=label, timestamp_method='receiveTime')
                   for value, label in series],
            y_axis_label=unit, show_legend=True, is_synced=True, x_axis_val='timestamp'))

    beam = plot('Beam pointing error vs command', [
        (f'{topic("truth/beam")}.vector.x', 'error x'),
        (f'{topic("truth/beam")}.vector.y', 'error y'),
        (f'{topic("adcs/command")}.vector.x', 'command x'),
        (f'{topic("adcs/command")}.vector.y', 'command y')], 'rad')
    apm = plot('APM drive angles', [
        (f'{topic("truth/apm")}.position[0]', 'apm_az (truth)'),
        (f'{topic("truth/apm")}.position[1]', 'apm_el (truth)'),
        (f'{topic("sensors/apm")}.position[0]', 'apm_az (measured)'),
        (f'{topic("sensors/apm")}.position[1]', 'apm_el (measured)')], 'rad')
    rates = plot('Body rates', [(f'{topic("truth/rate")}.vector.{axis}', f'omega {axis}')
                                for axis in 'xyz'], 'rad/s')
    modal = plot('Modal coordinates', [(f'{topic("truth/modes")}.data[{k}]', label)
                                       for k, label in enumerate(modes)], 'kg^0.5 m')
    diagnostics = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=fl.DiagnosticsSummaryPanel(
            title='Diagnostics', config=fl.DiagnosticsSummaryConfig(
                topic_to_render='/diagnostics', sort_by_level=True))),
        fl.SplitItem(content=fl.DiagnosticsDetailPanel(
            title='Diagnostics detail', config=fl.DiagnosticsDetailConfig(
                topic_to_render='/diagnostics'))),
    ])
    side = fl.TabContainer(tabs=[
        fl.TabItem(title='Diagnostics', content=diagnostics),
        fl.TabItem(title='Parameters', content=fl.ParametersPanel(title='Run parameters')),
        fl.TabItem(title='Frames', content=fl.TransformTreePanel(title='tf tree')),
    ])
    plots = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=fl.SplitContainer(direction='row', items=[
            fl.SplitItem(content=beam), fl.SplitItem(content=apm)])),
        fl.SplitItem(content=fl.SplitContainer(direction='row', items=[
            fl.SplitItem(content=rates), fl.SplitItem(content=modal)])),
    ])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=3, content=plots), fl.SplitItem(proportion=1, content=side)]))


def layout_json(plant_file: str = DEFAULT_PLANT, namespace: str = DEFAULT_NAMESPACE) -> str:
    """The layout file's text: indented JSON of ``layout`` (its keys as foxglove-sdk writes
    them), with a final newline."""
    import json
    return json.dumps(json.loads(layout(mode_labels(plant_file), namespace).to_json()),
                      indent=2) + '\n'


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    sys.stdout.write(layout_json(*args[:2]))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
