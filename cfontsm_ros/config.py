"""Finding and reading the package's YAML files (ROS 2 parameter-file layout) without ROS."""

from __future__ import annotations

import math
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


# The rates (Hz) that have gains of their own: config/gains/<kind>.yaml is 1 kHz's, and
# config/gains/<rate>hz/<kind>.yaml each other's. The law's sampled dynamics (the TDE's delay of
# one period, the reaching law's band, the manifold's discrete rate) change with the period, so
# gains tuned at 1 kHz do not carry over to 250 Hz.
RATE_BANDS = (1000.0, 500.0, 250.0)


def rate_band(rate_hz: float) -> float:
    """The band whose gains serve a loop at ``rate_hz``: the nearest on a log scale."""
    return min(RATE_BANDS, key=lambda band: abs(math.log(rate_hz / band)))


def gains_file(kind: str, rate_hz: float = 1000.0) -> Path:
    """The shipped gain file of controller ``kind`` for the rate band of ``rate_hz``."""
    band = rate_band(rate_hz)
    d = config_dir() / "gains"
    return d / f"{kind}.yaml" if band == RATE_BANDS[0] else d / f"{band:g}hz" / f"{kind}.yaml"


def motor_feedback_file(rate_hz: float = 1000.0) -> Path:
    """The shipped ``cfontsm`` gains for an arm whose drives measure the motors only (the
    bridge's ``feedback: motor``) at ``rate_hz``: ``config/gains/<band>hz/motor_feedback.yaml``
    where its band has one (500 Hz), else ``config/motor_feedback.yaml`` (1 kHz's, and 250 Hz's:
    the gains tuned at 250 Hz did worse on the test family, docs/identification.md). A
    parameter file to pass after the band's own gains."""
    own = gains_file("motor_feedback", rate_hz)  # beside the band's controllers; none at 1 kHz
    return own if own.is_file() else config_dir() / "motor_feedback.yaml"


def controller_gains(kind: str, files=(), rate_hz: float = 1000.0) -> dict:
    """Gains of controller ``kind``: the shipped ones for the rate band of ``rate_hz``
    (:func:`gains_file`), then each of ``files`` (parameter files; those without a block for
    ``kind`` are skipped) on top."""
    path = gains_file(kind, rate_hz)
    gains = dict(load_parameters(path, "controller").get(kind, {})) if path.is_file() else {}
    if not gains:
        raise KeyError(f"no shipped gains for controller '{kind}' at {rate_band(rate_hz):g} Hz ({path})")
    for f in files:
        gains.update(load_parameters(f, "controller").get(kind, {}))
    return gains
