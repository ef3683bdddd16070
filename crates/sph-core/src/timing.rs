//! Per-pass wall-clock timings. Only passes that ran appear.

use std::time::{Duration, Instant};

/// Accumulated time of one pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTiming {
    /// Pass name.
    pub name: &'static str,
    /// Total wall time.
    pub total: Duration,
    /// Number of calls.
    pub calls: u64,
}

/// Timings of every pass that has run, in first-run order.
#[derive(Clone, Debug, Default)]
pub struct PassTimings {
    entries: Vec<PassTiming>,
}

impl PassTimings {
    /// Adds `d` to pass `name`.
    pub fn record(&mut self, name: &'static str, d: Duration) {
        match self.entries.iter_mut().find(|e| e.name == name) {
            Some(e) => {
                e.total += d;
                e.calls += 1;
            }
            None => self.entries.push(PassTiming {
                name,
                total: d,
                calls: 1,
            }),
        }
    }

    /// Runs `f` and records its time under `name`.
    pub fn time<R>(&mut self, name: &'static str, f: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = f();
        self.record(name, t.elapsed());
        r
    }

    /// The passes that ran.
    pub fn entries(&self) -> &[PassTiming] {
        &self.entries
    }

    /// Whether a pass of that name ran.
    pub fn ran(&self, name: &str) -> bool {
        self.entries.iter().any(|e| e.name == name)
    }

    /// Sum of all passes.
    pub fn total(&self) -> Duration {
        self.entries.iter().map(|e| e.total).sum()
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// A plain-text table: pass, calls, total ms, ms per call, share.
    pub fn table(&self) -> String {
        let total = self.total().as_secs_f64().max(1e-12);
        let mut s = format!(
            "{:<24} {:>8} {:>12} {:>10} {:>7}\n",
            "pass", "calls", "total ms", "ms/call", "share"
        );
        for e in &self.entries {
            let ms = e.total.as_secs_f64() * 1e3;
            s += &format!(
                "{:<24} {:>8} {:>12.1} {:>10.3} {:>6.1}%\n",
                e.name,
                e.calls,
                ms,
                ms / e.calls.max(1) as f64,
                100.0 * e.total.as_secs_f64() / total
            );
        }
        s
    }
}
