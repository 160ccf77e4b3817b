//! The binary packet format of the UDP robot link, little-endian, one packet per datagram.
//!
//! ```text
//! offset  size  field
//!      0     2  magic b"CD"
//!      2     1  version (2)
//!      3     1  kind: 1 state (robot -> controller), 2 command (back), 3 hello (controller
//!               announces itself; header only)
//!      4     2  flags: state bit 0 = robot holding (watchdog); command bit 0 = force command
//!      6     2  count N: end-effectors, 1 to MAX_END_EFFECTORS (0 in a hello)
//!      8     8  seq: sender's sequence number
//!     16     8  state: robot time (s, f64); command: the state seq it answers (u64)
//!     24     8  state: last round trip measured by the robot (ns); command: 0
//!     32   ...  f64 payload, one block of N 3-vectors per quantity:
//!               state x, v, force (9 N values: 32 + 72 N bytes in all);
//!               command x, v, a, force (12 N values: 32 + 96 N bytes in all)
//! ```
//!
//! Version 1 (two end-effectors, no count) is refused as another version. Decoding checks the
//! magic, the version, the kind, the count, the exact size for the kind and count, and that
//! every value is finite; anything else is malformed and never applied. Encoding and decoding
//! work on caller-owned buffers: nothing allocates.

use super::robot::{CommandKind, Points, RobotCommand, RobotState, MAX_END_EFFECTORS};

/// The format's version byte.
pub const VERSION: u8 = 2;
const MAGIC: [u8; 2] = *b"CD";
const HEADER: usize = 32;
const STATE_VALUES: usize = 9;
const COMMAND_VALUES: usize = 12;

/// Bytes of a state packet for `count` end-effectors.
pub const fn state_size(count: usize) -> usize {
    HEADER + STATE_VALUES * 8 * count
}

/// Bytes of a command packet for `count` end-effectors.
pub const fn command_size(count: usize) -> usize {
    HEADER + COMMAND_VALUES * 8 * count
}

/// Bytes of a hello packet.
pub const HELLO_SIZE: usize = HEADER;
/// A buffer that holds any packet (and shows an oversized datagram as too long).
pub const MAX_SIZE: usize = command_size(MAX_END_EFFECTORS) + 8;

const KIND_STATE: u8 = 1;
const KIND_COMMAND: u8 = 2;
const KIND_HELLO: u8 = 3;

/// Why a datagram was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Malformed {
    /// Not the size of its kind and count.
    Size,
    /// Not a coopdmp packet.
    Magic,
    /// Another version of the format.
    Version,
    /// Another kind than expected here.
    Kind,
    /// An end-effector count outside 1 to [`MAX_END_EFFECTORS`] (or not the link's).
    Count,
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

fn header(buf: &mut [u8], kind: u8, flags: u16, count: usize, seq: u64, a: u64, b: u64) {
    buf[0..2].copy_from_slice(&MAGIC);
    buf[2] = VERSION;
    buf[3] = kind;
    buf[4..6].copy_from_slice(&flags.to_le_bytes());
    buf[6..8].copy_from_slice(&(count as u16).to_le_bytes());
    buf[8..16].copy_from_slice(&seq.to_le_bytes());
    buf[16..24].copy_from_slice(&a.to_le_bytes());
    buf[24..32].copy_from_slice(&b.to_le_bytes());
}

/// Writes the first `count` rows of each block; returns the payload's end.
fn put_blocks(buf: &mut [u8], count: usize, blocks: &[&Points]) -> usize {
    let values = blocks.iter().flat_map(|p| p[..count].iter()).flatten();
    let end = HEADER + 24 * count * blocks.len();
    for (chunk, v) in buf[HEADER..end].chunks_exact_mut(8).zip(values) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    end
}

fn u64_at(buf: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    u64::from_le_bytes(b)
}

fn u16_at(buf: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([buf[at], buf[at + 1]])
}

/// Block `index` of `count` rows, the rest zero.
fn block_at(buf: &[u8], count: usize, index: usize) -> Points {
    let at = HEADER + index * 24 * count;
    std::array::from_fn(|k| {
        if k < count {
            std::array::from_fn(|d| f64::from_bits(u64_at(buf, at + 24 * k + 8 * d)))
        } else {
            [0.0; 3]
        }
    })
}

/// Writes `state` into `buf` (at least [`state_size`]`(state.count)` bytes); returns the
/// packet's length. `state.count` must be 1 to [`MAX_END_EFFECTORS`] (the robot's, checked when
/// it was built).
pub fn encode_state(state: &RobotState, buf: &mut [u8]) -> usize {
    let count = state.count.min(MAX_END_EFFECTORS);
    let time = state.time.to_bits();
    header(
        buf,
        KIND_STATE,
        state.holding as u16,
        count,
        state.seq,
        time,
        state.round_trip_ns,
    );
    put_blocks(buf, count, &[&state.x, &state.v, &state.force])
}

/// Writes `command` into `buf` (at least [`command_size`]`(command.count)` bytes); returns the
/// packet's length.
pub fn encode_command(command: &RobotCommand, buf: &mut [u8]) -> usize {
    let count = command.count.min(MAX_END_EFFECTORS);
    let flags = (command.kind == CommandKind::Force) as u16;
    header(
        buf,
        KIND_COMMAND,
        flags,
        count,
        command.seq,
        command.state_seq,
        0,
    );
    put_blocks(
        buf,
        count,
        &[&command.x, &command.v, &command.a, &command.force],
    )
}

/// Writes a hello into `buf`; returns the packet's length.
pub fn encode_hello(buf: &mut [u8]) -> usize {
    header(buf, KIND_HELLO, 0, 0, 0, 0, 0);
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
    let count = u16_at(buf, 6) as usize;
    let size = match buf[3] {
        KIND_STATE | KIND_COMMAND if !(1..=MAX_END_EFFECTORS).contains(&count) => {
            return Err(Malformed::Count)
        }
        KIND_STATE => state_size(count),
        KIND_COMMAND => command_size(count),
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
    let flags = u16_at(buf, 4);
    let seq = u64_at(buf, 8);
    Ok(match buf[3] {
        KIND_STATE => Packet::State(RobotState {
            seq,
            time,
            count,
            round_trip_ns: u64_at(buf, 24),
            holding: flags & 1 != 0,
            x: block_at(buf, count, 0),
            v: block_at(buf, count, 1),
            force: block_at(buf, count, 2),
        }),
        KIND_COMMAND => Packet::Command(RobotCommand {
            seq,
            state_seq: u64_at(buf, 16),
            kind: if flags & 1 != 0 {
                CommandKind::Force
            } else {
                CommandKind::Motion
            },
            count,
            x: block_at(buf, count, 0),
            v: block_at(buf, count, 1),
            a: block_at(buf, count, 2),
            force: block_at(buf, count, 3),
        }),
        _ => Packet::Hello,
    })
}

#[cfg(test)]
mod tests {
    use super::super::robot::points;
    use super::*;

    fn state(count: usize) -> RobotState {
        let rows = |f: f64| -> Vec<[f64; 3]> {
            (0..count)
                .map(|k| [f * (k as f64 + 1.0), -f * k as f64, 0.5 * f])
                .collect()
        };
        RobotState {
            seq: 7,
            time: 0.123,
            count,
            x: points(&rows(1.0)),
            v: points(&rows(0.1)),
            force: points(&rows(9.0)),
            holding: true,
            round_trip_ns: 4567,
        }
    }

    #[test]
    fn packets_round_trip_bit_for_bit_for_every_count() {
        let mut buf = [0u8; MAX_SIZE];
        for count in 1..=MAX_END_EFFECTORS {
            let s = state(count);
            let n = encode_state(&s, &mut buf);
            assert_eq!(n, state_size(count));
            assert_eq!(decode(&buf[..n]), Ok(Packet::State(s)));
            let mut force = s.force;
            force[0] = [1e-300, -0.0, 5e300];
            let c = RobotCommand {
                seq: 3,
                state_seq: 7,
                kind: CommandKind::Force,
                count,
                x: s.x,
                v: s.v,
                a: s.force,
                force,
            };
            let n = encode_command(&c, &mut buf);
            assert_eq!(n, command_size(count));
            assert_eq!(decode(&buf[..n]), Ok(Packet::Command(c)));
        }
        assert_eq!(command_size(MAX_END_EFFECTORS), 800);
        let n = encode_hello(&mut buf);
        assert_eq!(decode(&buf[..n]), Ok(Packet::Hello));
    }

    #[test]
    fn malformed_packets_are_named() {
        let mut buf = [0u8; MAX_SIZE];
        let n = encode_state(&state(2), &mut buf);
        assert_eq!(decode(&buf[..n - 1]), Err(Malformed::Size));
        assert_eq!(decode(&buf[..n + 8]), Err(Malformed::Size));
        // The size of another count is not this packet's.
        assert_eq!(decode(&buf[..state_size(1)]), Err(Malformed::Size));
        assert_eq!(decode(&buf[..10]), Err(Malformed::Size));
        let mut bad = buf;
        bad[0] = b'X';
        assert_eq!(decode(&bad[..n]), Err(Malformed::Magic));
        let mut bad = buf;
        bad[2] = 1;
        assert_eq!(decode(&bad[..n]), Err(Malformed::Version));
        let mut bad = buf;
        bad[3] = 9;
        assert_eq!(decode(&bad[..n]), Err(Malformed::Kind));
        for count in [0u16, MAX_END_EFFECTORS as u16 + 1, u16::MAX] {
            let mut bad = buf;
            bad[6..8].copy_from_slice(&count.to_le_bytes());
            assert_eq!(decode(&bad[..n]), Err(Malformed::Count), "count {count}");
        }
        let mut bad = buf;
        bad[HEADER + 40..HEADER + 48].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(decode(&bad[..n]), Err(Malformed::NonFinite));
        bad[HEADER + 40..HEADER + 48].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes());
        assert_eq!(decode(&bad[..n]), Err(Malformed::NonFinite));
    }
}
