//! FMU states: in memory (`fmi2GetFMUstate`) and as bytes (`fmi2SerializeFMUstate`).
//!
//! Byte format, version 1, all numbers little-endian:
//!
//! ```text
//! magic      8 bytes  the model's (`FmuModel::STATE_MAGIC`; WormGear: "WRMGEAR\0")
//! version    u16      the model's payload format (`FmuModel::STATE_VERSION`; WormGear: 1)
//! fmi state  u16      bit of the FMI state machine
//! length     u64      payload length in bytes
//! payload    ...      the model's `write_state` (WormGear: `Slave::write_state`)
//! checksum   u64      FNV-1a 64 of every byte before it
//! ```
//!
//! Deserialization checks the magic, version, length and checksum and the FMI state; the
//! model reads and checks its payload itself, each layer its own part (src/codec.rs).

use super::instance::saved_in;
use super::model::FmuModel;
use crate::codec::{Reader, Writer};

const HEADER: usize = 8 + 2 + 2 + 8;

/// A saved instance: the FMI state-machine state and the model.
#[derive(Clone, Debug)]
pub struct Snapshot<M> {
    pub fmi_state: u16,
    pub model: M,
}

/// The checksum of a serialized state: FNV-1a 64 of every byte before it.
pub fn checksum(body: &[u8]) -> u64 {
    super::xml::fnv1a(super::xml::FNV_OFFSET, body)
}

pub fn serialize<M: FmuModel>(s: &Snapshot<M>) -> Vec<u8> {
    let mut payload = Writer::default();
    s.model.write_state(&mut payload);
    let mut w = Writer(Vec::with_capacity(HEADER + payload.0.len() + 8));
    w.bytes(&M::STATE_MAGIC);
    w.u16(M::STATE_VERSION);
    w.u16(s.fmi_state);
    w.u64(payload.0.len() as u64);
    w.bytes(&payload.0);
    let sum = checksum(&w.0);
    w.u64(sum);
    w.0
}

/// Parses bytes from [`serialize`].
pub fn deserialize<M: FmuModel>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    if bytes.len() < HEADER + 8 {
        return Err(format!("the serialized state is truncated ({} bytes)", bytes.len()));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = Reader::new(body);
    let fail = |e: crate::Error| e.to_string();
    if r.take(8).map_err(fail)? != M::STATE_MAGIC {
        return Err("not a state of this FMU (bad magic)".into());
    }
    let version = r.u16().map_err(fail)?;
    if version != M::STATE_VERSION {
        return Err(format!(
            "unsupported state format version {version} (this FMU reads version {})",
            M::STATE_VERSION
        ));
    }
    let fmi_state = r.u16().map_err(fail)?;
    let len = r.u64().map_err(fail)?;
    if len != (body.len() - HEADER) as u64 {
        return Err(format!(
            "the serialized state is truncated or padded ({len} payload bytes declared)"
        ));
    }
    if checksum(body).to_le_bytes() != sum {
        return Err("the serialized state is corrupted (checksum mismatch)".into());
    }
    let Some(saved) = saved_in(fmi_state) else {
        return Err(format!("invalid FMI state {fmi_state} in the serialized state"));
    };
    let model = M::read_state(&mut r, saved).map_err(fail)?;
    if !r.at_end() {
        return Err("trailing bytes in the serialized state".into());
    }
    Ok(Snapshot { fmi_state, model })
}
