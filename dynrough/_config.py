"""Vehicles and pavements described by a preset name, ``key=value`` parameters or a
small TOML file: what the command line's ``--vehicle`` and ``--pavement`` accept.

Vehicle (:class:`dynrough.QuarterCar`, SI units)
    ``golden``, ``car``, ``truck``; or ``ms=4500,mt=500,ks=4e5,cs=1e4,kt=1.75e6,ct=2e3``
    (ms, mt [kg]; ks, kt [N/m]; cs, ct [N s/m]; ct defaults to 0); or a preset with
    some parameters changed, ``truck,cs=8000``.
Pavement (:class:`dynrough.Pavement`)
    ``concrete``, ``asphalt``; or a layer on a subgrade,
    ``E=5e9,h=0.18,k=4e7,zeta=0.2`` (E [Pa], h [m], k the modulus of subgrade reaction
    [N/m^3], zeta the foundation damping ratio [-]; also width [m], default 1, and
    density [kg/m^3], default 2400); or the beam itself, ``EI=2.43e6,m=432,K=4e7,C=1.6e5``
    (EI [N m^2], m [kg/m], K [N/m^2], C [N s/m^2]); or a preset with changes,
    ``asphalt,zeta=0.1``.
TOML file (``--vehicle truck.toml``)
    The same keys in a ``[vehicle]`` or ``[pavement]`` table (or at the top level),
    numbers in SI units, with an optional ``name`` (used in titles) and ``preset``::

        [vehicle]
        name = "3-axle tipper, rear axle"
        ms = 4500.0    # kg
        mt = 500.0     # kg
        ks = 4.0e5     # N/m
        cs = 1.0e4     # N s/m
        kt = 1.75e6    # N/m
        ct = 2.0e3     # N s/m
"""
import dataclasses
import math
import os

from .pavement import Pavement
from .vehicle import QuarterCar

__all__ = ["SpecError", "Spec", "vehicle", "pavement", "VEHICLE_PRESETS", "PAVEMENT_PRESETS"]

#: Vehicle presets: name -> constructor.
VEHICLE_PRESETS = {"golden": QuarterCar.golden, "car": QuarterCar.passenger_car,
                   "truck": QuarterCar.truck}
#: QuarterCar parameters: key -> (unit, description).
VEHICLE_KEYS = {"ms": ("kg", "sprung mass"), "mt": ("kg", "unsprung mass"),
                "ks": ("N/m", "suspension stiffness"), "cs": ("N s/m", "suspension damping"),
                "kt": ("N/m", "tyre stiffness"), "ct": ("N s/m", "tyre damping")}
#: Pavement presets as layers (the values of Pavement.concrete / Pavement.asphalt;
#: tests/test_cli.py checks that they build the same beams).
PAVEMENT_PRESETS = {
    "concrete": {"E": 30e9, "h": 0.25, "width": 1.0, "density": 2400.0, "k": 5.0e7, "zeta": 0.1},
    "asphalt": {"E": 5e9, "h": 0.18, "width": 1.0, "density": 2400.0, "k": 4.0e7, "zeta": 0.2},
}
#: Layer parameters: key -> (Pavement.from_layer argument, unit, description).
LAYER_KEYS = {"E": ("E", "Pa", "Young's modulus of the layer"),
              "h": ("h", "m", "layer thickness"),
              "width": ("width", "m", "strip width"),
              "density": ("density", "kg/m^3", "layer density"),
              "k": ("subgrade_modulus", "N/m^3", "modulus of subgrade reaction"),
              "zeta": ("damping_ratio", "-", "foundation damping ratio")}
_LAYER_ALIASES = {"subgrade_modulus": "k", "damping_ratio": "zeta"}
#: Beam parameters: key -> (unit, description).
BEAM_KEYS = {"EI": ("N m^2", "bending stiffness"), "m": ("kg/m", "mass per length"),
             "K": ("N/m^2", "foundation stiffness per length"),
             "C": ("N s/m^2", "foundation damping per length")}


class SpecError(ValueError):
    """A vehicle or pavement description that cannot be used (the message says why)."""


@dataclasses.dataclass(frozen=True)
class Spec:
    """A vehicle or pavement and how it was described.

    Attributes
    ----------
    obj : QuarterCar or Pavement
    label : str
        Short name for titles and tables: the preset, the TOML ``name``, or ``custom``,
        followed by the changed parameters.
    preset : str or None
        The preset it starts from.
    layer : dict or None
        Pavements given as a layer: E, h, width, density, k, zeta (SI).
    source : str
        What was given (the flag's value).
    """

    obj: object
    label: str
    preset: object
    layer: object
    source: str


def _at(where):
    return f"{where}: " if where else ""


def _number(key, value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise SpecError(_at(where) + f"{key} must be a number, got {value!r}")
    try:
        v = float(value)
    except ValueError:
        raise SpecError(_at(where) + f"{key}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise SpecError(_at(where) + f"{key} must be finite, got {value!r}")
    return v


def _split(text, kind):
    """'truck,cs=8000' -> ('truck', {'cs': '8000'})."""
    preset, params = None, {}
    for i, tok in enumerate(t.strip() for t in text.split(",")):
        if not tok:
            continue
        if "=" not in tok:
            if i != 0:
                raise SpecError(f"{tok!r}: expected key=value after the {kind} preset "
                                f"(e.g. truck,cs=8000)")
            preset = tok
            continue
        key, _, value = tok.partition("=")
        key = key.strip()
        if key in params:
            raise SpecError(f"{key} is given twice")
        params[key] = value.strip()
    return preset, params


def _read_toml(path, table):
    try:
        import tomllib
    except ImportError:          # Python < 3.11
        try:
            import tomli as tomllib
        except ImportError:
            raise SpecError("reading a TOML file needs Python 3.11 or the tomli package "
                            "(pip install tomli)") from None
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML: {exc}") from None
    if table in data:
        data = data[table]
        if not isinstance(data, dict):
            raise SpecError(f"{path}: [{table}] must be a table")
    else:
        other = "pavement" if table == "vehicle" else "vehicle"
        data = {k: v for k, v in data.items() if k != other}
    if not data:
        raise SpecError(f"{path}: no [{table}] table and no {table} keys")
    data = dict(data)
    name = data.pop("name", None)
    preset = data.pop("preset", None)
    if name is not None and not isinstance(name, str):
        raise SpecError(f"{path}: name must be a string")
    if preset is not None and not isinstance(preset, str):
        raise SpecError(f"{path}: preset must be a string")
    return name, preset, data


def _is_file(text):
    return text.lower().endswith(".toml") or (os.sep in text or "/" in text) and \
        os.path.isfile(text)


def _changed(params, fmt=lambda k, v: f"{k}={v:g}"):
    return ", ".join(fmt(k, v) for k, v in params.items())


def vehicle(text):
    """A :class:`Spec` of a QuarterCar from a preset, parameters or a TOML file.

    Examples
    --------
    >>> from dynrough import _config
    >>> s = _config.vehicle("truck,cs=8000")
    >>> s.label, s.obj.cs, s.obj.ms
    ('truck (cs=8000)', 8000.0, 4500.0)
    """
    text = str(text).strip()
    if _is_file(text):
        name, preset, raw = _read_toml(text, "vehicle")
        where = text
    else:
        name, (preset, raw) = None, _split(text, "vehicle")
        where = None
    unknown = [k for k in raw if k not in VEHICLE_KEYS]
    if unknown:
        raise SpecError(_at(where) + f"unknown vehicle parameter {unknown[0]!r}; accepted: "
                        + ", ".join(f"{k} [{u}]" for k, (u, _) in VEHICLE_KEYS.items()))
    params = {k: _number(k, v, where) for k, v in raw.items()}
    if preset is not None:
        if preset not in VEHICLE_PRESETS:
            raise SpecError(_at(where) + f"unknown vehicle preset {preset!r}; presets: "
                            f"{', '.join(VEHICLE_PRESETS)}")
        base = dataclasses.asdict(VEHICLE_PRESETS[preset]())
    else:
        missing = [k for k in ("ms", "mt", "ks", "cs", "kt") if k not in params]
        if missing:
            raise SpecError(_at(where) + f"a vehicle needs a preset ({', '.join(VEHICLE_PRESETS)}) "
                            f"or all of ms, mt, ks, cs, kt (ct optional); missing "
                            f"{', '.join(missing)}")
        base = {"ct": 0.0}
    base.update(params)
    try:
        car = QuarterCar(**base)
    except ValueError as exc:
        raise SpecError(_at(where) + f"{exc}") from None
    label = name or preset or "custom vehicle"
    if preset is not None and params and name is None:
        label = f"{preset} ({_changed(params)})"
    return Spec(car, label, preset, None, text)


def pavement(text):
    """A :class:`Spec` of a Pavement from a preset, layer or beam parameters, or TOML.

    Examples
    --------
    >>> from dynrough import _config
    >>> s = _config.pavement("E=5e9,h=0.18,k=4e7,zeta=0.2")
    >>> round(s.obj.EI), s.obj.K
    (2430000, 40000000.0)
    """
    text = str(text).strip()
    if _is_file(text):
        name, preset, raw = _read_toml(text, "pavement")
        where = text
    else:
        name, (preset, raw) = None, _split(text, "pavement")
        where = None
    raw = {_LAYER_ALIASES.get(k, k): v for k, v in raw.items()}
    accepted = (", ".join(f"{k} [{u}]" for k, (_, u, _) in LAYER_KEYS.items()) + "; or "
                + ", ".join(f"{k} [{u}]" for k, (u, _) in BEAM_KEYS.items()))
    unknown = [k for k in raw if k not in LAYER_KEYS and k not in BEAM_KEYS]
    if unknown:
        raise SpecError(_at(where) + f"unknown pavement parameter {unknown[0]!r}; accepted: "
                        f"{accepted}")
    params = {k: _number(k, v, where) for k, v in raw.items()}
    layer_keys = [k for k in params if k in LAYER_KEYS]
    beam_keys = [k for k in params if k in BEAM_KEYS]
    if preset is not None and preset not in PAVEMENT_PRESETS:
        raise SpecError(_at(where) + f"unknown pavement preset {preset!r}; presets: "
                        f"{', '.join(PAVEMENT_PRESETS)}")
    if layer_keys and beam_keys:
        raise SpecError(_at(where) + f"give the layer ({', '.join(LAYER_KEYS)}) or the beam "
                        f"({', '.join(BEAM_KEYS)}), not both")
    layer = None
    try:
        if beam_keys:
            if preset is not None:
                p = PAVEMENT_PRESETS[preset]
                base = dataclasses.asdict(_from_layer(p))
            else:
                missing = [k for k in ("EI", "m", "K") if k not in params]
                if missing:
                    raise SpecError(_at(where) + f"a beam needs EI, m and K (C optional); "
                                    f"missing {', '.join(missing)}")
                base = {"C": 0.0}
            base.update(params)
            pav = Pavement(**base)
        else:
            if preset is not None:
                layer = dict(PAVEMENT_PRESETS[preset])
            else:
                missing = [k for k in ("E", "h", "k") if k not in params]
                if missing:
                    raise SpecError(
                        _at(where) + f"a pavement needs a preset ({', '.join(PAVEMENT_PRESETS)}), "
                        f"a layer (E, h, k; width, density, zeta optional) or a beam (EI, m, "
                        f"K; C optional); missing {', '.join(missing)}")
                layer = {"width": 1.0, "density": 2400.0, "zeta": 0.1}
            layer.update(params)
            pav = _from_layer(layer)
    except SpecError:
        raise
    except ValueError as exc:
        raise SpecError(_at(where) + f"{exc}") from None
    label = name or preset or "custom pavement"
    if preset is not None and params and name is None:
        label = f"{preset} ({_changed(params)})"
    return Spec(pav, label, preset, layer, text)


def _from_layer(layer):
    return Pavement.from_layer(**{LAYER_KEYS[k][0]: v for k, v in layer.items()})
