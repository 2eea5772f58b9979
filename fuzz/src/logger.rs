//! The checks on every message the FMU logs: the environment pointer and instance name given
//! at fmi2Instantiate, a status of the enum, a category of modelDescription.xml, enabled by
//! fmi2SetDebugLogging unless the status is fmi2Error or worse, and a message that is a
//! printf format with no conversions (src/logger.c formats it).

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{CStr, c_char, c_int, c_void};

unsafe extern "C" {
    /// src/logger.c: the variadic fmi2CallbackLogger handed to the FMU.
    pub fn fuzz_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// The log categories of modelDescription.xml, in its order.
pub fn categories() -> Vec<String> {
    const XML: &str = include_str!("../../modelDescription.xml");
    XML.split("<Category name=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .map(str::to_owned)
        .collect()
}

/// What the logger expects of, and saw from, the instance being fuzzed.
#[derive(Debug, Default)]
pub struct Log {
    /// The componentEnvironment given to fmi2Instantiate (compared, never followed).
    pub env: usize,
    pub instance_name: String,
    pub categories: Vec<String>,
    /// Per category: may it log below fmi2Error?
    pub enabled: Vec<bool>,
    /// Messages per status (OK, Warning, Discard, Error, Fatal).
    pub by_status: [u64; 5],
    pub violations: Vec<String>,
    pub last: String,
}

thread_local! {
    static LOG: RefCell<Option<Log>> = const { RefCell::new(None) };
}

/// Installs the expectations for a new instance (and drops the last one's).
pub fn install(log: Log) {
    LOG.with(|l| *l.borrow_mut() = Some(log));
}

/// Runs `f` on the current log (None when no instance is being fuzzed).
pub fn with<R>(f: impl FnOnce(&mut Log) -> R) -> Option<R> {
    LOG.with(|l| l.borrow_mut().as_mut().map(f))
}

fn c_text(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the FMU passes NUL-terminated strings valid during the logger call (FMI 2.0).
    unsafe { CStr::from_ptr(p) }.to_str().ok().map(str::to_owned)
}

/// Called by src/logger.c for every message.
///
/// # Safety
/// The string pointers must be NULL or NUL-terminated (the FMI logger contract).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fuzz_log_record(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    text: *const c_char,
    format_ok: c_int,
) {
    let name = c_text(instance_name);
    let seen = record(env, Some(name.clone()), status, category, text, format_ok != 0);
    debug_assert!(seen || name.is_some(), "a message with no instance being fuzzed");
}

/// FMI 3.0's logMessage callback (no instance name; the message is text, not a format).
///
/// # Safety
/// The string pointers must be NULL or NUL-terminated (the FMI logger contract).
pub unsafe extern "C" fn fuzz_log3(env: *mut c_void, status: c_int, category: *const c_char, text: *const c_char) {
    let _ = record(env, None, status, category, text, !text.is_null());
}

/// Checks one message against the current log's expectations; false if no instance is being
/// fuzzed. `name`: FMI 2.0's instance name (None: FMI 3.0 passes none).
fn record(
    env: *mut c_void,
    name: Option<Option<String>>,
    status: c_int,
    category: *const c_char,
    text: *const c_char,
    format_ok: bool,
) -> bool {
    let category = c_text(category);
    let text = c_text(text);
    with(|log| {
        let mut bad = Vec::new();
        if env as usize != log.env {
            bad.push(format!("componentEnvironment {env:p}, expected {:#x}", log.env));
        }
        if let Some(name) = name
            && name.as_deref() != Some(log.instance_name.as_str())
        {
            bad.push(format!("instance name {name:?}, expected {:?}", log.instance_name));
        }
        if !(0..=4).contains(&status) {
            bad.push(format!("status {status} is not an fmi2Status"));
        }
        match category
            .as_deref()
            .and_then(|c| log.categories.iter().position(|k| k == c))
        {
            None => bad.push(format!("category {category:?} is not in modelDescription.xml")),
            Some(i) if status < 3 && !log.enabled[i] => bad.push(format!(
                "category {category:?} logged with status {status} while disabled"
            )),
            Some(_) => {}
        }
        if !format_ok {
            bad.push("message is null or has a '%' conversion (a variadic argument would be read)".into());
        }
        match &text {
            Some(t) if !t.trim().is_empty() => log.last = t.clone(),
            _ => bad.push("empty message".into()),
        }
        if let Ok(s) = usize::try_from(status)
            && s < 5
        {
            log.by_status[s] += 1;
        }
        for b in bad {
            log.violations.push(format!("logger: {b} (message: {text:?})"));
        }
    })
    .is_some()
}
