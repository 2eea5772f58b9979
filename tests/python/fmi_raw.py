"""The FMI 2.0 functions of a binary, called through ctypes with no importer in between, so that
tests see exactly the statuses and state transitions the FMU produces."""

import ctypes
import xml.etree.ElementTree as ET
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED = 0, 1, 2, 3

# The FMI states as this FMU's serialized states record them (fmi/src/saved_state.rs, the header's
# "fmi state" field): one bit each.
STATE_BITS = {
    1 << 0: "Instantiated",
    1 << 1: "InitializationMode",
    1 << 2: "StepComplete",
    1 << 3: "StepInProgress",
    1 << 4: "StepFailed",
    1 << 5: "StepCanceled",
    1 << 6: "Terminated",
    1 << 7: "Error",
    1 << 8: "Fatal",
}

LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOC = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", ctypes.c_void_p)]


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]
_calloc = ALLOC(lambda n, s: _libc.calloc(n, s))
_free = FREE(lambda p: _libc.free(p))

P = ctypes.c_void_p
U32P = ctypes.POINTER(ctypes.c_uint)
D = ctypes.c_double
I = ctypes.c_int
SZ = ctypes.c_size_t

SIGNATURES = {
    "fmi2Instantiate": ([ctypes.c_char_p, I, ctypes.c_char_p, ctypes.c_char_p, ctypes.POINTER(Callbacks), I, I], P),
    "fmi2FreeInstance": ([P], None),
    "fmi2SetDebugLogging": ([P, I, SZ, ctypes.POINTER(ctypes.c_char_p)], I),
    "fmi2SetupExperiment": ([P, I, D, D, I, D], I),
    "fmi2EnterInitializationMode": ([P], I),
    "fmi2ExitInitializationMode": ([P], I),
    "fmi2Terminate": ([P], I),
    "fmi2Reset": ([P], I),
    "fmi2GetReal": ([P, U32P, SZ, ctypes.POINTER(D)], I),
    "fmi2GetInteger": ([P, U32P, SZ, ctypes.POINTER(I)], I),
    "fmi2GetBoolean": ([P, U32P, SZ, ctypes.POINTER(I)], I),
    "fmi2GetString": ([P, U32P, SZ, ctypes.POINTER(ctypes.c_char_p)], I),
    "fmi2SetReal": ([P, U32P, SZ, ctypes.POINTER(D)], I),
    "fmi2SetInteger": ([P, U32P, SZ, ctypes.POINTER(I)], I),
    "fmi2SetBoolean": ([P, U32P, SZ, ctypes.POINTER(I)], I),
    "fmi2SetString": ([P, U32P, SZ, ctypes.POINTER(ctypes.c_char_p)], I),
    "fmi2GetFMUstate": ([P, ctypes.POINTER(P)], I),
    "fmi2SetFMUstate": ([P, P], I),
    "fmi2FreeFMUstate": ([P, ctypes.POINTER(P)], I),
    "fmi2SerializedFMUstateSize": ([P, P, ctypes.POINTER(SZ)], I),
    "fmi2SerializeFMUstate": ([P, P, ctypes.c_char_p, SZ], I),
    "fmi2DeSerializeFMUstate": ([P, ctypes.c_char_p, SZ, ctypes.POINTER(P)], I),
    "fmi2GetDirectionalDerivative": ([P, U32P, SZ, U32P, SZ, ctypes.POINTER(D), ctypes.POINTER(D)], I),
    "fmi2SetRealInputDerivatives": ([P, U32P, SZ, ctypes.POINTER(I), ctypes.POINTER(D)], I),
    "fmi2GetRealOutputDerivatives": ([P, U32P, SZ, ctypes.POINTER(I), ctypes.POINTER(D)], I),
    "fmi2DoStep": ([P, D, D, I], I),
    "fmi2CancelStep": ([P], I),
    "fmi2GetStatus": ([P, I, ctypes.POINTER(I)], I),
    "fmi2GetRealStatus": ([P, I, ctypes.POINTER(D)], I),
    "fmi2GetIntegerStatus": ([P, I, ctypes.POINTER(I)], I),
    "fmi2GetBooleanStatus": ([P, I, ctypes.POINTER(I)], I),
    "fmi2GetStringStatus": ([P, I, ctypes.POINTER(ctypes.c_char_p)], I),
}


class EventInfo(ctypes.Structure):
    _fields_ = [("newDiscreteStatesNeeded", I), ("terminateSimulation", I), ("nominalsOfContinuousStatesChanged", I),
                ("valuesOfContinuousStatesChanged", I), ("nextEventTimeDefined", I), ("nextEventTime", D)]


# Model Exchange's ten functions (fmi2FunctionTypes.h).
ME_SIGNATURES = {
    "fmi2EnterEventMode": ([P], I),
    "fmi2NewDiscreteStates": ([P, ctypes.POINTER(EventInfo)], I),
    "fmi2EnterContinuousTimeMode": ([P], I),
    "fmi2CompletedIntegratorStep": ([P, I, ctypes.POINTER(I), ctypes.POINTER(I)], I),
    "fmi2SetTime": ([P, D], I),
    "fmi2SetContinuousStates": ([P, ctypes.POINTER(D), SZ], I),
    "fmi2GetDerivatives": ([P, ctypes.POINTER(D), SZ], I),
    "fmi2GetEventIndicators": ([P, ctypes.POINTER(D), SZ], I),
    "fmi2GetContinuousStates": ([P, ctypes.POINTER(D), SZ], I),
    "fmi2GetNominalsOfContinuousStates": ([P, ctypes.POINTER(D), SZ], I),
}

# Model Exchange's states, on the bits fmi/src/state_machine.rs gives them.
STATE_BITS.update({1 << 9: "EventMode", 1 << 10: "ContinuousTimeMode"})


class Binary:
    """A loaded WormGear binary and its model description (GUID, value references)."""

    def __init__(self, so: Path, model_description: Path):
        self.lib = ctypes.CDLL(str(so))
        for name, (args, res) in {**SIGNATURES, **ME_SIGNATURES}.items():
            f = getattr(self.lib, name)
            f.argtypes, f.restype = args, res
        root = ET.parse(model_description).getroot()
        self.guid = root.get("guid").encode()
        self.vr = {v.get("name"): int(v.get("valueReference")) for v in root.iter("ScalarVariable")}

    def instance(self, logging_on=False, model_exchange=False):
        return Instance(self, logging_on, model_exchange)


class Instance:
    def __init__(self, binary: Binary, logging_on=False, model_exchange=False):
        self.b = binary
        self.lib = binary.lib
        self.messages = []

        def log(env, name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = LOGGER(log)
        self._callbacks = Callbacks(self._logger, _calloc, _free, STEP_FINISHED(), None)
        self.c = self.lib.fmi2Instantiate(b"raw", 0 if model_exchange else 1, binary.guid, b"",
                                          ctypes.byref(self._callbacks), 0, 1 if logging_on else 0)
        assert self.c, self.messages

    def __getattr__(self, name):
        """`inst.DoStep(t, h, 1)` calls fmi2DoStep(c, t, h, 1)."""
        f = getattr(self.lib, "fmi2" + name)
        return lambda *args: f(self.c, *args)

    def free(self):
        if self.c:
            self.lib.fmi2FreeInstance(self.c)
            self.c = None

    @staticmethod
    def vrs(*values):
        return (ctypes.c_uint * len(values))(*values)

    def set_real(self, name, value):
        return self.SetReal(self.vrs(self.b.vr[name]), 1, (D * 1)(value))

    def get_real(self, name):
        out = (D * 1)()
        status = self.GetReal(self.vrs(self.b.vr[name]), 1, out)
        return status, out[0]

    def initialize(self, start=0.0, tolerance=None):
        assert self.SetupExperiment(0 if tolerance is None else 1, tolerance or 0.0, start, 0, 0.0) == OK
        assert self.EnterInitializationMode() == OK
        assert self.ExitInitializationMode() == OK

    def save(self):
        """A new FMU state (its pointer)."""
        s = P()
        assert self.GetFMUstate(ctypes.byref(s)) == OK, self.messages[-1:]
        return s

    def serialized(self):
        """The serialized bytes of the current state (None where the state cannot be saved)."""
        s = P()
        if self.GetFMUstate(ctypes.byref(s)) != OK:
            return None
        n = SZ()
        assert self.SerializedFMUstateSize(s, ctypes.byref(n)) == OK
        buf = ctypes.create_string_buffer(n.value)
        assert self.SerializeFMUstate(s, buf, n.value) == OK
        self.FreeFMUstate(ctypes.byref(s))
        return buf.raw

    def fmi_state(self):
        """The FMI state, from the serialized state's header (bytes 10-11); None if it cannot be
        saved (Fatal)."""
        raw = self.serialized()
        if raw is None:
            return None
        return STATE_BITS[int.from_bytes(raw[10:12], "little")]

    @staticmethod
    def payload(raw):
        """A serialized state without its FMI state field and checksum: the model's values."""
        return raw[:10] + raw[12:-8]
