//! The state message an agent publishes every control period, and its binary layout.
//!
//! One message per period on the agent's state key, little-endian, `40 + 16 n` bytes for `n`
//! DoFs (72 in the plane):
//!
//! ```text
//! offset  size  type     field
//! 0       2     bytes    magic b"CD"
//! 2       1     u8       version (2)
//! 3       1     u8       flags: 1 HELD, 2 FINISHED (movement complete), 4 WAITING (not started
//!                        yet), 8 READY (heard from every neighbour), 16 STOPPED (left the run
//!                        short of its end: signal, abort, error, ended held or off its goal)
//! 4       2     u16      agent id (must equal the id in the key)
//! 6       2     u16      n, the DoFs
//! 8       8     u64      run tag: the first 8 bytes of BLAKE2b(run_id)
//! 16      8     u64      sequence number: the steps taken so far (0 while waiting)
//! 24      8     i64      send time, ns since the Unix epoch (CLOCK_REALTIME of the sender)
//! 32      8     f64      the agent's DMP time (s)
//! 40      8 n   f64[n]   position (m): the DMP state, or the measured position
//! 40+8n   8 n   f64[n]   commanded velocity (m/s)
//! ```
//!
//! This is the one implementation of the layout: Python's `coopdmp.distributed.wire` packs and
//! unpacks through it. What a receiver accepts beyond the layout is [`super::guard`]'s.

use crate::error::{Error, Result};

/// The first two bytes of every message.
pub const MAGIC: [u8; 2] = *b"CD";
/// The layout's version.
pub const VERSION: u8 = 2;
/// Bytes before the position.
pub const HEADER_SIZE: usize = 40;
/// The most DoFs an agent has (a Cartesian workspace).
pub const MAX_DIMS: usize = 3;
/// The longest message an agent sends (`40 + 16 MAX_DIMS` bytes).
pub const MAX_MESSAGE: usize = HEADER_SIZE + 16 * MAX_DIMS;

/// The sender holds (its neighbours' data went stale).
pub const HELD: u8 = 1;
/// The sender's movement is complete.
pub const FINISHED: u8 = 2;
/// The sender has not started yet.
pub const WAITING: u8 = 4;
/// The sender has heard from every neighbour.
pub const READY: u8 = 8;
/// The sender left the run short of its end.
pub const STOPPED: u8 = 16;
/// Every flag bit a sender may set.
pub const ALL_FLAGS: u8 = HELD | FINISHED | WAITING | READY | STOPPED;

/// The fixed fields of a message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    /// Sender id.
    pub agent: u16,
    /// Bitwise OR of [`HELD`], [`FINISHED`], [`WAITING`], [`READY`], [`STOPPED`].
    pub flags: u8,
    /// DoFs n.
    pub n: u16,
    /// The run tag.
    pub run: u64,
    /// Steps taken so far.
    pub seq: u64,
    /// Send time (ns since the Unix epoch).
    pub t_send_ns: i64,
    /// The sender's DMP time (s).
    pub t_agent: f64,
}

/// The size of a message of `n` DoFs.
pub fn message_size(n: usize) -> usize {
    HEADER_SIZE + 16 * n
}

/// Writes the message of `header`, `position` and `velocity` (`header.n` values each) into
/// `out`; returns its length. Allocates nothing.
///
/// Errors: `position` or `velocity` not `header.n` long, `out` shorter than the message.
pub fn encode_into(
    header: &Header,
    position: &[f64],
    velocity: &[f64],
    out: &mut [u8],
) -> Result<usize> {
    let n = header.n as usize;
    for (name, v) in [("position", position), ("velocity", velocity)] {
        if v.len() != n {
            return Err(Error::invalid(
                name,
                format!("{n} values (the header's n)"),
                format!("{} values", v.len()),
            ));
        }
    }
    let size = message_size(n);
    if out.len() < size {
        return Err(Error::invalid(
            "out",
            format!("room for {size} bytes"),
            format!("{} bytes", out.len()),
        ));
    }
    out[0..2].copy_from_slice(&MAGIC);
    out[2] = VERSION;
    out[3] = header.flags;
    out[4..6].copy_from_slice(&header.agent.to_le_bytes());
    out[6..8].copy_from_slice(&header.n.to_le_bytes());
    out[8..16].copy_from_slice(&header.run.to_le_bytes());
    out[16..24].copy_from_slice(&header.seq.to_le_bytes());
    out[24..32].copy_from_slice(&header.t_send_ns.to_le_bytes());
    out[32..40].copy_from_slice(&header.t_agent.to_le_bytes());
    for (k, v) in position.iter().chain(velocity).enumerate() {
        let at = HEADER_SIZE + 8 * k;
        out[at..at + 8].copy_from_slice(&v.to_le_bytes());
    }
    Ok(size)
}

/// The message as a new vector (see [`encode_into`]); any `n` up to `u16::MAX`.
pub fn encode(header: &Header, position: &[f64], velocity: &[f64]) -> Result<Vec<u8>> {
    let mut out = vec![0; message_size(header.n as usize)];
    encode_into(header, position, velocity, &mut out)?;
    Ok(out)
}

fn u64_at(buf: &[u8], at: usize) -> u64 {
    let mut b = [0; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    u64::from_le_bytes(b)
}

/// How a message's bytes are shown in errors: `b'..'` as Python writes them.
fn show_bytes(b: &[u8]) -> String {
    let mut s = String::from("b'");
    for &c in b {
        match c {
            b'\\' => s.push_str("\\\\"),
            b'\'' => s.push_str("\\'"),
            0x20..=0x7e => s.push(c as char),
            _ => s.push_str(&format!("\\x{c:02x}")),
        }
    }
    s.push('\'');
    s
}

/// Reads the header of a message, checking its size, magic and version and that its length
/// matches its `n`. The values are read with [`value`].
///
/// Errors ([`Error::InvalidArgument`] named `state message`): fewer than 40 bytes, another magic
/// or version, a length other than `40 + 16 n`.
pub fn decode_header(buf: &[u8]) -> Result<Header> {
    let name = "state message";
    if buf.len() < HEADER_SIZE {
        return Err(Error::invalid(
            name,
            format!("at least {HEADER_SIZE} bytes"),
            buf.len(),
        ));
    }
    if buf[0..2] != MAGIC || buf[2] != VERSION {
        return Err(Error::invalid(
            name,
            format!("magic b'CD' version {VERSION}"),
            format!("{} version {}", show_bytes(&buf[0..2]), buf[2]),
        ));
    }
    let n = u16::from_le_bytes([buf[6], buf[7]]);
    let size = message_size(n as usize);
    if buf.len() != size {
        return Err(Error::invalid(
            name,
            format!("{size} bytes for n = {n}"),
            buf.len(),
        ));
    }
    Ok(Header {
        agent: u16::from_le_bytes([buf[4], buf[5]]),
        flags: buf[3],
        n,
        run: u64_at(buf, 8),
        seq: u64_at(buf, 16),
        t_send_ns: u64_at(buf, 24) as i64,
        t_agent: f64::from_bits(u64_at(buf, 32)),
    })
}

/// Value `k` of a message [`decode_header`] accepted: position `k < n`, velocity `n + k`.
pub fn value(buf: &[u8], k: usize) -> f64 {
    f64::from_bits(u64_at(buf, HEADER_SIZE + 8 * k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_round_trips_with_the_documented_size_and_offsets() {
        let h = Header {
            agent: 2,
            flags: HELD | READY,
            n: 2,
            run: 77,
            seq: 1234,
            t_send_ns: 1_700_000_000_123_456_789,
            t_agent: 1.234,
        };
        let buf = encode(&h, &[0.5, -1.0], &[0.1, 0.2]).unwrap();
        assert_eq!(buf.len(), 72);
        assert_eq!(&buf[..4], b"CD\x02\x09");
        assert_eq!(decode_header(&buf).unwrap(), h);
        assert_eq!(
            (0..4).map(|k| value(&buf, k)).collect::<Vec<_>>(),
            [0.5, -1.0, 0.1, 0.2]
        );
        let err = |b: &[u8]| decode_header(b).unwrap_err().to_string();
        assert_eq!(
            err(b"XX"),
            "state message: expected at least 40 bytes, got 2"
        );
        let mut bad = buf.clone();
        bad[0] = b'X';
        assert_eq!(
            err(&bad),
            "state message: expected magic b'CD' version 2, got b'XD' version 2"
        );
        assert_eq!(
            err(&buf[..64]),
            "state message: expected 72 bytes for n = 2, got 64"
        );
    }
}
