//! Peak resident memory of this process (Linux `/proc`; `None` elsewhere).

/// Resets the peak so the next reading covers only what follows.
pub fn reset_peak() {
    // Writing 5 to clear_refs resets VmHWM (Linux ≥ 4.0); harmless if refused.
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Peak resident set size since the last reset, MB.
pub fn peak_mb() -> Option<f64> {
    status_mb("VmHWM:")
}

/// Resident set size now, MB.
pub fn current_mb() -> Option<f64> {
    status_mb("VmRSS:")
}

fn status_mb(key: &str) -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
