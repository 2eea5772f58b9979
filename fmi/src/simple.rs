//! Small FMUs of real variables on the generic layer: a model declares its variables in one
//! table and gives its derivatives and outputs as pure functions; [`Simple`] implements
//! [`FmuModel`] for it (values by value reference with the causality and variability
//! rules, all-or-nothing setters, fixed-step RK4 over each communication step, the state
//! as bytes, and Model Exchange over the same derivatives) and [`model_description`] writes
//! its modelDescription.xml from the same table. The drivetrain's Motor and Load FMUs are
//! built this way.
//!
//! Model Exchange: every state is a variable of the table, and each state's derivative is a
//! local variable that names it in `derivative_of`; the states are in the order of their
//! derivatives in the table. Time events come from [`RealModel::next_time_event`]. A small
//! model has no event indicators: a kink of its right-hand side is left to the importer's
//! error control (say so in the model's docs).

use crate::description::{DefaultExperiment, Kind, ModelDescription, ScalarVariable, Unit};
use crate::model::{EventUpdate, FmuModel, SavedIn, StepLog, StepOutcome};

pub use crate::description::{Causality, Variability};

/// One Real variable. Its value reference is its index in the table.
#[derive(Clone, Copy, Debug)]
pub struct RealVar {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// SI unit as spelled in the unit definitions (`None`: dimensionless).
    pub unit: Option<&'static str>,
    /// Start value (parameters and inputs; ignored for outputs).
    pub start: f64,
    pub description: &'static str,
    /// Outputs: the inputs they depend on directly (ModelStructure's `dependencies`).
    pub depends_on: &'static [&'static str],
    /// A state's derivative: the state variable's name (Model Exchange).
    pub derivative_of: Option<&'static str>,
}

impl RealVar {
    /// A variable with a unit: a parameter is fixed, an input or output continuous, and it
    /// depends on no input (set `depends_on` with struct update syntax where it does).
    pub const fn new(
        name: &'static str,
        causality: Causality,
        unit: &'static str,
        start: f64,
        description: &'static str,
    ) -> RealVar {
        RealVar {
            name,
            causality,
            variability: match causality {
                Causality::Parameter => Variability::Fixed,
                _ => Variability::Continuous,
            },
            unit: Some(unit),
            start,
            description,
            depends_on: &[],
            derivative_of: None,
        }
    }

    /// The derivative of the state variable `state`: a continuous local.
    pub const fn derivative(
        name: &'static str,
        state: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> RealVar {
        RealVar {
            derivative_of: Some(state),
            ..RealVar::new(name, Causality::Local, unit, 0.0, description)
        }
    }
}

/// The unit definitions a small FMU may use (the base-unit exponents of each; a model
/// description lists the ones its variables use).
pub const UNITS: &[Unit] = &[
    unit("s", &[("s", 1)]),
    unit("rad/s", &[("s", -1), ("rad", 1)]),
    unit("rad", &[("rad", 1)]),
    unit("N.m", &[("kg", 1), ("m", 2), ("s", -2)]),
    unit("N.m.s/rad", &[("kg", 1), ("m", 2), ("s", -1), ("rad", -1)]),
    unit("N.m.s2/rad2", &[("kg", 1), ("m", 2), ("rad", -2)]),
    unit("N.m/rad", &[("kg", 1), ("m", 2), ("s", -2), ("rad", -1)]),
    unit("kg.m2", &[("kg", 1), ("m", 2)]),
    unit("V", &[("kg", 1), ("m", 2), ("s", -3), ("A", -1)]),
    unit("A", &[("A", 1)]),
    unit("A/s", &[("s", -1), ("A", 1)]),
    unit("rad/s2", &[("s", -2), ("rad", 1)]),
    unit("Ohm", &[("kg", 1), ("m", 2), ("s", -3), ("A", -2)]),
    unit("H", &[("kg", 1), ("m", 2), ("s", -2), ("A", -2)]),
    unit("V.s/rad", &[("kg", 1), ("m", 2), ("s", -2), ("A", -1), ("rad", -1)]),
    unit("V.s/rad2", &[("kg", 1), ("m", 2), ("s", -2), ("A", -1), ("rad", -2)]),
    unit("V/(rad/s)", &[("kg", 1), ("m", 2), ("s", -2), ("A", -1), ("rad", -1)]),
    unit("W", &[("kg", 1), ("m", 2), ("s", -3)]),
    unit("J", &[("kg", 1), ("m", 2), ("s", -2)]),
];

const fn unit(name: &'static str, base: &'static [(&'static str, i32)]) -> Unit {
    Unit {
        name,
        base,
        display: None,
    }
}

/// What a small FMU's model provides. Values are addressed by table index (`v[K]`).
pub trait RealModel: Clone + Send + 'static {
    /// modelName and modelIdentifier.
    const NAME: &'static str;
    const DESCRIPTION: &'static str;
    const VARIABLES: &'static [RealVar];
    /// Number of continuous states.
    const STATES: usize;
    const STATE_MAGIC: [u8; 8];
    /// DefaultExperiment: start, stop, step.
    const DEFAULT_EXPERIMENT: (f64, f64, f64);

    /// Checks parameters and inputs together (every value is already finite).
    fn check(v: &[f64]) -> Result<(), String>;
    /// The states at the start (from the parameters and inputs).
    fn initial_states(v: &[f64]) -> Vec<f64>;
    /// dx/dt at time `t` with the inputs of `v` held.
    fn derivatives(v: &[f64], t: f64, x: &[f64], dx: &mut [f64]);
    /// Writes the outputs into `v` from the states (the layer writes the state variables and
    /// their derivatives itself).
    fn outputs(v: &mut [f64], t: f64, x: &[f64]);
    /// The largest RK4 substep (s) that resolves the model's fastest time constant.
    fn max_substep(v: &[f64]) -> f64;
    /// Model Exchange: the states' nominal magnitudes (the importer scales its absolute
    /// tolerances by them).
    fn nominals(_v: &[f64], n: &mut [f64]) {
        n.fill(1.0);
    }
    /// Model Exchange: the first time event after `t` (a step in an input schedule), if any.
    fn next_time_event(_v: &[f64], _t: f64) -> Option<f64> {
        None
    }
}

/// Each state's variable and its derivative's variable, by table index, in state order.
fn state_variables<M: RealModel>() -> impl Iterator<Item = (usize, usize)> {
    M::VARIABLES.iter().enumerate().filter_map(|(d, v)| {
        let state = v.derivative_of?;
        let s = M::VARIABLES.iter().position(|u| u.name == state);
        Some((
            s.unwrap_or_else(|| panic!("`{}` is the derivative of `{state}`, which is no variable", v.name)),
            d,
        ))
    })
}

/// The FMU of a [`RealModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct Simple<M> {
    values: Vec<f64>,
    states: Vec<f64>,
    t: f64,
    initialized: bool,
    terminated: bool,
    _model: std::marker::PhantomData<M>,
}

fn index_of<M: RealModel>(vr: u32) -> Result<usize, String> {
    let k = vr as usize;
    if k < M::VARIABLES.len() {
        Ok(k)
    } else {
        Err(format!("unknown Real value reference {vr}"))
    }
}

impl<M: RealModel> Simple<M> {
    /// The current values, by table index.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The outputs, and the state and derivative variables, from the states.
    fn refresh_outputs(&mut self) {
        M::outputs(&mut self.values, self.t, &self.states);
        if M::VARIABLES.iter().any(|v| v.derivative_of.is_some()) {
            let mut dx = vec![0.0; M::STATES];
            M::derivatives(&self.values, self.t, &self.states, &mut dx);
            for (k, (s, d)) in state_variables::<M>().enumerate() {
                self.values[s] = self.states[k];
                self.values[d] = dx[k];
            }
        }
    }

    fn rk4(v: &[f64], t: f64, x: &mut [f64], h: f64) {
        let n = x.len();
        let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut tmp = vec![0.0; n];
        M::derivatives(v, t, x, &mut k1);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        M::derivatives(v, t + 0.5 * h, &tmp, &mut k2);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        M::derivatives(v, t + 0.5 * h, &tmp, &mut k3);
        for i in 0..n {
            tmp[i] = x[i] + h * k3[i];
        }
        M::derivatives(v, t + h, &tmp, &mut k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// Most RK4 substeps of one communication step (a longer step is refused, not run for
/// minutes).
pub const MAX_SUBSTEPS: f64 = 1e7;

impl<M: RealModel> FmuModel for Simple<M> {
    type Error = String;
    const LOG_CATEGORIES: &'static [(&'static str, &'static str)] = &[];
    const STATE_MAGIC: [u8; 8] = M::STATE_MAGIC;
    const STATE_VERSION: u16 = 1;
    /// After the variables' value references 0..n.
    const TIME_VALUE_REFERENCE: u32 = M::VARIABLES.len() as u32;

    fn guid() -> &'static str {
        guid::<M>()
    }

    fn kind_of(vr: u32) -> Option<Kind> {
        ((vr as usize) < M::VARIABLES.len()).then_some(Kind::Real)
    }

    fn new() -> Self {
        let values: Vec<f64> = M::VARIABLES.iter().map(|v| v.start).collect();
        let mut s = Simple {
            states: M::initial_states(&values),
            values,
            t: 0.0,
            initialized: false,
            terminated: false,
            _model: std::marker::PhantomData,
        };
        s.refresh_outputs();
        s
    }

    fn setup_experiment(&mut self, _tolerance: Option<f64>, start_time: f64) -> Result<(), String> {
        if !start_time.is_finite() {
            return Err(format!("start time {start_time} must be finite"));
        }
        self.t = start_time;
        Ok(())
    }

    fn enter_initialization(&mut self) -> Result<(), String> {
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        M::check(&self.values)?;
        self.states = M::initial_states(&self.values);
        self.refresh_outputs();
        self.initialized = true;
        Ok(())
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        for &vr in vrs {
            index_of::<M>(vr)?;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values[vr as usize];
        }
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[u32], _out: &mut [i32]) -> Result<(), String> {
        match vrs.first() {
            Some(vr) => Err(format!("unknown Integer value reference {vr}")),
            None => Ok(()),
        }
    }

    fn get_boolean(&mut self, vrs: &[u32], _write: &mut dyn FnMut(usize, bool)) -> Result<(), String> {
        match vrs.first() {
            Some(vr) => Err(format!("unknown Boolean value reference {vr}")),
            None => Ok(()),
        }
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let mut next = self.values.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let k = index_of::<M>(vr)?;
            let var = &M::VARIABLES[k];
            match (var.causality, var.variability) {
                (Causality::Output | Causality::Local, _) => {
                    return Err(format!("`{}` is computed by the model and cannot be set", var.name));
                }
                (Causality::Parameter, Variability::Fixed) if self.initialized => {
                    return Err(format!(
                        "`{}` is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                        var.name
                    ));
                }
                _ => {}
            }
            if !value.is_finite() {
                return Err(format!("`{}` = {value}: the value must be finite", var.name));
            }
            next[k] = value;
        }
        M::check(&next)?;
        self.values = next;
        if self.initialized {
            // Inputs feed through at once where ModelStructure says so.
            self.refresh_outputs();
        } else {
            self.states = M::initial_states(&self.values);
            self.refresh_outputs();
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], _values: &[i32]) -> Result<(), String> {
        self.get_integer(vrs, &mut [])
    }

    fn set_boolean(&mut self, vrs: &[u32], _value: &dyn Fn(usize) -> bool) -> Result<(), String> {
        self.get_boolean(vrs, &mut |_, _| {})
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &StepLog) -> StepOutcome<String> {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return StepOutcome::Error(format!(
                "communication point {t} and step size {h} must be finite, the step > 0"
            ));
        }
        if (t - self.t).abs() > 1e-12 * self.t.abs().max(1.0) + 1e-9 * h {
            return StepOutcome::Error(format!(
                "communication point {t} does not match the instance time {}",
                self.t
            ));
        }
        let substep = M::max_substep(&self.values);
        let n = (h / substep).ceil().max(1.0);
        if n > MAX_SUBSTEPS {
            return StepOutcome::Error(format!(
                "a step of {h} s needs {n:e} substeps of {substep:e} s: take shorter communication steps"
            ));
        }
        let dt = h / n;
        let mut x = self.states.clone();
        for k in 0..n as u64 {
            Self::rk4(&self.values, self.t + k as f64 * dt, &mut x, dt);
        }
        if x.iter().any(|v| !v.is_finite()) {
            self.terminated = true;
            return StepOutcome::Discard(format!("the states left the finite range in the step from t = {t} s"));
        }
        self.states = x;
        self.t += h;
        self.refresh_outputs();
        StepOutcome::Ok
    }

    fn last_successful_time(&self) -> f64 {
        self.t
    }

    fn terminated(&self) -> bool {
        self.terminated
    }

    const CONTINUOUS_STATES: usize = M::STATES;

    fn model_exchange(&mut self) -> Result<(), String> {
        if state_variables::<M>().count() == M::STATES && M::STATES > 0 {
            Ok(())
        } else {
            Err(format!(
                "{} declares no state variables: it has no Model Exchange interface",
                M::NAME
            ))
        }
    }

    fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.t = t;
        self.refresh_outputs();
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.states.copy_from_slice(x);
        self.refresh_outputs();
        Ok(())
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        x.copy_from_slice(&self.states);
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        M::derivatives(&self.values, self.t, &self.states, dx);
        Ok(())
    }

    fn event_indicators(&mut self, _z: &mut [f64]) -> Result<(), String> {
        Ok(())
    }

    fn nominals(&mut self, n: &mut [f64]) -> Result<(), String> {
        M::nominals(&self.values, n);
        Ok(())
    }

    fn update_discrete_states(&mut self) -> Result<EventUpdate, String> {
        Ok(EventUpdate {
            next_time: M::next_time_event(&self.values, self.t),
            ..EventUpdate::default()
        })
    }

    fn completed_integrator_step(&mut self) -> Result<crate::model::CompletedStep, String> {
        Ok(crate::model::CompletedStep::default())
    }

    fn fixed_parameter_changes(&self, other: &Self) -> Vec<String> {
        M::VARIABLES
            .iter()
            .zip(self.values.iter().zip(&other.values))
            .filter(|(v, (a, b))| {
                v.causality == Causality::Parameter && v.variability == Variability::Fixed && a.to_bits() != b.to_bits()
            })
            .map(|(v, (a, b))| format!("{}: {a} -> {b}", v.name))
            .collect()
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        for v in self.values.iter().chain(&self.states).chain([&self.t]) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.push(u8::from(self.initialized));
        out.push(u8::from(self.terminated));
    }

    fn read_state(payload: &[u8], saved_in: SavedIn) -> Result<Self, String> {
        let n = M::VARIABLES.len() + M::STATES + 1;
        if payload.len() != 8 * n + 2 {
            return Err(format!("{} bytes of state, {} expected", payload.len(), 8 * n + 2));
        }
        let reals: Vec<f64> = payload[..8 * n]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if reals.iter().any(|v| !v.is_finite()) {
            return Err("the state holds a non-finite value".into());
        }
        let (initialized, terminated) = (payload[8 * n], payload[8 * n + 1]);
        if initialized > 1 || terminated > 1 || (initialized == 1) != saved_in.initialized() {
            return Err("the state's flags do not match its FMI state".into());
        }
        let values = reals[..M::VARIABLES.len()].to_vec();
        M::check(&values)?;
        let mut s = Simple {
            values,
            states: reals[M::VARIABLES.len()..n - 1].to_vec(),
            t: reals[n - 1],
            initialized: initialized == 1,
            terminated: terminated == 1,
            _model: std::marker::PhantomData,
        };
        s.refresh_outputs();
        Ok(s)
    }
}

/// `M`'s model description, with `version` as the FMU's version.
pub fn description<M: RealModel>(version: &'static str) -> ModelDescription<'static> {
    let units: Vec<Unit> = UNITS
        .iter()
        .filter(|u| M::VARIABLES.iter().any(|v| v.unit == Some(u.name)))
        .copied()
        .collect();
    ModelDescription {
        model_name: M::NAME,
        model_identifier: M::NAME,
        description: M::DESCRIPTION,
        author: None,
        version,
        generation_tool: format!("fmi2 simple {version}"),
        units,
        enumerations: &[],
        log_categories: crate::logger::log_categories::<Simple<M>>().copied().collect(),
        default_experiment: DefaultExperiment {
            start: M::DEFAULT_EXPERIMENT.0,
            stop: M::DEFAULT_EXPERIMENT.1,
            tolerance: None,
            step: M::DEFAULT_EXPERIMENT.2,
        },
        variables: M::VARIABLES
            .iter()
            .enumerate()
            .map(|(vr, v)| ScalarVariable {
                name: v.name,
                value_reference: vr as u32,
                description: v.description,
                causality: v.causality,
                variability: v.variability,
                kind: Kind::Real,
                declared_type: None,
                unit: v.unit,
                display_unit: None,
                start: matches!(v.causality, Causality::Parameter | Causality::Input).then_some(v.start),
                depends_on: v.depends_on,
                derivative_of: v.derivative_of,
            })
            .collect(),
        states: state_variables::<M>().map(|(s, _)| M::VARIABLES[s].name).collect(),
        indicators: Vec::new(),
    }
}

fn body<M: RealModel>(guid: &str, version: &'static str) -> String {
    description::<M>(version).xml(guid)
}

/// The GUID: a hash of the model description, so any change of the table changes it.
pub fn guid<M: RealModel>() -> &'static str {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static GUIDS: OnceLock<Mutex<HashMap<&'static str, &'static str>>> = OnceLock::new();
    let mut map = GUIDS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    map.entry(M::NAME).or_insert_with(|| {
        let g = crate::hash::guid_of(&body::<M>("{GUID}", env!("CARGO_PKG_VERSION")));
        Box::leak(g.into_boxed_str())
    })
}

/// Every way `xml` differs from `M`'s model description, and every log category the
/// instance accepts that `xml` does not declare (empty: the file is `M`'s).
pub fn check_description<M: RealModel>(xml: &str) -> Vec<String> {
    let want = description::<M>(env!("CARGO_PKG_VERSION"));
    let mut diffs = crate::fmi2::check::differences(xml, &want, guid::<M>());
    for (name, _) in crate::logger::log_categories::<Simple<M>>() {
        if !xml.contains(&format!("<Category name=\"{name}\"")) {
            diffs.push(format!("log category {name} is not declared"));
        }
    }
    diffs
}

/// The complete modelDescription.xml of `M`'s FMU.
pub fn model_description<M: RealModel>() -> String {
    body::<M>(guid::<M>(), env!("CARGO_PKG_VERSION"))
}
