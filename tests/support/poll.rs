//! Waiting on a condition with a deadline: the only place a test sleeps.
//!
//! A test that needs time to pass (a move to finish, frames to pile up, a boot reply) waits
//! for the state it needs, not for a guessed duration, and fails naming what it waited for
//! if the state does not come before the deadline. The deadline is generous (a loaded machine
//! is slow, not wrong); the poll interval is short, so a fast machine does not wait for it.

use std::time::{Duration, Instant};

/// The default deadline: long enough for a loaded two-core machine, short enough that a hung
/// condition fails the test instead of the CI run.
pub const DEADLINE: Duration = Duration::from_secs(30);

/// Poll interval between checks.
pub const POLL: Duration = Duration::from_millis(5);

/// Call `check` until it returns `Some`, and return that value; panic naming `what` if
/// `deadline` passes first.
pub fn wait_for<T>(what: &str, deadline: Duration, check: impl FnMut() -> Option<T>) -> T {
    wait_for_every(what, deadline, POLL, check, String::new)
}

/// [`wait_for`] polling every `poll` (for a check that starts a process, say), with
/// `context()` (logs, the last state seen) in the failure message.
pub fn wait_for_every<T>(
    what: &str,
    deadline: Duration,
    poll: Duration,
    mut check: impl FnMut() -> Option<T>,
    context: impl Fn() -> String,
) -> T {
    let give_up = Instant::now() + deadline;
    loop {
        if let Some(v) = check() {
            return v;
        }
        assert!(
            Instant::now() < give_up,
            "{what}: not reached within {deadline:?}\n{}",
            context()
        );
        std::thread::sleep(poll);
    }
}

/// [`wait_for`] with a condition that only says yes or no.
pub fn wait_until(what: &str, deadline: Duration, mut done: impl FnMut() -> bool) {
    wait_for(what, deadline, || done().then_some(()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_the_value_once_the_condition_holds() {
        let mut n = 0;
        let v = wait_for("n reaches 3", DEADLINE, || {
            n += 1;
            (n >= 3).then_some(n)
        });
        assert_eq!(v, 3);
    }

    #[test]
    #[should_panic(expected = "never: not reached within")]
    fn fails_naming_the_condition_after_the_deadline() {
        wait_until("never", Duration::from_millis(20), || false);
    }

    #[test]
    #[should_panic(expected = "never: not reached within 20ms\nlast seen 7")]
    fn the_failure_carries_the_context() {
        wait_for_every(
            "never",
            Duration::from_millis(20),
            POLL,
            || None::<()>,
            || "last seen 7".to_string(),
        );
    }
}
