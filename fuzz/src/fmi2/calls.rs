//! The calls of the FMI 2.0 driver: for each function, its arguments drawn from the input
//! (valid ones on the happy path; else NULLs, wrong counts, special values, stale or garbage
//! pointers, mutated blobs), the call through the real export, and what the driver makes of
//! it ([`Outcome`]). The sequence and its judging are the parent module's.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use super::*;

impl Sequence<'_> {
    /// A component for the call: this instance, or (rarely) NULL, a freed or a foreign one.
    fn component(&mut self, foreign: &u64) -> (fmi2Component, bool) {
        if !self.input.percent(4) {
            return (self.c, true);
        }
        let stale = STALE_COMPONENTS.with(|s| s.borrow().iter().copied().find(|&p| p != self.c as usize));
        match self.input.below(3) {
            0 => (std::ptr::null_mut(), false),
            1 if stale.is_some() => (stale.unwrap_or(0) as fmi2Component, false),
            _ => (std::ptr::from_ref(foreign) as fmi2Component, false),
        }
    }

    /// How many elements, and whether to pass NULL arrays: mostly small and valid; sometimes
    /// NULL with n > 0; a huge n with short arrays only where the call is illegal (it must be
    /// refused before any array is read) and with NULL arrays anywhere.
    fn count(&mut self, name: &str, typical: usize) -> (usize, bool) {
        let illegal = !self.table.row(name).states.contains(&self.state);
        if self.sane {
            return (1 + self.input.below(typical), false);
        }
        match self.input.below(20) {
            0 => (0, self.input.percent(50)),
            1 => (1 + self.input.below(4), true),
            2 => (HUGE_N, true),
            3 if illegal => (HUGE_N, false),
            _ => (1 + self.input.below(typical), false),
        }
    }

    fn real_vr(&mut self, pool: &[&'static Variable]) -> (c_uint, bool) {
        match if self.sane { 9 } else { self.input.below(10) } {
            0 => (self.input.u32(), false),
            1 => (self.input.pick(&self.integers).value_reference, false),
            _ if pool.is_empty() => (self.input.u32(), false),
            _ => (self.input.pick(pool).value_reference, true),
        }
    }

    fn real_value(&mut self, v: Option<&Variable>) -> f64 {
        let start = v.and_then(|v| v.start).unwrap_or(1.0);
        let scale = if start == 0.0 { 1.0 } else { start };
        let edges = v.map_or(&[][..], |v| edge_values(&v.name));
        match if self.sane {
            2 + self.input.below(5)
        } else {
            self.input.below(11)
        } {
            0 | 1 => start,
            6 | 10 if !edges.is_empty() => self.input.pick(edges),
            2..=6 => scale * (1.0 + (self.input.unit() - 0.5)),
            7 => scale * self.input.log_uniform(1e-3, 1e3),
            8 => -scale,
            _ => self.input.pick(&SPECIAL_REALS),
        }
    }

    pub(super) fn call(&mut self, name: &'static str) -> Outcome {
        if name == "GetTypesPlatform" || name == "GetVersion" {
            return self.call_on(name, std::ptr::null_mut());
        }
        let foreign = 0u64;
        let (c, on_instance) = self.component(&foreign);
        let mut out = self.call_on(name, c);
        out.on_instance = on_instance;
        if !on_instance {
            out.what = format!(
                "{} on a {} component",
                out.what,
                if c.is_null() { "NULL" } else { "freed or foreign" }
            );
            if out.status.is_some_and(|s| s != ERROR) {
                out.problem = Some("a call on a component that is not a live instance was not refused".into());
            }
        }
        out
    }

    fn call_on(&mut self, name: &'static str, c: fmi2Component) -> Outcome {
        match name {
            "GetTypesPlatform" | "GetVersion" => {
                let (p, want) = if name == "GetVersion" {
                    (fmi2GetVersion(), "2.0")
                } else {
                    (fmi2GetTypesPlatform(), "default")
                };
                // SAFETY: both return static NUL-terminated strings.
                let got = unsafe { CStr::from_ptr(p) }.to_str().unwrap_or("");
                let mut o = Outcome::new(OK, true, format!("{name}() = {got:?}"));
                o.status = None;
                o.on_instance = false;
                if got != want {
                    o.problem = Some(format!("expected {want:?}"));
                }
                o
            }
            "SetDebugLogging" => self.set_debug_logging(c),
            "SetupExperiment" => self.setup_experiment(c),
            "EnterInitializationMode" | "ExitInitializationMode" | "Terminate" | "Reset" | "CancelStep" => {
                let s = match name {
                    "EnterInitializationMode" => fmi2EnterInitializationMode(c),
                    "ExitInitializationMode" => fmi2ExitInitializationMode(c),
                    "Terminate" => fmi2Terminate(c),
                    "Reset" => fmi2Reset(c),
                    _ => fmi2CancelStep(c),
                };
                if s == OK && c == self.c {
                    match name {
                        "ExitInitializationMode" => self.time = self.start_time,
                        "Reset" => {
                            self.start_time = Some(0.0);
                            self.time = Some(0.0);
                            self.edge = self.drawn;
                            // As after fmi2Instantiate: debug logging as loggingOn said.
                            let on = self.logging_on;
                            logger::with(|l| l.enabled.iter_mut().for_each(|e| *e = on));
                        }
                        _ => {}
                    }
                }
                Outcome::new(s, true, format!("{name}()"))
            }
            "GetReal" => self.get_real(c),
            "GetInteger" | "GetBoolean" => self.get_integer_or_boolean(c, name),
            "GetString" | "SetString" => self.strings(c, name),
            "SetReal" => self.set_real(c),
            "SetInteger" | "SetBoolean" => self.set_integer_or_boolean(c, name),
            "GetFMUstate" => self.get_fmu_state(c),
            "SetFMUstate" => self.set_fmu_state(c),
            "FreeFMUstate" => self.free_fmu_state(c),
            "SerializedFMUstateSize" | "SerializeFMUstate" => self.serialize(c, name),
            "DeSerializeFMUstate" => self.deserialize(c),
            "GetDirectionalDerivative" | "SetRealInputDerivatives" | "GetRealOutputDerivatives" => {
                self.derivatives(c, name)
            }
            "DoStep" => self.do_step(c),
            "EnterEventMode" | "EnterContinuousTimeMode" => {
                let s = if name == "EnterEventMode" {
                    fmi2EnterEventMode(c)
                } else {
                    fmi2EnterContinuousTimeMode(c)
                };
                Outcome::new(s, true, format!("{name}()"))
            }
            "NewDiscreteStates" | "CompletedIntegratorStep" => self.event_call(c, name),
            "SetTime"
            | "SetContinuousStates"
            | "GetDerivatives"
            | "GetEventIndicators"
            | "GetContinuousStates"
            | "GetNominalsOfContinuousStates" => self.continuous(c, name),
            _ => self.status_getter(c, name),
        }
    }

    /// fmi2NewDiscreteStates and fmi2CompletedIntegratorStep, with their out-pointers (NULL,
    /// sometimes: refused).
    fn event_call(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let null = !self.sane && self.input.percent(8);
        // Not a boolean: an output left unwritten shows.
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: f64::NAN,
        };
        let mut flags: [fmi2Boolean; 2] = [7, 7];
        let s = if name == "NewDiscreteStates" {
            let p = if null { std::ptr::null_mut() } else { &mut info };
            // SAFETY: a writable event info, or NULL.
            unsafe { fmi2NewDiscreteStates(c, p) }
        } else {
            let p = if null { std::ptr::null_mut() } else { flags.as_mut_ptr() };
            let q = if null { std::ptr::null_mut() } else { p.wrapping_add(1) };
            let no_set_prior = c_int::from(self.input.percent(50));
            // SAFETY: two writable booleans, or NULL.
            unsafe { fmi2CompletedIntegratorStep(c, no_set_prior, p, q) }
        };
        let mut out = Outcome::new(s, !null, format!("{name}(null {null})"));
        if s == OK && !null {
            let booleans = if name == "NewDiscreteStates" {
                vec![
                    info.newDiscreteStatesNeeded,
                    info.terminateSimulation,
                    info.nominalsOfContinuousStatesChanged,
                    info.valuesOfContinuousStatesChanged,
                    info.nextEventTimeDefined,
                ]
            } else {
                flags.to_vec()
            };
            if booleans.iter().any(|&b| b != 0 && b != 1) {
                out.problem = Some(format!(
                    "fmi2OK with booleans {booleans:?} that are neither fmi2True nor fmi2False"
                ));
            } else if name == "NewDiscreteStates" && info.nextEventTimeDefined == 1 && !info.nextEventTime.is_finite() {
                out.problem = Some(format!("nextEventTime {} is not finite", info.nextEventTime));
            } else if name == "CompletedIntegratorStep" && c == self.c && flags[1] == 0 {
                // A point the model cannot resolve (a worm speed that ran away, issue 29)
                // must end the simulation.
                if let Some(omega) = self.probe_real("omega")
                    && omega.abs() > MAX_OMEGA
                {
                    out.problem = Some(format!(
                        "terminateSimulation false at omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves"
                    ));
                }
            }
        }
        out
    }

    /// One real variable of this instance by name, read as a pure call (`None`: refused).
    fn probe_real(&mut self, name: &str) -> Option<f64> {
        let vr = self.reals.iter().find(|v| v.name == name)?.value_reference;
        let mut v = f64::NAN;
        self.report.probe_calls += 1;
        // SAFETY: one value reference and one writable value.
        (unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) } == OK).then_some(v)
    }

    /// Model Exchange's continuous part with the model's lengths (sometimes a wrong one, a
    /// NULL array or a non-finite value: refused). The states are only moved a little, so
    /// that the derivatives stay finite and the table's status is expected.
    fn continuous(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let n = if name == "GetEventIndicators" {
            INDICATORS
        } else {
            STATES
        };
        let (len, right) = match if self.sane { 9 } else { self.input.below(12) } {
            0 => (n - 1, false),
            1 => (n + 1, false),
            2 if !self.table.row(name).states.contains(&self.state) => (HUGE_N, false),
            _ => (n, true),
        };
        let null = !self.sane && self.input.percent(4);
        let mut buf = vec![0.0f64; n + 1];
        if name == "SetContinuousStates" {
            self.states_to_set(&mut buf);
        }
        let finite = buf[..n].iter().all(|v| v.is_finite());
        let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
        let t = if !self.sane && self.input.percent(5) {
            self.input.pick(&SPECIAL_REALS[..3])
        } else {
            self.time.unwrap_or(0.0) + 1e-7 * self.input.unit()
        };
        // SAFETY: arrays of at least `len` elements (n + 1), or NULL, or a huge length on a
        // call that must be refused before it reads anything.
        let s = unsafe {
            match name {
                "SetTime" => fmi2SetTime(c, t),
                "SetContinuousStates" => fmi2SetContinuousStates(c, p, len),
                "GetDerivatives" => fmi2GetDerivatives(c, p, len),
                "GetEventIndicators" => fmi2GetEventIndicators(c, p, len),
                "GetContinuousStates" => fmi2GetContinuousStates(c, p, len),
                _ => fmi2GetNominalsOfContinuousStates(c, p, len),
            }
        };
        let valid = if name == "SetTime" {
            t.is_finite()
        } else {
            right && !null && finite
        };
        if name == "SetTime" && s == OK && c == self.c {
            self.time = Some(t);
        }
        let what = if name == "SetTime" {
            format!("{name}({t:e})")
        } else {
            format!("{name}(n {len}, null {null})")
        };
        let mut out = Outcome::new(s, valid, what);
        if s == OK && name.starts_with("Get") && buf[..n].iter().any(|v| !v.is_finite()) {
            out.problem = Some("a non-finite value with fmi2OK".into());
        }
        out
    }

    /// The states fmi2SetContinuousStates sets: the instance's own, one moved a little, made
    /// non-finite, or set far beyond its scale (a runaway in shaft-angle mode).
    fn states_to_set(&mut self, buf: &mut [f64]) {
        if self.table.row("GetContinuousStates").states.contains(&self.state) {
            self.report.probe_calls += 1;
            // SAFETY: a read of the states into a buffer one longer (a pure call).
            let _ = unsafe { fmi2GetContinuousStates(self.c, buf.as_mut_ptr(), STATES) };
        }
        let runaway = self.edge.runaway && self.input.percent(30);
        let k = if runaway { DOF + 6 } else { self.input.below(STATES) };
        buf[k] = if !self.sane && self.input.percent(8) {
            self.input.pick(&SPECIAL_REALS[..3])
        } else if (runaway || self.input.percent(5))
            && self
                .table
                .row("GetNominalsOfContinuousStates")
                .states
                .contains(&self.state)
        {
            // Far beyond the state's scale: in shaft-angle mode the worm's rotation rate
            // (state 14) makes a runaway speed, which must end the simulation.
            let mut nominals = [0.0; STATES];
            self.report.probe_calls += 1;
            // SAFETY: a pure read of the nominals into STATES values, in a state where it
            // is allowed.
            let _ = unsafe { fmi2GetNominalsOfContinuousStates(self.c, nominals.as_mut_ptr(), STATES) };
            nominals[k] * 1e6
        } else {
            buf[k] * (1.0 + 1e-3 * self.input.unit())
        };
    }

    fn set_debug_logging(&mut self, c: fmi2Component) -> Outcome {
        let on = self.input.percent(60);
        let known = logger::categories();
        let mut names: Vec<CString> = Vec::new();
        let mut nulls = false;
        let mut valid = true;
        let (n, null_array) = self.count("SetDebugLogging", 3);
        let n_real = if n == HUGE_N { 1 } else { n };
        for _ in 0..n_real {
            match self.input.below(12) {
                0 => {
                    names.push(CString::new("logNothingLikeThis").expect("no NUL"));
                    valid = false;
                }
                1 => {
                    nulls = true;
                    valid = false;
                    names.push(CString::default());
                }
                _ => names.push(CString::new(known[self.input.below(known.len())].as_str()).expect("no NUL")),
            }
        }
        let mut ptrs: Vec<*const c_char> = names.iter().map(|s| s.as_ptr()).collect();
        if nulls {
            for (p, s) in ptrs.iter_mut().zip(&names) {
                if s.as_bytes().is_empty() {
                    *p = std::ptr::null();
                }
            }
        }
        let arr = if null_array { std::ptr::null() } else { ptrs.as_ptr() };
        valid &= !null_array || n == 0;
        valid &= n != HUGE_N;
        // SAFETY: `arr` is NULL or holds n pointers (NULL or strings), except for the huge n,
        // made only where the call is refused before the array is read.
        let s = unsafe { fmi2SetDebugLogging(c, c_int::from(on), n, arr) };
        if s == OK && c == self.c {
            let listed: Vec<usize> = names
                .iter()
                .filter_map(|s| s.to_str().ok())
                .filter_map(|s| known.iter().position(|k| k == s))
                .collect();
            logger::with(|l| {
                if n == 0 {
                    l.enabled.iter_mut().for_each(|e| *e = on);
                } else {
                    if on {
                        l.enabled.iter_mut().for_each(|e| *e = false);
                    }
                    for i in &listed {
                        l.enabled[*i] = on;
                    }
                }
            });
        }
        let shown: Vec<&str> = names.iter().map(|s| s.to_str().unwrap_or("?")).collect();
        Outcome::new(
            s,
            valid,
            format!(
                "SetDebugLogging({on}, n {n}{}, {shown:?})",
                if null_array { " NULL" } else { "" }
            ),
        )
    }

    fn setup_experiment(&mut self, c: fmi2Component) -> Outcome {
        let tol_defined = self.input.percent(50);
        let tol = if self.sane || self.input.percent(60) {
            self.input.log_uniform(1e-12, 1e-3)
        } else {
            self.input
                .pick(&[0.0, -1e-6, f64::NAN, f64::INFINITY, 5e-324, 1e-15, 1.0, 0.5, 1e-14])
        };
        let start = match if self.sane { 0 } else { self.input.below(10) } {
            0..=6 => 0.0,
            7 | 8 => self.input.log_uniform(1e-3, 1e4),
            _ => self.input.pick(&[f64::NAN, f64::INFINITY, -1.0, 1e17, 5e-324, -0.0]),
        };
        let stop_defined = !self.sane && self.input.percent(30);
        let stop = self.input.pick(&[start + 1.0, start - 1.0, f64::NAN, start]);
        let valid = (!tol_defined || (1e-12..=1e-3).contains(&tol))
            && (start == 0.0 || (1e-3..=1e4).contains(&start))
            && (!stop_defined || stop == start + 1.0);
        let s = fmi2SetupExperiment(c, c_int::from(tol_defined), tol, start, c_int::from(stop_defined), stop);
        if s == OK && c == self.c {
            self.start_time = Some(start);
            self.time = Some(start);
        }
        Outcome::new(
            s,
            valid,
            format!("SetupExperiment(tol {tol_defined} {tol:e}, start {start:e}, stop {stop_defined} {stop:e})"),
        )
    }

    fn get_real(&mut self, c: fmi2Component) -> Outcome {
        let (n, null) = self.count("GetReal", 8);
        let mut valid = !null && n != HUGE_N;
        let reals = self.reals.clone();
        let vrs: Vec<c_uint> = (0..n.min(64))
            .map(|_| {
                let (vr, ok) = self.real_vr(&reals);
                valid &= ok;
                vr
            })
            .collect();
        let mut values = vec![f64::NAN; vrs.len().max(1)];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), values.as_mut_ptr())
        };
        // SAFETY: arrays of n elements, or NULL, or a huge n only where it is refused unread.
        let s = unsafe { fmi2GetReal(c, vp, n, op) };
        let mut o = Outcome::new(
            s,
            valid,
            format!("GetReal(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        );
        if s == OK
            && let Some(i) = values.iter().take(n.min(vrs.len())).position(|v| !v.is_finite())
        {
            o.problem = Some(format!("vr {} = {} with fmi2OK", vrs[i], values[i]));
        }
        o
    }

    fn get_integer_or_boolean(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 4);
        let pool = if name == "GetInteger" {
            self.integers.clone()
        } else {
            self.booleans.clone()
        };
        let mut valid = !null && n != HUGE_N && !pool.is_empty();
        let vrs: Vec<c_uint> = (0..n.min(64))
            .map(|_| {
                if pool.is_empty() || self.input.percent(10) {
                    valid = false;
                    self.input.u32()
                } else {
                    self.input.pick(&pool).value_reference
                }
            })
            .collect();
        let mut values = vec![i32::MIN; vrs.len().max(1)];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), values.as_mut_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe {
            if name == "GetInteger" {
                fmi2GetInteger(c, vp, n, op)
            } else {
                fmi2GetBoolean(c, vp, n, op)
            }
        };
        let mut o = Outcome::new(
            s,
            valid,
            format!("{name}(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        );
        if s == OK && name == "GetBoolean" && values.iter().take(n.min(vrs.len())).any(|b| *b != 0 && *b != 1) {
            o.problem = Some(format!("a boolean other than fmi2True/fmi2False: {values:?}"));
        }
        o
    }

    fn strings(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8)).map(|_| self.input.below(200) as c_uint).collect();
        let text = c"text";
        let mut values: Vec<*const c_char> = vec![text.as_ptr(); vrs.len().max(1)];
        let vp = if null { std::ptr::null() } else { vrs.as_ptr() };
        let op = if null {
            std::ptr::null_mut()
        } else {
            values.as_mut_ptr()
        };
        // SAFETY: as in get_real; the strings set are static.
        let s = unsafe {
            if name == "GetString" {
                fmi2GetString(c, vp, n, op)
            } else {
                fmi2SetString(c, vp, n, op)
            }
        };
        // This FMU has no string variables: only n = 0 is valid.
        Outcome::new(
            s,
            n == 0,
            format!("{name}(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        )
    }

    fn settable_reals(&self) -> Vec<&'static Variable> {
        let running = self.state == State::StepComplete;
        self.reals
            .iter()
            .copied()
            .filter(|v| match v.causality {
                Causality::Input => true,
                Causality::Parameter => !running || v.variability == Variability::Tunable,
                _ => false,
            })
            .collect()
    }

    fn set_real(&mut self, c: fmi2Component) -> Outcome {
        if self.sane
            && let Some((vr, value)) = self.edge.real.take()
        {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi2SetReal(c, &vr, 1, &value) };
            let mut out = Outcome::new(s, false, format!("SetReal(edge: {vr}={value:e})"));
            if s == OK && unusable_max_step(vr, value) {
                out.problem = Some("a largest step no solver can use was accepted".into());
            }
            return out;
        }
        let (n, null) = self.count("SetReal", 3);
        let pool = self.settable_reals();
        let vrs: Vec<c_uint> = (0..n.min(64)).map(|_| self.real_vr(&pool).0).collect();
        let values: Vec<f64> = vrs
            .iter()
            .map(|vr| {
                let v = variables::find(Kind::Real, *vr);
                self.real_value(v)
            })
            .collect();
        let (vp, valp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe { fmi2SetReal(c, vp, n, valp) };
        let shown: Vec<String> = vrs.iter().zip(&values).map(|(r, v)| format!("{r}={v:e}")).collect();
        // Whether a value is usable depends on the others: only n = 0 is known valid.
        Outcome::new(
            s,
            n == 0 && !null,
            format!("SetReal(n {n}{}, {shown:?})", if null { " NULL" } else { "" }),
        )
    }

    fn set_integer_or_boolean(&mut self, c: fmi2Component, name: &str) -> Outcome {
        if self.sane
            && name == "SetInteger"
            && let Some((vr, value)) = self.edge.integer.take()
        {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi2SetInteger(c, &vr, 1, &value) };
            return Outcome::new(s, false, format!("SetInteger(edge: {vr}={value})"));
        }
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8))
            .map(|_| match self.input.below(10) {
                0..=3 => variables::VR_FORMULATION,
                4..=6 => variables::VR_EXCITATION,
                _ => self.input.u32(),
            })
            .collect();
        let values: Vec<c_int> = vrs
            .iter()
            .map(|_| self.input.pick(&[1, 2, 1, 0, -1, 3, i32::MAX]))
            .collect();
        let (vp, valp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe {
            if name == "SetInteger" {
                fmi2SetInteger(c, vp, n, valp)
            } else {
                fmi2SetBoolean(c, vp, n, valp)
            }
        };
        Outcome::new(
            s,
            n == 0 && !null,
            format!("{name}(n {n}{}, {vrs:?} = {values:?})", if null { " NULL" } else { "" }),
        )
    }

    fn garbage_state(&mut self) -> fmi2FMUstate {
        let p = match self.input.below(3) {
            0 => self.freed_states.first().copied().unwrap_or(8),
            1 => std::ptr::from_ref(&self.held) as usize,
            _ => 0x10 + (self.input.u32() as usize & !7),
        };
        let live = self.held.iter().any(|h| h.ptr as usize == p) || self.probe as usize == p;
        (if live { 8 } else { p }) as fmi2FMUstate
    }

    fn get_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let choice = self.input.below(10);
        let overwrite = (choice == 6 || choice == 7 || self.held.len() >= MAX_HELD) && !self.held.is_empty();
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = if overwrite {
            self.held[k].ptr
        } else {
            std::ptr::null_mut()
        };
        let (arg, valid, what): (*mut fmi2FMUstate, bool, &str) = match choice {
            8 => (std::ptr::null_mut(), false, "NULL"),
            9 => {
                slot = self.garbage_state();
                (&mut slot, false, "*garbage")
            }
            _ => (&mut slot, true, if overwrite { "overwrite" } else { "new" }),
        };
        // SAFETY: `arg` is NULL or points to `slot`, which is NULL, held, or refused unread.
        let s = unsafe { fmi2GetFMUstate(c, arg) };
        let mut o = Outcome::new(s, valid, format!("GetFMUstate({what}) = {slot:p}"));
        if s == OK && c == self.c && valid {
            let h = Held {
                ptr: slot,
                saved_in: self.state,
                time: self.time,
                start_time: self.start_time,
                clean: true,
            };
            if overwrite {
                if slot != self.held[k].ptr {
                    o.problem = Some("overwriting a state moved it".into());
                }
                self.held[k] = h;
            } else {
                self.freed_states.retain(|p| *p != slot as usize);
                self.held.push(h);
            }
        }
        o
    }

    fn set_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let restorable: Vec<Held> = self
            .held
            .iter()
            .copied()
            .filter(|h| h.clean && h.saved_in != State::Error)
            .collect();
        let (ptr, held) = if self.sane && !restorable.is_empty() {
            let h = restorable[self.input.below(restorable.len())];
            (h.ptr, Some(h))
        } else if !self.held.is_empty() && self.input.percent(75) {
            let h = self.held[self.input.below(self.held.len())];
            (h.ptr, Some(h))
        } else if self.input.percent(30) {
            (std::ptr::null_mut(), None)
        } else {
            (self.garbage_state(), None)
        };
        let restorable = held.is_some_and(|h| h.clean && h.saved_in != State::Error);
        // SAFETY: NULL, a held state, or a pointer the registry refuses unread.
        let s = unsafe { fmi2SetFMUstate(c, ptr) };
        let shown = held.map_or("not a state".into(), |h| format!("{:?} at {:p}", h.saved_in, h.ptr));
        let mut o = Outcome::new(s, restorable, format!("SetFMUstate({shown})"));
        if (s == OK || s == WARNING) && held.is_some_and(|h| h.saved_in == State::Error) {
            o.problem = Some("a state saved in Error was restored".into());
        }
        if (s == OK || s == WARNING) && c == self.c {
            o.restored = held.map(|h| h.saved_in);
            self.time = held.and_then(|h| h.time);
            self.start_time = held.and_then(|h| h.start_time);
        }
        o
    }

    /// The instance time, from fmi2LastSuccessfulTime where it may be asked (Co-Simulation:
    /// Model Exchange has no status getters, and its time is the importer's).
    pub(super) fn sync_time(&mut self) {
        let mut t = f64::NAN;
        if !self.model_exchange && matches!(self.state, State::StepComplete | State::StepFailed | State::Terminated) {
            self.report.probe_calls += 1;
            // SAFETY: a writable double.
            let s = unsafe { fmi2GetRealStatus(self.c, 2, &mut t) };
            if s == OK {
                self.time = Some(t);
            }
        }
    }

    fn free_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let choice = self.input.below(10);
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = std::ptr::null_mut();
        let (arg, valid, what): (*mut fmi2FMUstate, bool, &str) = match choice {
            0..=5 if !self.held.is_empty() => {
                slot = self.held[k].ptr;
                (&mut slot, true, "held")
            }
            6 => (std::ptr::null_mut(), false, "NULL"),
            7 => {
                slot = self.garbage_state();
                (&mut slot, false, "*garbage")
            }
            _ => (&mut slot, true, "*NULL"),
        };
        let freeing = slot;
        // SAFETY: NULL, or a pointer to a slot that is NULL, held, or refused unread.
        let s = unsafe { fmi2FreeFMUstate(c, arg) };
        let mut o = Outcome::new(s, valid, format!("FreeFMUstate({what})"));
        if s == OK && c == self.c && what == "held" {
            if !slot.is_null() {
                o.problem = Some("fmi2FreeFMUstate did not set *FMUstate to NULL".into());
            }
            self.held.remove(k);
            self.freed_states.push(freeing as usize);
        }
        o
    }

    fn serialize(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let held = (!self.held.is_empty() && (self.sane || self.input.percent(85)))
            .then(|| self.held[self.input.below(self.held.len())]);
        let ptr = held.map_or_else(|| self.garbage_state(), |h| h.ptr);
        let mut size = 0usize;
        if name == "SerializedFMUstateSize" {
            let null = self.input.percent(10);
            let arg: *mut usize = if null { std::ptr::null_mut() } else { &mut size };
            // SAFETY: a held state or one the registry refuses; `arg` NULL or writable.
            let s = unsafe { fmi2SerializedFMUstateSize(c, ptr, arg) };
            let mut o = Outcome::new(
                s,
                held.is_some() && !null,
                format!("SerializedFMUstateSize(held {})", held.is_some()),
            );
            if s == OK && !(20..1 << 24).contains(&size) {
                o.problem = Some(format!("implausible size {size}"));
            }
            return o;
        }
        let mut exact = 0usize;
        if held.is_some() {
            self.report.probe_calls += 1;
            // SAFETY: a held state and a writable size_t.
            unsafe { fmi2SerializedFMUstateSize(self.c, ptr, &mut exact) };
        }
        let (size, null) = match if self.sane { 9 } else { self.input.below(10) } {
            0 => (exact.saturating_sub(1), false),
            1 => (exact + 1, false),
            2 => (exact.max(1), true),
            _ => (exact, false),
        };
        let mut buf = vec![0u8; size.max(1)];
        let out = if null {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr().cast::<c_char>()
        };
        // SAFETY: `out` is NULL or has `size` writable bytes.
        let s = unsafe { fmi2SerializeFMUstate(c, ptr, out, size) };
        let valid = held.is_some() && !null && size == exact && exact > 0;
        let mut o = Outcome::new(
            s,
            valid,
            format!("SerializeFMUstate(held {}, size {size} of {exact})", held.is_some()),
        );
        if s == OK && valid {
            buf.truncate(size);
            let body = buf.len() - 8;
            if buf[..8] != *b"WRMGEAR\0" || checksum(&buf[..body]).to_le_bytes() != buf[body..] {
                o.problem = Some("the serialized state has a bad magic or checksum".into());
            } else if header_state(&buf) != held.map(|h| h.saved_in) {
                o.problem = Some(format!(
                    "serialized FMI state {:?}, saved in {:?}",
                    header_state(&buf),
                    held.map(|h| h.saved_in)
                ));
            }
            if self.blobs.len() >= 4 {
                self.blobs.remove(0);
            }
            self.blobs.push(buf);
        }
        o
    }

    /// Mutates a serialized state as the input says; returns what was done.
    fn mutate(&mut self, bytes: &mut Vec<u8>) -> &'static str {
        match self.input.below(20) {
            0..=8 => "none",
            9..=15 if bytes.len() > 28 => {
                for _ in 0..1 + self.input.below(4) {
                    let i = 20 + self.input.below(bytes.len() - 28);
                    bytes[i] ^= 1 << self.input.below(8);
                }
                if self.input.percent(80) {
                    let body = bytes.len() - 8;
                    let sum = checksum(&bytes[..body]).to_le_bytes();
                    bytes[body..].copy_from_slice(&sum);
                    "bytes flipped, checksum recomputed"
                } else {
                    "bytes flipped"
                }
            }
            16 if !bytes.is_empty() => {
                bytes.truncate(self.input.below(bytes.len()));
                "truncated"
            }
            17 => {
                bytes.extend_from_slice(&[0; 9]);
                "extended"
            }
            18 if bytes.len() > 12 => {
                let bit: u16 = 1 << self.input.below(10);
                bytes[10..12].copy_from_slice(&bit.to_le_bytes());
                let body = bytes.len() - 8;
                let sum = checksum(&bytes[..body]).to_le_bytes();
                bytes[body..].copy_from_slice(&sum);
                "FMI state field changed, checksum recomputed"
            }
            _ => {
                bytes.iter_mut().for_each(|b| *b = self.input.byte());
                "random"
            }
        }
    }

    fn deserialize(&mut self, c: fmi2Component) -> Outcome {
        let mut bytes = if self.blobs.is_empty() {
            (0..self.input.below(64)).map(|_| self.input.byte()).collect()
        } else {
            self.blobs[self.input.below(self.blobs.len())].clone()
        };
        let mutation = self.mutate(&mut bytes);
        let from_blob = !self.blobs.is_empty();
        let null = self.input.percent(5);
        let overwrite = !self.held.is_empty() && (self.input.percent(20) || self.held.len() >= MAX_HELD);
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = if overwrite {
            self.held[k].ptr
        } else {
            std::ptr::null_mut()
        };
        let data = if null {
            std::ptr::null()
        } else {
            bytes.as_ptr().cast::<c_char>()
        };
        // SAFETY: `data` is NULL or has bytes.len() readable bytes; `slot` is NULL or held.
        let s = unsafe { fmi2DeSerializeFMUstate(c, data, bytes.len(), &mut slot) };
        let valid = from_blob && mutation == "none" && !null && header_state(&bytes) != Some(State::Error);
        let o = Outcome::new(
            s,
            valid,
            format!(
                "DeSerializeFMUstate({} bytes, mutation {mutation}{}) = {slot:p}",
                bytes.len(),
                if null { ", NULL" } else { "" }
            ),
        );
        if s == OK && c == self.c {
            let h = Held {
                ptr: slot,
                saved_in: header_state(&bytes).unwrap_or(State::Error),
                time: None,
                start_time: None,
                clean: mutation == "none",
            };
            if overwrite {
                self.held[k] = h;
            } else {
                self.freed_states.retain(|p| *p != slot as usize);
                self.held.push(h);
            }
        }
        o
    }

    fn derivatives(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8)).map(|_| self.input.below(120) as c_uint).collect();
        let orders: Vec<c_int> = vrs.iter().map(|_| 1).collect();
        let mut values = vec![0.0; vrs.len().max(1)];
        let vp = if null { std::ptr::null() } else { vrs.as_ptr() };
        let s = match name {
            "GetDirectionalDerivative" => {
                fmi2GetDirectionalDerivative(c, vp, n, vp, n, values.as_ptr(), values.as_mut_ptr())
            }
            "SetRealInputDerivatives" => fmi2SetRealInputDerivatives(c, vp, n, orders.as_ptr(), values.as_ptr()),
            _ => fmi2GetRealOutputDerivatives(c, vp, n, orders.as_ptr(), values.as_mut_ptr()),
        };
        Outcome::new(s, true, format!("{name}(n {n})"))
    }

    fn do_step(&mut self, c: fmi2Component) -> Outcome {
        let now = self.time;
        let exact = now.is_some() && (self.sane || self.input.percent(85));
        let t = match (exact, now) {
            (true, Some(t)) => t,
            (_, known) => {
                let base = known.unwrap_or(0.0);
                self.input
                    .pick(&[base + 1e-3, base - 1e-3, f64::NAN, base * (1.0 + 1e-15), 0.0, 1e17])
            }
        };
        let h = match if self.sane {
            self.input.below(87)
        } else {
            self.input.below(100)
        } {
            0..=74 => self.input.log_uniform(1e-7, 2e-3),
            75..=84 => self.input.log_uniform(2e-3, 5e-2),
            85..=86 => self.input.log_uniform(5e-2, 0.5),
            _ => self.input.pick(&[
                0.0,
                -1e-5,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e300,
                5e-324,
                1e-300,
            ]),
        };
        let no_set_prior = self.input.percent(50);
        let periods = if h.is_finite() && h > 0.0 {
            h * self.fastest_frequency() / std::f64::consts::TAU
        } else {
            0.0
        };
        let s = fmi2DoStep(c, t, h, c_int::from(no_set_prior));
        // Valid: from the instance time, a step the time grid can represent.
        let valid = exact && (1e-7..=0.5).contains(&h) && (t + h) - t >= 0.5 * h;
        if c == self.c && s == OK {
            self.time = Some(t + h);
        }
        let mut o = Outcome::new(s, valid, format!("DoStep({t:e}, {h:e})"));
        o.periods = periods.min(1e12);
        o
    }

    /// The faster of the mesh frequency z1·speed and the natural frequency ω_n (rad/s), from
    /// the parameters as they will be for the next step (ω_n as docs/model.md defines it:
    /// natural_frequency, or sqrt(Km / M1) when that is 0); 0 if they cannot be read.
    fn fastest_frequency(&mut self) -> f64 {
        let names = [
            "worm_threads",
            "worm_speed",
            "natural_frequency",
            "mesh_stiffness",
            "worm_mass",
        ];
        let vrs: Vec<c_uint> = names
            .iter()
            .filter_map(|n| self.reals.iter().find(|v| v.name == *n).map(|v| v.value_reference))
            .collect();
        let mut v = [0.0; 5];
        if vrs.len() != 5 || self.state != State::StepComplete {
            return 0.0;
        }
        self.report.probe_calls += 1;
        // SAFETY: arrays of five elements.
        if unsafe { fmi2GetReal(self.c, vrs.as_ptr(), 5, v.as_mut_ptr()) } != OK {
            return 0.0;
        }
        let omega_n = if v[2] > 0.0 { v[2] } else { (v[3] / v[4]).sqrt() };
        (v[0] * v[1]).abs().max(omega_n)
    }

    fn status_getter(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let kind = if self.input.percent(90) {
            self.input.below(4) as c_int
        } else {
            self.input.pick(&[-1, 4, 1000])
        };
        let null = self.input.percent(8);
        let mut status_value: c_int = -7;
        let mut real = f64::NAN;
        let mut text: *const c_char = std::ptr::null();
        // SAFETY: each output is NULL or a writable value of the getter's type.
        let s = unsafe {
            match name {
                "GetStatus" => fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value }),
                "GetRealStatus" => fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut real }),
                "GetIntegerStatus" => {
                    fmi2GetIntegerStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value })
                }
                "GetBooleanStatus" => {
                    fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value })
                }
                _ => fmi2GetStringStatus(c, kind, if null { std::ptr::null_mut() } else { &mut text }),
            }
        };
        let mut o = Outcome::new(
            s,
            (0..4).contains(&kind) && !null,
            format!("{name}(kind {kind}{})", if null { ", NULL" } else { "" }),
        );
        o.kind = kind;
        if s == OK {
            match name {
                "GetRealStatus" if !real.is_finite() => o.problem = Some(format!("last successful time {real}")),
                "GetRealStatus" => {
                    if self.state == State::StepComplete
                        && let Some(t) = self.time
                        && (real - t).abs() > 1e-9 * t.abs().max(1.0)
                    {
                        o.problem = Some(format!("last successful time {real}, the instance time is {t}"));
                    }
                    if c == self.c {
                        self.time = Some(real);
                    }
                }
                "GetBooleanStatus" if status_value != 0 && status_value != 1 => {
                    o.problem = Some(format!("a boolean of {status_value}"));
                }
                "GetStatus" if !(0..=4).contains(&status_value) => {
                    o.problem = Some(format!("a status of {status_value}"));
                }
                _ => {}
            }
        }
        o
    }
}
