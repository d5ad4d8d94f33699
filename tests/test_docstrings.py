"""Docstrings of the public API (issue 6.4): numpydoc form, every parameter documented, units on
physical quantities.

The public API is every function or class named in the ``__all__`` of a module of quadsym,
quadsym.derivations or quadsym.verify (the package ``__init__`` re-exports included), plus the
public methods and properties (names not starting with ``_``) that such a class defines itself.
Modules are found with :func:`pkgutil.walk_packages`, so a new module is covered without editing
this file. The docstrings are parsed and checked by numpydoc itself, not by hand.
"""

import enum
import importlib
import inspect
import pkgutil
import re
import tomllib
from pathlib import Path

import pytest
from numpydoc.docscrape import get_doc_object
from numpydoc.validate import validate

REPO = Path(__file__).resolve().parents[1]

#: The installed packages (pyproject's [tool.setuptools] packages; checked below). Each is walked
#: separately: derivations/ and verify/ are mapped under quadsym by package-dir, so walking the
#: quadsym/ folder alone would not reach them.
PACKAGES = ("quadsym", "quadsym.derivations", "quadsym.verify")

#: The numpydoc checks every public callable must pass. The rest of numpydoc's codes are style
#: (capitalisation, final periods, imperative mood, See Also, Examples) and are not required.
REQUIRED = {
    "GL06": "a section numpydoc does not know (a misspelt heading hides what it holds)",
    "GL08": "no docstring",
    "SS01": "no summary line",
    "PR01": "a signature parameter is not documented",
    "PR02": "a documented parameter is not in the signature",
    "PR04": "a parameter has no type",
    "PR07": "a parameter has no description",
    "PR10": "no space before the colon of 'name : type'",
    "RT01": "the function returns a value but has no Returns section",
    "RT03": "a return value has no description",
}


def _modules():
    for package_name in PACKAGES:
        package = importlib.import_module(package_name)
        yield package
        for info in pkgutil.walk_packages(package.__path__, package_name + "."):
            if info.name.rsplit(".", 1)[-1] == "__main__":
                continue
            yield importlib.import_module(info.name)


def _is_member(value):
    """A method or property a class defines itself (descriptors as found in the class __dict__)."""
    return (inspect.isfunction(value) or isinstance(value, (staticmethod, classmethod, property))
            or type(value).__name__ == "cached_property")


def _public_api():
    """Import path -> object, for every public function, class and class member."""
    found = {}
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if inspect.isclass(obj) or (callable(obj) and hasattr(obj, "__qualname__")):
                if not getattr(obj, "__module__", "").startswith("quadsym"):
                    continue  # a third-party object re-exported; not ours to document
                path = f"{obj.__module__}.{obj.__qualname__}"
                found.setdefault(path, obj)
                if inspect.isclass(obj):
                    for attr, value in vars(obj).items():
                        if not attr.startswith("_") and _is_member(value):
                            found.setdefault(f"{path}.{attr}", getattr(obj, attr))
    return dict(sorted(found.items()))


API = _public_api()


def _numpydoc_errors(path):
    obj = API[path]
    # Validate the undecorated function: numpydoc takes an lru_cache wrapper for a non-function and
    # would skip the Returns checks (RT01) of every cached Function builder.
    report = validate(get_doc_object(inspect.unwrap(obj)))
    errors = [(code, message) for code, message in report["errors"] if code in REQUIRED]
    if inspect.isclass(obj) and issubclass(obj, enum.Enum):
        # The signature of an Enum class is Enum's functional API (value, names, module, ...),
        # not a constructor users call: its docstring documents the members instead.
        errors = [(code, message) for code, message in errors if code not in ("PR01", "PR02")]
    return errors


def test_discovery_covers_the_installed_packages():
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    rooms = {info.name for info in pkgutil.walk_packages(importlib.import_module("quadsym").__path__, "quadsym.")
             if info.ispkg}
    assert set(PACKAGES) | rooms == set(pyproject["tool"]["setuptools"]["packages"])
    modules = {path.rsplit(".", 1)[0] for path in API}
    for expected in ("quadsym.design.params", "quadsym.derivations.pid", "quadsym.verify.roots"):
        assert any(m.startswith(expected) for m in modules), expected
    assert len(API) > 100


@pytest.mark.parametrize("path", list(API))
def test_numpydoc(path):
    errors = _numpydoc_errors(path)
    assert not errors, f"{path}:\n" + "\n".join(f"  {code} {message}" for code, message in errors)


# ---------------------------------------------------------------------------------------------
# Units of physical parameters
# ---------------------------------------------------------------------------------------------

#: Parameter names (full-match regular expressions) that hold a physical quantity, and the SI
#: units their description may give, in parentheses or brackets: "Mass m (kg)", "[rad/s]".
#: Ambiguous names (tau: a torque or a lag; force: a vector or an overwrite flag) list every
#: unit they are used with; a parameter documented as bool, str, path, callable or a set of
#: options ("{...}") carries no unit.
PHYSICAL = {
    r"mass": {"kg"},
    r"gravity": {"m/s^2"},
    r"inertia": {"kg m^2"},
    r"arm|arm_length": {"m"},
    r"thrust_factor": {"N s^2"},
    r"drag_factor": {"N m s^2"},
    r"natural_frequency|wn": {"rad/s"},
    r"lam": {"1/s"},
    r"rate|inner_rate": {"Hz"},
    r"climb_rate|descent_rate": {"m/s"},
    r"dt|duration|period|hold|max_shift|track_start|.*_timeout": {"s"},
    r"motor_time_constant|attitude_lag": {"s"},
    r"t|times": {"s"},
    r"tau": {"s", "N m"},
    r"omega|omega_h|max_rotor_speed": {"rad/s"},
    r"thrust|fz_min": {"N"},
    r"torque": {"N m"},
    r"force": {"N"},
    r"tilt_limit": {"rad"},
    r"radius|side|spacing|amplitude|altitude|.*_altitude|altitude_tolerance": {"m"},
    r"position|hover_point": {"m"},
    r"velocity|velocities": {"m/s"},
    r"acceleration": {"m/s^2"},
}

_NOT_PHYSICAL_TYPES = ("bool", "str", "path", "callable", "{")  # "{...}": a set of options
_CLOSE = {"(": ")", "[": "]"}


def _groups(text):
    """The outermost parenthesised or bracketed groups of ``text``, nesting allowed."""
    stack, start = [], 0
    for i, char in enumerate(text):
        if char in _CLOSE:
            if not stack:
                start = i + 1
            stack.append(_CLOSE[char])
        elif stack and char == stack[-1]:
            stack.pop()
            if not stack:
                yield text[start:i]


def _normalise_unit(text):
    text = text.replace("**", "^").replace("·", " ").replace("*", " ").replace("²", "^2")
    return " ".join(text.split())


def _units_given(text):
    """Every unit-like item in parentheses or brackets of ``text``: "(m, Earth frame)" gives "m"
    (and "Earth frame"), "(N s^2 = N/(rad/s)^2)" gives "N s^2" and "N/(rad/s)^2"."""
    units = set()
    for group in _groups(text):
        for part in re.split(r"[,;=]| or ", group):
            units.add(_normalise_unit(part))
    return units


def _physical_units(name):
    for pattern, units in PHYSICAL.items():
        if re.fullmatch(pattern, name):
            return units
    return None


def _physical_parameters(path):
    """(name, type, description, allowed units) of each documented physical parameter."""
    doc = get_doc_object(API[path])
    found = []
    for parameter in doc["Parameters"]:
        for name in parameter.name.split(", "):
            name = name.strip().lstrip("*")
            units = _physical_units(name)
            kind = parameter.type.strip().lower()
            if units is None or kind.startswith(_NOT_PHYSICAL_TYPES):
                continue
            found.append((name, parameter.type, " ".join(parameter.desc), units))
    return found


UNIT_CASES = [path for path in API if _physical_parameters(path)]


@pytest.mark.parametrize("path", UNIT_CASES)
def test_physical_parameters_give_units(path):
    missing = []
    for name, kind, desc, units in _physical_parameters(path):
        if not units & _units_given(f"{kind} {desc}"):
            missing.append(f"  {name}: give the unit, one of {sorted(units)} in parentheses")
    assert not missing, f"{path}:\n" + "\n".join(missing)


def test_every_physical_pattern_is_used():
    """Each pattern of PHYSICAL names a parameter of the API: the mapping does not rot."""
    names = set()
    for path, obj in API.items():
        try:
            names.update(inspect.signature(obj).parameters)
        except (TypeError, ValueError):
            pass
    unused = [pattern for pattern in PHYSICAL if not any(re.fullmatch(pattern, n) for n in names)]
    assert not unused


def test_unit_parsing():
    assert _units_given("Mass m (kg).") == {"kg"}
    assert "rad/s" in _units_given("Rates [rad/s] of the body")
    assert "m" in _units_given("Position (m, Earth frame)")
    assert "kg m^2" in _units_given("Inertia (kg·m**2)")
    assert "N s^2" in _units_given("Thrust factor t (N s^2 = N/(rad/s)^2).")
    assert not _units_given("Mass of the vehicle.")
    assert _physical_units("land_timeout") == {"s"} and _physical_units("mass_margin") is None
