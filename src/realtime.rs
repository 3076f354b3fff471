//! The control loop's clock and its thread's real-time settings, on Linux's monotonic clock:
//! absolute deadlines (`clock_nanosleep` with `TIMER_ABSTIME`, so that a late wake does not
//! shift the next deadline), an optional spin over the last microseconds, and `SCHED_FIFO`,
//! `mlockall` and a CPU pin where the system permits them (`pardyn control`, `pardyn plant`).
//! Nothing here allocates except [`setup`]'s messages, called once before the loop starts.

/// The monotonic clock, s.
pub fn now() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Sleeps until the monotonic clock reads `t` (s), the last `spin` s spinning.
pub fn sleep_until(t: f64, spin: f64) {
    let wake = t - spin;
    let ts = libc::timespec {
        tv_sec: wake.floor() as libc::time_t,
        tv_nsec: (wake.fract() * 1e9) as libc::c_long,
    };
    loop {
        // SAFETY: an absolute sleep on a valid timespec; no pointer is kept.
        let r = unsafe {
            libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut())
        };
        if r != libc::EINTR {
            break;
        }
    }
    while spin > 0.0 && now() < t {
        std::hint::spin_loop();
    }
}

/// SCHED_FIFO at `priority`, mlockall and the CPU pin, each where the system permits it: the
/// messages of what could not be had.
pub fn setup(priority: Option<i32>, cpu: Option<usize>) -> Vec<String> {
    let mut notes = vec![];
    let errno = || std::io::Error::last_os_error();
    if let Some(priority) = priority {
        let param = libc::sched_param { sched_priority: priority };
        // SAFETY: plain system calls on this thread with valid arguments.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
            notes.push(format!("SCHED_FIFO not permitted ({}): running at normal priority", errno()));
        }
        // SAFETY: as above.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
            notes.push(format!("mlockall not permitted ({}): memory may be paged", errno()));
        }
    }
    if let Some(cpu) = cpu {
        // SAFETY: a zeroed cpu_set_t is empty; CPU_SET writes inside it for cpu < CPU_SETSIZE.
        let ok = cpu < libc::CPU_SETSIZE as usize
            && unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(cpu, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
            };
        if !ok {
            notes.push(format!("cannot pin the loop to CPU {cpu} ({}): not pinned", errno()));
        }
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever the load, an absolute sleep never returns before its deadline, with the spin or
    /// without it, and from a deadline already past it returns at once.
    #[test]
    fn sleep_until_never_wakes_before_the_deadline() {
        for spin in [0.0, 200e-6] {
            for _ in 0..20 {
                let t = now() + 300e-6;
                sleep_until(t, spin);
                let woke = now();
                assert!(woke >= t, "woke {:.1} µs early (spin {spin} s)", (t - woke) * 1e6);
            }
        }
        let before = now();
        sleep_until(before - 1.0, 100e-6);
        assert!(now() - before < 0.5, "a deadline a second past returns at once");
    }

    /// Without a priority or a CPU there is nothing to set and nothing to say; a CPU beyond any
    /// set is refused with a message naming it, and the thread runs on.
    #[test]
    fn setup_reports_what_it_cannot_have() {
        assert!(setup(None, None).is_empty());
        let notes = setup(None, Some(100_000));
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(notes[0].contains("CPU 100000"), "{notes:?}");
    }
}
