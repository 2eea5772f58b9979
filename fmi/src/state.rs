//! FMU states: in memory (`fmi2GetFMUstate`) and as bytes (`fmi2SerializeFMUstate`).
//!
//! Byte format, all numbers little-endian:
//!
//! ```text
//! magic      8 bytes  the model's (`FmuModel::STATE_MAGIC`)
//! version    u16      the model's payload format (`FmuModel::STATE_VERSION`)
//! fmi state  u16      bit of the FMI state machine
//! length     u64      payload length in bytes
//! payload    ...      the model's `FmuModel::write_state`
//! checksum   u64      FNV-1a 64 of every byte before it
//! ```
//!
//! Deserialization checks the magic, version, length and checksum and the FMI state; the
//! model reads and checks its payload itself, each layer its own part.

use crate::model::FmuModel;
use crate::states::saved_in;

const HEADER: usize = 8 + 2 + 2 + 8;

/// A saved instance: the FMI state-machine state and the model.
#[derive(Clone, Debug)]
pub struct Snapshot<M> {
    pub fmi_state: u16,
    pub model: M,
}

/// The checksum of a serialized state: FNV-1a 64 of every byte before it.
pub fn checksum(body: &[u8]) -> u64 {
    crate::hash::fnv1a(crate::hash::FNV_OFFSET, body)
}

pub fn serialize<M: FmuModel>(s: &Snapshot<M>) -> Vec<u8> {
    let mut payload = Vec::new();
    s.model.write_state(&mut payload);
    let mut w = Vec::with_capacity(HEADER + payload.len() + 8);
    w.extend_from_slice(&M::STATE_MAGIC);
    w.extend_from_slice(&M::STATE_VERSION.to_le_bytes());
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

/// Parses bytes from [`serialize`].
pub fn deserialize<M: FmuModel>(bytes: &[u8]) -> Result<Snapshot<M>, StateError> {
    if bytes.len() < HEADER + 8 {
        return Err(StateError::Truncated { len: bytes.len() });
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let (header, payload) = body.split_at(HEADER);
    if header[..8] != M::STATE_MAGIC {
        return Err(StateError::BadMagic);
    }
    let version = u16::from_le_bytes([header[8], header[9]]);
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
    let Some(saved) = saved_in(fmi_state) else {
        return Err(StateError::FmiState(fmi_state));
    };
    let model = M::read_state(payload, saved).map_err(StateError::Payload)?;
    Ok(Snapshot { fmi_state, model })
}
