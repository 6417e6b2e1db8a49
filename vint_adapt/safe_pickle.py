"""Restricted unpickling: read pickles from untrusted files without executing their code.

A pickle may name any global and call it. :class:`RestrictedUnpickler` resolves a global only when it is

* on an explicit allow-list of inert callables (containers, numpy / torch tensor rebuilders), or
* under an allow-listed *class prefix* (the official ViNT code, efficientnet_pytorch, ``torch.nn``
  modules, optimizers and schedulers): such a name is never imported; it becomes an inert
  :class:`StubObject` subclass that only records the attributes the pickle sets on it.

Everything else (``os.system``, ``builtins.eval``, ``subprocess.Popen``, ...) raises
:class:`UnsafePickleError` naming the global, before anything is called.
"""

from __future__ import annotations

import _compat_pickle
import codecs
import collections
import io
import pickle
from typing import Any, BinaryIO, Callable, Iterable


class UnsafePickleError(pickle.UnpicklingError):
    """A pickle referenced a global outside the allow-list."""


class StubObject:
    """Inert stand-in for a pickled class that is not (and must not be) imported.

    Pickled ``nn.Module`` objects restore through ``__setstate__`` / ``__dict__`` updates only, so the
    stub ends up holding ``_parameters``, ``_buffers`` and ``_modules`` exactly as saved.
    """

    _stub_qualname = "StubObject"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._stub_args = args
        self._stub_kwargs = kwargs

    def __setstate__(self, state: Any) -> None:
        if isinstance(state, tuple) and len(state) == 2:  # (dict_state, slots_state)
            state = {**(state[0] or {}), **(state[1] or {})}
        if isinstance(state, dict):
            self.__dict__.update(state)
        else:
            self.__dict__["_stub_state"] = state

    def __repr__(self) -> str:
        return f"<stub {self._stub_qualname}>"


def _stub_class(module: str, name: str) -> type:
    return type(name, (StubObject,), {"_stub_qualname": f"{module}.{name}", "__module__": "vint_adapt.stubs"})


def _numpy_globals() -> dict[tuple[str, str], Callable]:
    import numpy as np

    rebuild = {
        ("numpy", "ndarray"): np.ndarray,
        ("numpy", "dtype"): np.dtype,
    }
    for mod in ("numpy.core.multiarray", "numpy._core.multiarray"):
        rebuild[(mod, "_reconstruct")] = np._core.multiarray._reconstruct  # type: ignore[attr-defined]
        rebuild[(mod, "scalar")] = np._core.multiarray.scalar  # type: ignore[attr-defined]
    for mod in ("numpy.core.numeric", "numpy._core.numeric"):
        rebuild[(mod, "_frombuffer")] = np._core.numeric._frombuffer  # type: ignore[attr-defined]
    for dtype_name in ("Float64DType", "Float32DType", "Int64DType", "Int32DType", "UInt8DType", "BoolDType"):
        if hasattr(np.dtypes, dtype_name):
            rebuild[("numpy.dtypes", dtype_name)] = getattr(np.dtypes, dtype_name)
    return rebuild


BASE_GLOBALS: dict[tuple[str, str], Callable] = {
    ("collections", "OrderedDict"): collections.OrderedDict,
    ("collections", "defaultdict"): collections.defaultdict,
    ("builtins", "dict"): dict,
    ("builtins", "list"): list,
    ("builtins", "tuple"): tuple,
    ("builtins", "set"): set,
    ("builtins", "frozenset"): frozenset,
    ("builtins", "int"): int,
    ("builtins", "float"): float,
    ("builtins", "complex"): complex,
    ("builtins", "bool"): bool,
    ("builtins", "str"): str,
    ("builtins", "bytes"): bytes,
    ("builtins", "bytearray"): bytearray,
    ("builtins", "slice"): slice,
    ("builtins", "range"): range,
    ("builtins", "object"): object,
    ("_codecs", "encode"): codecs.encode,  # protocol-2 pickles store bytes as latin-1 text
}


class RestrictedUnpickler(pickle.Unpickler):
    """An unpickler that resolves only allow-listed globals (see module docstring)."""

    def __init__(
        self,
        file: BinaryIO,
        extra_globals: dict[tuple[str, str], Callable] | None = None,
        stub_prefixes: Iterable[str] = (),
        persistent_load: Callable[[Any], Any] | None = None,
    ) -> None:
        super().__init__(file)
        self._globals = {**BASE_GLOBALS, **_numpy_globals(), **(extra_globals or {})}
        self._stub_prefixes = tuple(stub_prefixes)
        self._stubs: dict[tuple[str, str], type] = {}
        self._persistent = persistent_load

    def find_class(self, module: str, name: str) -> Any:  # noqa: D102 - pickle API
        # protocol < 3 pickles carry Python 2 names (__builtin__.set); translate as pickle itself does
        if (module, name) in _compat_pickle.NAME_MAPPING:
            module, name = _compat_pickle.NAME_MAPPING[(module, name)]
        module = _compat_pickle.IMPORT_MAPPING.get(module, module)
        key = (module, name)
        if key == ("copyreg", "_reconstructor"):
            return self._reconstructor
        if key in self._globals:
            return self._globals[key]
        if f"{module}.".startswith(self._stub_prefixes) and not name.startswith("_"):
            if key not in self._stubs:
                self._stubs[key] = _stub_class(module, name)
            return self._stubs[key]
        raise UnsafePickleError(
            f"refusing to load global '{module}.{name}': it is not on vint_adapt's allow-list of inert "
            "classes and tensor rebuilders (the file may be malicious, or of a format vint_adapt does not read)"
        )

    def persistent_load(self, pid: Any) -> Any:  # noqa: D102 - pickle API
        if self._persistent is None:
            raise pickle.UnpicklingError("this pickle refers to external storage, which a plain pickle cannot have")
        return self._persistent(pid)

    @staticmethod
    def _reconstructor(cls: type, base: type, state: Any) -> Any:
        # copyreg._reconstructor would call base.__init__(obj, state) for non-object bases; only allow
        # building stubs and plain objects so nothing but allow-listed constructors ever runs.
        if base is object:
            return object.__new__(cls)
        if isinstance(cls, type) and issubclass(cls, StubObject):
            return cls()
        if base in (dict, list, tuple, set, collections.OrderedDict):
            obj = base.__new__(cls)
            base.__init__(obj, state)
            return obj
        raise UnsafePickleError(f"refusing copyreg reconstruction of {cls!r} with base {base!r}")


def safe_load(file: BinaryIO | bytes, **kwargs: Any) -> Any:
    """Unpickle ``file`` (a binary stream or bytes) with :class:`RestrictedUnpickler`."""
    if isinstance(file, (bytes, bytearray)):
        file = io.BytesIO(file)
    return RestrictedUnpickler(file, **kwargs).load()


def load_data_pickle(path: str) -> Any:
    """Load a data pickle such as ``traj_data.pkl`` (containers, numbers, numpy arrays only)."""
    with open(path, "rb") as handle:
        return safe_load(handle)
