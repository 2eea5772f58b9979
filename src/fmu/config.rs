//! What the worm-gear FMU says of itself besides its variables: names, the description,
//! log categories, units, enumeration types and the default experiment. The variable table
//! ([`super::variables`]), the model description ([`super::xml`]) and the slave
//! ([`super::slave`]) read it from here.

use fmi::description::{DefaultExperiment, Enumeration, Unit};

pub const MODEL_NAME: &str = "WormGear";
pub const MODEL_IDENTIFIER: &str = "WormGear";
pub const AUTHOR: &str = "wormgear";
pub const DESCRIPTION: &str = "8-DOF bending-torsional-axial worm-gear pair with backlash, support clearances, time-varying mesh stiffness and transmission error";

/// The model's own log categories; the FMI layer adds its status categories after them.
pub const MODEL_LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Contact events located during a step: impacts, separations, support contacts",
    ),
    ("logSolver", "Solver statistics per communication step"),
];

/// Every log category, in modelDescription.xml's order: the model's, then the layer's.
pub fn log_categories() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    fmi::logger::categories(MODEL_LOG_CATEGORIES)
}

/// DefaultExperiment: about 390 forcing periods at the default ω = 1.2.
pub const DEFAULT_START_TIME: f64 = 0.0;
pub const DEFAULT_STOP_TIME: f64 = 0.05;
pub const DEFAULT_STEP_SIZE: f64 = 1e-5;
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

pub const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment {
    start: DEFAULT_START_TIME,
    stop: DEFAULT_STOP_TIME,
    tolerance: Some(DEFAULT_TOLERANCE),
    step: DEFAULT_STEP_SIZE,
};

/// Unit definitions: the SI base-unit exponents of each, and display units for angles and
/// speeds.
pub const UNITS: &[Unit] = &[
    unit("m", &[("m", 1)], None),
    unit("m/s", &[("m", 1), ("s", -1)], None),
    unit("m/s2", &[("m", 1), ("s", -2)], None),
    unit("s", &[("s", 1)], None),
    unit("kg", &[("kg", 1)], None),
    unit("kg.m2", &[("kg", 1), ("m", 2)], None),
    unit("N", &[("kg", 1), ("m", 1), ("s", -2)], None),
    unit("N/m", &[("kg", 1), ("s", -2)], None),
    unit("N.m", &[("kg", 1), ("m", 2), ("s", -2)], None),
    unit("W", &[("kg", 1), ("m", 2), ("s", -3)], None),
    unit("J", &[("kg", 1), ("m", 2), ("s", -2)], None),
    unit("rad", &[("rad", 1)], Some(("deg", 57.29577951308232))),
    unit("rad/s", &[("s", -1), ("rad", 1)], Some(("rpm", 9.549296585513721))),
    unit("rad/s2", &[("s", -2), ("rad", 1)], None),
];

const fn unit(name: &'static str, base: &'static [(&'static str, i32)], display: Option<(&'static str, f64)>) -> Unit {
    Unit { name, base, display }
}

/// Enumeration items of the `Formulation` type.
pub const FORMULATION_ITEMS: &[(&str, i32, &str)] = &[
    (
        "newton_consistent",
        1,
        "Newton-consistent equations (docs/model.md section 3), the default",
    ),
    (
        "seed_literal",
        2,
        "The seed's equations as printed (docs/model.md section 3); diverges for the defaults",
    ),
];

/// Enumeration items of the `ExcitationMode` type.
pub const EXCITATION_ITEMS: &[(&str, i32, &str)] = &[
    (
        "prescribed_frequency",
        1,
        "The mesh frequency is z1 times the prescribed worm_speed (docs/model.md section 8), the default",
    ),
    (
        "shaft_angle",
        2,
        "The mesh phase follows the worm's own angle; the rotations are states (docs/model.md section 8)",
    ),
];

/// The enumeration types.
pub const ENUMERATIONS: &[Enumeration] = &[
    Enumeration {
        name: "Formulation",
        items: FORMULATION_ITEMS,
    },
    Enumeration {
        name: "ExcitationMode",
        items: EXCITATION_ITEMS,
    },
];
