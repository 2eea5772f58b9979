/*
 * wormgear: worm-gear pair dynamics as FMI 2.0 and 3.0 FMUs and a native C API.
 *
 * Generated from the Rust source by capi/tests/header.rs (cbindgen with capi/cbindgen.toml
 * for the wg_* API; the fmi2* prototypes from the fmi crate's list of exports). Do not edit.
 *
 * Two APIs, in two binaries:
 *  - the native wg_* API of libwormgear (link -lwormgear; wormgear.dll on Windows):
 *    wg_params_default, wg_model_new, wg_model_step, wg_model_set_inputs, wg_model_outputs,
 *    wg_bifurcation_point, wg_model_free, wg_last_error, wg_status_name;
 *  - the 44 fmi2* functions of FMI 2.0 Co-Simulation and Model Exchange, exported by the FMU's
 *    binary (load binaries/<platform>/WormGear.so from WormGear.fmu, or link -lwormgear_fmu);
 *    it exports the 75 fmi3* functions of FMI 3.0 too, declared by the standard's
 *    fmi3Functions.h. Each binary exports its own API and nothing else.
 */

#ifndef WORMGEAR_H
#define WORMGEAR_H

#include <stddef.h>
#include <stdint.h>
/*
 * FMI 2.0 types. If the official FMI 2.0 headers were included before this one, their
 * typedefs are used and any prototype mismatch below is a compile error; otherwise this
 * header declares the same types itself.
 */
#if !defined(fmi2TypesPlatform_h)
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0
#endif
#if !defined(fmi2FunctionTypes_h)
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;
#endif


/**
 * The result codes of the native C API (`wg_*`); `ErrorKind::info` says which each kind
 * of failure returns.
 */
typedef enum {
  WG_STATUS_OK = 0,
  /**
   * A null pointer, a non-finite or negative step, a bad option.
   */
  WG_STATUS_INVALID_ARGUMENT = 1,
  /**
   * A parameter out of range (the message names it).
   */
  WG_STATUS_INVALID_PARAMETER = 2,
  /**
   * The trajectory diverged; the model keeps its last good state.
   */
  WG_STATUS_DIVERGED = 3,
  /**
   * The solver's step budget ran out before the target time.
   */
  WG_STATUS_STEP_BUDGET_EXHAUSTED = 4,
  /**
   * A bug: a panic was caught at the boundary.
   */
  WG_STATUS_INTERNAL_ERROR = 5,
} WgStatus;

/**
 * Whether a bifurcation point's classification is established.
 */
typedef enum {
  /**
   * Periodic (confirmed), chaotic (established) or quasi-periodic.
   */
  WG_POINT_STATUS_OK = 0,
  /**
   * Neither a period nor chaos was established within the bounds.
   */
  WG_POINT_STATUS_UNSETTLED = 1,
} WgPointStatus;

/**
 * An opaque model handle.
 */
typedef struct WgModel WgModel;

/**
 * SI parameters (docs/parameters.md's table: same names, same units).
 */
typedef struct {
  double characteristic_length;
  double backlash;
  double support_clearance;
  double input_torque;
  double load_torque;
  double load_torque_fluctuation;
  double transmission_error_amplitude;
  double transmission_error_phase;
  double mesh_stiffness;
  double mesh_stiffness_fluctuation;
  double mesh_stiffness_phase;
  double mesh_damping_ratio;
  double normal_module;
  double worm_threads;
  double wheel_teeth;
  double worm_pitch_diameter;
  double normal_pressure_angle;
  double worm_mass;
  double worm_inertia;
  double wheel_mass;
  double wheel_inertia;
  double worm_support_stiffness_x;
  double worm_support_stiffness_y;
  double worm_support_stiffness_z;
  double wheel_support_stiffness_x;
  double wheel_support_stiffness_y;
  double wheel_support_stiffness_z;
  double support_damping_ratio;
  double worm_torsional_damping_ratio;
  double wheel_torsional_damping_ratio;
  double natural_frequency;
  double worm_speed;
  double initial_worm_speed;
  /**
   * 1 = Newton-consistent (default), 2 = seed-literal.
   */
  int32_t formulation;
  /**
   * 1 = prescribed frequency (default: `worm_speed` sets the mesh frequency), 2 = shaft
   * angle (the mesh phase follows the worm's own angle; docs/model.md §8).
   */
  int32_t excitation_mode;
} WgParams;

/**
 * Solver settings; pass NULL for the defaults (rtol 1e-8, atol 1e-10, automatic max step).
 */
typedef struct {
  double relative_tolerance;
  /**
   * In units of the characteristic length.
   */
  double absolute_tolerance;
  /**
   * Largest internal step (s); 0 = a tenth of the forcing period.
   */
  double max_step;
} WgSolverOptions;

/**
 * The inputs of the shaft ports, held constant over each step until set again.
 */
typedef struct {
  /**
   * Torque the driver puts on the worm shaft (N·m).
   */
  double input_torque;
  /**
   * Torque the load puts on the wheel shaft, positive when it resists (N·m).
   */
  double load_torque;
  /**
   * Prescribed worm speed (rad/s); prescribed-frequency mode only: in shaft-angle mode the
   * speed is a state, and a value different from the current one is refused.
   */
  double worm_speed;
} WgInputs;

/**
 * Outputs in SI units at the model's current time.
 */
typedef struct {
  /**
   * Time (s).
   */
  double time;
  /**
   * Dynamic mesh deflection Xn (m) and its dimensionless value xn = Xn / b_c.
   */
  double mesh_deflection;
  double xn;
  /**
   * dxn/dτ (dimensionless).
   */
  double xn_dot;
  /**
   * Dynamic mesh force Fm (N).
   */
  double mesh_force;
  /**
   * Fm over the static (mean load path) mesh force; 0 when that is 0 or too small to
   * divide by.
   */
  double dynamic_factor;
  /**
   * Static mesh force of the mean load path (N).
   */
  double static_mesh_force;
  /**
   * Support forces (N): worm x, y, z, wheel x, y, z.
   */
  double support_forces[6];
  /**
   * Translational displacements (m) and velocities (m/s), same order.
   */
  double displacements[6];
  double velocities[6];
  /**
   * Vibratory rotations (rad) and their rates (rad/s): worm, wheel.
   */
  double rotations[2];
  double rotation_rates[2];
  /**
   * Dimensionless mesh frequency ω.
   */
  double omega;
  /**
   * Flank contact: 1 drive side, 0 separated, -1 back side.
   */
  int32_t contact_state;
  /**
   * Impacts (entries into flank contact, both sides) since the start.
   */
  uint64_t impact_count;
  /**
   * Absolute shaft speeds (rad/s) and angles (rad) in each shaft's driving sense: the
   * nominal motion plus the vibration. The wheel turns at the kinematic ratio z1/z2.
   */
  double worm_shaft_speed;
  double worm_shaft_angle;
  double wheel_shaft_speed;
  double wheel_shaft_angle;
  /**
   * Torque the mesh puts on each shaft (N·m), positive in the shaft's driving sense: on
   * the worm it resists (about -a1 R1 Fm), on the wheel it drives (a3 R2 Fm).
   */
  double worm_mesh_torque;
  double wheel_mesh_torque;
  /**
   * Power (W) of the input torque on the worm shaft, delivered to the load torque on the
   * wheel shaft, and dissipated by the dampers.
   */
  double input_power;
  double output_power;
  double dissipated_power;
  /**
   * Energy stored in the pair (J): kinetic (absolute speeds) and elastic.
   */
  double stored_energy;
  /**
   * Mesh frequency Omega (rad/s): z1 times the prescribed speed, or the shaft's.
   */
  double mesh_frequency;
  /**
   * Mesh phase (rad) reduced to [0, 2pi).
   */
  double mesh_phase;
} WgOutputs;

/**
 * Summary of one bifurcation point.
 */
typedef struct {
  /**
   * Whether the classification is established.
   */
  WgPointStatus status;
  /**
   * Period n of the response (section recurrence), 0 unless periodic.
   */
  uint32_t period;
  /**
   * 1 if chaos was established (the Lyapunov exponent's lower bound is above the
   * threshold), else 0.
   */
  int32_t chaotic;
  /**
   * The largest Lyapunov exponent per unit τ and the half-width of its uncertainty;
   * NaN where it was not computed (periodic points).
   */
  double lyapunov;
  double lyapunov_half_width;
  /**
   * Periods actually run: the transient, then the record.
   */
  uint32_t transient_periods;
  uint32_t record_periods;
  /**
   * Section points written to the caller's arrays.
   */
  size_t points_written;
  double impacts_drive_per_period;
  double impacts_back_per_period;
  double xn_min;
  double xn_max;
} WgPointSummary;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

/**
 * Fills `out` with the default parameters (docs/model.md, section 5).
 *
 * # Safety
 * `out` must be NULL or point to a writable `WgParams`.
 */
WgStatus wg_params_default(WgParams *out);

/**
 * Creates a model at time 0 in static equilibrium. `options` may be NULL.
 *
 * # Safety
 * `params` must be NULL or point to a `WgParams`, `options` NULL or to a
 * `WgSolverOptions`, `out` NULL or to a writable `WgModel *`.
 */
WgStatus wg_model_new(const WgParams *params,
                      const WgSolverOptions *options,
                      WgModel **out);

/**
 * Advances by `dt` seconds (> 0), landing exactly on the new time.
 *
 * # Safety
 * `model` must be NULL or a model from `wg_model_new` not yet freed, used by one thread at
 * a time.
 */
WgStatus wg_model_step(WgModel *model,
                       double dt);

/**
 * Sets the inputs from the model's current time on (a drivetrain host calls it between
 * steps with the torques of the motor and load it couples). All or nothing: refused
 * values (non-finite, out of range, a prescribed speed in shaft-angle mode) change nothing.
 *
 * # Safety
 * `model` as in `wg_model_step`; `inputs` NULL or pointing to a readable `WgInputs`.
 */
WgStatus wg_model_set_inputs(WgModel *model,
                             const WgInputs *inputs);

/**
 * Reads the outputs at the model's current time.
 *
 * # Safety
 * `model` as in `wg_model_step`; `out` NULL or pointing to a writable `WgOutputs`.
 */
WgStatus wg_model_outputs(const WgModel *model,
                          WgOutputs *out);

/**
 * Frees a model (NULL is ignored).
 *
 * # Safety
 * `model` must be NULL or a model from `wg_model_new` not yet freed; it must not be used
 * afterwards.
 */
void wg_model_free(WgModel *model);

/**
 * Runs one bifurcation point at dimensionless mesh frequency `omega` from the static
 * equilibrium, with the adaptive settling of the CLI's sweeps: the transient ends when the
 * Poincaré section has settled (at most `transient_periods`, or 1500 while it is visibly
 * converging), the record goes on until the
 * period is confirmed or chaos is established (at most `record_periods`). The recorded
 * section points (xn, xn') are written to `xn` and `xn_dot` (up to `capacity` each; either
 * may be NULL when `capacity` is 0), and a summary.
 *
 * # Safety
 * `params` and `summary` must be NULL or valid (`summary` writable); `xn` and `xn_dot` must
 * each point to `capacity` writable doubles (either may be NULL when `capacity` is 0).
 */
WgStatus wg_bifurcation_point(const WgParams *params,
                              double omega,
                              uint32_t transient_periods,
                              uint32_t record_periods,
                              double *xn,
                              double *xn_dot,
                              size_t capacity,
                              WgPointSummary *summary);

/**
 * The message of the last failed wg_* call on this thread ("" after a success). The
 * pointer stays valid until the next wg_* call on the same thread.
 */
const char *wg_last_error(void);

/**
 * A static name for a status code (an int, so that any value a caller passes is safe).
 */
const char *wg_status_name(int status);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus


/*
 * The FMI 2.0 functions of the FMU's binary (WormGear.so, libwormgear_fmu), in the order of
 * the standard's fmi2FunctionTypes.h.
 */

#ifdef __cplusplus
extern "C" {
#endif  // __cplusplus

/**
 * "default": the FMI 2.0 standard types.
 */
const char *fmi2GetTypesPlatform(void);

/**
 * "2.0".
 */
const char *fmi2GetVersion(void);

/**
 * # Safety
 * `categories` must be NULL (with `nCategories` = 0) or point to `nCategories` pointers,
 * each NULL or a NUL-terminated string.
 */
fmi2Status fmi2SetDebugLogging(fmi2Component c,
                               fmi2Boolean loggingOn,
                               size_t nCategories,
                               const fmi2String *categories);

/**
 * Creates a Co-Simulation instance, or returns NULL (with a logged reason where a logger
 * was given).
 *
 * # Safety
 * `instanceName` and `fmuGUID` must be NULL or NUL-terminated strings; `functions` must be
 * NULL or point to a callback struct that stays valid for the instance's lifetime, whose
 * logger (if any) is a function of the FMI logger type.
 */
fmi2Component fmi2Instantiate(fmi2String instanceName,
                              fmi2Type fmuType,
                              fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible,
                              fmi2Boolean loggingOn);

/**
 * Frees an instance and every FMU state it still holds (NULL and unknown pointers are
 * ignored).
 *
 * # Safety
 * `c` must be NULL or a component from fmi2Instantiate; no other call may run on it.
 */
void fmi2FreeInstance(fmi2Component c);

/**
 * Sets the start time and the tolerance (the solver's relative tolerance).
 */
fmi2Status fmi2SetupExperiment(fmi2Component c,
                               fmi2Boolean toleranceDefined,
                               fmi2Real tolerance,
                               fmi2Real startTime,
                               fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime);

/**
 * fmi2EnterInitializationMode.
 */
fmi2Status fmi2EnterInitializationMode(fmi2Component c);

/**
 * fmi2ExitInitializationMode.
 */
fmi2Status fmi2ExitInitializationMode(fmi2Component c);

/**
 * fmi2Terminate.
 */
fmi2Status fmi2Terminate(fmi2Component c);

/**
 * fmi2Reset.
 */
fmi2Status fmi2Reset(fmi2Component c);

/**
 * # Safety
 * `vr` must point to `nvr` value references and `value` to `nvr` writable doubles (either
 * may be NULL when `nvr` is 0).
 */
fmi2Status fmi2GetReal(fmi2Component c,
                       const fmi2ValueReference *vr,
                       size_t nvr,
                       fmi2Real *value);

/**
 * # Safety
 * As [`fmi2GetReal`], with `value` pointing to `nvr` writable ints.
 */
fmi2Status fmi2GetInteger(fmi2Component c,
                          const fmi2ValueReference *vr,
                          size_t nvr,
                          fmi2Integer *value);

/**
 * # Safety
 * As [`fmi2GetReal`], with `value` pointing to `nvr` writable fmi2Booleans.
 */
fmi2Status fmi2GetBoolean(fmi2Component c,
                          const fmi2ValueReference *vr,
                          size_t nvr,
                          fmi2Boolean *value);

/**
 * This FMU has no String variables: an empty list succeeds, any value reference is unknown.
 *
 * # Safety
 * As [`fmi2GetReal`], with `value` pointing to `nvr` writable string pointers.
 */
fmi2Status fmi2GetString(fmi2Component c,
                         const fmi2ValueReference *vr,
                         size_t nvr,
                         fmi2String *value);

/**
 * All or nothing: the values are checked (each, and the model they make together) before
 * any is taken.
 *
 * # Safety
 * `vr` must point to `nvr` value references and `value` to `nvr` doubles (either may be
 * NULL when `nvr` is 0).
 */
fmi2Status fmi2SetReal(fmi2Component c,
                       const fmi2ValueReference *vr,
                       size_t nvr,
                       const fmi2Real *value);

/**
 * # Safety
 * As [`fmi2SetReal`], with `value` pointing to `nvr` ints.
 */
fmi2Status fmi2SetInteger(fmi2Component c,
                          const fmi2ValueReference *vr,
                          size_t nvr,
                          const fmi2Integer *value);

/**
 * Sets Boolean values (this FMU has none that can be set: an empty list succeeds,
 * anything else is refused).
 *
 * # Safety
 * As [`fmi2SetReal`], with `value` pointing to `nvr` fmi2Booleans.
 */
fmi2Status fmi2SetBoolean(fmi2Component c,
                          const fmi2ValueReference *vr,
                          size_t nvr,
                          const fmi2Boolean *value);

/**
 * This FMU has no String variables: an empty list succeeds, any value reference is unknown.
 *
 * # Safety
 * As [`fmi2SetReal`], with `value` pointing to `nvr` string pointers.
 */
fmi2Status fmi2SetString(fmi2Component c,
                         const fmi2ValueReference *vr,
                         size_t nvr,
                         const fmi2String *value);

/**
 * Saves the instance's state into `*FMUstate`: a new state if it is NULL, else the state
 * it points to (which must be one of this FMU's).
 *
 * # Safety
 * `FMUstate` must point to a writable fmi2FMUstate.
 */
fmi2Status fmi2GetFMUstate(fmi2Component c,
                           fmi2FMUstate *FMUstate);

/**
 * # Safety
 * `FMUstate` must be NULL or a value this FMU returned (anything else is refused).
 */
fmi2Status fmi2SetFMUstate(fmi2Component c,
                           fmi2FMUstate FMUstate);

/**
 * Frees `*FMUstate` and sets it to NULL (a NULL state is fine).
 *
 * # Safety
 * `FMUstate` must point to a writable fmi2FMUstate.
 */
fmi2Status fmi2FreeFMUstate(fmi2Component c,
                            fmi2FMUstate *FMUstate);

/**
 * # Safety
 * `size` must point to a writable size_t; `FMUstate` as in [`fmi2SetFMUstate`].
 */
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c,
                                      fmi2FMUstate FMUstate,
                                      size_t *size);

/**
 * # Safety
 * `serializedState` must point to `size` writable bytes; `FMUstate` as in
 * [`fmi2SetFMUstate`].
 */
fmi2Status fmi2SerializeFMUstate(fmi2Component c,
                                 fmi2FMUstate FMUstate,
                                 fmi2Byte *serializedState,
                                 size_t size);

/**
 * Checks a serialized state as strictly as the setters would check its values, and stores
 * it into `*FMUstate` (a new state if NULL).
 *
 * # Safety
 * `serializedState` must point to `size` readable bytes; `FMUstate` to a writable
 * fmi2FMUstate.
 */
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c,
                                   const fmi2Byte *serializedState,
                                   size_t size,
                                   fmi2FMUstate *FMUstate);

/**
 * Not provided (fmi2Error after the state check).
 */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                        const fmi2ValueReference *vUnknown_ref,
                                        size_t nUnknown,
                                        const fmi2ValueReference *vKnown_ref,
                                        size_t nKnown,
                                        const fmi2Real *dvKnown,
                                        fmi2Real *dvUnknown);

/**
 * Event Mode, from Continuous-Time Mode (a state, time or step event).
 */
fmi2Status fmi2EnterEventMode(fmi2Component c);

/**
 * The discrete update of Event Mode: the contact modes switch here, and nowhere else.
 *
 * # Safety
 * `fmi2eventInfo` must point to a writable fmi2EventInfo.
 */
fmi2Status fmi2NewDiscreteStates(fmi2Component c,
                                 fmi2EventInfo *fmi2eventInfo);

/**
 * fmi2EnterContinuousTimeMode.
 */
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c);

/**
 * # Safety
 * `enterEventMode` and `terminateSimulation` must point to writable fmi2Booleans.
 */
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation);

/**
 * fmi2SetTime.
 */
fmi2Status fmi2SetTime(fmi2Component c,
                       fmi2Real time);

/**
 * # Safety
 * `x` must point to `nx` readable reals.
 */
fmi2Status fmi2SetContinuousStates(fmi2Component c,
                                   const fmi2Real *x,
                                   size_t nx);

/**
 * # Safety
 * `derivatives` must point to `nx` writable reals.
 */
fmi2Status fmi2GetDerivatives(fmi2Component c,
                              fmi2Real *derivatives,
                              size_t nx);

/**
 * The switching functions as continuous residuals (never exactly 0).
 *
 * # Safety
 * `eventIndicators` must point to `ni` writable reals.
 */
fmi2Status fmi2GetEventIndicators(fmi2Component c,
                                  fmi2Real *eventIndicators,
                                  size_t ni);

/**
 * # Safety
 * `x` must point to `nx` writable reals.
 */
fmi2Status fmi2GetContinuousStates(fmi2Component c,
                                   fmi2Real *x,
                                   size_t nx);

/**
 * # Safety
 * `x_nominal` must point to `nx` writable reals.
 */
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c,
                                             fmi2Real *x_nominal,
                                             size_t nx);

/**
 * Not provided (fmi2Error after the state check).
 */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                       const fmi2ValueReference *vr,
                                       size_t nvr,
                                       const fmi2Integer *order,
                                       const fmi2Real *value);

/**
 * Not provided (fmi2Error after the state check).
 */
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                        const fmi2ValueReference *vr,
                                        size_t nvr,
                                        const fmi2Integer *order,
                                        fmi2Real *value);

/**
 * Integrates from `currentCommunicationPoint` (which must be the instance's time) over
 * `communicationStepSize` seconds, landing exactly on the end.
 */
fmi2Status fmi2DoStep(fmi2Component c,
                      fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint);

/**
 * Never allowed: fmi2DoStep is synchronous, so no step is ever in progress.
 */
fmi2Status fmi2CancelStep(fmi2Component c);

/**
 * fmi2DoStepStatus: the status of the last fmi2DoStep.
 *
 * # Safety
 * `value` must point to a writable fmi2Status.
 */
fmi2Status fmi2GetStatus(fmi2Component c,
                         fmi2StatusKind s,
                         fmi2Status *value);

/**
 * fmi2LastSuccessfulTime: the last time the integration reached (after a Discard, where the
 * state stays).
 *
 * # Safety
 * `value` must point to a writable fmi2Real.
 */
fmi2Status fmi2GetRealStatus(fmi2Component c,
                             fmi2StatusKind s,
                             fmi2Real *value);

/**
 * There are no Integer statuses in FMI 2.0: fmi2Discard for every kind.
 *
 * # Safety
 * `value` is not written.
 */
fmi2Status fmi2GetIntegerStatus(fmi2Component c,
                                fmi2StatusKind s,
                                fmi2Integer *value);

/**
 * fmi2Terminated: true once a step was discarded (the integration cannot go on).
 *
 * # Safety
 * `value` must point to a writable fmi2Boolean.
 */
fmi2Status fmi2GetBooleanStatus(fmi2Component c,
                                fmi2StatusKind s,
                                fmi2Boolean *value);

/**
 * fmi2PendingStatus only, and no step is ever pending: fmi2Discard.
 *
 * # Safety
 * `value` is not written.
 */
fmi2Status fmi2GetStringStatus(fmi2Component c,
                               fmi2StatusKind s,
                               fmi2String *value);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* WORMGEAR_H */
