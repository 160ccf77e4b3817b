//! A robot in another process, over UDP, in the style of 1 kHz robot interfaces: the robot sends
//! a state packet every period (sequence number, its time stamp), the controller answers each
//! with a command within the period. [`UdpRobot`] is the controller's end; the robot's end is
//! [`super::SimRobotServer`] (or a real robot speaking [`super::packet`]).
//!
//! Every received datagram is checked ([`super::packet::decode`]); malformed ones, states whose
//! sequence number is not above the last one taken (out of order or repeated) and states
//! superseded by a newer one in the same read are dropped and counted in [`LinkCounters`]. The
//! first valid state fixes the robot's end-effector count; a later state with another count is
//! malformed.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use super::packet::{self, Packet, MAX_SIZE};
use super::robot::{LinkCounters, Robot, RobotCommand, RobotState};
use crate::error::{Error, Result};

/// The controller's end of a UDP robot link.
pub struct UdpRobot {
    socket: UdpSocket,
    server: SocketAddr,
    newest: RobotState,
    /// The robot's end-effectors, from its first valid state (0 before it).
    count: usize,
    /// A state newer than the one last read is waiting.
    pending: bool,
    last_seq: Option<u64>,
    counters: LinkCounters,
    buf: [u8; MAX_SIZE],
}

fn io_error(name: &str, expected: &str, err: std::io::Error) -> Error {
    Error::invalid(name, expected, err)
}

impl UdpRobot {
    /// Binds an ephemeral port on loopback, announces itself to the robot at `server` and waits
    /// up to `timeout` (s) for its first valid state. Errors: a bad address, or no state in time.
    pub fn connect(server: SocketAddr, timeout: f64) -> Result<Self> {
        crate::error::check::positive("connect_timeout", timeout)?;
        let bind: SocketAddr = if server.is_ipv4() {
            ([127, 0, 0, 1], 0).into()
        } else {
            (std::net::Ipv6Addr::LOCALHOST, 0).into()
        };
        let socket =
            UdpSocket::bind(bind).map_err(|e| io_error("bind", "a free local UDP port", e))?;
        let mut robot = Self {
            socket,
            server,
            newest: RobotState::default(),
            count: 0,
            pending: false,
            last_seq: None,
            counters: LinkCounters::default(),
            buf: [0; MAX_SIZE],
        };
        let start = Instant::now();
        let limit = Duration::from_secs_f64(timeout);
        while start.elapsed() < limit {
            let n = packet::encode_hello(&mut robot.buf);
            robot
                .socket
                .send_to(&robot.buf[..n], server)
                .map_err(|e| io_error("server", "a reachable UDP address", e))?;
            if robot.wait_state(10_000_000)? {
                return Ok(robot);
            }
        }
        Err(Error::invalid(
            "server",
            format!("a robot sending states within connect_timeout = {timeout} s"),
            format!("nothing valid from {server}"),
        ))
    }

    /// The robot's address.
    pub fn server(&self) -> SocketAddr {
        self.server
    }

    /// Takes one datagram already received into `self.buf[..n]`.
    fn take(&mut self, n: usize) {
        match packet::decode(&self.buf[..n]) {
            Ok(Packet::State(s)) => {
                if self.count != 0 && s.count != self.count {
                    self.counters.malformed += 1;
                    return;
                }
                if self.last_seq.is_some_and(|last| s.seq <= last) {
                    self.counters.out_of_order += 1;
                    return;
                }
                if self.pending {
                    self.counters.stale += 1;
                }
                self.last_seq = Some(s.seq);
                self.count = s.count;
                self.newest = s;
                self.pending = true;
                self.counters.accepted += 1;
            }
            // A command or hello is not for the controller.
            Ok(_) | Err(_) => self.counters.malformed += 1,
        }
    }

    /// Reads every datagram waiting, without blocking.
    fn drain(&mut self) -> Result<()> {
        self.set_blocking(None)?;
        loop {
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) if from == self.server => self.take(n),
                // Another sender on our port is not our robot.
                Ok(_) => self.counters.malformed += 1,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                Err(_) => {
                    // E.g. ICMP port unreachable: the robot is gone for now; the watchdog acts.
                    self.counters.io_errors += 1;
                    return Ok(());
                }
            }
        }
    }

    /// `None`: non-blocking; `Some(d)`: blocking for at most `d`.
    fn set_blocking(&self, timeout: Option<Duration>) -> Result<()> {
        let r = match timeout {
            None => self.socket.set_nonblocking(true),
            Some(d) => self
                .socket
                .set_nonblocking(false)
                .and_then(|_| self.socket.set_read_timeout(Some(d))),
        };
        r.map_err(|e| io_error("socket", "a usable UDP socket", e))
    }
}

impl Robot for UdpRobot {
    /// From the robot's first state ([`UdpRobot::connect`] waits for it).
    fn end_effectors(&self) -> usize {
        self.count
    }

    fn read_state(&mut self, state: &mut RobotState) -> Result<bool> {
        self.drain()?;
        *state = self.newest;
        Ok(std::mem::replace(&mut self.pending, false))
    }

    fn write_command(&mut self, command: &RobotCommand) -> Result<()> {
        command.check(self.count)?;
        let n = packet::encode_command(command, &mut self.buf);
        if self.socket.send_to(&self.buf[..n], self.server).is_err() {
            self.counters.io_errors += 1;
        }
        Ok(())
    }

    fn wait_state(&mut self, timeout_ns: u64) -> Result<bool> {
        let start = Instant::now();
        let limit = Duration::from_nanos(timeout_ns.max(1));
        self.drain()?;
        while !self.pending {
            let left = match limit.checked_sub(start.elapsed()) {
                Some(d) if !d.is_zero() => d,
                _ => return Ok(false),
            };
            self.set_blocking(Some(left))?;
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) if from == self.server => self.take(n),
                Ok(_) => self.counters.malformed += 1,
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    return Ok(false)
                }
                Err(_) => {
                    self.counters.io_errors += 1;
                    // Do not spin on a persistent error: wait out the rest of the timeout.
                    std::thread::sleep(left.min(Duration::from_micros(100)));
                }
            }
        }
        // Newer states may be queued behind the first: take the newest.
        self.drain()?;
        Ok(true)
    }

    fn counters(&self) -> LinkCounters {
        self.counters
    }
}
