//! Process CPU time for the benchmarks (shared by several bench binaries).

use std::time::Duration;

/// CPU time of the whole process (all threads) so far, from `/proc/self/stat` (Linux; in
/// clock ticks of 1/100 s, the kernel's `USER_HZ` on every mainstream build). `None`
/// elsewhere. Unlike wall time, it does not grow when other processes share the cores.
pub fn cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(Duration::from_millis(ticks * 10))
}
