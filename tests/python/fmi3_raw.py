"""The FMI 3.0 functions of a binary, called through ctypes with no importer in between, so that
tests see exactly the statuses and state transitions the FMU produces (the FMI 3.0 counterpart
of fmi_raw.py). The signatures are written from the standard's fmi3FunctionTypes.h."""

import ctypes
import xml.etree.ElementTree as ET
from pathlib import Path

from fmi_raw import ERROR, OK  # noqa: F401 (the statuses are FMI 2.0's numbers)

# The FMI 3.0 states as this FMU's serialized states record them (fmi/src/saved_state.rs, the
# header's "fmi state" field, on FMI 2.0's bits: fmi/src/fmi3/state_machine.rs).
STATE_BITS = {
    1 << 0: "Instantiated",
    1 << 1: "InitializationMode",
    1 << 2: "StepMode",
    1 << 4: "StepDiscarded",
    1 << 6: "Terminated",
    1 << 7: "Error",
    1 << 9: "EventMode",
    1 << 10: "ContinuousTimeMode",
}

LOG = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
P = ctypes.c_void_p
U32P = ctypes.POINTER(ctypes.c_uint32)
D = ctypes.c_double
DP = ctypes.POINTER(D)
B = ctypes.c_bool
BP = ctypes.POINTER(B)
I = ctypes.c_int
SZ = ctypes.c_size_t
SZP = ctypes.POINTER(SZ)
U64P = ctypes.POINTER(ctypes.c_uint64)
S = ctypes.c_char_p

# (the element type of each typed getter and setter, by the function's type name)
TYPES = {"Float32": ctypes.c_float, "Float64": D, "Int8": ctypes.c_int8, "UInt8": ctypes.c_uint8,
         "Int16": ctypes.c_int16, "UInt16": ctypes.c_uint16, "Int32": ctypes.c_int32, "UInt32": ctypes.c_uint32,
         "Int64": ctypes.c_int64, "UInt64": ctypes.c_uint64, "Boolean": B, "String": S}

SIGNATURES = {
    "fmi3GetVersion": ([], S),
    "fmi3SetDebugLogging": ([P, B, SZ, ctypes.POINTER(S)], I),
    "fmi3InstantiateModelExchange": ([S, S, S, B, B, P, LOG], P),
    "fmi3InstantiateCoSimulation": ([S, S, S, B, B, B, B, U32P, SZ, P, LOG, P], P),
    "fmi3InstantiateScheduledExecution": ([S, S, S, B, B, P, LOG, P, P, P], P),
    "fmi3FreeInstance": ([P], None),
    "fmi3EnterInitializationMode": ([P, B, D, D, B, D], I),
    "fmi3ExitInitializationMode": ([P], I),
    "fmi3EnterEventMode": ([P], I),
    "fmi3Terminate": ([P], I),
    "fmi3Reset": ([P], I),
    "fmi3GetBinary": ([P, U32P, SZ, SZP, ctypes.POINTER(P), SZ], I),
    "fmi3SetBinary": ([P, U32P, SZ, SZP, ctypes.POINTER(P), SZ], I),
    "fmi3GetClock": ([P, U32P, SZ, BP], I),
    "fmi3SetClock": ([P, U32P, SZ, BP], I),
    "fmi3GetNumberOfVariableDependencies": ([P, ctypes.c_uint32, SZP], I),
    "fmi3GetVariableDependencies": ([P, ctypes.c_uint32, SZP, U32P, SZP, ctypes.POINTER(I), SZ], I),
    "fmi3GetFMUState": ([P, ctypes.POINTER(P)], I),
    "fmi3SetFMUState": ([P, P], I),
    "fmi3FreeFMUState": ([P, ctypes.POINTER(P)], I),
    "fmi3SerializedFMUStateSize": ([P, P, SZP], I),
    "fmi3SerializeFMUState": ([P, P, ctypes.c_char_p, SZ], I),
    "fmi3DeserializeFMUState": ([P, ctypes.c_char_p, SZ, ctypes.POINTER(P)], I),
    "fmi3GetDirectionalDerivative": ([P, U32P, SZ, U32P, SZ, DP, SZ, DP, SZ], I),
    "fmi3GetAdjointDerivative": ([P, U32P, SZ, U32P, SZ, DP, SZ, DP, SZ], I),
    "fmi3EnterConfigurationMode": ([P], I),
    "fmi3ExitConfigurationMode": ([P], I),
    "fmi3GetIntervalDecimal": ([P, U32P, SZ, DP, ctypes.POINTER(I)], I),
    "fmi3GetIntervalFraction": ([P, U32P, SZ, U64P, U64P, ctypes.POINTER(I)], I),
    "fmi3GetShiftDecimal": ([P, U32P, SZ, DP], I),
    "fmi3GetShiftFraction": ([P, U32P, SZ, U64P, U64P], I),
    "fmi3SetIntervalDecimal": ([P, U32P, SZ, DP], I),
    "fmi3SetIntervalFraction": ([P, U32P, SZ, U64P, U64P], I),
    "fmi3SetShiftDecimal": ([P, U32P, SZ, DP], I),
    "fmi3SetShiftFraction": ([P, U32P, SZ, U64P, U64P], I),
    "fmi3EvaluateDiscreteStates": ([P], I),
    "fmi3UpdateDiscreteStates": ([P, BP, BP, BP, BP, BP, DP], I),
    "fmi3EnterContinuousTimeMode": ([P], I),
    "fmi3CompletedIntegratorStep": ([P, B, BP, BP], I),
    "fmi3SetTime": ([P, D], I),
    "fmi3SetContinuousStates": ([P, DP, SZ], I),
    "fmi3GetContinuousStateDerivatives": ([P, DP, SZ], I),
    "fmi3GetEventIndicators": ([P, DP, SZ], I),
    "fmi3GetContinuousStates": ([P, DP, SZ], I),
    "fmi3GetNominalsOfContinuousStates": ([P, DP, SZ], I),
    "fmi3GetNumberOfEventIndicators": ([P, SZP], I),
    "fmi3GetNumberOfContinuousStates": ([P, SZP], I),
    "fmi3EnterStepMode": ([P], I),
    "fmi3GetOutputDerivatives": ([P, U32P, SZ, ctypes.POINTER(I), DP, SZ], I),
    "fmi3DoStep": ([P, D, D, B, BP, BP, BP, DP], I),
    "fmi3ActivateModelPartition": ([P, ctypes.c_uint32, D], I),
}
for _t, _c in TYPES.items():
    SIGNATURES[f"fmi3Get{_t}"] = ([P, U32P, SZ, ctypes.POINTER(_c), SZ], I)
    SIGNATURES[f"fmi3Set{_t}"] = ([P, U32P, SZ, ctypes.POINTER(_c), SZ], I)


class Binary3:
    """A loaded binary and its FMI 3.0 model description (token, value references)."""

    def __init__(self, so: Path, model_description: Path):
        self.lib = ctypes.CDLL(str(so))
        for name, (args, res) in SIGNATURES.items():
            f = getattr(self.lib, name)
            f.argtypes, f.restype = args, res
        root = ET.parse(model_description).getroot()
        self.token = root.get("instantiationToken").encode()
        variables = root.find("ModelVariables")
        self.vr = {v.get("name"): int(v.get("valueReference")) for v in variables}
        self.type = {v.get("name"): v.tag for v in variables}
        self.start = {v.get("name"): float(v.get("start")) for v in variables if v.tag == "Float64" and v.get("start")}

    def instance(self, logging_on=False, event_mode=False, token=None, model_exchange=False):
        return Instance3(self, logging_on, event_mode, token, model_exchange)


class Instance3:
    def __init__(self, binary: Binary3, logging_on=False, event_mode=False, token=None, model_exchange=False):
        self.b = binary
        self.lib = binary.lib
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._log = LOG(log)
        if model_exchange:
            self.c = self.lib.fmi3InstantiateModelExchange(b"raw3", token or binary.token, b"", False, logging_on,
                                                           None, self._log)
        else:
            self.c = self.lib.fmi3InstantiateCoSimulation(b"raw3", token or binary.token, b"", False, logging_on,
                                                          event_mode, False, None, 0, None, self._log, None)

    def __getattr__(self, name):
        """`inst.Terminate()` calls fmi3Terminate(instance)."""
        f = getattr(self.lib, "fmi3" + name)
        return lambda *args: f(self.c, *args)

    def free(self):
        if self.c:
            self.lib.fmi3FreeInstance(self.c)
            self.c = None

    @staticmethod
    def vrs(*values):
        return (ctypes.c_uint32 * len(values))(*values)

    def initialize(self, start=0.0, tolerance=None):
        assert self.EnterInitializationMode(tolerance is not None, tolerance or 0.0, start, False, 0.0) == OK
        assert self.ExitInitializationMode() == OK, self.messages[-1:]

    def step(self, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        e, term, early, last = B(True), B(True), B(True), D(-1.0)
        s = self.DoStep(t, h, True, ctypes.byref(e), ctypes.byref(term), ctypes.byref(early), ctypes.byref(last))
        return s, e.value, term.value, early.value, last.value

    def get(self, type_name, *names):
        t = TYPES[type_name]
        out = (t * len(names))()
        status = getattr(self, "Get" + type_name)(self.vrs(*(self.b.vr[n] for n in names)), len(names), out,
                                                  len(names))
        return status, list(out)

    def set(self, type_name, **values):
        t = TYPES[type_name]
        vals = (t * len(values))(*values.values())
        return getattr(self, "Set" + type_name)(self.vrs(*(self.b.vr[n] for n in values)), len(values), vals,
                                                len(values))

    def serialized(self):
        """The serialized bytes of the current state (None where the state cannot be saved)."""
        s = P()
        if self.GetFMUState(ctypes.byref(s)) != OK:
            return None
        n = SZ()
        assert self.SerializedFMUStateSize(s, ctypes.byref(n)) == OK
        buf = ctypes.create_string_buffer(n.value)
        assert self.SerializeFMUState(s, buf, n.value) == OK
        self.FreeFMUState(ctypes.byref(s))
        return buf.raw

    def fmi_state(self):
        """The FMI state, from the serialized state's header; None if it cannot be saved."""
        raw = self.serialized()
        if raw is None:
            return None
        return STATE_BITS[int.from_bytes(raw[10:12], "little")]
