//! Optional real-time hygiene for the controller process: lock memory, SCHED_FIFO, CPU pinning.
//! Each step falls back with a warning when the host does not permit it.

/// What was applied.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct RtReport {
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` succeeded.
    pub memory_locked: bool,
    /// SCHED_FIFO priority set (0 = not).
    pub fifo_priority: i32,
    /// The CPU the process is pinned to.
    pub cpu: Option<usize>,
    /// Warnings for what failed.
    pub warnings: Vec<String>,
}

/// Applies what the host permits: memory lock, SCHED_FIFO at `priority`, pinning to `cpu`.
pub fn apply(priority: i32, cpu: Option<usize>) -> RtReport {
    let mut r = RtReport::default();
    let errno = || std::io::Error::last_os_error().to_string();
    // SAFETY: plain syscalls with valid constant arguments.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        r.memory_locked = true;
    } else {
        r.warnings.push(format!("mlockall: {}", errno()));
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid sched_param; pid 0 is this process.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
        r.fifo_priority = priority;
    } else {
        r.warnings
            .push(format!("SCHED_FIFO priority {priority}: {}", errno()));
    }
    if let Some(c) = cpu {
        // SAFETY: `set` is zero-initialised and only modified through the libc macros' helpers.
        let ok = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(c, &mut set);
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
        };
        if ok {
            r.cpu = Some(c);
        } else {
            r.warnings.push(format!("pinning to CPU {c}: {}", errno()));
        }
    }
    r
}
