//! Cooperative cancellation of long computations (an equilibrium search of a large formation):
//! a caller installs a stop flag for the thread that does the work ([`with_stop`]), the work
//! looks at it at safe points ([`check`]: between Newton iterations and starts) and returns
//! [`Error::Interrupted`] once it is set. The Python bindings set it on Ctrl-C. Without a flag
//! installed, [`check`] never fails and the work computes the same bits.

use crate::error::{Error, Result};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

thread_local! {
    static STOP: RefCell<Option<Arc<AtomicBool>>> = const { RefCell::new(None) };
}

/// Runs `work` on this thread with `stop` installed as its stop flag (the previous one, if any,
/// restored afterwards, also after a panic).
pub fn with_stop<T>(stop: Arc<AtomicBool>, work: impl FnOnce() -> T) -> T {
    struct Restore(Option<Arc<AtomicBool>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            STOP.with(|s| *s.borrow_mut() = previous);
        }
    }
    let _restore = Restore(STOP.with(|s| s.borrow_mut().replace(stop)));
    work()
}

/// `Err(Error::Interrupted { steps_done })` once this thread's stop flag is set; `Ok` otherwise
/// and always without one. `steps_done`: how far the work got (iterations, starts).
pub fn check(steps_done: usize) -> Result<()> {
    let stopped = STOP.with(|s| {
        s.borrow()
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    });
    if stopped {
        Err(Error::Interrupted { steps_done })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_flag_stops_only_the_thread_it_is_installed_on() {
        assert!(check(3).is_ok());
        let flag = Arc::new(AtomicBool::new(true));
        assert_eq!(
            with_stop(flag.clone(), || check(3)),
            Err(Error::Interrupted { steps_done: 3 })
        );
        // Restored: outside the call, and on another thread, no flag.
        assert!(check(3).is_ok());
        with_stop(flag, || std::thread::spawn(|| check(0)).join().unwrap()).unwrap();
        let clear = Arc::new(AtomicBool::new(false));
        assert!(with_stop(clear, || check(1)).is_ok());
    }
}
