//! The native C API (`wg_*`): create a model from a parameter struct, step it in SI time,
//! read its outputs, run one bifurcation point, free it. Errors are status codes; the
//! message of the last failure on the calling thread comes from `wg_last_error()`.
//!
//! Like the fmi crate's `ffi.rs`, this is FFI layer: every function runs in the panic boundary of
//! `ffi_toolkit` (a panic is `WG_STATUS_INTERNAL_ERROR`, its message in `wg_last_error`).

#![allow(unsafe_code)]

use fmi::ffi_toolkit::{catch, inject_fault};
use std::cell::RefCell;
use std::ffi::{CString, c_char};
use wormgear::analysis::Motion;
use wormgear::error::Error;
use wormgear::params::{Excitation, Formulation, Params};
use wormgear::settle::{PointOptions, Status, run_point};
use wormgear::si_simulation::Stepper;
use wormgear::simulation::SimOptions;

pub use wormgear::error::WgStatus;

/// SI parameters (docs/parameters.md's table: same names, same units).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WgParams {
    pub characteristic_length: f64,
    pub backlash: f64,
    pub support_clearance: f64,
    pub input_torque: f64,
    pub load_torque: f64,
    pub load_torque_fluctuation: f64,
    pub transmission_error_amplitude: f64,
    pub transmission_error_phase: f64,
    pub mesh_stiffness: f64,
    pub mesh_stiffness_fluctuation: f64,
    pub mesh_stiffness_phase: f64,
    pub mesh_damping_ratio: f64,
    pub normal_module: f64,
    pub worm_threads: f64,
    pub wheel_teeth: f64,
    pub worm_pitch_diameter: f64,
    pub normal_pressure_angle: f64,
    pub worm_mass: f64,
    pub worm_inertia: f64,
    pub wheel_mass: f64,
    pub wheel_inertia: f64,
    pub worm_support_stiffness_x: f64,
    pub worm_support_stiffness_y: f64,
    pub worm_support_stiffness_z: f64,
    pub wheel_support_stiffness_x: f64,
    pub wheel_support_stiffness_y: f64,
    pub wheel_support_stiffness_z: f64,
    pub support_damping_ratio: f64,
    pub worm_torsional_damping_ratio: f64,
    pub wheel_torsional_damping_ratio: f64,
    pub natural_frequency: f64,
    pub worm_speed: f64,
    pub initial_worm_speed: f64,
    /// 1 = Newton-consistent (default), 2 = seed-literal.
    pub formulation: i32,
    /// 1 = prescribed frequency (default: `worm_speed` sets the mesh frequency), 2 = shaft
    /// angle (the mesh phase follows the worm's own angle; docs/model.md §8).
    pub excitation_mode: i32,
}

/// Converts between the C struct and `Params` field by field; a field missing on either
/// side is a compile error.
macro_rules! convert_params {
    ($($f:ident),* $(,)?) => {
        impl From<&Params> for WgParams {
            fn from(p: &Params) -> Self {
                Self { $($f: p.$f,)* formulation: p.formulation.code(), excitation_mode: p.excitation.code() }
            }
        }
        impl WgParams {
            /// The parameters, validated.
            pub fn to_params(&self) -> Result<Params, Error> {
                let formulation = Formulation::from_code(self.formulation).ok_or(Error::InvalidParameter {
                    field: "formulation",
                    value: f64::from(self.formulation),
                    reason: "must be 1 (Newton-consistent) or 2 (seed-literal)",
                })?;
                let excitation = Excitation::from_code(self.excitation_mode).ok_or(Error::InvalidParameter {
                    field: "excitation_mode",
                    value: f64::from(self.excitation_mode),
                    reason: "must be 1 (prescribed frequency) or 2 (shaft angle)",
                })?;
                let p = Params { $($f: self.$f,)* formulation, excitation };
                p.validate()?;
                Ok(p)
            }
        }
    };
}

convert_params!(
    characteristic_length,
    backlash,
    support_clearance,
    input_torque,
    load_torque,
    load_torque_fluctuation,
    transmission_error_amplitude,
    transmission_error_phase,
    mesh_stiffness,
    mesh_stiffness_fluctuation,
    mesh_stiffness_phase,
    mesh_damping_ratio,
    normal_module,
    worm_threads,
    wheel_teeth,
    worm_pitch_diameter,
    normal_pressure_angle,
    worm_mass,
    worm_inertia,
    wheel_mass,
    wheel_inertia,
    worm_support_stiffness_x,
    worm_support_stiffness_y,
    worm_support_stiffness_z,
    wheel_support_stiffness_x,
    wheel_support_stiffness_y,
    wheel_support_stiffness_z,
    support_damping_ratio,
    worm_torsional_damping_ratio,
    wheel_torsional_damping_ratio,
    natural_frequency,
    worm_speed,
    initial_worm_speed,
);

/// Solver settings; pass NULL for the defaults (rtol 1e-8, atol 1e-10, automatic max step).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WgSolverOptions {
    pub relative_tolerance: f64,
    /// In units of the characteristic length.
    pub absolute_tolerance: f64,
    /// Largest internal step (s); 0 = a tenth of the forcing period.
    pub max_step: f64,
}

/// The outputs in SI units (the C struct `WgOutputs`: cbindgen.toml renames [`SiOutputs`],
/// declared once in src/outputs.rs).
pub use wormgear::outputs::{SiOutputs, SiOutputs as WgOutputs};

/// Summary of one bifurcation point.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WgPointSummary {
    /// Whether the classification is established.
    pub status: WgPointStatus,
    /// Period n of the response (section recurrence), 0 unless periodic.
    pub period: u32,
    /// 1 if chaos was established (the Lyapunov exponent's lower bound is above the
    /// threshold), else 0.
    pub chaotic: i32,
    /// The largest Lyapunov exponent per unit τ and the half-width of its uncertainty;
    /// NaN where it was not computed (periodic points).
    pub lyapunov: f64,
    pub lyapunov_half_width: f64,
    /// Periods actually run: the transient, then the record.
    pub transient_periods: u32,
    pub record_periods: u32,
    /// Section points written to the caller's arrays.
    pub points_written: usize,
    pub impacts_drive_per_period: f64,
    pub impacts_back_per_period: f64,
    pub xn_min: f64,
    pub xn_max: f64,
}

/// Whether a bifurcation point's classification is established.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WgPointStatus {
    /// Periodic (confirmed), chaotic (established) or quasi-periodic.
    Ok = 0,
    /// Neither a period nor chaos was established within the bounds.
    Unsettled = 1,
}

/// An opaque model handle.
pub struct WgModel {
    stepper: Stepper,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn remember(msg: &str) {
    let c = CString::new(msg.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

fn fail(e: Error) -> WgStatus {
    remember(&e.to_string());
    e.kind().info().c_status
}

fn null(what: &str) -> WgStatus {
    remember(&format!("{what} is a null pointer"));
    WgStatus::InvalidArgument
}

/// Runs `f` (the body of `func`) in the panic boundary; a panic is `InternalError` with its
/// message remembered.
fn boundary(func: &str, f: impl FnOnce() -> WgStatus) -> WgStatus {
    match catch(|| {
        inject_fault(func);
        f()
    }) {
        Ok(s) => {
            if s == WgStatus::Ok {
                remember("");
            }
            s
        }
        Err(panic) => {
            remember(&format!(
                "{func}: internal error: {panic} (a panic caught at the C boundary; please report it)"
            ));
            WgStatus::InternalError
        }
    }
}

fn sim_options(opts: Option<&WgSolverOptions>, omega_n: f64) -> Result<SimOptions, Error> {
    let mut s = SimOptions {
        record_events: false,
        ..SimOptions::default()
    };
    if let Some(o) = opts {
        if !(o.max_step.is_finite() && o.max_step >= 0.0) {
            return Err(Error::InvalidOption {
                field: "max_step",
                reason: format!(
                    "{} must be finite and >= 0 (0: a tenth of the forcing period)",
                    o.max_step
                ),
            });
        }
        s.rtol = o.relative_tolerance;
        s.atol = o.absolute_tolerance;
        s.max_step = if o.max_step > 0.0 {
            o.max_step * omega_n
        } else {
            f64::INFINITY
        };
        if s.max_step < s.smallest_max_step() {
            return Err(Error::InvalidOption {
                field: "max_step",
                reason: format!(
                    "{:e} s is below the smallest usable value {:e} s (one natural period 2 pi/omega_n over the step budget of {} steps); 0 lets the solver choose",
                    o.max_step,
                    s.smallest_max_step() / omega_n,
                    s.max_steps
                ),
            });
        }
    }
    s.validate()?;
    Ok(s)
}

/// Fills `out` with the default parameters (docs/model.md, section 5).
///
/// # Safety
/// `out` must be NULL or point to a writable `WgParams`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_params_default(out: *mut WgParams) -> WgStatus {
    boundary("wg_params_default", || {
        // SAFETY: a non-null `out` points to a writable WgParams (the API contract).
        let Some(out) = (unsafe { out.as_mut() }) else {
            return null("out");
        };
        *out = WgParams::from(&Params::default());
        WgStatus::Ok
    })
}

/// Creates a model at time 0 in static equilibrium. `options` may be NULL.
///
/// # Safety
/// `params` must be NULL or point to a `WgParams`, `options` NULL or to a
/// `WgSolverOptions`, `out` NULL or to a writable `WgModel *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_model_new(
    params: *const WgParams,
    options: *const WgSolverOptions,
    out: *mut *mut WgModel,
) -> WgStatus {
    boundary("wg_model_new", || {
        // SAFETY: non-null pointers point to valid values (the API contract).
        let (Some(p), Some(out)) = (unsafe { params.as_ref() }, unsafe { out.as_mut() }) else {
            return null(if params.is_null() { "params" } else { "out" });
        };
        // SAFETY: as above; NULL selects the defaults.
        let opts = unsafe { options.as_ref() };
        let params = match p.to_params() {
            Ok(p) => p,
            Err(e) => return fail(e),
        };
        let opts = match sim_options(opts, params.omega_n()) {
            Ok(o) => o,
            Err(e) => return fail(e),
        };
        match Stepper::new(&params, &opts, 0.0) {
            Ok(stepper) => {
                *out = Box::into_raw(Box::new(WgModel { stepper }));
                WgStatus::Ok
            }
            Err(e) => fail(e),
        }
    })
}

/// Advances by `dt` seconds (> 0), landing exactly on the new time.
///
/// # Safety
/// `model` must be NULL or a model from `wg_model_new` not yet freed, used by one thread at
/// a time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_model_step(model: *mut WgModel, dt: f64) -> WgStatus {
    boundary("wg_model_step", || {
        // SAFETY: a non-null model came from wg_model_new and is not freed or shared.
        let Some(m) = (unsafe { model.as_mut() }) else {
            return null("model");
        };
        match m.stepper.step(dt) {
            Ok(()) => WgStatus::Ok,
            Err(e) => fail(e),
        }
    })
}

/// The inputs of the shaft ports, held constant over each step until set again.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WgInputs {
    /// Torque the driver puts on the worm shaft (N·m).
    pub input_torque: f64,
    /// Torque the load puts on the wheel shaft, positive when it resists (N·m).
    pub load_torque: f64,
    /// Prescribed worm speed (rad/s); prescribed-frequency mode only: in shaft-angle mode the
    /// speed is a state, and a value different from the current one is refused.
    pub worm_speed: f64,
}

/// Sets the inputs from the model's current time on (a drivetrain host calls it between
/// steps with the torques of the motor and load it couples). All or nothing: refused
/// values (non-finite, out of range, a prescribed speed in shaft-angle mode) change nothing.
///
/// # Safety
/// `model` as in `wg_model_step`; `inputs` NULL or pointing to a readable `WgInputs`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_model_set_inputs(model: *mut WgModel, inputs: *const WgInputs) -> WgStatus {
    boundary("wg_model_set_inputs", || {
        // SAFETY: non-null pointers from wg_model_new / the caller (the API contract).
        let (Some(m), Some(inputs)) = (unsafe { model.as_mut() }, unsafe { inputs.as_ref() }) else {
            return null(if model.is_null() { "model" } else { "inputs" });
        };
        let mut p = m.stepper.params().clone();
        for (name, value) in [
            ("input_torque", inputs.input_torque),
            ("load_torque", inputs.load_torque),
            ("worm_speed", inputs.worm_speed),
        ] {
            if let Err(e) = p.set(name, value) {
                return fail(e);
            }
        }
        let mut next = m.stepper.clone();
        match next.set_params(&p) {
            Ok(()) => {
                m.stepper = next;
                WgStatus::Ok
            }
            Err(e) => fail(e),
        }
    })
}

/// Reads the outputs at the model's current time.
///
/// # Safety
/// `model` as in `wg_model_step`; `out` NULL or pointing to a writable `WgOutputs`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_model_outputs(model: *const WgModel, out: *mut SiOutputs) -> WgStatus {
    boundary("wg_model_outputs", || {
        // SAFETY: non-null pointers from wg_model_new / the caller (the API contract).
        let (Some(m), Some(out)) = (unsafe { model.as_ref() }, unsafe { out.as_mut() }) else {
            return null(if model.is_null() { "model" } else { "out" });
        };
        *out = m.stepper.outputs();
        WgStatus::Ok
    })
}

/// Frees a model (NULL is ignored).
///
/// # Safety
/// `model` must be NULL or a model from `wg_model_new` not yet freed; it must not be used
/// afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_model_free(model: *mut WgModel) {
    let _ = catch(|| {
        if !model.is_null() {
            // SAFETY: `model` came from Box::into_raw in wg_model_new and is freed only here.
            drop(unsafe { Box::from_raw(model) });
        }
    });
}

/// Runs one bifurcation point at dimensionless mesh frequency `omega` from the static
/// equilibrium, with the adaptive settling of the CLI's sweeps: the transient ends when the
/// Poincaré section has settled (at most `transient_periods`, or 1500 while it is visibly
/// converging), the record goes on until the
/// period is confirmed or chaos is established (at most `record_periods`). The recorded
/// section points (xn, xn') are written to `xn` and `xn_dot` (up to `capacity` each; either
/// may be NULL when `capacity` is 0), and a summary.
///
/// # Safety
/// `params` and `summary` must be NULL or valid (`summary` writable); `xn` and `xn_dot` must
/// each point to `capacity` writable doubles (either may be NULL when `capacity` is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn wg_bifurcation_point(
    params: *const WgParams,
    omega: f64,
    transient_periods: u32,
    record_periods: u32,
    xn: *mut f64,
    xn_dot: *mut f64,
    capacity: usize,
    summary: *mut WgPointSummary,
) -> WgStatus {
    boundary("wg_bifurcation_point", || {
        // SAFETY: non-null pointers point to valid values (the API contract).
        let (Some(p), Some(summary)) = (unsafe { params.as_ref() }, unsafe { summary.as_mut() }) else {
            return null(if params.is_null() { "params" } else { "summary" });
        };
        if capacity > 0 && (xn.is_null() || xn_dot.is_null()) {
            return null("xn or xn_dot (with capacity > 0)");
        }
        let params = match p.to_params() {
            Ok(p) => p,
            Err(e) => return fail(e),
        };
        let defaults = PointOptions::default();
        let opts = PointOptions {
            transient_max: transient_periods,
            transient_converging_max: defaults.transient_converging_max.max(transient_periods),
            record_max: record_periods,
            record_min: defaults.record_min.min(record_periods),
            ..defaults
        };
        let r = match run_point(&params, omega, None, &opts) {
            Ok(r) => r,
            Err(e) => return fail(e),
        };
        let n = r.section.len().min(capacity);
        if n > 0 {
            // SAFETY: the caller provides `capacity` writable doubles in each array.
            let (a, b) = unsafe {
                (
                    std::slice::from_raw_parts_mut(xn, n),
                    std::slice::from_raw_parts_mut(xn_dot, n),
                )
            };
            for (k, pt) in r.section.iter().take(n).enumerate() {
                a[k] = pt[0];
                b[k] = pt[1];
            }
        }
        let lyap = r.lyapunov.map_or((f64::NAN, f64::NAN), |l| (l.mean, l.half_width));
        *summary = WgPointSummary {
            status: if r.status == Status::Ok {
                WgPointStatus::Ok
            } else {
                WgPointStatus::Unsettled
            },
            period: r.period,
            chaotic: i32::from(r.motion == Motion::Chaotic),
            lyapunov: lyap.0,
            lyapunov_half_width: lyap.1,
            transient_periods: r.transient_periods,
            record_periods: r.record_periods,
            points_written: n,
            impacts_drive_per_period: r.impacts_by_side.map_or(f64::NAN, |s| s[0]),
            impacts_back_per_period: r.impacts_by_side.map_or(f64::NAN, |s| s[1]),
            xn_min: r.xn_min,
            xn_max: r.xn_max,
        };
        WgStatus::Ok
    })
}

/// The message of the last failed wg_* call on this thread ("" after a success). The
/// pointer stays valid until the next wg_* call on the same thread.
#[unsafe(no_mangle)]
pub extern "C" fn wg_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// A static name for a status code (an int, so that any value a caller passes is safe).
#[unsafe(no_mangle)]
pub extern "C" fn wg_status_name(status: std::ffi::c_int) -> *const c_char {
    match status {
        0 => c"ok".as_ptr(),
        1 => c"invalid argument".as_ptr(),
        2 => c"invalid parameter".as_ptr(),
        3 => c"diverged".as_ptr(),
        4 => c"step budget exhausted".as_ptr(),
        5 => c"internal error".as_ptr(),
        _ => c"unknown status".as_ptr(),
    }
}

#[cfg(test)]
mod tests {
    use super::WgParams;
    use wormgear::{PARAMETERS, Params};

    #[test]
    fn native_parameter_struct_maps_every_field() {
        // Give every parameter a distinct valid value, round-trip through the C struct.
        let mut p = Params::default();
        for (k, spec) in PARAMETERS.iter().enumerate() {
            let v = match spec.rule {
                wormgear::params::Rule::UnitFraction => 0.01 * (k + 1) as f64,
                wormgear::params::Rule::AcuteAngle => 0.3 + 0.001 * k as f64,
                wormgear::params::Rule::Count => 3.0 + k as f64,
                // A speed that keeps the mesh frequency within range at omega_n = 30 rad/s.
                _ if spec.name == "worm_speed" => 1000.0 + k as f64,
                _ => spec.default * 1.1 + k as f64,
            };
            p.set(spec.name, v).unwrap();
        }
        // The time scale near sqrt(Km / M1) (distinct from the automatic 0), so that the
        // frequencies stay within the model's range.
        p.natural_frequency = 1.01 * (p.mesh_stiffness / p.worm_mass).sqrt();
        p.formulation = wormgear::Formulation::SeedLiteral;
        let c = WgParams::from(&p);
        assert_eq!(c.to_params().unwrap(), p);
        assert_eq!(size_of::<WgParams>(), 8 * PARAMETERS.len() + 8);
        let mut bad = c;
        bad.worm_mass = 0.0;
        assert!(bad.to_params().unwrap_err().to_string().contains("worm_mass"));
    }
}
