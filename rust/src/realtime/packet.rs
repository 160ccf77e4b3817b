//! The binary packet format of the UDP robot link, little-endian, one packet per datagram.
//!
//! ```text
//! offset  size  field
//!      0     2  magic b"CD"
//!      2     1  version (1)
//!      3     1  kind: 1 state (robot -> controller), 2 command (back), 3 hello (controller
//!               announces itself; header only)
//!      4     4  flags: state bit 0 = robot holding (watchdog); command bit 0 = force command
//!      8     8  seq: sender's sequence number
//!     16     8  state: robot time (s, f64); command: the state seq it answers (u64)
//!     24     8  state: last round trip measured by the robot (ns); command: 0
//!     32   ...  f64 payload: state x, v, force (18 values, 176 bytes in all);
//!               command x, v, a, force (24 values, 224 bytes in all)
//! ```
//!
//! Decoding checks the exact size of each kind, the magic, the version, the kind and that every
//! value is finite; anything else is malformed and never applied. Encoding and decoding work on
//! caller-owned buffers: nothing allocates.

use super::robot::{CommandKind, Pair, RobotCommand, RobotState};

/// The format's version byte.
pub const VERSION: u8 = 1;
const MAGIC: [u8; 2] = *b"CD";
const HEADER: usize = 32;
/// Bytes of a state packet.
pub const STATE_SIZE: usize = HEADER + 18 * 8;
/// Bytes of a command packet.
pub const COMMAND_SIZE: usize = HEADER + 24 * 8;
/// Bytes of a hello packet.
pub const HELLO_SIZE: usize = HEADER;
/// A buffer that holds any packet (and shows an oversized datagram as too long).
pub const MAX_SIZE: usize = 256;

const KIND_STATE: u8 = 1;
const KIND_COMMAND: u8 = 2;
const KIND_HELLO: u8 = 3;

/// Why a datagram was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Malformed {
    /// Not the size of its kind.
    Size,
    /// Not a coopdmp packet.
    Magic,
    /// Another version of the format.
    Version,
    /// Another kind than expected here.
    Kind,
    /// A NaN or an infinity in the payload.
    NonFinite,
}

/// A decoded packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Packet {
    /// A robot state.
    State(RobotState),
    /// A command.
    Command(RobotCommand),
    /// A controller announcing its address.
    Hello,
}

fn header(buf: &mut [u8], kind: u8, flags: u32, seq: u64, a: u64, b: u64) {
    buf[0..2].copy_from_slice(&MAGIC);
    buf[2] = VERSION;
    buf[3] = kind;
    buf[4..8].copy_from_slice(&flags.to_le_bytes());
    buf[8..16].copy_from_slice(&seq.to_le_bytes());
    buf[16..24].copy_from_slice(&a.to_le_bytes());
    buf[24..32].copy_from_slice(&b.to_le_bytes());
}

fn put_pairs(buf: &mut [u8], pairs: &[&Pair]) {
    let values = pairs.iter().flat_map(|p| p.iter()).flatten();
    for (chunk, v) in buf[HEADER..].chunks_exact_mut(8).zip(values) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
}

fn u64_at(buf: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    u64::from_le_bytes(b)
}

fn pair_at(buf: &[u8], index: usize) -> Pair {
    let at = HEADER + index * 48;
    std::array::from_fn(|k| {
        std::array::from_fn(|d| f64::from_bits(u64_at(buf, at + 24 * k + 8 * d)))
    })
}

/// Writes `state` into `buf` (at least [`STATE_SIZE`] bytes); returns the packet's length.
pub fn encode_state(state: &RobotState, buf: &mut [u8]) -> usize {
    let time = state.time.to_bits();
    header(
        buf,
        KIND_STATE,
        state.holding as u32,
        state.seq,
        time,
        state.round_trip_ns,
    );
    put_pairs(buf, &[&state.x, &state.v, &state.force]);
    STATE_SIZE
}

/// Writes `command` into `buf` (at least [`COMMAND_SIZE`] bytes); returns the packet's length.
pub fn encode_command(command: &RobotCommand, buf: &mut [u8]) -> usize {
    let flags = (command.kind == CommandKind::Force) as u32;
    header(buf, KIND_COMMAND, flags, command.seq, command.state_seq, 0);
    put_pairs(buf, &[&command.x, &command.v, &command.a, &command.force]);
    COMMAND_SIZE
}

/// Writes a hello into `buf`; returns the packet's length.
pub fn encode_hello(buf: &mut [u8]) -> usize {
    header(buf, KIND_HELLO, 0, 0, 0, 0);
    HELLO_SIZE
}

/// Decodes one datagram (see the module docs for what is checked).
pub fn decode(buf: &[u8]) -> Result<Packet, Malformed> {
    if buf.len() < HEADER {
        return Err(Malformed::Size);
    }
    if buf[0..2] != MAGIC {
        return Err(Malformed::Magic);
    }
    if buf[2] != VERSION {
        return Err(Malformed::Version);
    }
    let size = match buf[3] {
        KIND_STATE => STATE_SIZE,
        KIND_COMMAND => COMMAND_SIZE,
        KIND_HELLO => HELLO_SIZE,
        _ => return Err(Malformed::Kind),
    };
    if buf.len() != size {
        return Err(Malformed::Size);
    }
    if buf[HEADER..]
        .chunks_exact(8)
        .any(|c| !f64::from_le_bytes(c.try_into().unwrap_or([0; 8])).is_finite())
    {
        return Err(Malformed::NonFinite);
    }
    let time = f64::from_bits(u64_at(buf, 16));
    if buf[3] == KIND_STATE && !time.is_finite() {
        return Err(Malformed::NonFinite);
    }
    let flags = u32::from_le_bytes([buf[4], buf[5], buf[6], buf[7]]);
    let seq = u64_at(buf, 8);
    Ok(match buf[3] {
        KIND_STATE => Packet::State(RobotState {
            seq,
            time,
            round_trip_ns: u64_at(buf, 24),
            holding: flags & 1 != 0,
            x: pair_at(buf, 0),
            v: pair_at(buf, 1),
            force: pair_at(buf, 2),
        }),
        KIND_COMMAND => Packet::Command(RobotCommand {
            seq,
            state_seq: u64_at(buf, 16),
            kind: if flags & 1 != 0 {
                CommandKind::Force
            } else {
                CommandKind::Motion
            },
            x: pair_at(buf, 0),
            v: pair_at(buf, 1),
            a: pair_at(buf, 2),
            force: pair_at(buf, 3),
        }),
        _ => Packet::Hello,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> RobotState {
        RobotState {
            seq: 7,
            time: 0.123,
            x: [[1.0, 2.0, 3.0], [-1.0, -2.0, -3.0]],
            v: [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
            force: [[9.0, 8.0, 7.0], [6.0, 5.0, 4.0]],
            holding: true,
            round_trip_ns: 4567,
        }
    }

    #[test]
    fn packets_round_trip_bit_for_bit() {
        let mut buf = [0u8; MAX_SIZE];
        let n = encode_state(&state(), &mut buf);
        assert_eq!(decode(&buf[..n]), Ok(Packet::State(state())));
        let c = RobotCommand {
            seq: 3,
            state_seq: 7,
            kind: CommandKind::Force,
            x: state().x,
            v: state().v,
            a: state().force,
            force: [[1e-300, -0.0, 5e300], [1.0, 2.0, 3.0]],
        };
        let n = encode_command(&c, &mut buf);
        assert_eq!(decode(&buf[..n]), Ok(Packet::Command(c)));
        let n = encode_hello(&mut buf);
        assert_eq!(decode(&buf[..n]), Ok(Packet::Hello));
    }

    #[test]
    fn malformed_packets_are_named() {
        let mut buf = [0u8; MAX_SIZE];
        let n = encode_state(&state(), &mut buf);
        assert_eq!(decode(&buf[..n - 1]), Err(Malformed::Size));
        assert_eq!(decode(&buf[..n + 8]), Err(Malformed::Size));
        assert_eq!(decode(&buf[..10]), Err(Malformed::Size));
        let mut bad = buf;
        bad[0] = b'X';
        assert_eq!(decode(&bad[..n]), Err(Malformed::Magic));
        let mut bad = buf;
        bad[2] = VERSION + 1;
        assert_eq!(decode(&bad[..n]), Err(Malformed::Version));
        let mut bad = buf;
        bad[3] = 9;
        assert_eq!(decode(&bad[..n]), Err(Malformed::Kind));
        let mut bad = buf;
        bad[HEADER + 40..HEADER + 48].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(decode(&bad[..n]), Err(Malformed::NonFinite));
        bad[HEADER + 40..HEADER + 48].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes());
        assert_eq!(decode(&bad[..n]), Err(Malformed::NonFinite));
    }
}
