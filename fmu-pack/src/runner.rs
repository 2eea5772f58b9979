//! Runs the FMU's default experiment through the FMI functions of the packed binary:
//! extracts `binaries/linux64/WormGear.so`, loads it (libloading), and steps it over the
//! DefaultExperiment grid, writing every output to CSV. This is FFI (loading a C library),
//! so `unsafe` appears here, each block with its justification.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use crate::error::{PackError, Result, io};
use libloading::{Library, Symbol};
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::io::Read;
use std::path::{Path, PathBuf};
use wormgear::fmu::config::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, DEFAULT_TOLERANCE};
use wormgear::fmu::variables::{Causality, Kind, variables};
use wormgear::fmu::xml::guid;

type Component = *mut c_void;
type InstantiateFn = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> Component;
type SetupFn = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
type PlainFn = unsafe extern "C" fn(Component) -> c_int;
type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type GetRealFn = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int;
type GetIntegerFn = unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> c_int;
type FreeFn = unsafe extern "C" fn(Component);

/// The FMI callback struct. The logger is left null (the FMU accepts that), because a
/// C-variadic callback cannot be defined in stable Rust; failures are read from the status.
#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

/// The FMI functions the run needs, borrowed from the loaded library.
struct Functions<'lib> {
    instantiate: Symbol<'lib, InstantiateFn>,
    setup: Symbol<'lib, SetupFn>,
    enter: Symbol<'lib, PlainFn>,
    exit: Symbol<'lib, PlainFn>,
    do_step: Symbol<'lib, DoStepFn>,
    get_real: Symbol<'lib, GetRealFn>,
    get_integer: Symbol<'lib, GetIntegerFn>,
    terminate: Symbol<'lib, PlainFn>,
    free: Symbol<'lib, FreeFn>,
}

impl<'lib> Functions<'lib> {
    /// # Safety
    /// `lib` must be an FMI 2.0 binary: each symbol must have the standard's signature.
    unsafe fn load(lib: &'lib Library) -> Result<Self> {
        // SAFETY: the caller's contract; the symbols borrow `lib`, so they cannot outlive it.
        unsafe {
            Ok(Functions {
                instantiate: lib.get(b"fmi2Instantiate")?,
                setup: lib.get(b"fmi2SetupExperiment")?,
                enter: lib.get(b"fmi2EnterInitializationMode")?,
                exit: lib.get(b"fmi2ExitInitializationMode")?,
                do_step: lib.get(b"fmi2DoStep")?,
                get_real: lib.get(b"fmi2GetReal")?,
                get_integer: lib.get(b"fmi2GetInteger")?,
                terminate: lib.get(b"fmi2Terminate")?,
                free: lib.get(b"fmi2FreeInstance")?,
            })
        }
    }
}

fn extract_binary(fmu: &Path, dir: &Path) -> Result<PathBuf> {
    let file = std::fs::File::open(fmu).map_err(io("open", fmu))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let mut so = Vec::new();
    zip.by_name("binaries/linux64/WormGear.so")?
        .read_to_end(&mut so)
        .map_err(io("read the binary in", fmu))?;
    std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    let path = dir.join("WormGear.so");
    std::fs::write(&path, so).map_err(io("write", &path))?;
    Ok(path)
}

fn check(status: c_int, what: &str) -> Result<()> {
    if status == 0 {
        Ok(())
    } else {
        Err(PackError::Fmi {
            call: what.to_string(),
            status,
        })
    }
}

/// Runs the default experiment; returns the path of the CSV.
/// The outputs a run records: the Real ones, then the Integer ones, by value reference, and
/// the CSV header (time, then their names).
struct Columns {
    reals: Vec<c_uint>,
    ints: Vec<c_uint>,
    header: Vec<String>,
}

impl Columns {
    fn of_outputs() -> Self {
        let outputs: Vec<_> = variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .collect();
        let of = |kind: Kind| outputs.iter().filter(move |v| v.kind == kind);
        let mut header = vec!["time".to_string()];
        header.extend(of(Kind::Real).map(|v| v.name.clone()));
        header.extend(of(Kind::Integer).map(|v| v.name.clone()));
        Self {
            reals: of(Kind::Real).map(|v| v.value_reference).collect(),
            ints: of(Kind::Integer).map(|v| v.value_reference).collect(),
            header,
        }
    }
}

/// One row: the time, the Real outputs, the Integer outputs.
type Row = (f64, Vec<f64>, Vec<c_int>);

/// The default experiment through the packed binary's fmi2* functions, from its
/// `DefaultExperiment`, every output read after each step; returns the CSV's path.
pub fn run_default_experiment(fmu: &Path, results: &Path) -> Result<PathBuf> {
    let so = extract_binary(fmu, &results.join("binary"))?;
    let so = std::fs::canonicalize(&so).map_err(io("resolve", &so))?;
    // SAFETY: loading runs the library's initializers; WormGear.so (this FMU) has none that
    // could misbehave.
    let lib = unsafe { Library::new(&so) }?;
    // SAFETY: the binary is an FMI 2.0 FMU's: each symbol has the standard's signature.
    let f = unsafe { Functions::load(&lib) }?;
    let cols = Columns::of_outputs();
    let callbacks = Callbacks {
        logger: std::ptr::null(),
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: std::ptr::null_mut(),
    };
    let name = c"fmu-pack";
    let guid = CString::new(guid()).expect("GUID has no NUL");
    // SAFETY: valid NUL-terminated strings and a callback struct that outlives the instance.
    let c = unsafe { (f.instantiate)(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0) };
    if c.is_null() {
        return Err(PackError::Instantiate);
    }
    let mut rows = Vec::new();
    let result = simulate(&f, c, &cols, &mut rows);
    // SAFETY: `c` came from fmi2Instantiate and is freed exactly once.
    unsafe { (f.free)(c) };
    result?;
    let csv_path = results.join("default_experiment.csv");
    write_csv(&csv_path, &cols.header, &rows)?;
    report(&cols, &rows);
    Ok(csv_path)
}

/// Sets the experiment up, then steps it to the end, reading every output at every
/// communication point.
fn simulate(f: &Functions, c: Component, cols: &Columns, rows: &mut Vec<Row>) -> Result<()> {
    // SAFETY: `c` is a live instance; the arrays passed below have the stated lengths.
    unsafe {
        check(
            (f.setup)(c, 1, DEFAULT_TOLERANCE, DEFAULT_START_TIME, 1, DEFAULT_STOP_TIME),
            "fmi2SetupExperiment",
        )?;
        check((f.enter)(c), "fmi2EnterInitializationMode")?;
        check((f.exit)(c), "fmi2ExitInitializationMode")?;
    }
    let (reals, ints) = (&cols.reals, &cols.ints);
    let steps = ((DEFAULT_STOP_TIME - DEFAULT_START_TIME) / DEFAULT_STEP_SIZE).round() as usize;
    let mut rv = vec![0.0; reals.len()];
    let mut iv = vec![0 as c_int; ints.len()];
    for k in 0..=steps {
        let t = DEFAULT_START_TIME + k as f64 * DEFAULT_STEP_SIZE;
        // SAFETY: as above.
        unsafe {
            check(
                (f.get_real)(c, reals.as_ptr(), reals.len(), rv.as_mut_ptr()),
                "fmi2GetReal",
            )?;
            check(
                (f.get_integer)(c, ints.as_ptr(), ints.len(), iv.as_mut_ptr()),
                "fmi2GetInteger",
            )?;
        }
        rows.push((t, rv.clone(), iv.clone()));
        if k < steps {
            // SAFETY: as above.
            unsafe {
                check(
                    (f.do_step)(c, t, DEFAULT_STEP_SIZE, 1),
                    &format!("fmi2DoStep at t = {t}"),
                )?;
            };
        }
    }
    // SAFETY: as above.
    unsafe { check((f.terminate)(c), "fmi2Terminate") }
}

fn write_csv(path: &Path, header: &[String], rows: &[Row]) -> Result<()> {
    let mut csv = csv::Writer::from_path(path)?;
    csv.write_record(header)?;
    for (t, r, i) in rows {
        let fields = std::iter::once(t.to_string())
            .chain(r.iter().map(f64::to_string))
            .chain(i.iter().map(i32::to_string));
        csv.write_record(fields)?;
    }
    csv.flush().map_err(io("write", path))
}

/// One line about the run: its rows, the mean mesh force of its second half, its impacts.
fn report(cols: &Columns, rows: &[Row]) {
    let col = |name: &str| cols.header.iter().position(|h| h == name).map(|i| i - 1);
    if let (Some(fm), Some(last)) = (col("mesh_force"), rows.last()) {
        let half = &rows[rows.len() / 2..];
        let mean = half.iter().map(|r| r.1[fm]).sum::<f64>() / half.len() as f64;
        let impacts = col("impact_count").map(|i| last.2[i - cols.reals.len()]).unwrap_or(0);
        eprintln!(
            "fmu-pack: default experiment {}..{} s, step {} s: {} rows; mean mesh force over the second half {:.1} N; {} impacts",
            DEFAULT_START_TIME,
            DEFAULT_STOP_TIME,
            DEFAULT_STEP_SIZE,
            rows.len(),
            mean,
            impacts
        );
    }
}
