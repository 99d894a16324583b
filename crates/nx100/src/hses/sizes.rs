//! The datagram's fixed sizes (docs/hses.md §1): every module uses them, so they depend on nothing.

/// Header length.
pub const HEADER_LEN: usize = 32;
/// Largest data part.
pub const MAX_DATA: usize = 479;
