"""What the FMI 2.0 and FMI 3.0 state-table tests share: reading a table of
tests/data/*_state_table.toml, and calling every function of it in one state."""

from fmi_raw import DISCARD, ERROR, OK


def load(name, saved_in):
    """tests/data/<name>: function -> (the states it may be called in, its status there with
    valid arguments, the state after it; None: unchanged). `after = "saved"` is `saved_in`, the
    state the tests' saved FMU state was taken in."""
    import tomllib

    from conftest import ROOT

    raw = tomllib.loads((ROOT / "tests" / "data" / name).read_text())
    codes = {"OK": OK, "Discard": DISCARD, "Error": ERROR}
    table = {}
    for function, row in raw["functions"].items():
        states = row["states"]
        states = set(raw["sets"][states] if isinstance(states, str) else states)
        after = {"unchanged": None, "saved": saved_in}.get(row["after"], row["after"])
        table[function] = (states, codes[row["status"]], after)
    return table


def failures_in(state, table, reach, call, prefix):
    """Every function of `table` on a new instance in `state` (`reach(state)`), called with
    valid arguments (`call(instance, name)`): the status and the state after it against the
    table; an illegal call is refused as such, and every refusal says why under the function's
    own name. Returns what failed, one line each."""
    failures = []
    for name, (allowed, status, after) in table.items():
        i = reach(state)
        got = call(i, name)
        if state in allowed:
            want, want_state = status, after or state
        else:
            want, want_state = ERROR, ("Fatal" if state == "Fatal" else "Error")
        got_state = i.fmi_state() or "Fatal"
        last = i.messages[-1][2] if i.messages else ""
        if (got, got_state) != (want, want_state):
            failures.append(f"{name} in {state}: status {got}, now {got_state}; expected {want}, {want_state} ({last})")
        elif got == ERROR and state != "Fatal":
            if not last.startswith(prefix + name + ": "):
                failures.append(f"{name} in {state}: the refusal is logged as {last!r}")
            if ("illegal call sequence" in last) != (state not in allowed):
                failures.append(f"{name} in {state}: refused for the wrong reason: {last!r}")
        i.free()
    return failures


def owned(raw, deserialize):
    """For `reach`'s `own`: `raw` deserialized by the instance itself through its
    `deserialize` function (fmi2DeSerializeFMUstate or fmi3DeserializeFMUState)."""
    import ctypes

    def make(i):
        s = ctypes.c_void_p()
        assert getattr(i, deserialize)(raw, len(raw), ctypes.byref(s)) == OK, i.messages[-1:]
        return s
    return make


def reach(i, state, path, fatal_function, own=None):
    """Takes the new instance `i` to `state`: `path[state](i)` makes the calls that get there
    (asserting their statuses; none for a state not in `path`), and Fatal is `path["Fatal"]`
    with a panic injected into `fatal_function` (its last call). Checks the state it got to,
    read back from a serialized state's header. `own(i)`, called first (in Instantiated),
    makes the FMU state the calls under test use, as `i.own_state`: a state is used only by
    the instance that saved it, so each instance deserializes its own copy."""
    import os

    if own is not None:
        i.own_state = own(i)
    if state == "Fatal":
        os.environ["FFI_FAULT_INJECT"] = fatal_function
        try:
            path["Fatal"](i)
        finally:
            del os.environ["FFI_FAULT_INJECT"]
    elif state in path:
        path[state](i)
    observed = i.fmi_state()
    assert observed == (None if state == "Fatal" else state), (state, observed, i.messages[-2:])
    return i


def returns(want, *statuses):
    """Asserts that every call returned `want` (so that a path reads as a list of calls)."""
    assert all(s == want for s in statuses), (want, statuses)


def ok(*statuses):
    returns(OK, *statuses)
