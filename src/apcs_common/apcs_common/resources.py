"""Where an apcs package's files are: its share directory, its executables, ``package://`` paths.

One rule for every layout an apcs package can be installed in:

- **a source checkout** (``pip install -e``, or ``colcon build --symlink-install``): the module
  imported comes from ``src/<pkg>/<pkg>/``, and ``src/<pkg>/`` (which holds the package.xml) is
  the package's share directory: its ``config/`` and ``launch/`` are there;
- **a colcon install space** (``source install/setup.bash``): the ament index
  (``AMENT_PREFIX_PATH``) gives ``<prefix>/share/<pkg>/`` and the node executables in
  ``<prefix>/lib/<pkg>/``, where ``ros2 run`` looks;
- **a plain pip install**: ``<sys.prefix>/share/<pkg>/`` and the console scripts beside the
  interpreter.

The share directory of the code that runs wins: the module's own source tree if it is one, else
the ament index, else ``sys.prefix``. No ROS client library here (the core imports none).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path

from .errors import ConfigurationError

SCHEME = 'package://'


def _ament(kind: str, package: str) -> Path | None:
    """The ament index's prefix (``kind`` 'prefix') or share directory of ``package``, or None
    when AMENT_PREFIX_PATH is unset or does not hold it."""
    if not os.environ.get('AMENT_PREFIX_PATH'):
        return None
    try:
        from ament_index_python.packages import (PackageNotFoundError, get_package_prefix,
                                                 get_package_share_directory)
    except ImportError:
        return None
    try:
        found = (get_package_prefix if kind == 'prefix' else get_package_share_directory)(package)
    except (PackageNotFoundError, ValueError, OSError):
        return None
    return Path(found)


def source_tree(package: str) -> Path | None:
    """``src/<package>/`` when the module that imports as ``package`` lives in a source checkout
    (beside a package.xml), else None."""
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin:
        return None
    candidate = Path(spec.origin).resolve().parents[1]
    return candidate if (candidate / 'package.xml').is_file() else None


def share_directory(package: str) -> Path:
    """The directory holding ``package``'s installed files (config/, launch/, package.xml).

    Raises:
        ConfigurationError: ``package`` is installed in none of the layouts above.
    """
    for found in (source_tree(package), _ament('share', package),
                  Path(sys.prefix) / 'share' / package):
        if found is not None and (found / 'package.xml').is_file():
            return found
    raise ConfigurationError(
        f'package {package!r} not found: not importable from a source checkout, not in the '
        f"ament index (AMENT_PREFIX_PATH={os.environ.get('AMENT_PREFIX_PATH', '')!r}) and not "
        f'under {Path(sys.prefix) / "share"} (is it installed? source install/setup.bash after '
        'colcon build, or run scripts/bootstrap)')


def package_file(uri: str) -> Path:
    """``package://<pkg>/<relative path>`` as a path in ``<pkg>``'s share directory.

    Raises:
        ConfigurationError: not such a URI, the package is not found, or the file is missing.
    """
    if not uri.startswith(SCHEME):
        raise ConfigurationError(f'{uri!r}: expected package://<package>/<path>')
    package, _, relative = uri[len(SCHEME):].partition('/')
    if not package or not relative:
        raise ConfigurationError(f'{uri!r}: expected package://<package>/<path>, both non-empty')
    path = share_directory(package) / relative
    if not path.exists():
        raise ConfigurationError(f'{uri!r}: {path} does not exist')
    return path.resolve()


def locate(value: str | Path) -> Path:
    """A file named on a command line: ``package://<pkg>/<path>``, or a path as it is (its
    existence is the reader's to check)."""
    text = str(value)
    return package_file(text) if text.startswith(SCHEME) else Path(value)


def resolve_path(value: str, base: Path) -> Path:
    """A path given in a file whose directory is ``base``: ``package://...``, absolute, or
    relative to ``base``.

    Raises:
        ConfigurationError: the file does not exist.
    """
    if value.startswith(SCHEME):
        return package_file(value)
    resolved = (base / Path(value).expanduser()).resolve()
    if not resolved.exists():
        raise ConfigurationError(f'{value!r} does not exist (looked for {resolved})')
    return resolved


def find_executable(name: str, package: str = '') -> str:
    """The path of the executable ``name`` of ``package`` (a path is returned as it is).

    Looked up, in order: ``<prefix>/lib/<package>/`` from the ament index (a colcon install,
    where ``ros2 run`` looks), beside this interpreter (a virtual environment), then PATH.

    Raises:
        ConfigurationError: not found; the message says where it looked.
    """
    if os.sep in name:
        path = Path(name)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise ConfigurationError(f'executable {name!r} is not an executable file')
        return name
    looked = []
    if package:
        prefix = _ament('prefix', package)
        if prefix is not None:
            candidate = prefix / 'lib' / package / name
            if candidate.is_file():
                return str(candidate)
            looked.append(str(candidate.parent))
        else:
            looked.append(f'the ament index (no package {package!r})')
    beside = Path(sys.executable).parent / name
    if beside.is_file():
        return str(beside)
    looked.append(str(beside.parent))
    found = shutil.which(name)
    if found is not None:
        return found
    looked.append('PATH')
    raise ConfigurationError(
        f'executable {name!r}{f" of package {package!r}" if package else ""} not found (looked '
        f'in {", ".join(looked)}); is its package installed? (scripts/bootstrap, or colcon build '
        'and source install/setup.bash)')


def system_file(name: str) -> Path:
    """A system description given on a command line: a path, or the name of one installed
    with apcs_bringup (``ets6`` is ``<share>/config/systems/ets6.yaml``).

    Raises:
        ConfigurationError: neither a file nor an installed system's name.
    """
    if name.startswith(SCHEME):
        return package_file(name)
    path = Path(name).expanduser()
    if path.exists() or os.sep in name or name.endswith(('.yaml', '.yml')):
        return path
    systems = share_directory('apcs_bringup') / 'config' / 'systems'
    candidate = systems / f'{name}.yaml'
    if candidate.is_file():
        return candidate
    known = sorted(p.stem for p in systems.glob('*.yaml'))
    raise ConfigurationError(f'system {name!r}: no such file, nor an installed system '
                             f'(installed: {", ".join(known) or "none"})')
