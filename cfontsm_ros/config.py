"""Finding and reading the package's YAML files (ROS 2 parameter-file layout) without ROS."""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

PACKAGE = "cfontsm_ros"


def _share_dirs():
    try:  # a ROS install (colcon or apt): the ament index knows the share directory
        from ament_index_python.packages import get_package_share_directory
        yield Path(get_package_share_directory(PACKAGE))
    except Exception:  # not installed with ROS, or no ament_index_python: look elsewhere
        pass
    here = Path(__file__).resolve()
    yield Path(sys.prefix) / "share" / PACKAGE  # pip install into a venv
    if len(here.parents) > 4:
        yield here.parents[4] / "share" / PACKAGE  # <prefix>/lib/pythonX.Y/site-packages/pkg
    yield here.parents[1]  # source tree, editable install


def config_dir() -> Path:
    """The installed ``share/cfontsm_ros/config``, else the source tree's ``config/``."""
    for base in _share_dirs():
        d = base / "config"
        if (d / "controller.yaml").is_file():
            return d
    raise FileNotFoundError(f"no {PACKAGE} config directory found (looked in {list(_share_dirs())})")


def find_config(path, folder: str, what: str) -> Path:
    """``path`` if it is a file, else, for a bare name, the shipped ``config/<folder>/<name>.yaml``;
    a ValueError listing the shipped ones if neither (``what``: "scenario", "family")."""
    path = Path(path)
    shipped = config_dir() / folder
    if not path.is_file() and path.suffix == "" and (shipped / f"{path}.yaml").is_file():
        path = shipped / f"{path}.yaml"
    if not path.is_file():
        names = ", ".join(sorted(f.stem for f in shipped.glob("*.yaml")))
        raise ValueError(f"{path}: no such {what} file, nor a shipped {what} of that name (shipped: {names})")
    return path


def load_parameters(path: Path | str, node: str) -> dict:
    """The ``ros__parameters`` of ``node`` in a parameter file (``/**`` entries merged in)."""
    doc = yaml.safe_load(Path(path).read_text()) or {}
    params = {}
    for key in ("/**", node, "/" + node):
        params.update((doc.get(key) or {}).get("ros__parameters", {}))
    return params


def controller_gains(kind: str, files=()) -> dict:
    """Gains of controller ``kind``: the shipped ``config/gains/<kind>.yaml``, then each of
    ``files`` (parameter files; those without a block for ``kind`` are skipped) on top."""
    gains = dict(load_parameters(config_dir() / "gains" / f"{kind}.yaml", "controller").get(kind, {}))
    if not gains:
        raise KeyError(f"no shipped gains for controller '{kind}'")
    for f in files:
        gains.update(load_parameters(f, "controller").get(kind, {}))
    return gains
