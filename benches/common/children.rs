//! CPU time of finished child processes, for the benchmarks that time whole `nimbus` runs
//! (shared by several bench binaries).

/// User plus system seconds of every child this process has waited for, so far
/// (`getrusage(RUSAGE_CHILDREN)`, in microseconds, unlike `/proc`'s ticks of 10 ms). The
/// difference around one `Command::status` is that command's CPU time, whatever else shares
/// the machine.
pub fn children_cpu() -> f64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0, "getrusage failed");
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    secs(usage.ru_utime) + secs(usage.ru_stime)
}
