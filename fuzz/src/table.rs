//! The Co-Simulation state tables, tests/data/fmi2_cs_state_table.toml and
//! fmi3_cs_state_table.toml (written from the standards, cited there; the Python state-table
//! tests read the same files). FMI 3.0's Step Mode and Step Discarded are FMI 2.0's
//! StepComplete and StepFailed, as in the FMU (fmi/src/fmi3/state_machine.rs).

use std::collections::HashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange's modes.
    EventMode,
    ContinuousTimeMode,
}

impl State {
    pub fn from_name(s: &str) -> Option<State> {
        Some(match s {
            "Instantiated" => State::Instantiated,
            "InitializationMode" => State::InitializationMode,
            "StepComplete" | "StepMode" => State::StepComplete,
            "StepFailed" | "StepDiscarded" => State::StepFailed,
            "Terminated" => State::Terminated,
            "Error" => State::Error,
            "Fatal" => State::Fatal,
            "EventMode" => State::EventMode,
            "ContinuousTimeMode" => State::ContinuousTimeMode,
            _ => return None,
        })
    }

    /// The bit fmi/src/saved_state.rs writes into a serialized state's header (bytes 10-11).
    pub fn from_bit(bit: u16) -> Option<State> {
        Some(match bit {
            0x001 => State::Instantiated,
            0x002 => State::InitializationMode,
            0x004 => State::StepComplete,
            0x010 => State::StepFailed,
            0x040 => State::Terminated,
            0x080 => State::Error,
            0x100 => State::Fatal,
            0x200 => State::EventMode,
            0x400 => State::ContinuousTimeMode,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum After {
    Unchanged,
    Saved,
    To(State),
}

#[derive(Clone, Debug)]
pub struct Row {
    pub states: Vec<State>,
    /// The status with valid arguments: 0 OK, 2 Discard, 3 Error.
    pub status: i32,
    pub after: After,
    /// Status getters: the fmi2StatusKind codes they provide.
    pub provided_kinds: Vec<i32>,
}

pub struct Table(HashMap<String, Row>);

impl Table {
    /// FMI 2.0's table.
    pub fn load() -> Table {
        Self::parse(include_str!("../../tests/data/fmi2_cs_state_table.toml"))
    }

    /// FMI 2.0 Model Exchange's table.
    pub fn fmi2_me() -> Table {
        Self::parse(include_str!("../../tests/data/fmi2_me_state_table.toml"))
    }

    /// FMI 3.0's table.
    pub fn fmi3() -> Table {
        Self::parse(include_str!("../../tests/data/fmi3_cs_state_table.toml"))
    }

    /// FMI 3.0 Model Exchange's table.
    pub fn fmi3_me() -> Table {
        Self::parse(include_str!("../../tests/data/fmi3_me_state_table.toml"))
    }

    fn parse(text: &str) -> Table {
        let raw: toml::Table = text.parse().expect("the state table parses");
        let states = |v: &toml::Value| -> Vec<State> {
            let list = match v {
                toml::Value::String(set) => &raw["sets"][set.as_str()],
                other => other,
            };
            list.as_array()
                .expect("a list of states")
                .iter()
                .map(|s| State::from_name(s.as_str().expect("a state name")).expect("a known state"))
                .collect()
        };
        let kinds = raw.get("provided_status_kinds").and_then(|k| k.as_table());
        let rows = raw["functions"]
            .as_table()
            .expect("[functions]")
            .iter()
            .map(|(name, row)| {
                let status = match row["status"].as_str() {
                    Some("OK") => 0,
                    Some("Discard") => 2,
                    Some("Error") => 3,
                    other => panic!("{name}: status {other:?}"),
                };
                let after = match row["after"].as_str().expect("after") {
                    "unchanged" => After::Unchanged,
                    "saved" => After::Saved,
                    s => After::To(State::from_name(s).expect("a known state")),
                };
                let provided_kinds = kinds
                    .and_then(|k| k.get(name))
                    .and_then(|v| v.as_array())
                    .map(|a| a.iter().filter_map(toml::Value::as_integer).map(|x| x as i32).collect())
                    .unwrap_or_default();
                let row = Row {
                    states: states(&row["states"]),
                    status,
                    after,
                    provided_kinds,
                };
                (name.clone(), row)
            })
            .collect();
        Table(rows)
    }

    /// The row of a function, by its name without the `fmi2` or `fmi3` prefix.
    pub fn row(&self, function: &str) -> &Row {
        self.0
            .get(function)
            .unwrap_or_else(|| panic!("{function} is not in the state table"))
    }

    pub fn functions(&self) -> impl Iterator<Item = &str> {
        self.0.keys().map(String::as_str)
    }
}
