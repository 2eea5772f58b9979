//! Runs the FMU's default experiment through the FMI functions of the packed binary:
//! extracts `binaries/linux64/WormGear.so`, loads it with dlopen, and steps it over the
//! DefaultExperiment grid, writing every output to CSV. This is FFI (loading a C library),
//! so `unsafe` appears here, each block with its justification.

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use wormgear::fmi::variables::{Causality, Kind, variables};
use wormgear::fmi::xml::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, DEFAULT_TOLERANCE, guid};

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

struct Library(*mut c_void);

impl Library {
    fn open(path: &Path) -> Result<Self, String> {
        let c = CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| "path contains NUL".to_string())?;
        // SAFETY: `c` is a valid NUL-terminated path; dlopen has no other preconditions.
        let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if h.is_null() {
            // SAFETY: dlerror returns a thread-local NUL-terminated string or null.
            let msg = unsafe { libc::dlerror() };
            let msg = if msg.is_null() {
                "unknown dlopen error".to_string()
            } else {
                // SAFETY: non-null dlerror result is a valid C string.
                unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned()
            };
            return Err(format!("cannot load {}: {msg}", path.display()));
        }
        Ok(Self(h))
    }

    /// Looks up `name` and reinterprets it as `T`, a function pointer type.
    ///
    /// # Safety
    /// `T` must be the exact C signature of the symbol.
    unsafe fn symbol<T: Copy>(&self, name: &str) -> Result<T, String> {
        let c = CString::new(name).expect("symbol names have no NUL");
        // SAFETY: the handle is open; `c` is NUL-terminated.
        let p = unsafe { libc::dlsym(self.0, c.as_ptr()) };
        if p.is_null() {
            return Err(format!("the FMU binary does not export {name}"));
        }
        assert_eq!(std::mem::size_of::<T>(), std::mem::size_of::<*mut c_void>());
        // SAFETY: `T` is a function pointer type with the symbol's signature (caller's contract).
        Ok(unsafe { std::mem::transmute_copy::<*mut c_void, T>(&p) })
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: the handle came from dlopen and no function pointer outlives `self`.
        unsafe { libc::dlclose(self.0) };
    }
}

fn extract_binary(fmu: &Path, dir: &Path) -> Result<PathBuf, String> {
    let file = std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| e.to_string())?;
    let mut so = Vec::new();
    zip.by_name("binaries/linux64/WormGear.so")
        .map_err(|e| format!("the FMU has no linux64 binary: {e}"))?
        .read_to_end(&mut so)
        .map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let path = dir.join("WormGear.so");
    std::fs::write(&path, so).map_err(|e| e.to_string())?;
    Ok(path)
}

fn check(status: c_int, what: &str) -> Result<(), String> {
    if status == 0 {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}"))
    }
}

/// Runs the default experiment; returns the path of the CSV.
pub fn run_default_experiment(fmu: &Path, results: &Path) -> Result<PathBuf, String> {
    let so = extract_binary(fmu, &results.join("binary"))?;
    let lib = Library::open(&std::fs::canonicalize(&so).map_err(|e| e.to_string())?)?;
    // SAFETY: each type alias is the FMI 2.0 signature of the named function.
    let (instantiate, setup, enter, exit, do_step, get_real, get_integer, terminate, free) = unsafe {
        (
            lib.symbol::<InstantiateFn>("fmi2Instantiate")?,
            lib.symbol::<SetupFn>("fmi2SetupExperiment")?,
            lib.symbol::<PlainFn>("fmi2EnterInitializationMode")?,
            lib.symbol::<PlainFn>("fmi2ExitInitializationMode")?,
            lib.symbol::<DoStepFn>("fmi2DoStep")?,
            lib.symbol::<GetRealFn>("fmi2GetReal")?,
            lib.symbol::<GetIntegerFn>("fmi2GetInteger")?,
            lib.symbol::<PlainFn>("fmi2Terminate")?,
            lib.symbol::<FreeFn>("fmi2FreeInstance")?,
        )
    };
    let outputs: Vec<_> = variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let reals: Vec<c_uint> = outputs
        .iter()
        .filter(|v| v.kind == Kind::Real)
        .map(|v| v.value_reference)
        .collect();
    let ints: Vec<c_uint> = outputs
        .iter()
        .filter(|v| v.kind == Kind::Integer)
        .map(|v| v.value_reference)
        .collect();
    let mut header = vec!["time".to_string()];
    header.extend(outputs.iter().filter(|v| v.kind == Kind::Real).map(|v| v.name.clone()));
    header.extend(
        outputs
            .iter()
            .filter(|v| v.kind == Kind::Integer)
            .map(|v| v.name.clone()),
    );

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
    let c = unsafe { instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0) };
    if c.is_null() {
        return Err("fmi2Instantiate returned NULL".into());
    }
    let mut rows = Vec::new();
    let mut result = (|| -> Result<(), String> {
        // SAFETY: `c` is a live instance; the arrays passed below have the stated lengths.
        unsafe {
            check(
                setup(c, 1, DEFAULT_TOLERANCE, DEFAULT_START_TIME, 1, DEFAULT_STOP_TIME),
                "fmi2SetupExperiment",
            )?;
            check(enter(c), "fmi2EnterInitializationMode")?;
            check(exit(c), "fmi2ExitInitializationMode")?;
        }
        let steps = ((DEFAULT_STOP_TIME - DEFAULT_START_TIME) / DEFAULT_STEP_SIZE).round() as usize;
        let mut rv = vec![0.0; reals.len()];
        let mut iv = vec![0 as c_int; ints.len()];
        for k in 0..=steps {
            let t = DEFAULT_START_TIME + k as f64 * DEFAULT_STEP_SIZE;
            // SAFETY: as above.
            unsafe {
                check(get_real(c, reals.as_ptr(), reals.len(), rv.as_mut_ptr()), "fmi2GetReal")?;
                check(
                    get_integer(c, ints.as_ptr(), ints.len(), iv.as_mut_ptr()),
                    "fmi2GetInteger",
                )?;
            }
            rows.push((t, rv.clone(), iv.clone()));
            if k < steps {
                // SAFETY: as above.
                unsafe { check(do_step(c, t, DEFAULT_STEP_SIZE, 1), &format!("fmi2DoStep at t = {t}"))? };
            }
        }
        // SAFETY: as above.
        unsafe { check(terminate(c), "fmi2Terminate") }
    })();
    // SAFETY: `c` came from fmi2Instantiate and is freed exactly once.
    unsafe { free(c) };
    drop(lib);
    let csv = results.join("default_experiment.csv");
    let mut f = std::fs::File::create(&csv).map_err(|e| format!("cannot create {}: {e}", csv.display()))?;
    let mut text = header.join(",") + "\n";
    for (t, r, i) in &rows {
        let mut line = format!("{t}");
        for v in r {
            line.push_str(&format!(",{v}"));
        }
        for v in i {
            line.push_str(&format!(",{v}"));
        }
        text.push_str(&line);
        text.push('\n');
    }
    if let Err(e) = f.write_all(text.as_bytes()) {
        result = result.and(Err(e.to_string()));
    }
    result?;
    let col = |name: &str| header.iter().position(|h| h == name).map(|i| i - 1);
    if let (Some(fm), Some(last)) = (col("mesh_force"), rows.last()) {
        let half = &rows[rows.len() / 2..];
        let mean = half.iter().map(|r| r.1[fm]).sum::<f64>() / half.len() as f64;
        let impacts = col("impact_count").map(|i| last.2[i - reals.len()]).unwrap_or(0);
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
    Ok(csv)
}
