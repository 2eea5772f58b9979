//! The output table (src/outputs.rs) against the record it reads, and the value references of
//! every FMU variable against the committed modelDescription.xml.

use std::collections::{HashMap, HashSet};
use wormgear::fmu::variables::{Kind, find, variables};
use wormgear::fmu::xml::declared_variables;
use wormgear::outputs::{OUTPUTS, OutputType, OutputValue, SiOutputs};

/// A record with every slot distinct (a new field makes this literal fail to compile: then add
/// it here and its row in OUTPUTS).
fn distinct() -> SiOutputs {
    let seq = |base: f64, k: usize| -> Vec<f64> { (0..k).map(|i| base + i as f64).collect() };
    let arr6 = |base| <[f64; 6]>::try_from(seq(base, 6)).unwrap();
    let arr2 = |base| <[f64; 2]>::try_from(seq(base, 2)).unwrap();
    SiOutputs {
        time: 1.0,
        mesh_deflection: 2.0,
        xn: 3.0,
        xn_dot: 4.0,
        mesh_force: 5.0,
        dynamic_factor: 6.0,
        static_mesh_force: 7.0,
        support_forces: arr6(10.0),
        displacements: arr6(20.0),
        velocities: arr6(30.0),
        rotations: arr2(40.0),
        rotation_rates: arr2(50.0),
        omega: 60.0,
        contact_state: -1,
        impact_count: 7_000_000_000,
        worm_shaft_speed: 70.0,
        worm_shaft_angle: 71.0,
        wheel_shaft_speed: 72.0,
        wheel_shaft_angle: 73.0,
        worm_mesh_torque: 74.0,
        wheel_mesh_torque: 75.0,
        input_power: 76.0,
        output_power: 77.0,
        dissipated_power: 78.0,
        stored_energy: 79.0,
        mesh_frequency: 80.0,
        mesh_phase: 81.0,
    }
}

#[test]
fn every_slot_of_the_record_but_time_is_one_real_output() {
    let o = distinct();
    let reals: Vec<f64> = OUTPUTS
        .iter()
        .filter_map(|r| match (r.get)(&o) {
            OutputValue::Real(v) => Some(v),
            _ => None,
        })
        .collect();
    let unique: HashSet<u64> = reals.iter().map(|v| v.to_bits()).collect();
    assert_eq!(unique.len(), reals.len(), "two Real outputs read the same slot");
    // 8 bytes per f64 slot (time and the Real outputs), then contact_state (i32, padded) and
    // impact_count (u64): a field added without its row changes the size.
    let size = 8 * (1 + reals.len()) + 8 + 8;
    assert_eq!(
        size_of::<SiOutputs>(),
        size,
        "a field of SiOutputs has no row in OUTPUTS"
    );
    assert!(
        !unique.contains(&o.time.to_bits()),
        "time is the FMU's own, not an output"
    );
}

#[test]
fn the_discrete_outputs_read_their_fields_and_saturate() {
    let o = distinct();
    let by_name: HashMap<&str, OutputValue> = OUTPUTS.iter().map(|r| (r.name, (r.get)(&o))).collect();
    assert_eq!(by_name["contact_state"], OutputValue::Integer(-1));
    assert_eq!(
        by_name["impact_count"],
        OutputValue::Integer(i32::MAX),
        "saturates, does not wrap"
    );
    assert_eq!(by_name["in_contact"], OutputValue::Boolean(true));
    for r in OUTPUTS {
        assert_eq!(
            (r.get)(&o).output_type(),
            r.output_type,
            "{}: declared and read types differ",
            r.name
        );
    }
    let separated = SiOutputs { contact_state: 0, ..o };
    assert_eq!(
        OUTPUTS
            .iter()
            .find(|r| r.name == "in_contact")
            .map(|r| (r.get)(&separated)),
        Some(OutputValue::Boolean(false))
    );
}

#[test]
fn no_type_and_value_reference_pair_is_used_twice_and_lookup_finds_each() {
    let mut seen = HashSet::new();
    for v in variables() {
        assert!(
            seen.insert((v.kind.api(), v.value_reference)),
            "{} reuses {:?} {}",
            v.name,
            v.kind.api(),
            v.value_reference
        );
        assert_eq!(find(v.kind.api(), v.value_reference).map(|f| &f.name), Some(&v.name));
    }
    assert!(find(Kind::Real, 999_999).is_none());
    assert_eq!(
        OUTPUTS.iter().filter(|r| r.output_type == OutputType::Real).count() + 3,
        OUTPUTS.len()
    );
}

#[test]
fn value_references_do_not_change_without_a_new_model_version() {
    let committed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml")).unwrap();
    let (version, declared) = declared_variables(&committed).unwrap();
    if version != env!("CARGO_PKG_VERSION") {
        return; // a new version may renumber; the committed file is regenerated with it
    }
    let table: HashMap<&str, _> = variables().iter().map(|v| (v.name.as_str(), v)).collect();
    for (name, ty, vr) in declared {
        let Some(v) = table.get(name.as_str()) else {
            panic!("`{name}` was removed without a new model version (bump the version in Cargo.toml)");
        };
        assert_eq!(
            (v.kind.xml_element(), v.value_reference),
            (ty, vr),
            "`{name}` changed its type or value reference without a new model version (bump the version in Cargo.toml, or keep it)"
        );
    }
}
