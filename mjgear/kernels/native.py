"""MuJoCo's C library for compiled code: function addresses, struct layouts, pointers.

The drop's step loop runs in one compiled (numba) call per check interval
(:mod:`mjgear.kernels.loop`): it calls ``mj_step1``, the control kernel and ``mj_step2`` itself,
so that the per-step Python of a drop (a C→Python control callback, a dozen attribute
reads of ``MjData`` and three compiled calls: ≈ 50 µs a step against MuJoCo's 150) does not
run (``benchmarks/bench_drop.py`` measures it).

Compiled code cannot see the bindings' ``MjData``, so it gets:

* the addresses of ``mjModel`` and ``mjData`` (the bindings' ``_address``) and of the C
  functions it calls, from the shared library the bindings load (``ctypes``);
* the byte offsets of the ``mjData`` fields that move or change size every step (the
  contacts and the constraint rows live in its arena), and of the ``mjContact`` fields,
  computed from MuJoCo's own struct declarations (``mujoco.introspect``) with the C
  layout rules of ``ctypes``, and checked against the bindings on a model with contacts
  before first use (:func:`layout`): a MuJoCo whose layout differs raises, it does not
  read the wrong memory.

Everything is passed to the compiled code as arguments (nothing baked in), so numba
caches it on disk across processes and MuJoCo versions.

Known limit: the bindings turn a MuJoCo error (``mju_error``: an arena overflow, say)
into a Python exception around each of their calls; called directly, MuJoCo's default
handler prints it and ends the process. The drop models have not reached one (their
arena is 64 MB); a worker that did would end, and the pool would report it broken.
"""

from __future__ import annotations

import ctypes
import functools
import pathlib

import mujoco
import numba
import numpy as np
from mujoco.introspect import ast_nodes, structs
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from mjgear.errors import DIVERGENCE_WARNINGS

_C_VALUES = {
    "int": ctypes.c_int, "mjtNum": ctypes.c_double, "double": ctypes.c_double, "float": ctypes.c_float,
    "mjtSize": ctypes.c_uint64, "uint64_t": ctypes.c_uint64, "int64_t": ctypes.c_int64, "uint32_t": ctypes.c_uint32,
    "size_t": ctypes.c_size_t, "uintptr_t": ctypes.c_size_t, "mjtBool": ctypes.c_ubyte, "mjtByte": ctypes.c_ubyte,
    "unsigned char": ctypes.c_ubyte, "char": ctypes.c_char,
}
DATA_FIELDS = ("ncon", "ne", "nefc", "nJ", "time", "contact", "efc_force", "efc_J", "efc_J_rownnz", "efc_J_rowadr",
               "efc_J_colind")
"""The ``mjData`` fields the step loop reads through their offsets (in this order); the
layout then gives the ``number`` counters of the WARNINGS."""
WARNINGS = tuple(warning for warning, _ in DIVERGENCE_WARNINGS)
"""MuJoCo's warnings of a diverged state, whose counters the step loop watches."""
CONTACT_FIELDS = ("dist", "pos", "frame", "geom", "efc_address")
"""The ``mjContact`` fields it reads (offsets within one contact, in this order)."""
FUNCTIONS = ("mj_step1", "mj_step2", "mj_subtreeVel", "mj_contactForce")
"""The C functions it calls: ``void f(const mjModel*, mjData*)`` but the last,
``void mj_contactForce(const mjModel*, const mjData*, int id, mjtNum result[6])``."""


def _ctype(declared):
    if isinstance(declared, ast_nodes.PointerType):
        return ctypes.c_void_p
    if isinstance(declared, ast_nodes.ArrayType):
        return _ctype(declared.inner_type) * int(np.prod(declared.extents))
    if isinstance(declared, ast_nodes.ValueType):
        return _C_VALUES.get(declared.name) or _struct(declared.name)
    raise TypeError(f"mjgear cannot lay out the MuJoCo field type {declared!r}.")


@functools.cache
def _struct(name: str) -> type[ctypes.Structure]:
    """A ctypes mirror of MuJoCo's struct ``name``, from its declaration."""
    fields = [(field.name, _ctype(field.type)) for field in structs.STRUCTS[name].fields]
    return type(name, (ctypes.Structure,), {"_fields_": fields})


def _library_path() -> pathlib.Path:
    folder = pathlib.Path(mujoco.__file__).parent
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(folder.glob(pattern))
        if found:
            return found[0]
    raise RuntimeError(f"mjgear cannot find MuJoCo's shared library next to {mujoco.__file__}.")


@functools.cache
def function_addresses() -> np.ndarray:
    """Addresses of FUNCTIONS in the MuJoCo library the bindings use, int64 array."""
    library = ctypes.CDLL(str(_library_path()))  # the same, already loaded library
    return np.array([ctypes.cast(getattr(library, name), ctypes.c_void_p).value for name in FUNCTIONS], dtype=np.int64)


_PROBE = """<mujoco><worldbody><geom name="ground" type="plane" size="1 1 .1"/>
<body pos="0 0 .09"><freejoint/><geom type="box" size=".1 .1 .1"/></body>
<body name="held" pos=".5 0 .2"><freejoint/><geom type="sphere" size=".1"/></body></worldbody>
<equality><weld body1="held"/></equality></mujoco>"""


@functools.cache
def layout() -> tuple[np.ndarray, np.ndarray, int]:
    """Byte offsets of DATA_FIELDS in ``mjData`` and of CONTACT_FIELDS in ``mjContact``
    (int64 arrays), and the size of one ``mjContact`` [bytes].

    Checked against the bindings on a small model with contacts and a weld.

    Raises
    ------
    RuntimeError
        This MuJoCo's ``mjData`` or ``mjContact`` is not laid out as its declarations say.
    """
    data_struct, contact_struct, warning_struct = _struct("mjData"), _struct("mjContact"), _struct("mjWarningStat")
    warning_counters = [data_struct.warning.offset + int(w) * ctypes.sizeof(warning_struct) + warning_struct.number.offset
                        for w in WARNINGS]
    data_offsets = np.array([getattr(data_struct, f).offset for f in DATA_FIELDS] + warning_counters, dtype=np.int64)
    contact_offsets = np.array([getattr(contact_struct, f).offset for f in CONTACT_FIELDS], dtype=np.int64)
    contact_size = ctypes.sizeof(contact_struct)
    model = mujoco.MjModel.from_xml_string(_PROBE)
    data = mujoco.MjData(model)
    for _ in range(3):
        mujoco.mj_step(model, data)
    mirror = data_struct.from_address(data._address)
    address = lambda array: array.__array_interface__["data"][0]  # noqa: E731
    expected = {"ncon": data.ncon, "ne": data.ne, "nefc": data.nefc, "nJ": data.nJ, "time": data.time,
                "efc_force": address(data.efc_force), "efc_J": address(data.efc_J),
                "efc_J_rownnz": address(data.efc_J_rownnz), "efc_J_rowadr": address(data.efc_J_rowadr),
                "efc_J_colind": address(data.efc_J_colind), "contact": address(data.contact.dist)}
    wrong = [f for f, value in expected.items() if getattr(mirror, f) != value]
    # the warning counters, each set to its own value through the bindings
    for k, (warning, offset) in enumerate(zip(WARNINGS, warning_counters)):
        data.warning[warning].number = 101 + k
    for k, (warning, offset) in enumerate(zip(WARNINGS, warning_counters)):
        if ctypes.c_int.from_address(data._address + offset).value != 101 + k:
            wrong.append(f"mjData.warning[{warning.name}].number")
    contact = data.contact
    if data.ncon < 1 or data.ne < 1 or contact.geom.strides[0] != contact_size:
        wrong.append("mjContact size")
    for field, offset in zip(CONTACT_FIELDS, contact_offsets):
        if address(getattr(contact, field)) != expected["contact"] + offset:
            wrong.append(f"mjContact.{field}")
    if wrong:
        raise RuntimeError(f"MuJoCo {mujoco.__version__}'s structs are not laid out as mjgear computed them "
                           f"({', '.join(wrong)}): the compiled drop loop cannot read them.")
    return data_offsets, contact_offsets, contact_size


# --------------------------------------------------------------------------- compiled helpers
@intrinsic
def as_pointer(typingctx, address):
    """The raw pointer at integer ``address`` (compiled code only)."""
    def codegen(context, builder, signature, arguments):
        return builder.inttoptr(arguments[0], cgutils.voidptr_t)
    return types.voidptr(address), codegen


@intrinsic
def call_model_data(typingctx, function, model, data):
    """Call the C function at address ``function`` as ``void f(const mjModel*, mjData*)``
    with the addresses ``model`` and ``data`` (compiled code only)."""
    def codegen(context, builder, signature, arguments):
        pointer = cgutils.voidptr_t
        function_type = ir.FunctionType(ir.VoidType(), [pointer, pointer])
        callee = builder.inttoptr(arguments[0], function_type.as_pointer())
        builder.call(callee, [builder.inttoptr(arguments[1], pointer), builder.inttoptr(arguments[2], pointer)])
        return context.get_dummy_value()
    return types.none(function, model, data), codegen


@intrinsic
def call_contact_force(typingctx, function, model, data, index, result):
    """Call ``mj_contactForce`` at address ``function`` for contact ``index`` into the
    C doubles at address ``result`` (compiled code only)."""
    def codegen(context, builder, signature, arguments):
        pointer = cgutils.voidptr_t
        function_type = ir.FunctionType(ir.VoidType(), [pointer, pointer, ir.IntType(32), pointer])
        callee = builder.inttoptr(arguments[0], function_type.as_pointer())
        builder.call(callee, [builder.inttoptr(arguments[1], pointer), builder.inttoptr(arguments[2], pointer),
                              builder.trunc(arguments[3], ir.IntType(32)), builder.inttoptr(arguments[4], pointer)])
        return context.get_dummy_value()
    return types.none(function, model, data, index, result), codegen


@numba.njit(cache=True, nogil=True)
def read_int(address):  # pragma: no cover - compiled
    """The C int at ``address``."""
    return numba.carray(as_pointer(address), (1,), np.int32)[0]


@numba.njit(cache=True, nogil=True)
def read_double(address):  # pragma: no cover - compiled
    """The C double at ``address``."""
    return numba.carray(as_pointer(address), (1,), np.float64)[0]


@numba.njit(cache=True, nogil=True)
def read_address(address):  # pragma: no cover - compiled
    """The pointer stored at ``address``, as an integer."""
    return numba.carray(as_pointer(address), (1,), np.int64)[0]


@numba.njit(cache=True, nogil=True)
def double_array(address, size):  # pragma: no cover - compiled
    """The ``size`` C doubles from ``address`` (a view)."""
    return numba.carray(as_pointer(address), (size,), np.float64)


@numba.njit(cache=True, nogil=True)
def int_array(address, size):  # pragma: no cover - compiled
    """The ``size`` C ints from ``address`` (a view)."""
    return numba.carray(as_pointer(address), (size,), np.int32)
