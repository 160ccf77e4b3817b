//! Best-effort real-time settings of the operating system: `SCHED_FIFO` priority and CPU pinning
//! of the loop's thread, and locked memory (`mlockall`), through the `libc` crate (std has no
//! binding for them). Each is tried once; where the system refuses (no `CAP_SYS_NICE`, an
//! rlimit of 0 locked pages, a container) the loop runs anyway and the outcome says why, for the
//! caller to report once. Nothing here prints.

use super::stats::PageFaults;

/// What to ask of the operating system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RealtimeRequest {
    /// `SCHED_FIFO` priority of the loop's thread (1-99), `None`: leave the scheduler alone.
    /// Typical: 80 (above the kernel's threaded interrupts at 50).
    pub priority: Option<i32>,
    /// Pin the loop's thread to this CPU, `None`: let it move.
    pub cpu: Option<usize>,
    /// Lock the process's current and future pages in RAM (`mlockall`): no page faults from
    /// swapping inside the loop.
    pub lock_memory: bool,
}

/// The outcome of one setting.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Outcome {
    /// Not asked for.
    #[default]
    NotRequested,
    /// Asked for and in effect.
    Applied,
    /// Asked for and refused by the system, with its reason; the loop runs without it.
    Refused(String),
}

/// What the operating system granted.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RealtimeStatus {
    /// `SCHED_FIFO` priority.
    pub priority: Outcome,
    /// CPU pinning.
    pub cpu: Outcome,
    /// Locked memory.
    pub lock_memory: Outcome,
}

impl RealtimeStatus {
    /// One line per refused setting ("priority: SCHED_FIFO 80 refused (Operation not
    /// permitted); running without it"), for the caller to show once.
    pub fn refusals(&self) -> Vec<String> {
        [
            ("priority", &self.priority),
            ("cpu", &self.cpu),
            ("lock_memory", &self.lock_memory),
        ]
        .iter()
        .filter_map(|(name, o)| match o {
            Outcome::Refused(why) => Some(format!("{name}: {why}; running without it")),
            _ => None,
        })
        .collect()
    }
}

fn last_os_error() -> String {
    std::io::Error::last_os_error().to_string()
}

/// Applies `request` to the calling thread (priority, pinning) and the process (memory).
/// Undo the memory lock with [`unlock_memory`] when the loop ends.
pub fn apply(request: &RealtimeRequest) -> RealtimeStatus {
    let mut status = RealtimeStatus::default();
    if let Some(priority) = request.priority {
        status.priority = set_fifo(priority);
    }
    if let Some(cpu) = request.cpu {
        status.cpu = pin(cpu);
    }
    if request.lock_memory {
        // SAFETY: mlockall takes flags only and touches no memory of ours.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        status.lock_memory = if rc == 0 {
            Outcome::Applied
        } else {
            Outcome::Refused(format!("mlockall refused ({})", last_os_error()))
        };
    }
    status
}

/// Releases a memory lock taken by [`apply`].
pub fn unlock_memory() {
    // SAFETY: munlockall has no arguments; failing (nothing locked) is harmless.
    unsafe {
        libc::munlockall();
    }
}

fn set_fifo(priority: i32) -> Outcome {
    if !(1..=99).contains(&priority) {
        return Outcome::Refused(format!("priority {priority} is outside 1-99"));
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` outlives the call; pthread_self is the calling thread.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Outcome::Applied
    } else {
        Outcome::Refused(format!(
            "SCHED_FIFO {priority} refused ({})",
            std::io::Error::from_raw_os_error(rc)
        ))
    }
}

#[cfg(target_os = "linux")]
fn pin(cpu: usize) -> Outcome {
    // SAFETY: cpu_set_t is plain data, zeroed is the empty set; CPU_SET is bounds-checked
    // against the set's size below.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if cpu >= 8 * std::mem::size_of::<libc::cpu_set_t>() {
            return Outcome::Refused(format!("cpu {cpu} is beyond the CPU set"));
        }
        libc::CPU_SET(cpu, &mut set);
        let rc = libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
        if rc == 0 {
            Outcome::Applied
        } else {
            Outcome::Refused(format!(
                "pinning to cpu {cpu} refused ({})",
                last_os_error()
            ))
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn pin(cpu: usize) -> Outcome {
    Outcome::Refused(format!("pinning to cpu {cpu} is supported on Linux only"))
}

/// Page faults of the calling thread so far (Linux: `RUSAGE_THREAD`; elsewhere the process's).
pub fn page_faults() -> PageFaults {
    #[cfg(target_os = "linux")]
    let who = libc::RUSAGE_THREAD;
    #[cfg(not(target_os = "linux"))]
    let who = libc::RUSAGE_SELF;
    // SAFETY: rusage is plain data; getrusage writes it and nothing else.
    unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        if libc::getrusage(who, &mut usage) != 0 {
            return PageFaults::default();
        }
        PageFaults {
            minor: usage.ru_minflt as u64,
            major: usage.ru_majflt as u64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_fresh_pages_counts_minor_faults() {
        let before = page_faults();
        // 16 MiB of fresh pages, each touched once: thousands of first-touch faults.
        let mut v = vec![0u8; 16 << 20];
        for i in (0..v.len()).step_by(4096) {
            v[i] = 1;
        }
        std::hint::black_box(&v);
        let after = page_faults();
        assert!(
            after.minor >= before.minor + 1000,
            "{before:?} -> {after:?}"
        );
    }

    #[test]
    fn a_refused_or_granted_setting_is_reported_not_fatal() {
        let status = apply(&RealtimeRequest {
            priority: Some(0),
            cpu: Some(0),
            lock_memory: false,
        });
        assert!(matches!(status.priority, Outcome::Refused(_)));
        assert_eq!(
            status.refusals().len(),
            1 + matches!(status.cpu, Outcome::Refused(_)) as usize
        );
        assert_eq!(status.lock_memory, Outcome::NotRequested);
    }
}
