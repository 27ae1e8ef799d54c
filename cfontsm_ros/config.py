"""Finding and reading the package's YAML files (ROS 2 parameter-file layout) without ROS."""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

PACKAGE = "cfontsm_ros"


def config_dir() -> Path:
    """The installed ``share/cfontsm_ros/config``, else the source tree's ``config/``."""
    for base in (Path(sys.prefix) / "share" / PACKAGE, Path(__file__).resolve().parents[1]):
        d = base / "config"
        if (d / "controller.yaml").is_file():
            return d
    raise FileNotFoundError(f"no {PACKAGE} config directory under {sys.prefix} or the source tree")


def load_parameters(path: Path | str, node: str) -> dict:
    """The ``ros__parameters`` of ``node`` in a parameter file (``/**`` entries merged in)."""
    doc = yaml.safe_load(Path(path).read_text()) or {}
    params = {}
    for key in ("/**", node, "/" + node):
        params.update((doc.get(key) or {}).get("ros__parameters", {}))
    return params


def controller_gains(kind: str, path: Path | str | None = None) -> dict:
    """Gains of controller ``kind`` from ``controller.yaml`` (the shipped one by default)."""
    params = load_parameters(path or config_dir() / "controller.yaml", "controller")
    if kind not in params:
        raise KeyError(f"no gains for controller '{kind}' in {path or 'the shipped controller.yaml'}")
    return params[kind]
