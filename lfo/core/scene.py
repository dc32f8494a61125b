"""The scene: what a user describes, and the paper's dimensionless groups derived from it.

A :class:`Scene` is a tree of frozen dataclasses in SI units — container, grains,
driving, contact laws and run settings — loaded from and saved to TOML. Every value is
validated against its unit and allowed range when the scene is built; a bad value raises
:class:`~lfo.core.errors.SceneError` with one line naming the key, the value and what is
allowed. Every number has a lower and an upper limit — what the physics admits and what
the machine can hold (finite derived groups, event times resolvable in float64) — and the
message names both. A scene file is read only if it is a regular file of at most
:data:`MAX_SCENE_BYTES`; a UTF-8 byte-order mark is accepted, nesting too deep for the
parser is one error line.

Coordinates: ``z = 0`` is the plate's mean position; the plate moves as
``z0(t) = a0 sin(2 pi f0 t)`` (paper, section II.A); the lid, if any, is at
``z = container.height``; side walls are the planes ``x = 0, width_x`` and
``y = 0, width_y``.

Derived groups (paper sections II–III; docs/physics.md §1.3), with
``L = sqrt(width_x * width_y)`` (the square column's width):

- ``F = N d^2 / L^2`` layers at rest, ``Gamma = a0 omega0^2 / g``,
  ``S_d = (a0 omega0)^2 / (g d)``, ``B = a0 f0 F / sqrt(g L)``;
- ``tau_osc = a0 f0 / g``, ``tau_heat = F a0 f0 / g``, ``tau_d = a0 f0 / (g F)``;
- the low-pass cut-off of the decorrelation analysis ``f_c = f_LFO + (f0 - f_LFO) / 2``.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lfo.core.contact_law import NAMED_RESTITUTION, ContactLaw, Restitution
from lfo.core.errors import SceneError

#: Packing fraction above which a random hard-sphere state cannot be prepared reliably.
MAX_PACKING_FRACTION = 0.58
#: A periodic direction must be at least this many diameters long (minimum image and the
#: event engine's neighbour lists, which need three cells of d + skin; particles.system.skin_for
#: shrinks the skin down to 0.01 d for the narrowest).
PERIODIC_CELLS = 3.03
#: Largest number of grains a scene may hold.
MAX_PARTICLES = 10_000_000   # < 2**26: the event engine's neighbour-list entries are int32 (j << 5 | image)
#: Largest speed (m/s) of the plate (a0 omega0) and of an initial gas (sqrt(2 T0 / m)): far above
#: any experiment's, and low enough that event times stay resolvable in float64.
MAX_SPEED = 1e3
#: A column's drive: the smallest gravity (m/s^2), amplitude (m) and frequency (Hz); below them the
#: time scales a0 f0 / g and the groups Gamma, S_d leave what float64 and the solvers resolve.
COLUMN_MINIMA = {"amplitude": 1e-9, "frequency": 1e-3, "gravity": 1e-2}
#: Largest scene file read (bytes).
MAX_SCENE_BYTES = 1024**2


# --------------------------------------------------------------------------------------
# Field specifications: unit, type, allowed range — the single source for validation,
# error messages and the comments of a written scene file.
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FieldSpec:
    """Type, unit and allowed range of one scene key."""

    kind: type  # float, int, bool or str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    doc: str = ""

    def allowed(self) -> str:
        """Human-readable statement of what is allowed."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        name = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}[self.kind]
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        unit = f" {self.unit}" if self.unit else ""
        return name + (" " + " and ".join(parts) if parts else "") + unit

    def check(self, key: str, value: Any) -> Any:
        """Return ``value`` converted to the field's type, or raise SceneError."""
        if self.kind is float:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            try:
                value = float(value) if ok else value
            except OverflowError:
                ok = False
            ok = ok and math.isfinite(value)
        elif self.kind is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:
            ok = isinstance(value, self.kind)
        if not ok:
            raise SceneError(f"{key} = {_show(value)}: wrong type; allowed: {self.allowed()}")
        if self.choices and value not in self.choices:
            hint = _did_you_mean(str(value), self.choices)
            raise SceneError(f"{key} = {_show(value)} is not allowed{hint}; allowed: {self.allowed()}")
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise SceneError(f"{key} = {_show(value)} is out of range; allowed: {self.allowed()}")
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise SceneError(f"{key} = {_show(value)} is out of range; allowed: {self.allowed()}")
        return value


def _show(value: Any) -> str:
    """repr of a value, cut short for messages."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _positive(unit: str, doc: str, high: float) -> FieldSpec:
    return FieldSpec(float, unit, low=0.0, low_open=True, high=high, doc=doc)


def _fraction(doc: str) -> FieldSpec:
    return FieldSpec(float, "", low=0.0, high=1.0, doc=doc)


CONTAINER_SPECS = {
    "kind": FieldSpec(str, choices=("column", "periodic-box"),
                      doc='"column" (gravity, side walls, vibrating plate) or "periodic-box"'),
    "width_x": _positive("m", "width along x", 10.0),
    "width_y": _positive("m", "width along y", 10.0),
    "height": _positive("m", "column: lid height above the plate's mean position; box: z-period", 100.0),
    "lid": FieldSpec(bool, doc="column: a fixed lid at `height`"),
    "lateral": FieldSpec(str, choices=("walls", "periodic"), doc='column: side "walls" or "periodic"'),
}
GRAINS_SPECS = {
    "diameter": FieldSpec(float, "m", low=1e-9, high=1.0, doc="grain diameter d"),
    "density": FieldSpec(float, "kg/m^3", low=1.0, high=1e5, doc="material density (steel: 7.9e3, an assumption)"),
    "layers": _positive("", "F = N d^2 / L^2, layers at rest; or give count or packing_fraction", 1e5),
    "count": FieldSpec(int, low=1, high=MAX_PARTICLES, doc="number of grains N"),
    "packing_fraction": FieldSpec(float, low=0.0, low_open=True, high=MAX_PACKING_FRACTION,
                                  doc="mean packing fraction N (pi d^3/6) / volume"),
}
DRIVING_SPECS = {
    "amplitude": FieldSpec(float, "m", low=0.0, high=1.0, doc="plate amplitude a0 (column)"),
    "frequency": FieldSpec(float, "Hz", low=0.0, high=1e5, doc="plate frequency f0 (column)"),
    "gravity": FieldSpec(float, "m/s^2", low=0.0, high=1e4, doc="g (periodic-box: 0)"),
    "schedule": FieldSpec(str, choices=("none", "step", "off"),
                          doc='a0(t): "none", "step" (a0 -> a0 (1 + step) and back) or "off" (plate stopped and back)'),
    "schedule_step": FieldSpec(float, low=-0.5, high=1.0, doc='"step": relative change of a0 (0.1 = +10 %)'),
    "schedule_hold": _positive("s", "time the switched level (stepped, or off) is held (whole drive periods)", 1e6),
    "schedule_recover": FieldSpec(float, "s", low=0.0, high=1e6,
                                  doc="time back at the base level before the next cycle; 0: schedule_hold"),
    "schedule_repeats": FieldSpec(int, low=1, high=10_000, doc="cycles of (switch, hold, switch back, hold)"),
    "schedule_start": FieldSpec(float, "s", low=0.0, high=1e7,
                                doc="first switch: the first upward zero crossing k / f0 at or after this"),
}
#: The schedule keys, written to a scene file only where they differ from the default (lfo.core.drive_schedule).
SCHEDULE_KEYS = ("schedule", "schedule_step", "schedule_hold", "schedule_recover", "schedule_repeats", "schedule_start")
CONTACT_SPECS = {
    "friction": FieldSpec(float, low=0.0, high=10.0, doc="Coulomb friction coefficient mu"),
    "tangential_restitution": FieldSpec(float, low=-1.0, high=1.0,
                                        doc="beta0, tangential restitution in the sticking limit"),
    "tc": FieldSpec(float, "s", low=0.0, high=1.0, doc="TC model: collisions within tc of the last are elastic; 0 = off"),
}
RESTITUTION_SPECS = {
    "law": FieldSpec(str, choices=("constant", "power"), doc="normal restitution law"),
    "r0": _fraction("constant law: r(v) = r0"),
    "r_bar": _fraction("power law: r at the reference speed v_bar"),
    "v_bar": _positive("m/s", "power law: reference impact speed", MAX_SPEED),
    "exponent": _positive("", "power law: exponent p", 10.0),
    "r_min": _fraction("power law: lower cap"),
}
RUN_SPECS = {
    "duration": _positive("s", "simulated time", 1e7),
    "transient": FieldSpec(float, "s", low=0.0, high=1e7, doc="discarded before analysis"),
    "sample_rate": _positive("Hz", "output sample rate (paper's camera: 500)", 1e6),
    "seed": FieldSpec(int, low=0, high=2**63 - 1, doc="random seed (same seed, same trajectory)"),
    "initial_temperature": FieldSpec(float, "J", low=0.0, high=1e6,
                                     doc="> 0 starts from a random gas instead of a packed bed"),
}
#: The default side-wall friction of the continuum (kinetic form, moving plate): the μ_w under which the
#: plate-frame continuum's period-mean wall friction rate equals the side walls' momentum removal
#: γ_walls measured in a 60 s particle run of the default scene (particles.force_response), F = 12, with
#: the default contact law (McNamara & Falcon's, r_min = r̄): γ_walls = 15.54 1/s, μ_w = 0.04866
#: (``lfo compare --run RUN.h5 --wall-friction measured``, studies/compare_reference.py); 0.0454 / 0.0487 /
#: 0.0547 at F = 8 / 12 / 16 (studies/results/compare_reference.md). With the earlier default law
#: (power-floor-0.5) it was 0.050 / 0.0528 / 0.059. It is calibrated on γ_walls only, never on f_LFO or τ.
DEFAULT_WALL_FRICTION = 0.0487
CONTINUUM_SPECS = {
    "closures": FieldSpec(str, choices=("effective", "constant"),
                          doc='"effective": the contact laws averaged over impact speeds, e(T); "constant": nominal e'),
    "plate": FieldSpec(str, choices=("moving", "fixed"),
                       doc='"moving": plate frame, Floquet LFO; "fixed": plate at rest, finite-speed energy input'),
    "contact_friction": FieldSpec(bool, doc="Walton friction of the contacts in the energy sinks (closures effective)"),
    "tc_model": FieldSpec(bool, doc="the contacts' TC model in the energy sinks (closures effective)"),
    "gas": FieldSpec(str, choices=("one-temperature", "two-temperature"),
                     doc='"two-temperature": the gas carries T_z and T_xy (docs/physics.md §4.13); "one-temperature": one T'),
    "wall_friction": FieldSpec(float, low=0.0, high=10.0, doc='side-wall Coulomb mu_w (kinetic form), or "measured" (calibration_run)'),
    "calibration_run": FieldSpec(str, doc='particle run file (.h5) on which "measured" calibrates mu_w to its gamma_walls'),
    "advection": FieldSpec(str, choices=("central", "upwind"), doc="fixed plate: advection scheme (moving plate: upwind)"),
    "plug_grid": FieldSpec(int, low=0, high=100_000, doc="fixed plate: cells of the plug grid of the steady state; 0: 800 stretched"),
    "cells": FieldSpec(int, low=20, high=100_000, doc="moving plate and hydro run: cells on the cut column"),
    "column_height": _positive("m", "moving plate and hydro run: the column is cut here (near vacuum above)",
                               100.0),
    "steps_per_period": FieldSpec(int, low=8, high=100_000, doc="moving plate: theta = 1 steps per drive period"),
    "noise_amplitude": FieldSpec(float, low=0.0, low_open=True, high=1.0,
                                 doc="noise runs: factor on the fluctuation-dissipation noise (1 = physical)"),
    "heat_noise": FieldSpec(bool, doc="noise runs: include the stochastic heat flux"),
    "noise_min_grains": _positive("", "noise runs: cells with fewer grains get no noise", 1e6),
}
RESTITUTION_KEYS = {"constant": ("r0",), "power": ("r_bar", "v_bar", "exponent", "r_min")}


# --------------------------------------------------------------------------------------
# The dataclasses
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Container:
    """The container (all lengths in m)."""

    kind: str = "column"
    width_x: float = 5e-3
    width_y: float = 5e-3
    height: float = 0.150
    lid: bool = True
    lateral: str = "walls"


@dataclass(frozen=True)
class Grains:
    """Monodisperse spheres. Exactly one of ``layers``, ``count``, ``packing_fraction`` is set."""

    diameter: float = 1e-3
    density: float = 7.9e3
    layers: float | None = 12.0
    count: int | None = None
    packing_fraction: float | None = None


@dataclass(frozen=True)
class Driving:
    """Sinusoidal plate z0(t) = amplitude sin(2 pi frequency t) under gravity, optionally with the
    amplitude switched at zero crossings by a schedule (:mod:`lfo.core.drive_schedule`)."""

    amplitude: float = 4e-3
    frequency: float = 55.7
    gravity: float = 9.81
    schedule: str = "none"
    schedule_step: float = 0.1
    schedule_hold: float = 2.0
    schedule_recover: float = 0.0
    schedule_repeats: int = 4
    schedule_start: float = 5.0


@dataclass(frozen=True)
class Contacts:
    """Particle–particle and particle–wall/plate contact laws."""

    particle: ContactLaw = ContactLaw()
    wall: ContactLaw = ContactLaw()


@dataclass(frozen=True)
class Run:
    """How long to simulate and how to sample (s, Hz, J)."""

    duration: float = 60.0
    transient: float = 5.0
    sample_rate: float = 500.0
    seed: int = 1
    initial_temperature: float = 0.0


@dataclass(frozen=True)
class Continuum:
    """The continuum model of the scene (CONTINUUM_SPECS; built by hydro.model.ContinuumModel.from_scene).

    The default is the model that agrees best with the particles today (docs/continuum_vs_particles.md):
    the moving plate with the full closures (ε_eff(T), contact friction, TC) and side walls at rest in
    the lab with μ_w = DEFAULT_WALL_FRICTION. The noise settings: at the fluctuation-dissipation
    amplitude the time-resolved noise runs lose positivity in the first step (the dilute gas at the
    plate); at 0.005 of it they are the linear response, whose f_LFO and τ do not depend on the
    amplitude (I_LFO, V_T^2 and std z_CM do, and are then not physical).
    """

    closures: str = "effective"
    plate: str = "moving"
    contact_friction: bool = True
    tc_model: bool = True
    gas: str = "one-temperature"
    wall_friction: float | str = DEFAULT_WALL_FRICTION
    calibration_run: str | None = None
    advection: str = "central"
    plug_grid: int = 3000
    cells: int = 100
    column_height: float = 0.04
    steps_per_period: int = 64
    noise_amplitude: float = 0.005
    heat_noise: bool = False
    noise_min_grains: float = 1.0


@dataclass(frozen=True)
class Scene:
    """A vibrated granular column (or a periodic validation box), in SI units."""

    container: Container = Container()
    grains: Grains = Grains()
    driving: Driving = Driving()
    contacts: Contacts = Contacts()
    run: Run = Run()
    continuum: Continuum = Continuum()

    # ------------------------------------------------------------------ construction
    @classmethod
    def default(cls) -> Scene:
        """The paper's Fig. 8 scene: a0 = 4 mm, f0 = 55.7 Hz, d = 1 mm, F = 12 (N = 300)."""
        return cls()

    @classmethod
    def from_dict(cls, raw: dict) -> Scene:
        """Build and validate a scene from the nested dict of a TOML file.

        Missing keys take the built-in default (for ``contacts.wall``, the value of
        ``contacts.particle``); unknown keys, wrong types and values out of range raise
        :class:`SceneError`.
        """
        return _scene_from_dict(raw)

    @classmethod
    def from_toml_text(cls, text: str, source: str = "<scene>") -> Scene:
        """Parse a scene from TOML text; ``source`` names it in error messages."""
        text = text.removeprefix("\ufeff")                 # a UTF-8 byte-order mark
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SceneError(f"{source}: not valid TOML: {exc}") from None
        except RecursionError:
            raise SceneError(f"{source}: arrays or tables nested too deeply to read; a scene is "
                             "at most 3 tables deep") from None
        return cls.from_dict(raw)

    @classmethod
    def from_toml(cls, path: str | Path) -> Scene:
        """Read a scene file."""
        import os
        import stat

        path = Path(path)
        try:
            info = os.stat(path)
        except FileNotFoundError:
            raise SceneError(f"scene file {str(path)!r} does not exist") from None
        except OSError as exc:
            raise SceneError(f"scene file {str(path)!r} cannot be read: {exc.strerror}") from None
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode) else "not a regular file"
            raise SceneError(f"scene file {str(path)!r} is {kind}; allowed: a regular TOML file")
        if info.st_size > MAX_SCENE_BYTES:
            raise SceneError(f"scene file {str(path)!r} has {info.st_size} bytes; allowed: <= {MAX_SCENE_BYTES}")
        try:
            with open(path, "rb") as fh:
                data = fh.read(MAX_SCENE_BYTES + 1)
            text = data.decode("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise SceneError(f"scene file {str(path)!r} cannot be read: {exc}") from None
        if len(data) > MAX_SCENE_BYTES:
            raise SceneError(f"scene file {str(path)!r} is longer than {MAX_SCENE_BYTES} bytes")
        return cls.from_toml_text(text, source=str(path))

    def to_dict(self) -> dict:
        """The nested dict of the scene's TOML form (None values left out)."""
        return _drop_none(dataclasses.asdict(self))

    def to_toml(self, continuum: bool = True) -> str:
        """The scene as a commented TOML file that reads back to an equal scene (``continuum=False``:
        without its [continuum] table, i.e. only what the particles see)."""
        return _scene_to_toml(self, continuum)

    def with_values(self, changes: dict[str, Any]) -> Scene:
        """A validated copy with dotted keys replaced, e.g. ``{"grains.layers": 8}``.

        Setting one of ``grains.layers/count/packing_fraction`` clears the other two.
        """
        raw = self.to_dict()
        for dotted, value in changes.items():
            *path, last = dotted.split(".")
            node = raw
            for part in path:
                node = node.setdefault(part, {})
            if path == ["grains"] and last in _AMOUNT_KEYS:
                for other in _AMOUNT_KEYS:
                    node.pop(other, None)
            node[last] = value
        return Scene.from_dict(raw)

    # ------------------------------------------------------------------ derived
    @property
    def is_column(self) -> bool:
        return self.container.kind == "column"

    @property
    def area(self) -> float:
        """Cross-section Lx * Ly (m^2)."""
        return self.container.width_x * self.container.width_y

    @property
    def width(self) -> float:
        """L = sqrt(Lx Ly), the width of the square column (m)."""
        return math.sqrt(self.area)

    @property
    def radius(self) -> float:
        return 0.5 * self.grains.diameter

    @property
    def mass(self) -> float:
        """Grain mass m = rho pi d^3 / 6 (kg)."""
        return self.grains.density * math.pi * self.grains.diameter**3 / 6.0

    @property
    def n_particles(self) -> int:
        """N, from layers (N = F L^2/d^2), count, or packing fraction, rounded."""
        return _particle_count(self.grains, self.area, self.container.height)

    @property
    def layers(self) -> float:
        """F = N d^2 / L^2 (paper, section II.A)."""
        return self.n_particles * self.grains.diameter**2 / self.area

    @property
    def packing_fraction_mean(self) -> float:
        """N (pi d^3 / 6) / (Lx Ly H)."""
        return self.n_particles * math.pi * self.grains.diameter**3 / 6.0 / (self.area * self.container.height)

    @property
    def omega0(self) -> float:
        """Angular drive frequency 2 pi f0 (rad/s)."""
        return 2.0 * math.pi * self.driving.frequency

    @property
    def Gamma(self) -> float:
        """Dimensionless acceleration a0 omega0^2 / g."""
        return self.driving.amplitude * self.omega0**2 / self.driving.gravity

    @property
    def S_d(self) -> float:
        """Shaking strength (a0 omega0)^2 / (g d), paper eq. (Sd)."""
        return (self.driving.amplitude * self.omega0) ** 2 / (self.driving.gravity * self.grains.diameter)

    @property
    def B(self) -> float:
        """Shaking parameter a0 f0 F / sqrt(g L), paper eq. (defB)."""
        a0f0 = self.driving.amplitude * self.driving.frequency
        return a0f0 * self.layers / math.sqrt(self.driving.gravity * self.width)

    @property
    def tau_osc(self) -> float:
        """Inertial time scale a0 f0 / g (s)."""
        return self.driving.amplitude * self.driving.frequency / self.driving.gravity

    @property
    def tau_heat(self) -> float:
        """Heat-conduction time scale F a0 f0 / g (s)."""
        return self.layers * self.tau_osc

    @property
    def tau_d(self) -> float:
        """Reference dissipative time scale a0 f0 / (g F) (s); tau_d = epsilon tau_diss."""
        return self.tau_osc / self.layers

    def f_c(self, f_lfo: float) -> float:
        """Low-pass cut-off f_LFO + (f0 - f_LFO)/2 of the decorrelation analysis (Hz)."""
        return f_lfo + 0.5 * (self.driving.frequency - f_lfo)

    def derived(self) -> dict[str, float]:
        """The derived groups in SI units; the drive groups only for a column."""
        out: dict[str, float] = {"N": self.n_particles, "F": self.layers, "m": self.mass,
                                 "phi_mean": self.packing_fraction_mean}
        if self.is_column:
            out.update(Gamma=self.Gamma, S_d=self.S_d, B=self.B, tau_osc=self.tau_osc,
                       tau_heat=self.tau_heat, tau_d=self.tau_d)
        return out


_AMOUNT_KEYS = ("layers", "count", "packing_fraction")


def _amount_in_layers(grains: Grains, area: float, height: float) -> float:
    """The amount of grains as a (real) number of layers F, before rounding N."""
    d = grains.diameter
    if grains.count is not None:
        return grains.count * d**2 / area
    if grains.layers is not None:
        return grains.layers
    return grains.packing_fraction * height * d**2 / (math.pi * d**3 / 6.0)


def _particle_count(grains: Grains, area: float, height: float) -> int:
    if grains.count is not None:
        return grains.count
    return int(round(_amount_in_layers(grains, area, height) * area / grains.diameter**2))


# --------------------------------------------------------------------------------------
# Reading: nested dict -> validated Scene
# --------------------------------------------------------------------------------------
def _check_keys(raw: Any, where: str, allowed) -> dict:
    if not isinstance(raw, dict):
        raise SceneError(f"{where} = {_show(raw)}: wrong type; allowed: a table")
    for key in raw:
        if key not in allowed:
            name = f"{where}.{key}" if where else key
            raise SceneError(f"unknown key {name!r}{_did_you_mean(key, allowed)}; "
                             f"allowed: {', '.join(allowed)}")
    return raw


def _read_fields(raw: dict, where: str, specs: dict[str, FieldSpec], defaults: dict) -> dict:
    _check_keys(raw, where, specs)
    values = dict(defaults)
    for key, value in raw.items():
        values[key] = specs[key].check(f"{where}.{key}", value)
    return values


def _read_restitution(raw: Any, where: str, default: Restitution) -> Restitution:
    if isinstance(raw, str):
        if raw not in NAMED_RESTITUTION:
            raise SceneError(f"{where} = {raw!r} is not a named restitution law; allowed: "
                             f"{', '.join(repr(n) for n in NAMED_RESTITUTION)}, or a table with law = ..."
                             f"{_did_you_mean(raw, NAMED_RESTITUTION)}")
        return NAMED_RESTITUTION[raw]
    raw = _check_keys(raw, where, RESTITUTION_SPECS)
    law = RESTITUTION_SPECS["law"].check(f"{where}.law", raw.get("law", default.law))
    used = RESTITUTION_KEYS[law]
    for key in raw:
        if key != "law" and key not in used:
            raise SceneError(f"{where}.{key} is not used by law = {law!r}; it takes {', '.join(used)}")
    base = default if default.law == law else _LAW_DEFAULTS[law]
    values = {key: getattr(base, key) for key in used}
    for key in used:
        if key in raw:
            values[key] = RESTITUTION_SPECS[key].check(f"{where}.{key}", raw[key])
    if law == "power" and values["r_min"] > values["r_bar"]:
        raise SceneError(f"{where}.r_min = {values['r_min']!r} exceeds r_bar = {values['r_bar']!r}; "
                         "allowed: 0 <= r_min <= r_bar")
    return Restitution(law=law, **{k: values.get(k) for k in ("r0", "r_bar", "v_bar", "exponent", "r_min")})


_LAW_DEFAULTS = {"power": Restitution(), "constant": Restitution(law="constant", r0=0.93, r_bar=None,
                                                                  v_bar=None, exponent=None, r_min=None)}


def _read_contact(raw: Any, where: str, default: ContactLaw) -> ContactLaw:
    raw = _check_keys(raw, where, ("restitution", *CONTACT_SPECS))
    rest = raw.get("restitution")
    restitution = default.restitution if rest is None else _read_restitution(rest, f"{where}.restitution",
                                                                             default.restitution)
    scalars = {k: v for k, v in raw.items() if k != "restitution"}
    values = _read_fields(scalars, where, CONTACT_SPECS,
                          {k: getattr(default, k) for k in CONTACT_SPECS})
    return ContactLaw(restitution=restitution, **values)


def _scene_from_dict(raw: dict) -> Scene:
    sections = ("container", "grains", "driving", "contacts", "run", "continuum")
    raw = _check_keys(raw, "", sections)
    base = Scene()

    container = Container(**_read_fields(raw.get("container", {}), "container", CONTAINER_SPECS,
                                         dataclasses.asdict(base.container)))
    is_box = container.kind == "periodic-box"

    graw = raw.get("grains", {})
    _check_keys(graw, "grains", GRAINS_SPECS)
    given = [k for k in _AMOUNT_KEYS if k in graw]
    if len(given) > 1:
        raise SceneError(f"grains: {' and '.join(given)} are both given; allowed: exactly one of "
                         "layers, count, packing_fraction")
    amount = {k: None for k in _AMOUNT_KEYS}
    if not given:
        amount["layers"] = base.grains.layers
    gdefaults = dict(diameter=base.grains.diameter, density=base.grains.density, **amount)
    grains = Grains(**_read_fields(graw, "grains", GRAINS_SPECS, gdefaults))

    ddefaults = dataclasses.asdict(base.driving)
    if is_box:
        ddefaults["gravity"] = 0.0
    driving = Driving(**_read_fields(raw.get("driving", {}), "driving", DRIVING_SPECS, ddefaults))

    craw = _check_keys(raw.get("contacts", {}), "contacts", ("particle", "wall"))
    particle = _read_contact(craw.get("particle", {}), "contacts.particle", base.contacts.particle)
    wall = _read_contact(craw.get("wall", {}), "contacts.wall", particle)
    contacts = Contacts(particle=particle, wall=wall)

    run = Run(**_read_fields(raw.get("run", {}), "run", RUN_SPECS, dataclasses.asdict(base.run)))
    scene = Scene(container=container, grains=grains, driving=driving, contacts=contacts, run=run,
                  continuum=_read_continuum(raw.get("continuum", {})))
    _check_consistency(scene)
    return scene


def _read_continuum(raw: Any) -> Continuum:
    raw = dict(_check_keys(raw, "continuum", CONTINUUM_SPECS))
    measured = raw.get("wall_friction") == "measured"
    if isinstance(raw.get("wall_friction"), str) and not measured:
        raise SceneError(f"continuum.wall_friction = {_show(raw['wall_friction'])} is not allowed; "
                         "allowed: a number mu_w >= 0 or \"measured\"")
    if measured:
        raw.pop("wall_friction")
    values = _read_fields(raw, "continuum", CONTINUUM_SPECS, dataclasses.asdict(Continuum()))
    if measured:
        values["wall_friction"] = "measured"
    c = Continuum(**values)
    if c.closures == "constant":
        for key in ("contact_friction", "tc_model"):
            if getattr(c, key):
                raise SceneError(f"continuum.{key} = true needs continuum.closures = \"effective\" "
                                 "(the scene's own contact laws); allowed with \"constant\": false")
    if (c.wall_friction == "measured") != (c.calibration_run is not None):
        raise SceneError(f"continuum.wall_friction = {_show(c.wall_friction)} with calibration_run = "
                         f"{_show(c.calibration_run)}; allowed: \"measured\" together with a calibration_run, "
                         "or a number mu_w >= 0 without one")
    return c


def _check_consistency(scene: Scene) -> None:
    """Cross-field rules: the grains fit, the bed fits, the drive exists, the run is sane."""
    c, g, dr, r = scene.container, scene.grains, scene.driving, scene.run
    d = g.diameter
    periodic_xy = c.kind == "periodic-box" or c.lateral == "periodic"
    for key in ("width_x", "width_y"):
        width = getattr(c, key)
        if periodic_xy and width < PERIODIC_CELLS * d:
            raise SceneError(f"grains.diameter = {d!r} m does not fit container.{key} = {width!r} m; "
                             f"allowed with periodic sides: diameter <= width / {PERIODIC_CELLS}")
        if width <= d:
            raise SceneError(f"grains.diameter = {d!r} m does not fit container.{key} = {width!r} m; "
                             "allowed: diameter < width")
    if c.kind == "periodic-box":
        if c.height < PERIODIC_CELLS * d:
            raise SceneError(f"grains.diameter = {d!r} m does not fit container.height = {c.height!r} m; "
                             f"allowed in a periodic box: diameter <= height / {PERIODIC_CELLS}")
        if dr.gravity != 0.0:
            raise SceneError(f"driving.gravity = {dr.gravity!r} m/s^2 in a periodic box; allowed: 0")
    else:
        for key, low in COLUMN_MINIMA.items():
            value = getattr(dr, key)
            if value < low:
                spec = DRIVING_SPECS[key]
                raise SceneError(f"driving.{key} = {value!r} {spec.unit} for a column; allowed: "
                                 f">= {low:g} and <= {spec.high:g} {spec.unit}")
        plate_speed = dr.amplitude * 2.0 * math.pi * dr.frequency
        if plate_speed > MAX_SPEED:
            raise SceneError(f"driving: the plate's peak speed a0 omega0 = {plate_speed:.4g} m/s; allowed: "
                             f">= 0 and <= {MAX_SPEED:g} m/s (lower driving.amplitude or driving.frequency)")
    if c.kind == "column":
        bed = _amount_in_layers(g, scene.area, c.height) * d
        top = c.height - dr.amplitude
        if bed >= top:
            raise SceneError(f"grains: a bed of F = {bed / d:.4g} layers ({bed * 1e3:.4g} mm at rest) is "
                             f"taller than container.height = {c.height * 1e3:.4g} mm less the plate "
                             f"amplitude; allowed: layers * diameter + amplitude < height")
    n_estimate = _amount_in_layers(g, scene.area, c.height) * scene.area / d**2
    if not 1.0 <= round(n_estimate) <= MAX_PARTICLES:
        raise SceneError(f"grains: the scene holds N = {n_estimate:.4g} grains; allowed: 1 <= N <= {MAX_PARTICLES:g}")
    phi = scene.packing_fraction_mean
    if phi > MAX_PACKING_FRACTION:
        raise SceneError(f"grains: mean packing fraction {phi:.3g} of N = {scene.n_particles} grains in the "
                         f"container; allowed: <= {MAX_PACKING_FRACTION}")
    thermal = math.sqrt(2.0 * r.initial_temperature / scene.mass)
    if thermal > MAX_SPEED:
        raise SceneError(f"run.initial_temperature = {r.initial_temperature!r} J gives grains of m = {scene.mass:.3g} kg "
                         f"a thermal speed sqrt(2 T/m) = {thermal:.4g} m/s; allowed: 0 <= speed <= {MAX_SPEED:g} m/s, "
                         f"i.e. T <= {0.5 * scene.mass * MAX_SPEED**2:.4g} J")
    _check_schedule(scene)
    if r.transient >= r.duration:
        raise SceneError(f"run.transient = {r.transient!r} s is not shorter than run.duration = "
                         f"{r.duration!r} s; allowed: transient < duration")


def _check_schedule(scene: Scene) -> None:
    """A drive schedule fits the container, the bounds of the drive and its own time grid."""
    dr = scene.driving
    if dr.schedule == "none":
        return
    if scene.container.kind == "periodic-box":
        if dr.schedule != "off" or dr.schedule_start != 0.0 or dr.schedule_repeats != 1:
            raise SceneError(f"driving.schedule = {dr.schedule!r} (start {dr.schedule_start!r} s, "
                             f"{dr.schedule_repeats} repeats) in a periodic box; allowed: \"off\" with "
                             "schedule_start = 0 and schedule_repeats = 1 (free cooling from t = 0), or \"none\"")
        return
    if dr.schedule == "step":
        if dr.schedule_step == 0.0:
            raise SceneError("driving.schedule_step = 0.0 with schedule = \"step\"; allowed: -0.5 <= step <= 1, not 0")
        top = dr.amplitude * (1.0 + max(dr.schedule_step, 0.0))
        speed = top * 2.0 * math.pi * dr.frequency
        if speed > MAX_SPEED:
            raise SceneError(f"driving.schedule_step = {dr.schedule_step!r}: the stepped plate's peak speed "
                             f"{speed:.4g} m/s; allowed: <= {MAX_SPEED:g} m/s")
        bed = _amount_in_layers(scene.grains, scene.area, scene.container.height) * scene.grains.diameter
        if scene.container.lid and bed >= scene.container.height - top:
            raise SceneError(f"driving.schedule_step = {dr.schedule_step!r}: the stepped amplitude {top * 1e3:.4g} mm "
                             "leaves no room under the lid; allowed: layers * diameter + amplitude (1 + step) < height")
    for key in ("schedule_hold", "schedule_recover"):
        value = getattr(dr, key)
        if (value > 0.0 or key == "schedule_hold") and value * dr.frequency < 1.0 - 1e-9:
            raise SceneError(f"driving.{key} = {value!r} s is shorter than one drive period "
                             f"1/f0 = {1.0 / dr.frequency:.4g} s; allowed: >= {1.0 / dr.frequency:.4g} s"
                             + (" or 0 (= schedule_hold)" if key == "schedule_recover" else ""))


def _drop_none(tree):
    if isinstance(tree, dict):
        return {k: _drop_none(v) for k, v in tree.items() if v is not None}
    return tree


# --------------------------------------------------------------------------------------
# Writing: Scene -> commented TOML
# --------------------------------------------------------------------------------------
def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _section_lines(title: str, values: dict, specs: dict[str, FieldSpec]) -> list[str]:
    lines = [f"[{title}]"]
    for key, value in values.items():
        spec = specs[key]
        unit = f"{spec.unit}; " if spec.unit else ""
        lines.append(f"{key} = {_toml_value(value)}".ljust(34) + f"# {unit}{spec.doc}")
    return lines


def _contact_lines(title: str, law: ContactLaw) -> list[str]:
    rest = _drop_none(dataclasses.asdict(law.restitution))
    inline = ", ".join(f"{k} = {_toml_value(v)}" for k, v in rest.items())
    lines = [f"[{title}]",
             '# restitution: law = "power", r = max(r_min, 1 - (1 - r_bar) (v_n / v_bar)^exponent),',
             '#   v_bar in m/s; or law = "constant", r = r0; or a named law: "mcnamara-falcon" (the',
             '#   paper\'s cited law and the default: r_min = r_bar, saturating above v_bar) or',
             '#   "power-floor-0.5" (the same law floored at 0.5 instead)',
             f"restitution = {{ {inline} }}"]
    values = {k: getattr(law, k) for k in CONTACT_SPECS}
    return lines + _section_lines(title, values, CONTACT_SPECS)[1:]


def _continuum_lines(c: Continuum) -> list[str]:
    lines = ["# The continuum model of lfo hydro, lfo eigen, lfo run, lfo compare (hydro.model.ContinuumModel.from_scene).",
             "# Default: the model that agrees best with the particles (docs/continuum_vs_particles.md): moving",
             "# plate, full closures, side walls at rest in the lab. The default wall_friction was calibrated on",
             "# the particles' measured side-wall friction rate gamma_walls (particles.force_response) of a 60 s",
             "# run of the default scene: 0.0454 / 0.0487 / 0.0547 at F = 8 / 12 / 16 with the moving plate",
             "# (docs/continuum_vs_particles.md); never on f_LFO or tau.",
             "# wall_friction = \"measured\" with calibration_run = \"RUN.h5\" calibrates it on that run instead.",
             "# Noise runs at noise_amplitude < 1 are the linear response: their f_LFO and tau are the model's,",
             "# their I_LFO, V_T^2 and std z_CM scale with the amplitude and are not physical."]
    return lines + _section_lines("continuum", _drop_none(dataclasses.asdict(c)), CONTINUUM_SPECS)


def _scene_to_toml(scene: Scene, continuum: bool = True) -> str:
    raw = scene.to_dict()
    out = ["# granular-lfo scene (SI units). Missing keys take the built-in default;",
           "# contacts.wall keys fall back to contacts.particle.", ""]
    out += _section_lines("container", raw["container"], CONTAINER_SPECS) + [""]
    out += _section_lines("grains", raw["grains"], GRAINS_SPECS) + [""]
    unscheduled = dataclasses.asdict(Driving())
    driving = {k: v for k, v in raw["driving"].items() if k not in SCHEDULE_KEYS or v != unscheduled[k]}
    out += _section_lines("driving", driving, DRIVING_SPECS) + [""]
    out += _contact_lines("contacts.particle", scene.contacts.particle) + [""]
    out += ["# particle-wall and particle-plate contacts"]
    out += _contact_lines("contacts.wall", scene.contacts.wall) + [""]
    out += _section_lines("run", raw["run"], RUN_SPECS)
    if continuum:
        out += [""] + _continuum_lines(scene.continuum)
    return "\n".join(out) + "\n"
