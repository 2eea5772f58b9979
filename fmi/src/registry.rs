//! The live instances and FMU states behind the C pointers of one API (FMI 2.0's exports
//! have one registry, FMI 3.0's another, so that a pointer of one is never driven through
//! the other): a pointer is followed only if this registry made it and has not freed it.
//! With `ffi_toolkit.rs` and the two `ffi.rs` this is the only place with `unsafe`.
//!
//! [`Registry::guarded`] is the one way into an instance: the pointer must be live, the call
//! sequence is checked **before** any array argument is looked at, and the call runs inside
//! the panic boundary (a panic becomes the Fatal status with its message logged).

#![allow(unsafe_code)]

use crate::ffi_toolkit::{catch, inject_fault};
use crate::instance::{Component, Func, SavedState, Standard, Status};
use std::collections::{HashMap, HashSet};
use std::ffi::c_void;
use std::sync::{Mutex, MutexGuard};

/// An instance behind an instance pointer.
pub type Boxed = Box<dyn Component>;
/// A saved state behind an FMU-state pointer.
pub type State = Box<dyn SavedState>;

/// Why a state pointer is not followed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotOurs {
    /// Null, freed, or never made by this FMU's API.
    Unknown,
    /// A live state of another instance.
    OtherInstance,
}

impl NotOurs {
    /// The reason, after the argument's name ("FMUstate is ...").
    pub fn reason(self) -> &'static str {
        match self {
            Self::Unknown => {
                "is null or not a live FMU state of this FMU (one made through this FMI version's functions and not freed)"
            }
            Self::OtherInstance => {
                "is an FMU state of another instance (a state is set, freed and serialized by the \
                 instance that saved it; serialize it to move it to another)"
            }
        }
    }
}

pub struct Registry {
    /// The live instances (their addresses).
    instances: Mutex<Option<HashSet<usize>>>,
    /// The live FMU states, each with the instance that made it.
    states: Mutex<Option<HashMap<usize, usize>>>,
}

/// A registry's set, even if a panic poisoned its lock (the sets stay consistent: every
/// change is one insert or remove).
fn lock<T: Default>(m: &Mutex<Option<T>>) -> MutexGuard<'_, Option<T>> {
    let mut g = m.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    g.get_or_insert_with(T::default);
    g
}

impl Registry {
    pub const fn new() -> Self {
        Self {
            instances: Mutex::new(None),
            states: Mutex::new(None),
        }
    }

    fn is_instance(&self, c: *mut c_void) -> bool {
        lock(&self.instances)
            .as_ref()
            .is_some_and(|s| s.contains(&(c as usize)))
    }

    /// Registers a new instance and returns its pointer.
    pub fn insert(&self, inst: Boxed) -> *mut c_void {
        let p = Box::into_raw(Box::new(inst)).cast::<c_void>();
        lock(&self.instances).as_mut().expect("initialised").insert(p as usize);
        p
    }

    /// Frees an instance and every FMU state it still holds (null and unknown pointers are
    /// ignored).
    pub fn free(&self, c: *mut c_void) {
        if !lock(&self.instances)
            .as_mut()
            .expect("initialised")
            .remove(&(c as usize))
        {
            return;
        }
        let held: Vec<usize> = lock(&self.states)
            .as_ref()
            .map(|m| m.iter().filter(|(_, o)| **o == c as usize).map(|(s, _)| *s).collect())
            .unwrap_or_default();
        for s in held {
            self.free_state(c, s as *mut c_void);
        }
        // SAFETY: `c` was registered, so it came from Box::into_raw in `insert`; it was just
        // removed from the registry, so this is the only free.
        drop(unsafe { Box::from_raw(c.cast::<Boxed>()) });
    }

    /// How many FMU states made by `c` are alive (none once `c` is freed): for diagnostics
    /// and the test that freeing an instance frees the states it still holds.
    pub fn states_of(&self, c: *mut c_void) -> usize {
        lock(&self.states)
            .as_ref()
            .map_or(0, |m| m.values().filter(|o| **o == c as usize).count())
    }

    pub fn new_state(&self, owner: *mut c_void, snap: State) -> *mut c_void {
        let p = Box::into_raw(Box::new(snap)).cast::<c_void>();
        lock(&self.states)
            .as_mut()
            .expect("initialised")
            .insert(p as usize, owner as usize);
        p
    }

    /// The snapshot behind the state pointer `s`, if this registry made it for `owner` and
    /// has not freed it. A state of another live instance is refused too: FMI pairs a state
    /// with the instance that saved it, and calls on different instances may run on different
    /// threads, so following it would alias that instance's state (serializing moves a state
    /// between instances).
    ///
    /// # Safety
    /// The caller must not hold another reference to the same state (FMI serializes the
    /// calls on one instance, and a state is only reached through its owner).
    pub unsafe fn state<'a>(&self, owner: *mut c_void, s: *mut c_void) -> Result<&'a mut State, NotOurs> {
        match lock(&self.states).as_ref().and_then(|m| m.get(&(s as usize))) {
            None => return Err(NotOurs::Unknown),
            Some(o) if *o != owner as usize => return Err(NotOurs::OtherInstance),
            Some(_) => {}
        }
        // SAFETY: registered pointers come from Box::into_raw in `new_state` and are removed
        // from the registry before they are freed; this one belongs to the calling instance,
        // whose calls FMI serializes.
        Ok(unsafe { &mut *s.cast::<State>() })
    }

    /// Frees a state that `owner` made (anything else is ignored, and refused by the callers
    /// through [`Registry::state`] first).
    pub fn free_state(&self, owner: *mut c_void, s: *mut c_void) {
        let mut states = lock(&self.states);
        let map = states.as_mut().expect("initialised");
        if map.get(&(s as usize)) == Some(&(owner as usize)) {
            map.remove(&(s as usize));
            drop(states);
            // SAFETY: it was registered, so it came from Box::into_raw in `new_state`, and it
            // was just removed from the registry, so this is the only free.
            drop(unsafe { Box::from_raw(s.cast::<State>()) });
        }
    }

    /// Runs `f` on the instance behind `c` for API `S`: the instance must be live, `func`
    /// must be allowed in its state (checked first, before `f` looks at any argument), and a
    /// panic inside becomes the Fatal status with the message logged. A null or unknown
    /// pointer is refused with the Error status (there is no instance to log to).
    pub fn guarded<S: Standard>(
        &self,
        c: *mut c_void,
        func: Func,
        f: impl FnOnce(&mut dyn Component) -> Status,
    ) -> Status {
        if !self.is_instance(c) {
            return Status::Error;
        }
        let ptr = c.cast::<Boxed>();
        let result = catch(|| {
            // SAFETY: a registered pointer comes from Box::into_raw in `insert` and has not
            // been freed; FMI forbids concurrent calls on one instance, so this is the only
            // live reference.
            let inst: &mut dyn Component = unsafe { &mut **ptr };
            if let Err(s) = inst.enter(func) {
                return s;
            }
            inject_fault(S::name(func));
            f(inst)
        });
        match result {
            Ok(s) => s,
            Err(msg) => catch(|| {
                // SAFETY: as above; the borrow taken inside the unwound closure has ended.
                let inst: &mut dyn Component = unsafe { &mut **ptr };
                inst.fatal(S::name(func), &msg)
            })
            .unwrap_or(Status::Fatal),
        }
    }
}

impl Default for Registry {
    fn default() -> Self {
        Self::new()
    }
}
