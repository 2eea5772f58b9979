//! The calls of the FMI 3.0 driver: for each function, its arguments drawn from the input,
//! the call through the real export, and what the arguments let the driver expect. The
//! sequence and its judging are the parent module's.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use super::*;

impl Sequence3<'_> {
    /// Value references of `kind` (valid), or unknown, or of another type.
    fn vrs(&mut self, kind: Kind, settable: bool) -> (Vec<u32>, bool) {
        let pool: Vec<&'static Variable> = variables::variables()
            .iter()
            .filter(|v| v.kind == kind && (!settable || self.settable(v)))
            .collect();
        let n = self.input.below(4);
        let mut valid = true;
        let mut out = Vec::new();
        for _ in 0..n {
            match self.input.below(12) {
                0 => {
                    out.push(9999);
                    valid = false;
                }
                1 => {
                    let other = if kind == Kind::Real {
                        Kind::Enumeration
                    } else {
                        Kind::Real
                    };
                    let v = variables::variables()
                        .iter()
                        .find(|v| v.kind == other)
                        .expect("a variable");
                    out.push(v.value_reference);
                    valid = false;
                }
                _ if !pool.is_empty() => out.push(pool[self.input.below(pool.len())].value_reference),
                _ => {
                    out.push(9999);
                    valid = false;
                }
            }
        }
        (out, valid)
    }

    fn settable(&self, v: &Variable) -> bool {
        match self.state {
            State::Instantiated | State::InitializationMode => v.causality != Causality::Output,
            State::StepComplete | State::EventMode | State::ContinuousTimeMode => {
                v.causality == Causality::Input || v.variability == Variability::Tunable
            }
            _ => false,
        }
    }

    /// (nValueReferences, nValues, NULL arrays, valid) for a list of `n`: mostly right;
    /// sometimes `nValues` off, NULL arrays with counts, or huge counts where the call must
    /// be refused before any array is read (NULL arrays, mismatched counts, an illegal call).
    fn counts(&mut self, name: &str, n: usize) -> (usize, usize, bool, bool) {
        let illegal = !self.table.row(name).states.contains(&self.state);
        match self.input.below(24) {
            0 => (n + 1, n, false, false),
            1 => (HUGE_N, n, false, false),
            2 => (HUGE_N, HUGE_N, true, false),
            3 if n > 0 => (n, n, true, false),
            4 if illegal => (HUGE_N, HUGE_N, false, false),
            _ => (n, n, false, true),
        }
    }

    /// Calls `name` on `c` with arguments drawn from the input: what it returned, and what
    /// the arguments let the driver expect.
    pub(super) fn call(&mut self, name: &'static str, c: fmi3Instance) -> Outcome {
        let (status, expect, what) = self.call_with_arguments(name, c);
        Outcome::judged(status, expect, what)
    }

    /// The call of [`Self::call`]: its status, what to expect and its arguments in words.
    fn call_with_arguments(&mut self, name: &'static str, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        match name {
            "GetVersion" => {
                // SAFETY: no arguments.
                let v = unsafe { std::ffi::CStr::from_ptr(fmi3GetVersion()) };
                if v.to_bytes() != b"3.0" {
                    self.fail(format!("fmi3GetVersion is {v:?}"));
                }
                (None, Expect::Table, String::new())
            }
            "InstantiateCoSimulation" | "InstantiateModelExchange" | "InstantiateScheduledExecution" => {
                self.instance_free(name)
            }
            "EnterInitializationMode" => self.enter_initialization(c),
            "DoStep" => self.do_step(c),
            "GetFloat64" => self.get_float64(c),
            "SetFloat64" => self.set_float64(c),
            "GetInt64" | "GetInt32" | "GetBoolean" => self.get_typed(c, name),
            "SetInt64" => self.set_int64(c),
            "GetFMUState" | "SetFMUState" | "FreeFMUState" => self.fmu_state(c, name),
            "SerializedFMUStateSize" | "SerializeFMUState" | "DeserializeFMUState" => self.serialized(c, name),
            "SetDebugLogging" => self.debug_logging(c),
            "SetTime"
            | "SetContinuousStates"
            | "GetContinuousStateDerivatives"
            | "GetEventIndicators"
            | "GetContinuousStates"
            | "GetNominalsOfContinuousStates"
                if self.model_exchange =>
            {
                self.continuous(c, name)
            }
            "Reset" => {
                let s = fmi3Reset(c);
                if s == OK && c == self.inst {
                    self.time = None;
                    self.edge = self.drawn;
                    let on = self.logging_on;
                    logger::with(|l| l.enabled.iter_mut().for_each(|e| *e = on));
                }
                (Some(s), Expect::Table, String::new())
            }
            _ => self.plain(c, name),
        }
    }

    /// Instantiation with random arguments: NULL unless they are valid (then freed again).
    fn instance_free(&mut self, name: &str) -> (Option<i32>, Expect, String) {
        let token = token();
        let t = if self.input.percent(50) {
            token.as_ptr()
        } else {
            c"x".as_ptr()
        };
        let n: *const c_char = if self.input.percent(80) {
            c"other".as_ptr()
        } else {
            std::ptr::null()
        };
        // SAFETY: valid or NULL strings, no callbacks.
        let p = unsafe {
            match name {
                "InstantiateCoSimulation" => fmi3InstantiateCoSimulation(
                    n,
                    t,
                    std::ptr::null(),
                    false,
                    false,
                    self.input.percent(50),
                    false,
                    std::ptr::null(),
                    0,
                    std::ptr::null_mut(),
                    None,
                    None,
                ),
                "InstantiateModelExchange" => {
                    fmi3InstantiateModelExchange(n, t, std::ptr::null(), false, false, std::ptr::null_mut(), None)
                }
                _ => fmi3InstantiateScheduledExecution(
                    n,
                    t,
                    std::ptr::null(),
                    false,
                    false,
                    std::ptr::null_mut(),
                    None,
                    None,
                    None,
                    None,
                ),
            }
        };
        if !p.is_null() {
            // SAFETY: the instance just made.
            unsafe { fmi3FreeInstance(p) };
        }
        (
            None,
            Expect::Table,
            format!("-> {}", if p.is_null() { "NULL" } else { "an instance" }),
        )
    }

    fn enter_initialization(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let start = if self.input.percent(90) {
            self.input.unit() * 10.0
        } else {
            self.input.pick(&SPECIAL_REALS)
        };
        let stop_defined = self.input.percent(50);
        let stop = if self.input.percent(80) {
            start + 1.0
        } else {
            start - 1.0
        };
        let tol_defined = self.input.percent(50);
        let valid = start.is_finite() && (!stop_defined || stop >= start);
        let s = fmi3EnterInitializationMode(c, tol_defined, 1e-6, start, stop_defined, stop);
        if s == OK {
            self.time = Some(start);
        }
        let expect = if valid { Expect::Table } else { Expect::Refused };
        (Some(s), expect, format!("start {start}, stop {stop_defined}:{stop}"))
    }

    fn do_step(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let now = self.time.unwrap_or(0.0);
        let (t, mut valid) = if self.input.percent(90) {
            (now, self.time.is_some())
        } else {
            (now + 1.0, false)
        };
        let h = match self.input.below(20) {
            0 => self.input.pick(&SPECIAL_REALS),
            1 => -1e-4,
            _ => self.input.log_uniform(1e-7, 1e-3),
        };
        // A step that leaves the time where it is (t + h == t) is no step.
        valid &= h.is_finite() && h > 0.0 && h < 1e-2 && t + h > t;
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
        let null_out = self.input.percent(3);
        let last_ptr: *mut f64 = if null_out { std::ptr::null_mut() } else { &mut last };
        valid &= !null_out;
        // SAFETY: any instance pointer; valid or NULL out-pointers.
        let s = unsafe { fmi3DoStep(c, t, h, false, &mut event, &mut terminate, &mut early, last_ptr) };
        if s == OK || s == DISCARD {
            if event || early || terminate != (s == DISCARD) {
                self.fail(format!("fmi3DoStep: eventHandlingNeeded {event}, earlyReturn {early}, terminateSimulation {terminate} with status {s}"));
            }
            self.time = Some(if s == OK { t + h } else { last });
            if s == OK && last != t + h {
                self.fail(format!("fmi3DoStep: lastSuccessfulTime {last}, expected {}", t + h));
            }
            if s == OK
                && c == self.inst
                && let Some(omega) = self.probe_omega()
                && omega.abs() > MAX_OMEGA
            {
                self.fail(format!(
                    "fmi3DoStep: fmi3OK with omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves (the step must end in fmi3Discard)"
                ));
            }
        }
        // With the time unknown (a deserialized state restored), the FMU judges the point.
        let expect = if !valid && self.time.is_none() && h.is_finite() && h > 0.0 && !null_out {
            Expect::Either
        } else if valid {
            Expect::Table
        } else {
            Expect::Refused
        };
        (Some(s), expect, format!("{t}, {h}"))
    }

    fn get_float64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let (mut vrs, mut valid) = self.vrs(Kind::Real, false);
        if self.input.percent(10) {
            vrs.push(variables::VR_TIME);
        }
        let (nvr, nv, null, right) = self.counts("GetFloat64", vrs.len());
        valid &= right;
        let mut out = vec![0.0f64; vrs.len() + 1];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), out.as_mut_ptr())
        };
        // SAFETY: arrays of at least min(nvr, nv) elements where the counts agree and the
        // call is legal; otherwise counts the FMU must refuse before it reads.
        let s = unsafe { fmi3GetFloat64(c, vp, nvr, op, nv) };
        if s == OK && out[..vrs.len()].iter().any(|v| !v.is_finite()) {
            self.fail(format!(
                "fmi3GetFloat64 returned a non-finite value with fmi3OK: {out:?}"
            ));
        }
        let expect = if valid { Expect::Table } else { Expect::Refused };
        (Some(s), expect, format!("{vrs:?}, n {nvr}/{nv}, null {null}"))
    }

    fn set_float64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        if let Some((vr, value)) = self.edge.real.take() {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi3SetFloat64(c, &vr, 1, &value, 1) };
            if s == OK && unusable_max_step(vr, value) {
                self.fail(format!(
                    "fmi3SetFloat64: a largest step of {value:e} s, which no solver can use, was accepted"
                ));
            }
            return (Some(s), Expect::Either, format!("edge: [{vr}] = [{value:e}]"));
        }
        let (vrs, valid) = self.vrs(Kind::Real, true);
        let mut special = false;
        let values: Vec<f64> = vrs
            .iter()
            .map(|vr| {
                let start = variables::by_value_reference(*vr).and_then(|v| v.start).unwrap_or(1.0);
                match self.input.below(10) {
                    0 => {
                        special = true;
                        self.input.pick(&SPECIAL_REALS)
                    }
                    1 => start * (0.5 + self.input.unit()),
                    _ => start,
                }
            })
            .collect();
        let (nvr, nv, null, right) = self.counts("SetFloat64", vrs.len());
        let (vp, xp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_float64.
        let s = unsafe { fmi3SetFloat64(c, vp, nvr, xp, nv) };
        let nan = values.iter().any(|v| !v.is_finite());
        let _ = special;
        // Even start values are the model's to judge (the shaft-angle mode refuses a changed
        // speed, and earlier changes make a start value a change).
        let expect = if !valid || !right || nan {
            Expect::Refused
        } else {
            Expect::Either
        };
        (
            Some(s),
            expect,
            format!("{vrs:?} = {values:?}, n {nvr}/{nv}, null {null}"),
        )
    }

    fn get_typed(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let kind = match name {
            "GetInt64" => Kind::Enumeration,
            "GetInt32" => Kind::Integer,
            _ => Kind::Boolean,
        };
        let (vrs, valid) = self.vrs(kind, false);
        let n = vrs.len();
        // SAFETY: arrays of their counts (8 bytes per value is enough for every type).
        let s = unsafe {
            let mut out = vec![0i64; n + 1];
            match name {
                "GetInt64" => fmi3GetInt64(c, vrs.as_ptr(), n, out.as_mut_ptr(), n),
                "GetInt32" => fmi3GetInt32(c, vrs.as_ptr(), n, out.as_mut_ptr().cast(), n),
                _ => fmi3GetBoolean(c, vrs.as_ptr(), n, out.as_mut_ptr().cast(), n),
            }
        };
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("{vrs:?}"),
        )
    }

    fn set_int64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        if let Some((vr, value)) = self.edge.integer.take() {
            let value = i64::from(value);
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi3SetInt64(c, &vr, 1, &value, 1) };
            return (Some(s), Expect::Either, format!("edge: [{vr}] = [{value}]"));
        }
        let (vrs, valid) = self.vrs(Kind::Enumeration, true);
        let values: Vec<i64> = vrs.iter().map(|_| self.input.pick(&[1, 1, 2, 0, 3, 1 << 40])).collect();
        // SAFETY: arrays of their counts.
        let s = unsafe { fmi3SetInt64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), vrs.len()) };
        let expect = if !valid || values.iter().any(|v| !(1..=2).contains(v)) {
            Expect::Refused
        } else {
            Expect::Either
        };
        (Some(s), expect, format!("{vrs:?} = {values:?}"))
    }

    fn fmu_state(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let pick = if self.held.is_empty() {
            None
        } else {
            Some(self.input.below(self.held.len()))
        };
        match name {
            "GetFMUState" => {
                let mut slot: fmi3FMUState = match pick {
                    Some(k) if self.input.percent(30) => self.held[k].ptr,
                    _ => std::ptr::null_mut(),
                };
                let fresh = slot.is_null();
                // SAFETY: a valid out-pointer holding NULL or a held state.
                let s = unsafe { fmi3GetFMUState(c, &mut slot) };
                if s == OK {
                    let h = Held {
                        ptr: slot,
                        saved_in: self.state,
                        time: self.time,
                    };
                    match pick.filter(|_| !fresh) {
                        Some(k) => self.held[k] = h,
                        None => self.held.push(h),
                    }
                }
                (Some(s), Expect::Table, format!("reuse {}", !fresh))
            }
            "SetFMUState" => {
                // A state saved in Error cannot be restored (the table's choice, cited there).
                let (ptr, valid) = match pick {
                    Some(k) if self.input.percent(85) => (self.held[k].ptr, self.held[k].saved_in != State::Error),
                    _ => (&self.blobs as *const _ as fmi3FMUState, false),
                };
                // SAFETY: any pointer (checked by the registry).
                let s = unsafe { fmi3SetFMUState(c, ptr) };
                self.restored = self.held.iter().find(|h| h.ptr == ptr).map(|h| (h.saved_in, h.time));
                (
                    Some(s),
                    if valid { Expect::Table } else { Expect::Refused },
                    String::new(),
                )
            }
            _ => {
                let (mut slot, k, valid) = match pick {
                    Some(k) if self.input.percent(80) => (self.held[k].ptr, Some(k), true),
                    _ if self.input.percent(50) => (std::ptr::null_mut(), None, true),
                    _ => (&self.stale as *const _ as fmi3FMUState, None, false),
                };
                // SAFETY: a valid out-pointer.
                let s = unsafe { fmi3FreeFMUState(c, &mut slot) };
                if s == OK
                    && let Some(k) = k
                {
                    self.held.remove(k);
                }
                (
                    Some(s),
                    if valid { Expect::Table } else { Expect::Refused },
                    String::new(),
                )
            }
        }
    }

    fn serialized(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        if name == "DeserializeFMUState" {
            let mut blob = if self.blobs.is_empty() {
                vec![0u8; 40]
            } else {
                self.blobs[self.input.below(self.blobs.len())].clone()
            };
            let mutated = self.input.percent(30) && !blob.is_empty();
            if mutated {
                let at = self.input.below(blob.len());
                blob[at] ^= 1 << self.input.below(8);
            }
            let valid = !mutated && !self.blobs.is_empty() && header_state(&blob) != Some(State::Error);
            let mut slot: fmi3FMUState = std::ptr::null_mut();
            // SAFETY: `blob.len()` readable bytes, a valid out-pointer.
            let s = unsafe { fmi3DeserializeFMUState(c, blob.as_ptr(), blob.len(), &mut slot) };
            if s == OK {
                let saved_in = header_state(&blob).unwrap_or(State::Error);
                self.held.push(Held {
                    ptr: slot,
                    saved_in,
                    time: None,
                });
            }
            return (
                Some(s),
                if valid { Expect::Table } else { Expect::Refused },
                format!("mutated {mutated}"),
            );
        }
        let ptr = self.held[self.input.below(self.held.len())].ptr;
        let mut size = 0usize;
        if name == "SerializedFMUStateSize" {
            // SAFETY: a held state, a valid out-pointer.
            return (
                Some(unsafe { fmi3SerializedFMUStateSize(c, ptr, &mut size) }),
                Expect::Table,
                String::new(),
            );
        }
        // SAFETY: as above (a probe: the size is needed to serialize).
        unsafe { fmi3SerializedFMUStateSize(self.inst, ptr, &mut size) };
        let wrong = self.input.percent(10);
        let mut buf = vec![0u8; size + 1];
        // SAFETY: `size + 1` writable bytes.
        let s = unsafe { fmi3SerializeFMUState(c, ptr, buf.as_mut_ptr(), size + usize::from(wrong)) };
        if s == OK && self.blobs.len() < 4 {
            buf.truncate(size);
            self.blobs.push(buf);
        }
        (
            Some(s),
            if wrong { Expect::Refused } else { Expect::Table },
            format!("size off {wrong}"),
        )
    }

    fn debug_logging(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let cats = logger::categories();
        let on = self.input.percent(50);
        let mut names: Vec<CString> = Vec::new();
        let mut valid = true;
        for _ in 0..self.input.below(3) {
            if self.input.percent(10) {
                names.push(CString::new("noSuchCategory").expect("no NUL"));
                valid = false;
            } else {
                names.push(CString::new(cats[self.input.below(cats.len())].clone()).expect("no NUL"));
            }
        }
        let ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `ptrs.len()` valid strings.
        let s = unsafe { fmi3SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr()) };
        if s == OK && c == self.inst {
            logger::with(|l| {
                let chosen: Vec<&str> = names.iter().map(|n| n.to_str().unwrap_or("")).collect();
                for (k, cat) in l.categories.clone().iter().enumerate() {
                    if chosen.is_empty() || chosen.contains(&cat.as_str()) {
                        l.enabled[k] = on;
                    } else if on {
                        l.enabled[k] = false;
                    }
                }
            });
        }
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("{on} {names:?}"),
        )
    }

    /// Model Exchange's continuous part with the model's lengths (sometimes a wrong one, a
    /// NULL array or a non-finite value: refused).
    fn continuous(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let n = if name == "GetEventIndicators" {
            INDICATORS
        } else {
            STATES
        };
        let (len, right) = match self.input.below(12) {
            0 => (n - 1, false),
            1 => (n + 1, false),
            _ => (n, true),
        };
        let null = self.input.percent(4);
        let mut buf = vec![0.0f64; n + 1];
        if name == "SetContinuousStates" {
            // The states the instance has (read where that is legal, so the probe changes
            // nothing), moved a little, or made non-finite.
            if !matches!(self.state, State::Instantiated | State::Fatal) {
                // SAFETY: a read of the states into a buffer one longer.
                let _ = unsafe { fmi3GetContinuousStates(self.inst, buf.as_mut_ptr(), STATES) };
                self.report.probe_calls += 1;
            }
            let runaway = self.edge.runaway && self.input.percent(30);
            let k = if runaway {
                wormgear::dof::DOF + 6
            } else {
                self.input.below(STATES)
            };
            buf[k] = if self.input.percent(8) {
                f64::NAN
            } else if (runaway || self.input.percent(5)) && !matches!(self.state, State::Instantiated | State::Fatal) {
                // Far beyond the state's scale (FMI 2.0's driver says why).
                let mut nominals = [0.0; STATES];
                self.report.probe_calls += 1;
                // SAFETY: a pure read of the nominals into STATES values.
                let _ = unsafe { fmi3GetNominalsOfContinuousStates(self.inst, nominals.as_mut_ptr(), STATES) };
                nominals[k] * 1e6
            } else {
                buf[k] * (1.0 + 1e-3 * self.input.unit())
            };
        }
        let finite = buf[..n].iter().all(|v| v.is_finite());
        let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
        let t = if self.input.percent(5) {
            f64::INFINITY
        } else {
            self.time.unwrap_or(0.0) + 1e-7 * self.input.unit()
        };
        // SAFETY: arrays of at least `len` elements (n + 1), or NULL with a length to refuse.
        let s = unsafe {
            match name {
                "SetTime" => fmi3SetTime(c, t),
                "SetContinuousStates" => fmi3SetContinuousStates(c, p, len),
                "GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, p, len),
                "GetEventIndicators" => fmi3GetEventIndicators(c, p, len),
                "GetContinuousStates" => fmi3GetContinuousStates(c, p, len),
                _ => fmi3GetNominalsOfContinuousStates(c, p, len),
            }
        };
        if s == OK && name.starts_with("Get") && buf[..n].iter().any(|v| !v.is_finite()) {
            self.fail(format!("fmi3{name} returned a non-finite value with fmi3OK"));
        }
        let valid = if name == "SetTime" {
            t.is_finite()
        } else {
            right && !null && finite
        };
        if name == "SetTime" && s == OK {
            self.time = Some(t);
        }
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("n {len}, null {null}"),
        )
    }

    /// A function whose outcome the table alone decides (with empty lists, zero counts and
    /// NULL optional outputs): the life cycle, the types without variables, and everything
    /// not provided.
    fn plain(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let none: *const u32 = std::ptr::null();
        let mut d = [0.0f64; 2];
        let mut z = [0usize; 2];
        let mut b = [false; 6];
        let mut u = [0u64; 2];
        let mut i = [0i32; 2];
        let dp = d.as_mut_ptr();
        let zp = z.as_mut_ptr();
        let bp = b.as_mut_ptr();
        let up = u.as_mut_ptr();
        let ip = i.as_mut_ptr();
        // SAFETY: empty lists with NULL arrays, valid out-pointers of at least two elements.
        let s = unsafe {
            match name {
                "ExitInitializationMode" => fmi3ExitInitializationMode(c),
                "EnterEventMode" => fmi3EnterEventMode(c),
                "Terminate" => fmi3Terminate(c),
                "GetFloat32" => fmi3GetFloat32(c, none, 0, dp.cast(), 0),
                "GetInt8" => fmi3GetInt8(c, none, 0, dp.cast(), 0),
                "GetUInt8" => fmi3GetUInt8(c, none, 0, dp.cast(), 0),
                "GetInt16" => fmi3GetInt16(c, none, 0, dp.cast(), 0),
                "GetUInt16" => fmi3GetUInt16(c, none, 0, dp.cast(), 0),
                "GetUInt32" => fmi3GetUInt32(c, none, 0, dp.cast(), 0),
                "GetUInt64" => fmi3GetUInt64(c, none, 0, up, 0),
                "GetString" => fmi3GetString(c, none, 0, dp.cast(), 0),
                "GetBinary" => fmi3GetBinary(c, none, 0, zp, dp.cast(), 0),
                "GetClock" => fmi3GetClock(c, none, 0, bp),
                "SetFloat32" => fmi3SetFloat32(c, none, 0, dp.cast(), 0),
                "SetInt8" => fmi3SetInt8(c, none, 0, dp.cast(), 0),
                "SetUInt8" => fmi3SetUInt8(c, none, 0, dp.cast(), 0),
                "SetInt16" => fmi3SetInt16(c, none, 0, dp.cast(), 0),
                "SetUInt16" => fmi3SetUInt16(c, none, 0, dp.cast(), 0),
                "SetInt32" => fmi3SetInt32(c, none, 0, ip, 0),
                "SetUInt32" => fmi3SetUInt32(c, none, 0, dp.cast(), 0),
                "SetUInt64" => fmi3SetUInt64(c, none, 0, up, 0),
                "SetBoolean" => fmi3SetBoolean(c, none, 0, bp, 0),
                "SetString" => fmi3SetString(c, none, 0, dp.cast(), 0),
                "SetBinary" => fmi3SetBinary(c, none, 0, zp, dp.cast(), 0),
                "SetClock" => fmi3SetClock(c, none, 0, bp),
                "GetNumberOfVariableDependencies" => fmi3GetNumberOfVariableDependencies(c, 1, zp),
                "GetVariableDependencies" => fmi3GetVariableDependencies(c, 1, zp, up.cast(), zp, ip, 0),
                "GetDirectionalDerivative" => fmi3GetDirectionalDerivative(c, none, 0, none, 0, dp, 0, dp, 0),
                "GetAdjointDerivative" => fmi3GetAdjointDerivative(c, none, 0, none, 0, dp, 0, dp, 0),
                "EnterConfigurationMode" => fmi3EnterConfigurationMode(c),
                "ExitConfigurationMode" => fmi3ExitConfigurationMode(c),
                "GetIntervalDecimal" => fmi3GetIntervalDecimal(c, none, 0, dp, ip),
                "GetIntervalFraction" => fmi3GetIntervalFraction(c, none, 0, up, up, ip),
                "GetShiftDecimal" => fmi3GetShiftDecimal(c, none, 0, dp),
                "GetShiftFraction" => fmi3GetShiftFraction(c, none, 0, up, up),
                "SetIntervalDecimal" => fmi3SetIntervalDecimal(c, none, 0, dp),
                "SetIntervalFraction" => fmi3SetIntervalFraction(c, none, 0, up, up),
                "SetShiftDecimal" => fmi3SetShiftDecimal(c, none, 0, dp),
                "SetShiftFraction" => fmi3SetShiftFraction(c, none, 0, up, up),
                "EvaluateDiscreteStates" => fmi3EvaluateDiscreteStates(c),
                "UpdateDiscreteStates" => {
                    fmi3UpdateDiscreteStates(c, bp, bp.add(1), bp.add(2), bp.add(3), bp.add(4), dp)
                }
                "EnterContinuousTimeMode" => fmi3EnterContinuousTimeMode(c),
                "CompletedIntegratorStep" => fmi3CompletedIntegratorStep(c, true, bp, bp.add(1)),
                "SetTime" => fmi3SetTime(c, 0.0),
                "SetContinuousStates" => fmi3SetContinuousStates(c, dp, 0),
                "GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, dp, 0),
                "GetEventIndicators" => fmi3GetEventIndicators(c, dp, 0),
                "GetContinuousStates" => fmi3GetContinuousStates(c, dp, 0),
                "GetNominalsOfContinuousStates" => fmi3GetNominalsOfContinuousStates(c, dp, 0),
                "GetNumberOfEventIndicators" => fmi3GetNumberOfEventIndicators(c, zp),
                "GetNumberOfContinuousStates" => fmi3GetNumberOfContinuousStates(c, zp),
                "EnterStepMode" => fmi3EnterStepMode(c),
                "GetOutputDerivatives" => fmi3GetOutputDerivatives(c, none, 0, ip, dp, 0),
                "ActivateModelPartition" => fmi3ActivateModelPartition(c, 0, 0.0),
                other => panic!("no call for fmi3{other}"),
            }
        };
        if name == "CompletedIntegratorStep" && s == OK && c == self.inst {
            self.check_terminate(b[1]);
        }
        (Some(s), Expect::Table, String::new())
    }

    /// After fmi3CompletedIntegratorStep: a point the model cannot resolve (a worm speed that
    /// ran away, issue 29) must end the simulation.
    fn check_terminate(&mut self, terminate: bool) {
        if !terminate
            && let Some(omega) = self.probe_omega()
            && omega.abs() > MAX_OMEGA
        {
            self.fail(format!(
                "fmi3CompletedIntegratorStep: terminateSimulation false at omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves"
            ));
        }
    }

    /// The mesh frequency output, read as a pure call (`None`: refused).
    fn probe_omega(&mut self) -> Option<f64> {
        let vr = variables::variables()
            .iter()
            .find(|v| v.name == "omega")?
            .value_reference;
        let mut v = f64::NAN;
        self.report.probe_calls += 1;
        // SAFETY: one value reference and one writable value.
        (unsafe { fmi3GetFloat64(self.inst, &vr, 1, &mut v, 1) } == OK).then_some(v)
    }
}
