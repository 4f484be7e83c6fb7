"""Loading a controller's YAML parameters: the shipped file (or a path or mapping), then the
entries under ``vehicles: {name: {...}}`` for the vehicle being driven, then overrides; checked
by the controller's dataclass (``hev_env.schema``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import yaml

from hev_env.schema import load


def load_agent_config(cls, shipped: str, source: str | Path | Mapping | None = None,
                      overrides: Mapping[str, Any] | None = None, vehicle: str | None = None):
    if source is None:
        raw, name = yaml.safe_load(resources.files("agents").joinpath(shipped).read_text()), shipped
    elif isinstance(source, Mapping):
        raw, name = dict(source), f"{shipped.split('.')[0]} config"
    else:
        raw, name = yaml.safe_load(Path(source).read_text()), str(source)
    raw = dict(raw)
    per_vehicle = raw.pop("vehicles", None) or {}
    raw.update(per_vehicle.get(vehicle, {}) if vehicle else {})
    raw.update(overrides or {})
    return load(cls, raw, name)
