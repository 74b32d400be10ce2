//! CPU time of the benchmark process (shared by the benches through `#[path]`).

/// CPU seconds (user + system) of this process so far, from /proc/self/stat (Linux; clock ticks of
/// 1/100 s). On a shared, loaded machine the wall time overstates the cost; both are printed.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}
