//! `WormGear.fmu`'s binary: the worm-gear slave registered with the generic FMI layer.
//!
//! `fmi::register_fmu!` defines here the 44 `fmi2*` and 75 `fmi3*` functions of the
//! standard, each forwarding to the `fmi` crate with this binary's model; they are the only
//! symbols the `cdylib` exports (tests/python/test_exports.py lists them against the
//! standard's headers), and none is looked up through the dynamic linker. A separate crate,
//! so that the C library (`libwormgear.so`, the `wormgear` crate's `cdylib`) exports the
//! `wg_*` API alone, and a process holding both, or Motor.fmu and Load.fmu beside them,
//! never binds one binary's calls to another's model (issue 29).

fmi::register_fmu!(wormgear::fmu::slave::Slave);
