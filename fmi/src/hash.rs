//! FNV-1a 64: the checksum of serialized states, and the GUID of a model description.

/// FNV-1a, 64 bit, from `seed` ([`FNV_OFFSET`] is the standard basis): the checksum of
/// serialized states, and what FMUs may hash their model description with for a GUID.
pub fn fnv1a(seed: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(seed, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3))
}

/// The FNV-1a 64 offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// A GUID derived from a model description written with the placeholder `{GUID}`: any change
/// of the description gives a new GUID, so a stale binary refuses a newer description.
pub fn guid_of(description: &str) -> String {
    let h1 = fnv1a(FNV_OFFSET, description.as_bytes());
    let h2 = fnv1a(0x8422_2325_cbf2_9ce4, description.as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}
