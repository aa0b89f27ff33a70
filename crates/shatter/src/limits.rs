//! Limits checked before anything is built or written: command-line
//! numbers, thread counts, memory, output volume (README, "Limits").

/// Threads beyond this many per core are refused: results do not depend
/// on the count, and more threads than cores only add overhead.
pub const THREADS_PER_CORE: usize = 4;

/// The cores this process may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The largest `--threads` accepted on this machine.
pub fn max_threads() -> usize {
    THREADS_PER_CORE * cores()
}

/// `--threads N`: an integer from 1 to [`max_threads`].
pub fn parse_threads(text: &str) -> Result<usize, String> {
    let max = max_threads();
    let range = || {
        format!(
            "expected an integer from 1 to {max} ({THREADS_PER_CORE} × the {} cores of this machine; results do not depend on the thread count)",
            cores()
        )
    };
    let n: i128 = text.trim().parse().map_err(|_| range())?;
    if n < 1 || n > max as i128 {
        return Err(range());
    }
    Ok(n as usize)
}

/// `--seed S`: an integer from 0 to 2⁶⁴ − 1.
pub fn parse_seed(text: &str) -> Result<u64, String> {
    let range = || format!("expected an integer from 0 to {}", u64::MAX);
    let n: i128 = text.trim().parse().map_err(|_| range())?;
    u64::try_from(n).map_err(|_| range())
}

/// A positive, finite number of seconds (e.g. `--checkpoint-interval`).
pub fn parse_interval(text: &str) -> Result<f64, String> {
    let t: f64 = text
        .trim()
        .parse()
        .map_err(|_| "expected a number of seconds > 0".to_string())?;
    if !(t.is_finite() && t > 0.0) {
        return Err("expected a number of seconds > 0".into());
    }
    Ok(t)
}

/// What a run of a config would need, estimated before anything is built.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// What the bodies are called: `particles`, `polygons`.
    pub bodies_name: &'static str,
    /// How many there will be.
    pub bodies: f64,
    /// Peak memory (bytes): sample, beams, neighbour lists, outputs.
    pub memory_bytes: f64,
    /// Snapshots up to `run.max_time`, the first and the last included.
    pub snapshots: f64,
    /// Bytes of one snapshot pair.
    pub snapshot_bytes: f64,
    /// Rows of the sampled tables up to `run.max_time`.
    pub rows: f64,
    /// The limits of the config: `run.max_memory_gib` (0: the machine's
    /// available memory), `output.max_snapshots`, `output.max_rows`.
    pub max_memory_gib: f64,
    pub max_snapshots: u64,
    pub max_rows: u64,
}

/// Bytes per body measured on the engines (peak resident size of runs of
/// 300 to 20 000 bodies, 2026-12-21: 3.7 KB per particle with its ~6 beams,
/// 3.2 KB per polygon with its ~3 beams), rounded up.
pub const BYTES_PER_BODY: f64 = 4096.0;
/// The program and its tables before any body (measured: 7–9 MB).
pub const BASE_BYTES: f64 = 16.0 * 1024.0 * 1024.0;
const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Memory of a run of `bodies` bodies (bytes).
pub fn memory_of(bodies: f64) -> f64 {
    BASE_BYTES + BYTES_PER_BODY * bodies
}

/// Rows (or snapshots) of a cadence of `interval` seconds up to `max_time`;
/// 0 for a cadence that is off (interval 0).
pub fn count_of(max_time: f64, interval: f64) -> f64 {
    if interval > 0.0 {
        (max_time / interval).floor() + 1.0
    } else {
        0.0
    }
}

/// The memory this machine has available now (bytes), where it can tell
/// (`MemAvailable` of /proc/meminfo on Linux).
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Human-readable bytes: `3.2 GiB`.
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut x = b;
    let mut k = 0;
    while x >= 1024.0 && k + 1 < UNITS.len() {
        x /= 1024.0;
        k += 1;
    }
    if k == 0 {
        format!("{x:.0} {}", UNITS[k])
    } else {
        format!("{x:.1} {}", UNITS[k])
    }
}

impl Estimate {
    /// `bodies` bodies of `snapshot_bytes_per_body` each in a snapshot, with
    /// snapshots every `snapshot_interval` s (0: the first and the last) up
    /// to `max_time`; no rows and no limits until they are set.
    pub fn of(
        bodies_name: &'static str,
        bodies: f64,
        snapshot_bytes_per_body: f64,
        max_time: f64,
        snapshot_interval: f64,
    ) -> Estimate {
        Estimate {
            bodies_name,
            bodies,
            memory_bytes: memory_of(bodies),
            snapshots: count_of(max_time, snapshot_interval).max(1.0) + 1.0,
            snapshot_bytes: snapshot_bytes_per_body * bodies,
            rows: 0.0,
            max_memory_gib: 0.0,
            max_snapshots: u64::MAX,
            max_rows: u64::MAX,
        }
    }

    /// With `rows` rows of the sampled tables.
    pub fn with_rows(self, rows: f64) -> Estimate {
        Estimate { rows, ..self }
    }

    /// With the config's limits: `run.max_memory_gib`, `output.max_snapshots`, `output.max_rows`.
    pub fn with_limits(self, max_memory_gib: f64, max_snapshots: u64, max_rows: u64) -> Estimate {
        Estimate {
            max_memory_gib,
            max_snapshots,
            max_rows,
            ..self
        }
    }

    /// The estimate in a few lines, for `--dry-run`.
    pub fn describe(&self) -> String {
        format!(
            "{} {:.0}\nmemory {} (estimate)\nsnapshots up to {:.0}, {} each\ntable rows up to {:.0}",
            self.bodies_name,
            self.bodies,
            bytes(self.memory_bytes),
            self.snapshots,
            bytes(self.snapshot_bytes),
            self.rows
        )
    }

    /// Refuses a run beyond the limits, with the key to change.
    pub fn check(&self, available: Option<f64>) -> Result<(), String> {
        let memory = self.memory_bytes;
        if self.max_memory_gib > 0.0 {
            if memory > self.max_memory_gib * GIB {
                return Err(format!(
                    "the run needs about {} for {:.3e} {} (estimate), more than run.max_memory_gib = {}; make the sample smaller or raise run.max_memory_gib",
                    bytes(memory),
                    self.bodies,
                    self.bodies_name,
                    self.max_memory_gib
                ));
            }
        } else if let Some(free) = available
            && memory > free
        {
            return Err(format!(
                "the run needs about {} for {:.3e} {} (estimate), more than the {} available on this machine; make the sample smaller, or set run.max_memory_gib to allow it",
                bytes(memory),
                self.bodies,
                self.bodies_name,
                bytes(free)
            ));
        }
        if self.snapshots > self.max_snapshots as f64 {
            return Err(format!(
                "output.snapshot_interval would write up to {:.3e} snapshots ({} in all) before run.max_time, more than output.max_snapshots = {}; make the interval longer (0 writes only the first and the last) or raise output.max_snapshots",
                self.snapshots,
                bytes(self.snapshots * self.snapshot_bytes),
                self.max_snapshots
            ));
        }
        if self.rows > self.max_rows as f64 {
            return Err(format!(
                "the table intervals would write up to {:.3e} rows before run.max_time, more than output.max_rows = {}; make output.timeseries_interval (and output.fragment_interval) longer or raise output.max_rows",
                self.rows, self.max_rows
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(bodies: f64) -> Estimate {
        Estimate {
            bodies_name: "particles",
            bodies,
            memory_bytes: memory_of(bodies),
            snapshots: 101.0,
            snapshot_bytes: 400.0 * bodies,
            rows: 5001.0,
            max_memory_gib: 0.0,
            max_snapshots: 1000,
            max_rows: 10_000_000,
        }
    }

    #[test]
    fn limits_name_the_key() {
        assert!(estimate(2e4).check(Some(1e9)).is_ok());
        let e = estimate(4e10).check(Some(1e10)).unwrap_err();
        assert!(
            e.contains("available on this machine") && e.contains("run.max_memory_gib"),
            "{e}"
        );
        let e = Estimate {
            max_memory_gib: 0.01,
            ..estimate(2e4)
        }
        .check(None)
        .unwrap_err();
        assert!(e.contains("run.max_memory_gib = 0.01"), "{e}");
        let e = Estimate {
            snapshots: 5e7,
            ..estimate(142.0)
        }
        .check(None)
        .unwrap_err();
        assert!(e.contains("output.max_snapshots = 1000"), "{e}");
        let e = Estimate {
            rows: 5e8,
            ..estimate(142.0)
        }
        .check(None)
        .unwrap_err();
        assert!(e.contains("output.max_rows"), "{e}");
        assert_eq!(count_of(5e-4, 5e-6), 101.0);
        assert_eq!(count_of(5e-4, 0.0), 0.0);
        assert_eq!(bytes(3.5 * GIB), "3.5 GiB");
    }

    #[test]
    fn numbers_out_of_range_say_the_range() {
        assert_eq!(parse_threads("1"), Ok(1));
        for bad in ["-1", "0", "10000", "x", "1.5"] {
            let e = parse_threads(bad).unwrap_err();
            assert!(e.contains("from 1 to"), "{bad}: {e}");
        }
        assert_eq!(parse_seed("18446744073709551615"), Ok(u64::MAX));
        for bad in ["-1", "18446744073709551616", "seed"] {
            assert!(parse_seed(bad).unwrap_err().contains("from 0 to"), "{bad}");
        }
        assert_eq!(parse_interval("1e-5"), Ok(1e-5));
        for bad in ["0", "-1e-5", "inf", "NaN"] {
            assert!(parse_interval(bad).is_err(), "{bad}");
        }
    }
}
