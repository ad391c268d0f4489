//! A classic CAN frame, independent of any transport.

/// A CAN 2.0 frame.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CanFrame {
    /// 11-bit (standard) or 29-bit (extended) identifier.
    pub id: u32,
    /// 29-bit identifier.
    pub extended: bool,
    /// Remote transmission request (no data; `len` is the requested length).
    pub rtr: bool,
    /// Data, at most 8 bytes.
    pub data: Vec<u8>,
    /// DLC of a remote frame.
    pub rtr_len: u8,
}

impl CanFrame {
    /// A standard data frame.
    pub fn new(id: u16, data: &[u8]) -> Self {
        Self {
            id: u32::from(id) & 0x7FF,
            data: data[..data.len().min(8)].to_vec(),
            ..Self::default()
        }
    }
}
