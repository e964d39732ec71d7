# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn.Case: a case (every key of a case file, doc/case-file.md) and geardyn.CaseError."""
from __future__ import annotations

import ctypes
import json
import os
import re
from ctypes import byref, c_double, c_void_p
from typing import Any, Iterator, Optional, Union

from . import _lib
from ._lib import GeardynError

Value = Union[float, int, bool, str]


class CaseError(GeardynError, ValueError):
    """A bad case, key or value, refused before any work, as the program refuses it with
    exit status 2.

    str(e) and e.message are the program's message (what `geardyn` prints after
    "geardyn: "), e.g. "--set: pair.backlash: must be a number in [0, 0.001) (m), got -2";
    e.key is the key it names ("pair.backlash"; None if it names none); e.line is the line of
    the case file it names (None for a value set from Python, a default or no file)."""

    def __init__(self, message: str, key: Optional[str] = None, line: Optional[int] = None,
                 code: str = "GD_EINVAL") -> None:
        super().__init__(message, code)
        self.key = key
        self.line = line


# the place gd_case_where puts before the key: "FILE:LINE: ", "--set: ", "FILE: " or nothing;
# then the key ("section.key", known to the schema or not), then an optional note in brackets
_KEY = r"(?P<key>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)+)"
_NOTE = r"(?: \([^)]*\))?: "


def case_error(err: _lib.Error, code: int, source: str = "") -> CaseError:
    """The CaseError of a refusal, its key and line read from the message's place."""
    msg = _lib.message(err, code)
    key = line = None
    rest = msg
    m = None
    if source and rest.startswith(source + ":"):
        after = rest[len(source) + 1:]
        m = re.match(r"(?P<line>\d+): " + _KEY + _NOTE, after) or re.match(" " + _KEY + _NOTE,
                                                                           after)
    elif rest.startswith("--set: "):
        m = re.match(_KEY + _NOTE, rest[len("--set: "):])
    else:
        m = re.match(r"(?:(?P<file>[^\n]*?):(?P<line>\d+): )?" + _KEY + _NOTE, rest)
    if not m:
        # an option's key: "continue: --param KEY: not a numeric case key ..."
        m = re.search(r"(?:--param|key) " + _KEY, rest)
    if m:
        key = m.group("key")
        if "line" in m.groupdict() and m.group("line"):
            line = int(m.group("line"))
    return CaseError(msg, key, line, _lib.status_name(code))


def _format(value: Value) -> str:
    """A Python value as the --set text of a case key."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)   # the shortest text that reads back to the same double
    if isinstance(value, (int, str)):
        return str(value)
    try:
        import numpy as np
        if isinstance(value, np.floating):
            return repr(float(value))
        if isinstance(value, np.integer):
            return str(int(value))
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"geardyn.Case: a value must be a number, a bool or a string, "
                    f"got {type(value).__name__}")


_INTEGER_KEYS: dict[str, bool] = {}


def _integer_key(key: str) -> bool:
    """True if the schema takes only integers for key (its refusal of 0.5 says so)."""
    if key not in _INTEGER_KEYS:
        c = _lib.Case_t()
        _lib.lib.gd_case_default(byref(c))
        err = _lib.Error()
        rc = _lib.lib.gd_case_set(byref(c), f"{key}=0.5".encode(), byref(err))
        _INTEGER_KEYS[key] = rc != _lib.GD_OK and b"integer" in err.msg
    return _INTEGER_KEYS[key]


class Case:
    """A case: every key of a case file (doc/case-file.md), in SI units.

    Case() is the built-in default (the seed paper's no-backlash case); Case(path) loads a
    YAML case file over it, as `geardyn simulate PATH` does. Keys are read and set by their
    path: case["pair.backlash"] = 2e-6 (m) is `--set pair.backlash=2e-6`; case["pair.backlash"]
    reads it back (numbers as float, integer keys as int, the rest as the case file spells them:
    "auto", "potential_energy", True). A refused value raises CaseError and leaves the case as
    it was.
    """

    def __init__(self, path: Optional[Union[str, os.PathLike]] = None,
                 **sets: Value) -> None:
        """path: a YAML case file (nullable: the built-in default). sets: keys to set after
        loading, with "__" for the dot (pair__backlash=2e-6), in the order given."""
        self._c = _lib.Case_t()
        _lib.lib.gd_case_default(byref(self._c))
        self.path: Optional[str] = os.fspath(path) if path is not None else None
        if self.path is not None:
            err = _lib.new_error()
            rc = _lib.lib.gd_case_load(byref(self._c), self.path.encode(), byref(err))
            if rc != _lib.GD_OK:
                raise case_error(err, rc, self.path)
        for k, v in sets.items():
            self[k.replace("__", ".")] = v

    # ---- the struct, for the library calls
    @property
    def _ptr(self) -> Any:
        return byref(self._c)

    @classmethod
    def _from_struct(cls, c: Any, path: Optional[str] = None) -> "Case":
        obj = cls.__new__(cls)
        obj._c = _lib.Case_t()
        ctypes.memmove(byref(obj._c), byref(c), ctypes.sizeof(_lib.Case_t))
        obj.path = path
        return obj

    def copy(self) -> "Case":
        """An independent copy."""
        return Case._from_struct(self._c, self.path)

    # ---- keys
    @staticmethod
    def keys() -> list[str]:
        """Every key of the schema, "section.key", in the case file's order."""
        lib = _lib.lib
        return [lib.gd_case_key_name(i).decode() for i in range(lib.gd_case_key_count())]

    @staticmethod
    def unit(key: str) -> str:
        """The SI unit of key as doc/case-file.md spells it ("m", "N m", "" if none)."""
        u = _lib.lib.gd_case_key_unit(key.encode())
        if u is None:
            raise CaseError(f"{key}: unknown key", key)
        return u.decode()

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and _lib.lib.gd_case_key_index(key.encode()) >= 0

    def __iter__(self) -> Iterator[str]:
        return iter(self.keys())

    def __len__(self) -> int:
        return int(_lib.lib.gd_case_key_count())

    def set(self, key: str, value: Value) -> "Case":
        """Set key to value (as --set key=value; the value checked against the key's range).
        Returns the case, for chaining."""
        self[key] = value
        return self

    def __setitem__(self, key: str, value: Value) -> None:
        err = _lib.new_error()
        text = f"{key}={_format(value)}"
        rc = _lib.lib.gd_case_set(byref(self._c), text.encode(), byref(err))
        if rc != _lib.GD_OK:
            raise case_error(err, rc, self._source())

    def __getitem__(self, key: str) -> Value:
        if key not in self:
            raise CaseError(f"{key}: unknown key", key, None, "GD_EINVAL")
        section, name = key.split(".", 1)
        value = self.to_dict()[section][name]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            # the double itself, not its decimal text
            x = c_double()
            err = _lib.new_error()
            if _lib.lib.gd_case_get_number(byref(self._c), key.encode(), byref(x),
                                           byref(err)) == _lib.GD_OK:
                return int(x.value) if _integer_key(key) else x.value
        return value

    def get(self, key: str, default: Any = None) -> Any:
        return self[key] if key in self else default

    def _source(self) -> str:
        return self.path or ""

    # ---- checks and texts
    def validate(self) -> "Case":
        """Check every key's range and the keys' consistency, as the program does before any
        work (CaseError); then the model (geometry, mesh table): the pair must mesh."""
        err = _lib.new_error()
        rc = _lib.lib.gd_case_validate(byref(self._c), byref(err))
        if rc != _lib.GD_OK:
            raise case_error(err, rc, self._source())
        m = _lib.lib.gd_model_create(byref(self._c), byref(err))
        if not m:
            code = err.code or _lib.GD_EINVAL
            if code == _lib.GD_ENOMEM:
                raise MemoryError(_lib.message(err, code))
            raise case_error(err, code, self._source())
        _lib.lib.gd_model_free(m)
        return self

    def to_yaml(self) -> str:
        """The case as a complete YAML case file that loads back to the same values."""
        rc, text = _lib.memstream_text(lambda f: _lib.lib.gd_case_write_yaml(byref(self._c), f,
                                                                              None))
        if rc != _lib.GD_OK:
            raise GeardynError("geardyn: writing the case failed", _lib.status_name(rc))
        return text

    def to_json(self) -> str:
        """The case as the JSON object of summary.json's "case" ("auto" for derived values)."""
        ptr = c_void_p()
        err = _lib.new_error()
        rc = _lib.lib.gd_case_json(byref(self._c), byref(ptr), byref(err))
        _lib.check(rc, err)
        return _lib.take_text(ptr)

    def to_dict(self) -> dict:
        """The case as a dict of sections ({"pair": {"backlash": 0.0, ...}, ...})."""
        return json.loads(self.to_json())

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Write the case as a YAML case file."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_yaml())

    def __repr__(self) -> str:
        return f"geardyn.Case({self.path!r})" if self.path else "geardyn.Case()"
