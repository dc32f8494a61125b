"""Dotted-key overrides of a scene (``--set KEY=VALUE``, a sweep's points), with the derived key S_d.

A change is a dotted scene key and a value, ``{"grains.layers": 16, "driving.amplitude": 2e-3}``,
validated exactly as the same value in a scene file (:meth:`lfo.core.scene.Scene.with_values`).
Two keys are not stored in the scene:

- ``driving.S_d``: the shaking strength S_d = (a0 ω0)² / (g d) (paper eq. Sd, :attr:`Scene.S_d`).
  It sets the frequency f0 = √(S_d g d) / (2π a0) at the scene's amplitude, or, with
  ``driving.hold = "frequency"``, the amplitude a0 = √(S_d g d) / ω0 at the scene's frequency.
  It is applied after every other key, so it sees the amplitude, diameter and gravity they set.
- ``driving.hold``: ``"amplitude"`` (default) or ``"frequency"``, what S_d keeps fixed.
"""

from __future__ import annotations

import math
import tomllib
from typing import Any

from lfo.core.errors import SceneError
from lfo.core.scene import FieldSpec, Scene

SHAKING_KEY = "driving.S_d"
HOLD_KEY = "driving.hold"
SHAKING_SPEC = FieldSpec(float, low=0.0, low_open=True, doc="shaking strength (a0 omega0)^2 / (g d)")
HOLD_SPEC = FieldSpec(str, choices=("amplitude", "frequency"), doc="what driving.S_d keeps fixed")


def parse_assignment(text: str) -> tuple[str, Any]:
    """``"KEY=VALUE"`` → (key, value); VALUE is read as a TOML value (``16``, ``2e-3``, ``true``,
    ``"walls"``), and a bare word that is not one is taken as a string (``container.lateral=periodic``)."""
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw:
        raise SceneError(f"--set {text!r} is not allowed; use KEY=VALUE with a dotted scene key, "
                         "e.g. --set grains.layers=16")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def parse_assignments(texts) -> dict[str, Any]:
    """Several ``KEY=VALUE`` in order (a later one of the same key wins)."""
    return dict(parse_assignment(t) for t in texts or ())


def apply_overrides(scene: Scene, changes: dict[str, Any]) -> Scene:
    """``scene`` with ``changes`` (dotted keys → values, module docstring) applied and validated;
    SceneError names the key of a bad one."""
    plain = {k: v for k, v in changes.items() if k not in (SHAKING_KEY, HOLD_KEY)}
    if plain:
        scene = scene.with_values(plain)
    hold = HOLD_SPEC.check(HOLD_KEY, changes.get(HOLD_KEY, "amplitude"))
    if SHAKING_KEY not in changes:
        if HOLD_KEY in changes:
            raise SceneError(f"{HOLD_KEY} = {hold!r} is given without {SHAKING_KEY}; allowed only with it")
        return scene
    shaking = SHAKING_SPEC.check(SHAKING_KEY, changes[SHAKING_KEY])
    if not scene.is_column:
        raise SceneError(f"{SHAKING_KEY} = {shaking!r} for a periodic box; allowed only for a column")
    speed = math.sqrt(shaking * scene.driving.gravity * scene.grains.diameter)      # a0 ω0 (m/s)
    if hold == "amplitude":
        update = {"driving.frequency": speed / (2.0 * math.pi * scene.driving.amplitude)}
    else:
        update = {"driving.amplitude": speed / scene.omega0}
    try:
        return scene.with_values(update)
    except SceneError as exc:
        raise SceneError(f"{SHAKING_KEY} = {shaking!r} gives {exc}") from None
