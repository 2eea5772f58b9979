//! Reading an instance's serialized state the way the drivers compare them: its FMI-state
//! field (the state machine's state, as the FMU recorded it) and the model's bytes around it.

use crate::table::State;

/// A serialized state without its FMI-state field (bytes 10-11) and checksum (last 8).
pub(crate) fn model_bytes(raw: &[u8]) -> &[u8] {
    if raw.len() < 20 { raw } else { &raw[12..raw.len() - 8] }
}

pub(crate) fn header_state(raw: &[u8]) -> Option<State> {
    let bits = u16::from_le_bytes([*raw.get(10)?, *raw.get(11)?]);
    State::from_bit(bits)
}

/// Where two serialized states' model bytes differ, as a failure's words; `None` if they do
/// not.
pub(crate) fn changed(before: &[u8], after: &[u8]) -> Option<String> {
    let (a, b) = (model_bytes(after), model_bytes(before));
    if a == b {
        return None;
    }
    let at = a
        .iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    Some(format!(
        "from byte {at} of the payload, {} -> {} bytes",
        b.len(),
        a.len()
    ))
}
