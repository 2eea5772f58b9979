//! FMU states: in memory (`fmi2GetFMUstate`) and as bytes (`fmi2SerializeFMUstate`).
//!
//! Byte format, all numbers little-endian:
//!
//! ```text
//! magic      8 bytes  the model's (`FmuModel::STATE_MAGIC`)
//! version    u16      the model's payload format (`FmuModel::STATE_VERSION`) in the low
//!                     byte, the API's tag (`Standard::STATE_TAG`: 0 for FMI 2.0
//!                     Co-Simulation, 3 for FMI 3.0's, 0x12 and 0x13 for their Model
//!                     Exchange) in the high byte
//! fmi state  u16      bit of the FMI state machine
//! length     u64      payload length in bytes
//! payload    ...      the model's `FmuModel::write_state`
//! checksum   u64      FNV-1a 64 of every byte before it
//! ```
//!
//! Deserialization checks the magic, version, length and checksum and the FMI state; the
//! model reads and checks its payload itself, each layer its own part.

use crate::model::FmuModel;
use crate::state_machine::Standard;
use std::marker::PhantomData;

const HEADER: usize = 8 + 2 + 2 + 8;

/// A saved instance of API `S`: the FMI state-machine state and the model.
#[derive(Clone, Debug)]
pub struct Snapshot<M, S> {
    pub fmi_state: u16,
    pub model: M,
    pub standard: PhantomData<S>,
}

/// The header's version field: the payload's version, and the API's tag above it.
fn version_field<M: FmuModel, S: Standard>() -> u16 {
    assert!(M::STATE_VERSION < 0x100, "a payload version must fit in one byte");
    (u16::from(S::STATE_TAG) << 8) | M::STATE_VERSION
}

/// The checksum of a serialized state: FNV-1a 64 of every byte before it.
pub fn checksum(body: &[u8]) -> u64 {
    crate::hash::fnv1a(crate::hash::FNV_OFFSET, body)
}

pub fn serialize<M: FmuModel, S: Standard>(s: &Snapshot<M, S>) -> Vec<u8> {
    let mut payload = Vec::new();
    s.model.write_state(&mut payload);
    let mut w = Vec::with_capacity(HEADER + payload.len() + 8);
    w.extend_from_slice(&M::STATE_MAGIC);
    w.extend_from_slice(&version_field::<M, S>().to_le_bytes());
    w.extend_from_slice(&s.fmi_state.to_le_bytes());
    w.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    w.extend_from_slice(&payload);
    let sum = checksum(&w);
    w.extend_from_slice(&sum.to_le_bytes());
    w
}

/// Why serialized bytes are not a state of this FMU.
#[derive(Debug, Clone, PartialEq)]
pub enum StateError {
    Truncated {
        len: usize,
    },
    BadMagic,
    Version {
        found: u16,
        expected: u16,
    },
    /// Written through another FMI version's API (its tag).
    Api {
        found: u8,
        expected: u8,
    },
    Length {
        declared: u64,
    },
    Checksum,
    FmiState(u16),
    /// The model refused its payload (the reason is the model's).
    Payload(String),
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StateError::Truncated { len } => write!(f, "the serialized state is truncated ({len} bytes)"),
            StateError::BadMagic => write!(f, "not a state of this FMU (bad magic)"),
            StateError::Version { found, expected } => {
                write!(
                    f,
                    "unsupported state format version {found} (this FMU reads version {expected})"
                )
            }
            StateError::Api { found, expected } => write!(
                f,
                "the state was serialized through the FMI {} API and this instance is FMI {}: a state is restored through the API that saved it",
                api_name(*found),
                api_name(*expected)
            ),
            StateError::Length { declared } => {
                write!(
                    f,
                    "the serialized state is truncated or padded ({declared} payload bytes declared)"
                )
            }
            StateError::Checksum => write!(f, "the serialized state is corrupted (checksum mismatch)"),
            StateError::FmiState(s) => write!(f, "invalid FMI state {s} in the serialized state"),
            StateError::Payload(why) => write!(f, "{why}"),
        }
    }
}

impl std::error::Error for StateError {}

fn api_name(tag: u8) -> String {
    match tag {
        0 => "2.0 Co-Simulation".to_string(),
        3 => "3.0 Co-Simulation".to_string(),
        0x12 => "2.0 Model Exchange".to_string(),
        0x13 => "3.0 Model Exchange".to_string(),
        t => format!("(unknown tag {t})"),
    }
}

/// Parses bytes from [`serialize`].
pub fn deserialize<M: FmuModel, S: Standard>(bytes: &[u8]) -> Result<Snapshot<M, S>, StateError> {
    if bytes.len() < HEADER + 8 {
        return Err(StateError::Truncated { len: bytes.len() });
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let (header, payload) = body.split_at(HEADER);
    if header[..8] != M::STATE_MAGIC {
        return Err(StateError::BadMagic);
    }
    let (version, tag) = (u16::from(header[8]), header[9]);
    if tag != S::STATE_TAG {
        return Err(StateError::Api {
            found: tag,
            expected: S::STATE_TAG,
        });
    }
    if version != M::STATE_VERSION {
        return Err(StateError::Version {
            found: version,
            expected: M::STATE_VERSION,
        });
    }
    let fmi_state = u16::from_le_bytes([header[10], header[11]]);
    let len = u64::from_le_bytes(header[12..20].try_into().expect("8 bytes"));
    if len != payload.len() as u64 {
        return Err(StateError::Length { declared: len });
    }
    if checksum(body).to_le_bytes() != sum {
        return Err(StateError::Checksum);
    }
    let Some(saved) = S::saved_in(fmi_state) else {
        return Err(StateError::FmiState(fmi_state));
    };
    let model = M::read_state(payload, saved).map_err(StateError::Payload)?;
    Ok(Snapshot {
        fmi_state,
        model,
        standard: PhantomData,
    })
}
