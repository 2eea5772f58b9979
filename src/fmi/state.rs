//! FMU states: in memory (`fmi2GetFMUstate`) and as bytes (`fmi2SerializeFMUstate`).
//!
//! Byte format, version 1, all numbers little-endian:
//!
//! ```text
//! magic      8 bytes  "WRMGEAR\0"
//! version    u16      1
//! fmi state  u16      bit of the FMI state machine
//! length     u64      payload length in bytes
//! payload    ...      see `write_payload`
//! checksum   u64      FNV-1a 64 of every byte before it
//! ```
//!
//! Deserialization checks the magic, version, length and checksum, then every value
//! (finite numbers, valid parameters, consistent solver state); any failure is an error.

use super::slave::{Slave, SolverSettings};
use crate::model::STATE_DIM;
use crate::ode::SolverSnapshot;
use crate::ode::controller::{ControllerState, ERR_PREV_FLOOR, MAX_GROWTH};
use crate::params::{Formulation, PARAMETERS, Params};
use crate::sim::{ImpactCount, SimSnapshot};
use crate::stepper::MAX_TAU;
use crate::stepper::{Stepper, StepperSnapshot};

const MAGIC: &[u8; 8] = b"WRMGEAR\0";
const VERSION: u16 = 1;
const HEADER: usize = 8 + 2 + 2 + 8;

/// A saved instance: the FMI state-machine state and the slave.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub fmi_state: u16,
    pub slave: Slave,
}

/// The checksum of a serialized state: FNV-1a 64 of every byte before it.
pub fn checksum(body: &[u8]) -> u64 {
    super::xml::fnv1a(super::xml::FNV_OFFSET, body)
}

struct Writer(Vec<u8>);

impl Writer {
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn bool(&mut self, v: bool) {
        self.0.push(u8::from(v));
    }
    fn params(&mut self, p: &Params) {
        self.u32(PARAMETERS.len() as u32);
        for spec in PARAMETERS {
            self.f64((spec.get)(p));
        }
        self.i32(p.formulation.code());
    }
    fn solver(&mut self, s: &SolverSettings) {
        self.f64(s.rtol);
        self.f64(s.atol);
        self.f64(s.max_step);
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

type R<T> = Result<T, String>;

impl Reader<'_> {
    fn take(&mut self, n: usize) -> R<&[u8]> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        let end = end.ok_or("the serialized state is truncated")?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn array<const K: usize>(&mut self) -> R<[u8; K]> {
        let mut a = [0u8; K];
        a.copy_from_slice(self.take(K)?);
        Ok(a)
    }
    fn f64(&mut self) -> R<f64> {
        let v = f64::from_le_bytes(self.array()?);
        if v.is_nan() {
            Err("the serialized state holds a NaN".into())
        } else {
            Ok(v)
        }
    }
    fn finite(&mut self) -> R<f64> {
        let v = self.f64()?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err("the serialized state holds a non-finite number".into())
        }
    }
    fn u64(&mut self) -> R<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> R<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn i32(&mut self) -> R<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    fn bool(&mut self) -> R<bool> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid boolean byte {b}")),
        }
    }
    fn params(&mut self) -> R<Params> {
        let n = self.u32()? as usize;
        if n != PARAMETERS.len() {
            return Err(format!("{n} parameters in the state, {} expected", PARAMETERS.len()));
        }
        let mut p = Params::default();
        for spec in PARAMETERS {
            (spec.set)(&mut p, self.f64()?);
        }
        let code = self.i32()?;
        p.formulation = Formulation::from_code(code).ok_or(format!("invalid formulation code {code}"))?;
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
    fn solver(&mut self) -> R<SolverSettings> {
        let s = SolverSettings {
            rtol: self.finite()?,
            atol: self.finite()?,
            max_step: self.finite()?,
        };
        if !((super::slave::MIN_TOLERANCE..1.0).contains(&s.rtol) && s.atol >= 1e-300 && s.max_step >= 0.0) {
            return Err("invalid solver settings in the state".into());
        }
        Ok(s)
    }
}

fn write_payload(w: &mut Writer, s: &Slave) {
    w.params(&s.params);
    w.solver(&s.solver);
    w.f64(s.start_time);
    w.bool(s.terminated);
    w.f64(s.last_successful_time);
    w.bool(s.pending);
    w.bool(s.stepper.is_some());
    if let Some(st) = &s.stepper {
        // The stepper may run on older values than `s.params` while a change is pending.
        w.params(st.params());
        let opts = st.simulation().options();
        w.f64(opts.rtol);
        w.f64(opts.atol);
        w.f64(opts.max_step);
        let snap = st.snapshot();
        w.f64(snap.t_start);
        w.f64(snap.t);
        let so = &snap.sim.solver;
        w.f64(so.t);
        for v in so.y.iter() {
            w.f64(*v);
        }
        w.f64(so.h);
        w.f64(so.controller.err_prev);
        w.bool(so.controller.last_rejected);
        w.u32(so.signs.len() as u32);
        for g in &so.signs {
            w.f64(*g);
        }
        w.u64(snap.sim.impacts.drive_side);
        w.u64(snap.sim.impacts.back_side);
        w.f64(snap.sim.phase_anchor.0);
        w.f64(snap.sim.phase_anchor.1);
    }
}

fn read_payload(r: &mut Reader) -> R<Slave> {
    let params = r.params()?;
    let solver = r.solver()?;
    let start_time = r.finite()?;
    let terminated = r.bool()?;
    let last_successful_time = r.finite()?;
    let pending = r.bool()?;
    let stepper = if r.bool()? {
        let sp = r.params()?;
        let mut opts = crate::sim::SimOptions {
            rtol: r.finite()?,
            atol: r.finite()?,
            max_step: r.f64()?,
            ..Default::default()
        };
        opts.validate().map_err(|e| e.to_string())?;
        opts.record_events = true;
        opts.max_logged_events = super::slave::MAX_EVENTS_PER_STEP;
        let t_start = r.finite()?;
        let t = r.finite()?;
        let tau = r.finite()?;
        let mut y = crate::model::State::zeros();
        for i in 0..STATE_DIM {
            y[i] = r.finite()?;
        }
        let h = r.finite()?;
        let controller = ControllerState {
            err_prev: r.finite()?,
            last_rejected: r.bool()?,
        };
        let n = r.u32()? as usize;
        if n != crate::model::EVENT_COUNT {
            return Err(format!("{n} switching functions in the state"));
        }
        let mut g_sign = Vec::with_capacity(n);
        for _ in 0..n {
            g_sign.push(r.finite()?);
        }
        let impacts = ImpactCount {
            drive_side: r.u64()?,
            back_side: r.u64()?,
        };
        let phase_anchor = (r.finite()?, r.finite()?);
        // Every value as strictly as the setters and the stepper itself would have it.
        let counts_ok = impacts.drive_side <= MAX_COUNT && impacts.back_side <= MAX_COUNT;
        let times_ok = t_start <= t && tau.abs() <= MAX_TAU && phase_anchor.1.abs() <= MAX_TAU;
        let omega_n = sp.omega_n();
        let tau_expected = (t - t_start) * omega_n;
        // After a discarded step the model stays where it got to, past the instance time.
        let slack = 1e-9 * tau_expected.abs().max(1.0);
        let tau_ok = if terminated {
            tau >= tau_expected - slack
        } else {
            (tau - tau_expected).abs() <= slack
        };
        let state_ok = y.iter().all(|v| v.abs() <= opts.divergence_bound);
        let h_max = opts.h_max(sp.groups().map_err(|e| e.to_string())?.omega);
        // h is the size proposed for the next step: clamped to h_max only when taken, it may
        // exceed it by the controller's growth limit.
        let controller_ok =
            h > 0.0 && h <= h_max * MAX_GROWTH * (1.0 + 1e-12) && (ERR_PREV_FLOOR..=1.0).contains(&controller.err_prev);
        let signs_ok = g_sign.iter().all(|s| *s == 1.0 || *s == -1.0);
        let phase_ok = phase_anchor.0.abs() <= 1e15;
        let checks = [
            (counts_ok, "an impact counter beyond 2^53"),
            (times_ok, "times out of order or out of range"),
            (tau_ok, "a dimensionless time that does not match the SI time"),
            (state_ok, "a state beyond the divergence bound"),
            (controller_ok, "an invalid step-size controller state"),
            (signs_ok, "an invalid side of a switching surface"),
            (phase_ok, "a mesh phase out of range"),
        ];
        if let Some((_, what)) = checks.iter().find(|(ok, _)| !ok) {
            return Err(format!("the serialized state holds {what}"));
        }
        // Values set but not yet taken up can only be tunable ones.
        if !pending && sp != params {
            return Err("the serialized state's running model differs from its parameters".into());
        }
        let mut stepper = Stepper::new(&sp, &opts, t_start).map_err(|e| e.to_string())?;
        let snap = StepperSnapshot {
            t_start,
            t,
            sim: SimSnapshot {
                solver: SolverSnapshot {
                    t: tau,
                    y,
                    h,
                    controller,
                    signs: g_sign,
                },
                impacts,
                phase_anchor,
            },
        };
        stepper.restore(&snap).map_err(|e| e.to_string())?;
        Some(stepper)
    } else {
        None
    };
    // The last successful time is the instance time, except after a discarded step, where
    // it lies between the start and where the model got to.
    let time = stepper.as_ref().map_or(start_time, |st| st.time());
    let lst_ok = if terminated {
        last_successful_time >= start_time && last_successful_time <= time
    } else {
        last_successful_time == time
    };
    if !lst_ok {
        return Err("the serialized state's last successful time is out of range".into());
    }
    Ok(Slave {
        params,
        solver,
        stepper,
        pending,
        start_time,
        terminated,
        last_successful_time,
        // Set from the FMI state by `deserialize`.
        initialized: false,
    })
}

/// Largest impact count a state may hold (counts are exact in a double up to here).
const MAX_COUNT: u64 = 1 << 53;

/// Checks that the slave fits the FMI state it was saved in, and sets what follows from it.
fn fit_to_state(slave: &mut Slave, fmi_state: u16) -> R<()> {
    use super::instance::st;
    slave.initialized = fmi_state & (st::INSTANTIATED | st::INITIALIZATION_MODE) == 0;
    let needs_model = fmi_state != st::INSTANTIATED;
    if needs_model != slave.stepper.is_some() {
        return Err(format!(
            "the serialized state {} a running model in state {}",
            if needs_model { "lacks" } else { "has" },
            st::name(fmi_state)
        ));
    }
    if slave.terminated && fmi_state & (st::STEP_FAILED | st::TERMINATED) == 0 {
        return Err(format!("a terminated run cannot be in state {}", st::name(fmi_state)));
    }
    Ok(())
}

pub fn serialize(s: &Snapshot) -> Vec<u8> {
    let mut payload = Writer(Vec::new());
    write_payload(&mut payload, &s.slave);
    let mut w = Writer(Vec::with_capacity(HEADER + payload.0.len() + 8));
    w.0.extend_from_slice(MAGIC);
    w.0.extend_from_slice(&VERSION.to_le_bytes());
    w.0.extend_from_slice(&s.fmi_state.to_le_bytes());
    w.u64(payload.0.len() as u64);
    w.0.extend_from_slice(&payload.0);
    let sum = checksum(&w.0);
    w.u64(sum);
    w.0
}

/// Parses bytes from [`serialize`]. `valid_state` says whether a state bit is acceptable.
pub fn deserialize(bytes: &[u8], valid_state: impl Fn(u16) -> bool) -> R<Snapshot> {
    if bytes.len() < HEADER + 8 {
        return Err(format!("the serialized state is truncated ({} bytes)", bytes.len()));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = Reader { bytes: body, pos: 0 };
    if r.take(8)? != MAGIC {
        return Err("not a wormgear FMU state (bad magic)".into());
    }
    let version = u16::from_le_bytes(r.array()?);
    if version != VERSION {
        return Err(format!(
            "unsupported state format version {version} (this FMU reads version {VERSION})"
        ));
    }
    let fmi_state = u16::from_le_bytes(r.array()?);
    let len = r.u64()?;
    if len != (body.len() - HEADER) as u64 {
        return Err(format!(
            "the serialized state is truncated or padded ({len} payload bytes declared)"
        ));
    }
    if checksum(body).to_le_bytes() != sum {
        return Err("the serialized state is corrupted (checksum mismatch)".into());
    }
    if !valid_state(fmi_state) {
        return Err(format!("invalid FMI state {fmi_state} in the serialized state"));
    }
    let mut slave = read_payload(&mut r)?;
    if r.pos != body.len() {
        return Err("trailing bytes in the serialized state".into());
    }
    fit_to_state(&mut slave, fmi_state)?;
    Ok(Snapshot { fmi_state, slave })
}
