"""The one reader of the project's YAML files (plant, system, scenario, parameter and campaign
files): a mapping, or an error of the caller's class that names the file and what is wrong
(missing, a directory, not UTF-8 text, not YAML, not a mapping). A ``package://<pkg>/<path>``
string names a file of an installed package (``apcs_common.resources``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigurationError
from .resources import locate


def read_mapping(path: str | Path, what: str = 'file',
                 error: type[Exception] = ConfigurationError) -> dict[str, Any]:
    """The top-level mapping of a YAML file; ``what`` names the file's kind in messages."""
    try:
        path = locate(path)
    except ConfigurationError as exc:
        raise error(f'{path}: no such {what}: {exc}') from None
    try:
        text = path.read_text(encoding='utf-8')
    except FileNotFoundError:
        raise error(f'{path}: no such {what}') from None
    except IsADirectoryError:
        raise error(f'{path}: is a directory, expected a {what}') from None
    except UnicodeDecodeError as exc:
        raise error(f'{path}: not UTF-8 text ({exc.reason})') from None
    except OSError as exc:
        raise error(f'{path}: cannot read the {what}: {exc.strerror or exc}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error(f'{path}: not valid YAML: {exc}') from None
    if not isinstance(data, dict):
        raise error(f'{path}: expected a mapping at the top level, got '
                    f'{type(data).__name__}')
    return data
