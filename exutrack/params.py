"""The parameter tree: frozen dataclasses in SI units, addressed by dotted keys.

Every field is declared with :func:`param`, which records its unit, its
allowed range and a one-line description.  The range is checked when the
section is built, so a bad value fails at the edge with a
:class:`ParameterError` that names the dotted key, the value, the allowed
range and a fix.  Combinations of fields are checked by
:meth:`Params.__post_init__`.

Keys are ``section.field`` (``pad.n_springs``).  :func:`set_values` applies
``--set key=value`` strings, :func:`to_toml` writes the tree as TOML that
:func:`from_toml` reads back, and unknown keys fail with the closest valid
name.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
import warnings
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, get_type_hints


class ParameterError(ValueError):
    """A parameter is invalid: names the dotted key, the value and the allowed range."""

    def __init__(self, key: str, value: Any, allowed: str, fix: str = "",
                 message: str | None = None):
        self.key, self.value, self.allowed, self.fix = key, value, allowed, fix
        msg = message or f"{key} = {value!r} is invalid: allowed {allowed}"
        super().__init__(msg + (f". {fix}" if fix else ""))


def unknown(what: str, name: str, choices: list[str], allowed: str) -> ParameterError:
    """An unknown name, with the closest valid one."""
    close = difflib.get_close_matches(name, choices, n=1, cutoff=0.5)
    fix = f"Did you mean {close[0]!r}?" if close else f"Allowed: {allowed}"
    return ParameterError(name, name, allowed, fix, message=f"unknown {what} {name!r}")


class ParameterWarning(UserWarning):
    """A valid but doubtful parameter value (e.g. a coarse time step)."""


def param(default: Any, unit: str = "", doc: str = "", *, low: float | None = None,
          high: float | None = None, low_open: bool = False, high_open: bool = False,
          choices: tuple | None = None, allow_inf: bool = False, optional: bool = False):
    """Declare a parameter field with its unit, range and description."""
    meta = dict(unit=unit, doc=doc, low=low, high=high, low_open=low_open, high_open=high_open,
                choices=choices, allow_inf=allow_inf, optional=optional)
    if isinstance(default, (list, tuple)):
        return field(default=tuple(default), metadata=meta)
    return field(default=default, metadata=meta)


def _range_text(meta: dict, kind: str) -> str:
    if meta["choices"] is not None:
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    lo, hi = meta["low"], meta["high"]
    parts = []
    if lo is not None:
        parts.append(("> " if meta["low_open"] else ">= ") + f"{lo:g}")
    if hi is not None:
        parts.append(("< " if meta["high_open"] else "<= ") + f"{hi:g}")
    text = f"a {kind}" + (" " + " and ".join(parts) if parts else "")
    if meta["allow_inf"]:
        text += " (inf allowed)"
    if meta["unit"]:
        text += f" [{meta['unit']}]"
    return text


def _check_scalar(key: str, value: Any, typ: type, meta: dict) -> Any:
    """Coerce one scalar to ``typ`` and check it against the field's range."""
    kind = {float: "finite number", int: "integer", bool: "boolean", str: "string"}[typ]
    allowed = _range_text(meta, kind)
    if typ is bool:
        if not isinstance(value, bool):
            raise ParameterError(key, value, allowed, "Use true or false")
        return value
    if typ is str:
        if not isinstance(value, str):
            raise ParameterError(key, value, allowed)
        if meta["choices"] is not None and value not in meta["choices"]:
            close = difflib.get_close_matches(value, meta["choices"], n=1)
            raise ParameterError(key, value, allowed,
                                 f"Did you mean {close[0]!r}?" if close else "")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(key, value, allowed, "Give a number")
    if typ is int:
        if isinstance(value, float):
            if not value.is_integer():
                raise ParameterError(key, value, allowed, "Give a whole number")
            value = int(value)
    else:
        value = float(value)
        if math.isnan(value) or (math.isinf(value) and not meta["allow_inf"]):
            raise ParameterError(key, value, allowed, "Give a finite number")
    lo, hi = meta["low"], meta["high"]
    if lo is not None and (value < lo or (meta["low_open"] and value == lo)):
        raise ParameterError(key, value, allowed)
    if hi is not None and (value > hi or (meta["high_open"] and value == hi)):
        raise ParameterError(key, value, allowed)
    if meta["choices"] is not None and value not in meta["choices"]:
        raise ParameterError(key, value, allowed)
    return value


def _base_type(hint: Any) -> tuple[type, bool, bool]:
    """Return (scalar type, is_tuple, is_optional) of a field's type hint."""
    text = str(hint)
    optional = "None" in text
    is_tuple = "tuple" in text
    for typ in (bool, int, float, str):
        if typ.__name__ in text.replace("NoneType", ""):
            return typ, is_tuple, optional
    raise TypeError(f"unsupported parameter type {hint}")


class Section:
    """Base of the parameter sections: validates every field in ``__post_init__``."""

    section: ClassVar[str] = ""

    def __post_init__(self) -> None:
        hints = get_type_hints(type(self))
        for f in fields(self):
            key = f"{self.section}.{f.name}"
            value = getattr(self, f.name)
            typ, is_tuple, optional = _base_type(hints[f.name])
            if value is None:
                if not (optional or f.metadata.get("optional")):
                    raise ParameterError(key, value, _range_text(f.metadata, typ.__name__))
                continue
            if is_tuple:
                if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                    raise ParameterError(key, value,
                                         "a list of " + _range_text(f.metadata, typ.__name__))
                checked = tuple(_check_scalar(key, v, typ, f.metadata) for v in value)
            else:
                checked = _check_scalar(key, value, typ, f.metadata)
            object.__setattr__(self, f.name, checked)
        self.check()

    def check(self) -> None:
        """Checks of several fields of one section (overridden where needed)."""

    def error(self, name: str, allowed: str, fix: str = "") -> ParameterError:
        return ParameterError(f"{self.section}.{name}", getattr(self, name), allowed, fix)


@dataclass(frozen=True)
class RunParams(Section):
    """What is simulated: speed, time step and duration."""

    section: ClassVar[str] = "run"
    speed: float = param(44.444, "m/s", "train speed", low=0.0, low_open=True, high=200.0)
    dt: float = param(1.8e-5, "s", "time step", low=0.0, low_open=True, high=0.01)
    t_end: float | None = param(None, "s", "simulated duration; unset: until the front wheel "
                                "is end_margin from the track end", low=0.0, low_open=True)
    start_margin: float | None = param(None, "m", "rear wheel's distance from the first sleeper "
                                       "at t = 0; unset: 3 sleeper spacings", low=0.0)
    end_margin: float | None = param(None, "m", "front wheel's distance from the last sleeper "
                                     "at the end; unset: 3 sleeper spacings", low=0.0)
    gravity: float = param(9.81, "m/s^2", "gravitational acceleration on the vehicle", low=0.0)
    static_start: bool = param(True, "", "start from the static equilibrium under the vehicle")
    track_self_weight: bool = param(False, "", "apply the weight of rail, sleepers and ballast "
                                    "(the authors' code does not)")
    allow_coarse_dt: bool = param(False, "", "accept fewer than 5 steps per shortest wavelength")


@dataclass(frozen=True)
class VehicleParams(Section):
    """Half vehicle on one rail: car body, two bogies, four wheels (10 DOF)."""

    section: ClassVar[str] = "vehicle"
    name: str = param("zhang2012_candidate", "", "name of the parameter set")
    car_body_mass: float = param(14800.0, "kg", "modelled car body mass (half vehicle)",
                                 low=0.0, low_open=True)
    car_body_pitch_inertia: float = param(2.319e6, "kg m^2", "car body pitch inertia",
                                          low=0.0, low_open=True)
    bogie_mass: float = param(850.0, "kg", "modelled mass of one bogie", low=0.0, low_open=True)
    bogie_pitch_inertia: float = param(1700.0, "kg m^2", "bogie pitch inertia",
                                       low=0.0, low_open=True)
    wheel_mass: float = param(850.0, "kg", "unsprung mass per modelled wheel (half wheelset)",
                              low=0.0, low_open=True)
    primary_stiffness: float = param(8.73e5, "N/m", "primary suspension stiffness per wheel",
                                     low=0.0, low_open=True)
    primary_damping: float = param(3.0e4, "N s/m", "primary suspension damping per wheel", low=0.0)
    secondary_stiffness: float = param(4.1e5, "N/m", "secondary stiffness per bogie (one side)",
                                       low=0.0, low_open=True)
    secondary_damping: float = param(1.087e5, "N s/m", "secondary damping per bogie (one side)",
                                     low=0.0)
    wheelbase: float = param(2.4, "m", "bogie wheelbase 2 l_b", low=0.0, low_open=True)
    bogie_spacing: float = param(18.0, "m", "distance between bogie centres 2 l_w",
                                 low=0.0, low_open=True)
    wheel_radius: float = param(0.458, "m", "wheel rolling radius", low=0.1, high=1.0)

    def check(self) -> None:
        if self.bogie_spacing <= self.wheelbase:
            raise self.error("bogie_spacing", f"> vehicle.wheelbase = {self.wheelbase:g} m",
                             "The bogies would overlap")

    @property
    def wheel_offsets(self) -> tuple[float, float, float, float]:
        """Distance of each wheel behind the front wheel [m], wheels 1-4 front to rear."""
        b, w = self.wheelbase, self.bogie_spacing
        return (0.0, b, w, w + b)

    @property
    def length(self) -> float:
        """Distance from the front to the rear wheel [m]."""
        return self.bogie_spacing + self.wheelbase

    @property
    def static_wheel_load(self) -> float:
        """Static load of one wheel per unit gravity [kg] (symmetric half vehicle)."""
        return self.car_body_mass / 4 + self.bogie_mass / 2 + self.wheel_mass


@dataclass(frozen=True)
class TrackParams(Section):
    """Track layout."""

    section: ClassVar[str] = "track"
    n_sleepers: int = param(100, "", "number of sleepers; the rail spans from the first "
                            "to the last", low=3, high=5000)
    sleeper_spacing: float = param(0.545, "m", "sleeper spacing", low=0.2, high=2.0)

    @property
    def length(self) -> float:
        """Rail length between the end sleeper centres [m]."""
        return (self.n_sleepers - 1) * self.sleeper_spacing


@dataclass(frozen=True)
class RailParams(Section):
    """The rail: Timoshenko beam section and its mesh."""

    section: ClassVar[str] = "rail"
    formulation: str = param("beam", "", "'beam': Exudyn ObjectBeamGeometricallyExact2D "
                             "elements; 'linear': the track as one linear Timoshenko "
                             "superelement (ObjectGenericODE2), faster", choices=("beam", "linear"))
    youngs_modulus: float = param(2.07e11, "Pa", "Young's modulus E", low=1e9, high=1e12)
    shear_modulus: float | None = param(None, "Pa", "shear modulus G; unset: E/2.6",
                                        low=1e8, high=1e12)
    second_moment: float = param(3.217e-5, "m^4", "second moment of area I",
                                 low=0.0, low_open=True, high=1e-3)
    area: float = param(7.62e-3, "m^2", "cross-section area A", low=0.0, low_open=True, high=0.1)
    shear_coefficient: float = param(0.34, "", "Timoshenko shear coefficient kappa",
                                     low=0.0, low_open=True, high=1.0)
    mass_per_length: float = param(60.64, "kg/m", "rail mass per length",
                                   low=0.0, low_open=True, high=500.0)
    free_span_elements: int = param(6, "", "beam elements between two pad zones", low=1, high=200)
    pad_elements: int = param(6, "", "beam elements over one pad zone (even)", low=2, high=200)
    rotary_inertia: bool = param(True, "", "include the rotary inertia rho I")
    axial_stiffness_factor: float = param(0.01, "", "factor on EA: the true EA leaves a "
                                          "round-off floor on the Newton residual; the vertical "
                                          "model does not depend on it", low=0.0, low_open=True,
                                          high=1.0)
    rayleigh_alpha: float = param(0.0, "1/s", "mass-proportional damping (lumped at the nodes)",
                                  low=0.0)
    rayleigh_beta: float = param(0.0, "s", "stiffness-proportional damping", low=0.0)

    def check(self) -> None:
        if self.pad_elements % 2:
            raise self.error("pad_elements", "an even integer", "The pad zone is split into two "
                             "equal halves about the sleeper centre")

    @property
    def shear_modulus_value(self) -> float:
        """G [Pa], E/2.6 (nu = 0.3) unless given."""
        return self.shear_modulus if self.shear_modulus is not None else self.youngs_modulus / 2.6


@dataclass(frozen=True)
class PadParams(Section):
    """Rail pads: a contact zone of springs under each rail seat."""

    section: ClassVar[str] = "pad"
    n_springs: int = param(7, "", "springs spread over the pad zone; 1 = point support", low=1,
                           high=201)
    length: float = param(0.17, "m", "pad zone length along the rail", low=0.0, low_open=True)
    stiffness: float = param(1.0e8, "N/m", "total pad stiffness per rail seat",
                             low=0.0, low_open=True)
    damping: float = param(2.0e4, "N s/m", "total pad damping per rail seat", low=0.0)


@dataclass(frozen=True)
class SleeperParams(Section):
    """Sleepers: rigid masses (half sleeper per rail)."""

    section: ClassVar[str] = "sleeper"
    mass: float = param(125.0, "kg", "half-sleeper mass", low=0.0, low_open=True)


@dataclass(frozen=True)
class BallastParams(Section):
    """Ballast blocks under each half sleeper, with shear coupling between neighbours."""

    section: ClassVar[str] = "ballast"
    model: str = param("direct", "", "'direct': stiffness and mass given; 'zhai': from the "
                       "pyramid model (Zhai, Wang & Lin 2004)", choices=("direct", "zhai"))
    stiffness: float = param(3.0e8, "N/m", "ballast stiffness k_b", low=0.0, low_open=True)
    damping: float = param(5.88e4, "N s/m", "ballast damping c_b", low=0.0)
    mass: float = param(0.0, "kg", "ballast block mass (ignored when subgrade.stiffness = inf)",
                        low=0.0)
    shear_fraction: float = param(0.3, "", "shear coupling as a fraction of k_b, c_b when "
                                  "shear_stiffness/shear_damping are unset", low=0.0, high=10.0)
    shear_stiffness: float | None = param(None, "N/m", "shear spring k_w between neighbours",
                                          low=0.0)
    shear_damping: float | None = param(None, "N s/m", "shear damper c_w between neighbours",
                                        low=0.0)
    contact_length: float = param(0.95, "m", "zhai: effective supporting length of the half "
                                  "sleeper l_e", low=0.0, low_open=True, high=5.0)
    contact_width: float = param(0.273, "m", "zhai: sleeper bottom width l_b",
                                 low=0.0, low_open=True, high=2.0)
    height: float = param(0.45, "m", "zhai: ballast height h_b", low=0.0, low_open=True, high=5.0)
    stress_angle_deg: float = param(20.0, "deg", "zhai: stress distribution angle alpha",
                                    low=0.0, low_open=True, high=80.0)
    elastic_modulus: float = param(1.1e8, "Pa", "zhai: ballast elastic modulus E_b",
                                   low=0.0, low_open=True)
    density: float = param(1800.0, "kg/m^3", "zhai: ballast density", low=0.0, low_open=True)

    def check(self) -> None:
        if self.model == "zhai" and self.contact_length <= self.contact_width:
            raise self.error("contact_length",
                             f"> ballast.contact_width = {self.contact_width:g} m",
                             "The pyramid formula needs l_e > l_b")


@dataclass(frozen=True)
class SubgradeParams(Section):
    """Subgrade spring-damper from each ballast block to ground."""

    section: ClassVar[str] = "subgrade"
    stiffness: float = param(math.inf, "N/m", "subgrade stiffness k_f; inf fixes the ballast "
                             "(no ballast DOFs)", low=0.0, low_open=True, allow_inf=True)
    damping: float = param(0.0, "N s/m", "subgrade damping c_f", low=0.0)
    modulus: float | None = param(None, "Pa/m", "zhai: subgrade modulus E_f; when set with "
                                  "ballast.model = 'zhai', k_f is computed", low=0.0, low_open=True)


@dataclass(frozen=True)
class ContactParams(Section):
    """Non-linear Hertz wheel/rail contact."""

    section: ClassVar[str] = "contact"
    kh: float | None = param(0.87e11, "N/m^1.5", "Hertz coefficient; unset: from the wheel "
                             "radius, G = 4.57 R^-0.149 1e-8, kh = G^-1.5",
                             low=0.0, low_open=True)
    ch: float = param(0.0, "N s/m", "contact damping", low=0.0)
    interpolation: str = param("cubic", "", "rail displacement at the contact point: 'cubic' "
                               "(Timoshenko shape functions) or 'linear'",
                               choices=("cubic", "linear"))
    local_compliance: bool = param(True, "", "add the local deflection of the element under "
                                   "the load in series with the Hertz spring")


@dataclass(frozen=True)
class IrregularityParams(Section):
    """Vertical rail irregularity eta(x) [m], bump positive; kinds can be summed with '+'."""

    section: ClassVar[str] = "irregularity"
    kind: str = param("none", "", "'none' or kinds joined by '+': corrugation, fra, iso3095, "
                      "profile, german_low, german_high, sncf, chinese")
    amplitude: float = param(25e-6, "m", "corrugation amplitude (half the peak-to-peak value)",
                             low=0.0)
    wavelength: float = param(0.033, "m", "corrugation wavelength", low=0.0, low_open=True)
    track_class: int = param(6, "", "FRA track class, 1 (worst) to 6 (best)", low=1, high=6)
    seed: int = param(0, "", "seed of the random phases and amplitudes", low=0)
    n_terms: int = param(200, "", "cosines in a random profile (fra and the other PSD kinds)",
                         low=1, high=1000000)
    wavelength_min: float = param(1.0, "m", "shortest wavelength of a random profile",
                                  low=0.0, low_open=True)
    wavelength_max: float = param(50.0, "m", "longest wavelength of a random profile",
                                  low=0.0, low_open=True)
    psd_factor: float = param(4.0, "", "variance of a cosine = psd_factor * S * d_omega; 4 "
                              "follows the authors (two-sided S), 2 reads S as one-sided",
                              choices=(2.0, 4.0))
    frequency_placement: str = param("midpoint", "", "wavenumbers of the cosines: 'midpoint' of "
                                     "N equal bands (Lei & Noda) or 'random' uniform (authors' "
                                     "code)", choices=("midpoint", "random"))
    iso_curve: str = param("table", "", "iso3095 levels: 'table' (ISO 3095:2013 limit) or "
                           "'authors_fit' (27.176 + 18.419 log10(lambda))",
                           choices=("table", "authors_fit"))
    terms_per_band: int = param(50, "", "iso3095: sinusoids per 1/3-octave band", low=1,
                                high=100000)
    omega_lower: float | None = param(None, "rad/s", "lower 'pulsation' of the paper's tables; "
                                      "when set with omega_upper, it sets wavelength_max "
                                      "(see pulsation_reading)", low=0.0, low_open=True)
    omega_upper: float | None = param(None, "rad/s", "upper 'pulsation'; sets wavelength_min",
                                      low=0.0, low_open=True)
    pulsation_reading: str = param("literal", "", "'literal': omega = 2 pi V / lambda, as "
                                   "labelled and as the authors' code reads it; 'no_2pi': the "
                                   "tables printed V / lambda", choices=("literal", "no_2pi"))
    file: str = param("", "", "profile: CSV file with columns x [m], eta [m]")
    ramp_length: float = param(0.0, "m", "each wheel sees the irregularity (and its defect) "
                               "fade in linearly over its first ramp_length of travel: a "
                               "smooth start from the static state", low=0.0)

    KINDS: ClassVar[tuple[str, ...]] = ("none", "corrugation", "fra", "iso3095", "profile",
                                        "german_low", "german_high", "sncf", "chinese")
    RANDOM_KINDS: ClassVar[tuple[str, ...]] = ("fra", "german_low", "german_high", "sncf",
                                               "chinese")

    def check(self) -> None:
        for part in self.components:
            if part not in self.KINDS:
                close = difflib.get_close_matches(part, self.KINDS, n=1)
                raise self.error("kind", "'none' or a '+'-joined list of "
                                 + ", ".join(repr(k) for k in self.KINDS[1:]),
                                 f"Did you mean {close[0]!r}?" if close else "")
        if (self.omega_lower is None) != (self.omega_upper is None):
            raise self.error("omega_lower", "set together with irregularity.omega_upper")
        if self.omega_lower is not None and self.omega_lower >= self.omega_upper:
            raise self.error("omega_lower", f"< irregularity.omega_upper = {self.omega_upper:g}")
        if self.wavelength_min >= self.wavelength_max:
            raise self.error("wavelength_min", f"< irregularity.wavelength_max = "
                             f"{self.wavelength_max:g} m")
        if "profile" in self.components and not self.file:
            raise self.error("file", "a CSV file path when kind includes 'profile'")

    @property
    def components(self) -> tuple[str, ...]:
        """The kinds summed, without 'none'."""
        return tuple(p.strip() for p in self.kind.split("+") if p.strip() not in ("", "none"))

    def band(self, speed: float) -> tuple[float, float]:
        """(wavelength_min, wavelength_max) [m] of a random profile at ``speed`` [m/s]."""
        if self.omega_lower is None:
            return self.wavelength_min, self.wavelength_max
        scale = speed * (2 * math.pi if self.pulsation_reading == "literal" else 1.0)
        return scale / self.omega_upper, scale / self.omega_lower

    def resolved(self, speed: float) -> IrregularityParams:
        """The same parameters with the wavelength band set from the pulsations."""
        if self.omega_lower is None:
            return self
        lo, hi = self.band(speed)
        return dataclasses.replace(self, wavelength_min=lo, wavelength_max=hi, omega_lower=None,
                                   omega_upper=None)


@dataclass(frozen=True)
class WheelDefectParams(Section):
    """Wheel defects, repeating every revolution 2 pi R; a flat is a dip."""

    section: ClassVar[str] = "wheel_defect"
    kind: str = param("none", "", "'none', 'flat' (rounded, haversine), 'new_flat' (sharp "
                      "edges, wheel-centre trajectory) or 'polygon'",
                      choices=("none", "flat", "new_flat", "polygon"))
    wheels: tuple[int, ...] = param((1,), "", "wheels that carry the defect, 1 = front",
                                    low=1, high=400)
    length: float = param(0.05, "m", "flat length", low=0.0, low_open=True, high=0.5)
    depth: float | None = param(None, "m", "flat depth; unset: L^2/(16 R) for 'flat', "
                                "L^2/(8 R) for 'new_flat'", low=0.0, low_open=True, high=0.01)
    first_impact: float | None = param(None, "m", "rolled distance from the start to the flat "
                                       "centre; unset: one flat length plus 0.2 m", low=0.0)
    harmonics: tuple[int, ...] = param((), "", "polygon: harmonic orders n", low=1, high=1000)
    amplitudes: tuple[float, ...] = param((), "m", "polygon: radius amplitude per harmonic",
                                          low=0.0)
    phases: tuple[float, ...] = param((), "rad", "polygon: phase per harmonic")

    def check(self) -> None:
        if self.kind == "polygon":
            n = len(self.harmonics)
            if n == 0 or len(self.amplitudes) != n or len(self.phases) not in (0, n):
                raise self.error("harmonics", "as many harmonics as amplitudes (and phases, "
                                 "if given), at least one", "Give wheel_defect.harmonics, "
                                 ".amplitudes and optionally .phases of equal length")


@dataclass(frozen=True)
class TrainParams(Section):
    """A train of several vehicles on the rail; empty: the [vehicle] section alone.

    The modelled track is lengthened by as much as the train is longer than its first
    vehicle, so every wheel starts and ends with the margins of a single vehicle and the
    travel is the same."""

    section: ClassVar[str] = "train"
    vehicles: tuple[str, ...] = param((), "", "vehicles front to rear: names of the library "
                                      "(x2000_power_car, aln668, zhang2012_candidate) or "
                                      "'vehicle' for the [vehicle] section")
    gaps: tuple[float, ...] = param((5.0,), "m", "rear wheel of a vehicle to the front wheel of "
                                    "the next, one per coupling (a single value: all)",
                                    low=0.5, high=100.0)


@dataclass(frozen=True)
class OutputParams(Section):
    """What is recorded."""

    section: ClassVar[str] = "output"
    probes: tuple[float, ...] | None = param(None, "m", "probe positions along the rail; "
                                             "unset: the mid-track sleeper and the next mid-span",
                                             low=0.0)
    deflection_snapshots: int = param(10, "", "rail deflection lines stored", low=0, high=1000)
    every: int = param(1, "", "store every n-th time step", low=1, high=100000)


@dataclass(frozen=True)
class SolverParams(Section):
    """Exudyn implicit integrator settings."""

    section: ClassVar[str] = "solver"
    integrator: str = param("generalized_alpha", "", "'generalized_alpha' or 'newmark' "
                            "(trapezoidal rule)", choices=("generalized_alpha", "newmark"))
    spectral_radius: float = param(0.9, "", "generalized-alpha spectral radius at infinity",
                                   low=0.0, high=1.0)
    rel_tol: float = param(1e-4, "", "Newton relative tolerance (1e-4 gives the force extremes "
                           "of 1e-6 within 3 N on cases 1 and 3 and a wheel flat)",
                           low=1e-12, high=1e-1)
    abs_tol: float = param(1e-8, "", "Newton absolute tolerance", low=0.0, high=1.0)
    max_iterations: int = param(25, "", "Newton iterations per step", low=1, high=1000)
    threads: int = param(1, "", "Exudyn threads for the residual (more threads cut the wall time "
                         "of the beam formulation, not its CPU time)", low=1, high=64)
    contact_jacobian: bool = param(True, "", "add the contact tangent to Exudyn's Newton "
                                   "matrix in the dynamic run (needed with contact damping); "
                                   "not used with contact_condensation")
    contact_condensation: bool = param(True, "", "solve the contact inside each Newton update "
                                       "(exutrack.condensation): one Newton iteration per step "
                                       "and a constant Newton matrix")
    max_contact_force: float = param(5e6, "N", "a contact force above this stops the run as "
                                     "diverged", low=0.0, low_open=True)


SECTIONS: dict[str, type[Section]] = {
    cls.section: cls for cls in (RunParams, VehicleParams, TrackParams, RailParams, PadParams,
                                 SleeperParams, BallastParams, SubgradeParams, ContactParams,
                                 IrregularityParams, WheelDefectParams, TrainParams,
                                 OutputParams, SolverParams)
}


@dataclass(frozen=True)
class Params:
    """The whole parameter tree of one run."""

    run: RunParams = field(default_factory=RunParams)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    track: TrackParams = field(default_factory=TrackParams)
    rail: RailParams = field(default_factory=RailParams)
    pad: PadParams = field(default_factory=PadParams)
    sleeper: SleeperParams = field(default_factory=SleeperParams)
    ballast: BallastParams = field(default_factory=BallastParams)
    subgrade: SubgradeParams = field(default_factory=SubgradeParams)
    contact: ContactParams = field(default_factory=ContactParams)
    irregularity: IrregularityParams = field(default_factory=IrregularityParams)
    wheel_defect: WheelDefectParams = field(default_factory=WheelDefectParams)
    train: TrainParams = field(default_factory=TrainParams)
    output: OutputParams = field(default_factory=OutputParams)
    solver: SolverParams = field(default_factory=SolverParams)

    def __post_init__(self) -> None:
        for name, cls in SECTIONS.items():
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, getattr(self, name), f"a {cls.__name__}")
        check_combinations(self)

    # -- geometry derived from the tree ---------------------------------------------------
    @property
    def vehicles(self) -> tuple[VehicleParams, ...]:
        """The vehicles front to rear: the train's, or the [vehicle] section alone."""
        if not self.train.vehicles:
            return (self.vehicle,)
        from .library import vehicle as named

        return tuple(self.vehicle if n == "vehicle" else named(n) for n in self.train.vehicles)

    @property
    def wheel_offsets(self) -> tuple[float, ...]:
        """Distance of every wheel behind the front wheel of the train [m]."""
        offsets, front = [], 0.0
        for i, v in enumerate(self.vehicles):
            offsets += [front + o for o in v.wheel_offsets]
            gaps = self.train.gaps
            front += v.length + (gaps[min(i, len(gaps) - 1)] if gaps else 0.0)
        return tuple(offsets)

    @property
    def wheel_vehicle(self) -> tuple[int, ...]:
        """Index of the vehicle of every wheel."""
        return tuple(i for i, _ in enumerate(self.vehicles) for _ in range(4))

    @property
    def n_sleepers(self) -> int:
        """Sleepers modelled: track.n_sleepers, plus the train's length beyond its first vehicle."""
        extra = self.wheel_offsets[-1] - self.vehicles[0].length
        return self.track.n_sleepers + math.ceil(extra / self.track.sleeper_spacing - 1e-9)

    @property
    def track_length(self) -> float:
        """Modelled rail length between the end sleeper centres [m]."""
        return (self.n_sleepers - 1) * self.track.sleeper_spacing

    @property
    def margins(self) -> tuple[float, float]:
        """(start, end) margins of the wheels from the end sleepers [m]."""
        default = 3 * self.track.sleeper_spacing
        start = self.run.start_margin if self.run.start_margin is not None else default
        end = self.run.end_margin if self.run.end_margin is not None else default
        return start, end

    @property
    def wheel_start_positions(self) -> tuple[float, ...]:
        """x of each wheel at t = 0 [m], front wheel first."""
        offsets = self.wheel_offsets
        front = self.margins[0] + offsets[-1]
        return tuple(front - o for o in offsets)

    @property
    def t_end(self) -> float:
        """Simulated duration [s]: given, or until the front wheel is end_margin from the end."""
        if self.run.t_end is not None:
            return self.run.t_end
        travel = self.track_length - self.margins[1] - self.wheel_start_positions[0]
        return travel / self.run.speed

    @property
    def n_steps(self) -> int:
        return max(1, int(round(self.t_end / self.run.dt)))

    @property
    def sleeper_passing_frequency(self) -> float:
        """V / sleeper spacing [Hz]."""
        return self.run.speed / self.track.sleeper_spacing

    @property
    def corrugation_frequency(self) -> float | None:
        """V / corrugation wavelength [Hz], None without corrugation."""
        if "corrugation" not in self.irregularity.components:
            return None
        return self.run.speed / self.irregularity.wavelength

    # -- dotted keys ----------------------------------------------------------------------
    def get(self, key: str) -> Any:
        section, name = split_key(key)
        return getattr(getattr(self, section), name)

    def replace(self, **changes: Any) -> Params:
        """New tree with some values changed: ``p.replace(**{"pad.n_springs": 1})``."""
        return set_values(self, changes)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {name: {f.name: getattr(getattr(self, name), f.name) for f in fields(cls)}
                for name, cls in SECTIONS.items()}


def check_combinations(p: Params) -> None:
    """Checks that involve several sections."""
    spacing = p.track.sleeper_spacing
    if p.pad.length >= spacing:
        raise ParameterError("pad.length", p.pad.length, f"< track.sleeper_spacing = {spacing:g} m",
                             "The pad zones of neighbouring sleepers would overlap")
    n = p.pad.n_springs
    if p.rail.formulation == "beam" and n > 1 and p.rail.pad_elements % (n - 1):
        raise ParameterError("pad.n_springs", n, f"1 or a value with (n - 1) dividing "
                             f"rail.pad_elements = {p.rail.pad_elements}",
                             "With the Exudyn beam every pad spring must sit on a rail node: "
                             f"change rail.pad_elements to a multiple of {n - 1}, choose "
                             f"n_springs - 1 among the divisors of {p.rail.pad_elements}, or use "
                             "rail.formulation = 'linear'")
    check_train(p)
    start, end = p.margins
    first = p.vehicles[0]
    if first.length + start + end > p.track.length:
        raise ParameterError("track.n_sleepers", p.track.n_sleepers,
                             f">= {math.ceil((first.length + start + end) / spacing) + 1} "
                             f"for a vehicle of {first.length:g} m with margins "
                             f"{start:g} + {end:g} m", "The vehicle does not fit on the track")
    if p.run.t_end is not None:
        x_front_end = p.wheel_start_positions[0] + p.run.speed * p.run.t_end
        if x_front_end > p.track_length:
            t_max = (p.track_length - p.wheel_start_positions[0]) / p.run.speed
            raise ParameterError("run.t_end", p.run.t_end, f"<= {t_max:.6g} s",
                                 "The front wheel would leave the modelled track")
    if p.t_end < p.run.dt:
        raise ParameterError("run.dt", p.run.dt, f"< the simulated duration {p.t_end:.6g} s")
    n_wheels = 4 * len(p.vehicles)
    for w in p.wheel_defect.wheels:
        if w > n_wheels:
            raise ParameterError("wheel_defect.wheels", p.wheel_defect.wheels,
                                 f"wheel numbers 1-{n_wheels}")
    if p.output.probes is not None:
        for x in p.output.probes:
            if x > p.track_length:
                raise ParameterError("output.probes", p.output.probes,
                                     f"positions within [0, {p.track_length:g}] m")
    shortest = shortest_wavelength(p)
    if shortest is not None:
        steps = shortest / (p.run.speed * p.run.dt)
        if steps < 20:
            warnings.warn(f"run.dt = {p.run.dt:g} s gives {steps:.1f} steps per shortest "
                          f"wavelength {shortest:g} m at {p.run.speed:g} m/s; the authors' rule "
                          f"asks for 20 (run.dt <= {shortest / (20 * p.run.speed):.3g} s)",
                          ParameterWarning, stacklevel=2)
        if steps < 5 and not p.run.allow_coarse_dt:
            raise ParameterError("run.dt", p.run.dt, f"<= {shortest / (5 * p.run.speed):.3g} s "
                                 f"(5 steps per shortest wavelength {shortest:g} m at "
                                 f"{p.run.speed:g} m/s; 20 recommended)",
                                 "Reduce run.dt or set run.allow_coarse_dt = true")


def check_train(p: Params) -> None:
    """Names and gaps of the train."""
    t = p.train
    if t.vehicles:
        from .library import VEHICLES

        for name in t.vehicles:
            if name != "vehicle" and name not in VEHICLES:
                raise unknown("vehicle", name, ["vehicle", *VEHICLES],
                              "'vehicle' or " + ", ".join(VEHICLES))
        if len(t.gaps) not in (1, max(len(t.vehicles) - 1, 1)):
            raise ParameterError("train.gaps", t.gaps, f"one value or {len(t.vehicles) - 1} "
                                 f"(one per coupling of {len(t.vehicles)} vehicles)")


def shortest_wavelength(p: Params) -> float | None:
    """Shortest excitation wavelength of rail and wheels [m], None if both are smooth."""
    irr, wd = p.irregularity, p.wheel_defect
    candidates = []
    if "corrugation" in irr.components and irr.amplitude > 0:
        candidates.append(irr.wavelength)
    if set(irr.components) - {"corrugation", "profile"}:
        candidates.append(irr.band(p.run.speed)[0])
    if wd.kind in ("flat", "new_flat"):
        candidates.append(wd.length)
    elif wd.kind == "polygon":
        radius = min(v.wheel_radius for v in p.vehicles)
        candidates.append(2 * math.pi * radius / max(wd.harmonics))
    return min(candidates) if candidates else None


# -- dotted keys, --set parsing, TOML ------------------------------------------------------
def all_keys() -> list[str]:
    return [f"{name}.{f.name}" for name, cls in SECTIONS.items() for f in fields(cls)]


def split_key(key: str) -> tuple[str, str]:
    """Split ``section.field``, failing with the closest valid key."""
    section, _, name = key.partition(".")
    if section in SECTIONS and name in {f.name for f in fields(SECTIONS[section])}:
        return section, name
    raise unknown("parameter", key, all_keys(), "the keys printed by `exutrack params SCENE`")


def parse_value(text: str) -> Any:
    """Parse a ``--set`` value as a TOML value; bare words are strings."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_assignments(items: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """``["pad.n_springs=1", ...]`` -> ``{"pad.n_springs": 1, ...}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep:
            raise ParameterError(item, "(no '=')", "key=value, e.g. run.speed=44.4")
        out[key.strip()] = parse_value(text.strip())
    return out


def set_values(p: Params, changes: dict[str, Any]) -> Params:
    """Apply dotted-key changes; each section is rebuilt, so it is validated again."""
    per_section: dict[str, dict[str, Any]] = {}
    whole: dict[str, Section] = {}
    for key, value in changes.items():
        if key == "vehicle" and isinstance(value, str):
            from .library import vehicle  # a named vehicle replaces the whole section

            whole["vehicle"] = vehicle(value)
            continue
        section, name = split_key(key)
        per_section.setdefault(section, {})[name] = value
    new = {s: dataclasses.replace(whole.pop(s, getattr(p, s)), **vals)
           for s, vals in per_section.items()}
    return dataclasses.replace(p, **whole, **new)


def from_dict(data: dict[str, Any], base: Params | None = None) -> Params:
    """Build a tree from nested tables (as read from TOML) on top of ``base``."""
    base = base or Params()
    changes = {}
    for section, table in data.items():
        if section not in SECTIONS:
            raise unknown("section", section, list(SECTIONS), ", ".join(SECTIONS))
        if not isinstance(table, dict):
            raise ParameterError(section, table, "a table of keys")
        for name, value in table.items():
            changes[f"{section}.{name}"] = value
    return set_values(base, changes)


def from_toml(text: str, base: Params | None = None) -> Params:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("(toml)", str(exc), "valid TOML") from None
    return from_dict(data, base)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def to_toml(p: Params, header: str = "") -> str:
    """The tree as commented TOML; unset optional values appear as comments."""
    lines = [f"# {line}" for line in header.splitlines()] + ([""] if header else [])
    for name, cls in SECTIONS.items():
        lines.append(f"[{name}]  # {cls.__doc__.splitlines()[0]}")
        section = getattr(p, name)
        for f in fields(cls):
            value = getattr(section, f.name)
            unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
            comment = f"  #{unit} {f.metadata['doc']}"
            if value is None:
                lines.append(f"# {f.name} ={comment}")
            else:
                lines.append(f"{f.name} = {_toml_value(value)}{comment}")
        lines.append("")
    return "\n".join(lines)
