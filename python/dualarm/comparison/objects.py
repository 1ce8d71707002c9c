"""What a comparison compares: the objects the controllers carry and their initial guesses of them
(:class:`Variant`), and the built-in set of them (:func:`variants`)."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass

from dualarm._core import Scenario

#: Standard deviations of the sensor noise of the "noise on" variants: 1e-5 rad of encoder and
#: 1e-5 m of stroke noise and 0.2 bar of pressure noise (the levels of docs/tuning.md's noise
#: runs), 2 N and 0.2 N·m per component of the wrist force/torque sensors.
NOISE: dict[str, float] = {
    "sensors.encoder_noise": 1e-5,
    "sensors.stroke_noise": 1e-5,
    "sensors.pressure_noise": 2e4,
    "sensors.force_noise": 2.0,
    "sensors.torque_noise": 0.2,
}

#: The default design: masses (kg), guess ratios and centres of mass in {O} (m).
MASSES: tuple[float, ...] = (200.0, 280.0, 360.0, 440.0, 520.0, 600.0)
GUESS_RATIOS: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25, 1.5)
COM_OFFSETS: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.0, 0.0),
    (0.05, 0.0, 0.0),
    (0.0, 0.03, -0.04),
    (-0.03, 0.0, 0.04),
)


#: The runs a comparison may name beside the registry's controllers: a label, its controller
#: (``controller.kind``) and the overrides that make it. ``cmc-wrist`` is CMC with the
#: wrist-sensor estimator beside the paper's law (docs/theory.md §5.8).
CONFIGURATIONS: dict[str, tuple[str, dict[str, object]]] = {
    "cmc-wrist": ("cmc", {"controller.object.estimator": "wrist"}),
}

#: How the reports name a run's controller or configuration.
LABELS: dict[str, str] = {"cmc-wrist": "CMC (wrist)"}


def configuration(controller: str) -> tuple[str, dict[str, object]]:
    """The registry controller a comparison's `controller` (a controller or a
    :data:`CONFIGURATIONS` label) runs, and the overrides it adds (none for a controller)."""
    return CONFIGURATIONS.get(controller, (controller, {}))


def controller_kind(controller: str) -> str:
    """The registry controller a comparison's `controller` runs (:func:`configuration`)."""
    return configuration(controller)[0]


def label(controller: str) -> str:
    """How the reports name `controller`: ``PC``, ``CMC``, ``CMC (wrist)``."""
    return LABELS.get(controller, controller.upper())


@dataclass(frozen=True)
class Variant:
    """One object the controllers carry, and the controller's initial guess of it.

    `overrides` are the dotted scenario keys that make it from `base` (a built-in scenario name,
    a TOML file or a :class:`dualarm.Scenario`): the object's true mass, centre of mass and
    inertia (about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]), the controller's initial
    estimate (``controller.object_initial``: `guess_ratio` times the true mass and inertia, the
    centre of mass at {O}) and the sensor noise (off, or :data:`NOISE` with seed `noise_seed`)."""

    name: str
    overrides: dict[str, object]
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia: tuple[float, ...]
    guess_ratio: float
    noise_seed: int | None
    base: str | Scenario = "paper"
    guess_mass_kg: float = math.nan
    guess_com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    guess_inertia: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        # By default the guess is the ratio times the truth.
        if math.isnan(self.guess_mass_kg):
            object.__setattr__(self, "guess_mass_kg", self.guess_ratio * self.mass_kg)
        if not self.guess_inertia:
            object.__setattr__(
                self, "guess_inertia", tuple(self.guess_ratio * i for i in self.inertia)
            )

    @property
    def noise(self) -> bool:
        """Whether the sensors are noisy."""
        return self.noise_seed is not None

    @property
    def com_offset_m(self) -> float:
        """Distance of the centre of mass from {O} (m)."""
        return math.hypot(*self.com_m)

    def scenario(self, controller: str | None = None, duration: float | None = None) -> Scenario:
        """The base with the overrides, the controller (``controller.kind``, or a
        :data:`CONFIGURATIONS` label and its overrides) and the run's length
        (``trajectory.duration``, s) when given. Raises ValueError naming a bad key."""
        base = Scenario.load(self.base) if isinstance(self.base, str) else self.base
        overrides = dict(self.overrides)
        if controller is not None:
            kind, extra = configuration(controller)
            overrides.update(extra)
            overrides["controller.kind"] = kind
        if duration is not None:
            overrides["trajectory.duration"] = float(duration)
        return base.with_overrides(overrides)


def _spec(base: str | Scenario) -> dict:
    scenario = Scenario.load(base) if isinstance(base, str) else base
    return tomllib.loads(scenario.to_toml())


def _vec(values: list[float]) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


def _vec3(values: list[float]) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return x, y, z


def _reference(base: str | Scenario, spec: dict) -> Variant:
    """The base's own object and initial guess, unchanged (so its runs are the base's runs),
    with the sensors quiet."""
    obj, guess = spec["object"], spec["controller"]["object_initial"]
    mass, com = float(obj["mass"]), _vec3(obj.get("com", [0.0, 0.0, 0.0]))
    ratio = float(guess["mass"]) / mass
    com_mm = round(1e3 * math.hypot(*com))
    return Variant(
        f"m{mass:g}_com{com_mm}mm_g{round(100 * ratio)}_quiet",
        dict.fromkeys(NOISE, 0.0),
        mass,
        com,
        _vec(obj["inertia"]),
        ratio,
        None,
        base,
        guess_mass_kg=float(guess["mass"]),
        guess_com_m=_vec3(guess["com"]),
        guess_inertia=_vec(guess["inertia"]),
    )


def _variant(
    base: str | Scenario,
    base_mass: float,
    base_inertia: list[float],
    mass: float,
    com: tuple[float, float, float],
    ratio: float,
    seed: int | None,
) -> Variant:
    inertia = tuple(i * mass / base_mass for i in base_inertia)
    overrides: dict[str, object] = {
        "object.mass": mass,
        "object.com": list(com),
        "object.inertia": list(inertia),
        "controller.object_initial.mass": ratio * mass,
        "controller.object_initial.com": [0.0, 0.0, 0.0],
        "controller.object_initial.inertia": [ratio * i for i in inertia],
    }
    for key, sigma in NOISE.items():
        overrides[key] = sigma if seed is not None else 0.0
    if seed is not None:
        overrides["sensors.seed"] = seed
    com_mm = round(1e3 * math.hypot(*com))
    name = f"m{mass:g}_com{com_mm}mm_g{round(100 * ratio)}_" + (
        f"noise{seed}" if seed is not None else "quiet"
    )
    return Variant(name, overrides, mass, com, inertia, ratio, seed, base)


def variants(
    base: str | Scenario = "paper",
    masses: Sequence[float] = MASSES,
    guess_ratios: Sequence[float] = GUESS_RATIOS,
    com_offsets: Sequence[tuple[float, float, float]] = COM_OFFSETS,
    reference: bool = True,
    validate: bool = True,
) -> list[Variant]:
    """The built-in, deterministic set of object variants of `base` (25 by default).

    Each mass of `masses` comes with every centre of mass of `com_offsets` (one variant each);
    the k-th of these takes the guess ratio ``guess_ratios[k % len(guess_ratios)]`` and has
    noisy sensors on alternate variants, in a checkerboard over (mass, centre of mass), each
    noisy one with its own seed (1, 2, ...). The inertia is the base object's scaled with the
    mass; the guess is the ratio times the true mass and inertia, its centre of mass at {O}.
    With `reference`, a first variant is the base's own object and initial guess, unchanged, with
    the sensors quiet (on ``paper``: Table II's experiment, 80 % guess). With `validate`,
    every variant's scenario is built once, so a bad value raises ValueError naming its key."""
    spec = _spec(base)
    base_mass = float(spec["object"]["mass"])
    base_inertia = [float(x) for x in spec["object"]["inertia"]]
    out: list[Variant] = [_reference(base, spec)] if reference else []
    k, seed = 0, 0
    for i, mass in enumerate(masses):
        for j, com in enumerate(com_offsets):
            noisy = (i + j) % 2 == 1
            if noisy:
                seed += 1
            ratio = guess_ratios[k % len(guess_ratios)]
            c = (float(com[0]), float(com[1]), float(com[2]))
            v = _variant(
                base, base_mass, base_inertia, float(mass), c, ratio, seed if noisy else None
            )
            out.append(v)
            k += 1
    if validate:
        for v in out:
            v.scenario()
    return out
