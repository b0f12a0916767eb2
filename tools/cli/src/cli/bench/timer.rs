//! The timer of `parakin bench`: each job's iterations calibrated to about one batch, then
//! batches round-robin over all the jobs, and the median of each job's batches. A batch
//! is timed in the thread's CPU time on unix ([`CLOCK`]: the time another process holds
//! the core is not counted, as a wall clock would count it on a shared machine), else by
//! the wall clock.

use std::hint::black_box;
use std::time::{Duration, Instant};

/// One timed call: a closure over its inputs and outputs.
pub(super) type Job<'a> = Box<dyn FnMut() + 'a>;

/// A job that calls `f` on each of `inputs` in turn, round and round, the input behind
/// `black_box`.
pub(super) fn cycling<'a, T>(inputs: &'a [T], mut f: impl FnMut(&'a T) + 'a) -> Job<'a> {
    let mut inputs = inputs.iter().cycle();
    Box::new(move || {
        if let Some(input) = inputs.next() {
            f(black_box(input));
        }
    })
}

/// The timer: `batches` batches of about `batch` each after a calibration.
#[derive(Debug, Clone, Copy)]
pub(super) struct Timer {
    /// Batches per job.
    pub(super) batches: usize,
    /// The duration a batch is calibrated to.
    pub(super) batch: Duration,
}

impl Timer {
    /// The full budget, or a much shorter one with `quick`.
    pub(super) fn new(quick: bool) -> Self {
        if quick {
            Self {
                batches: 5,
                batch: Duration::from_micros(400),
            }
        } else {
            Self {
                batches: 11,
                batch: Duration::from_millis(6),
            }
        }
    }

    /// The iterations of `f` that take about one batch (this also warms it up).
    fn calibrate(&self, f: &mut Job<'_>) -> u64 {
        let mut iterations = 1u64;
        loop {
            let elapsed = run_batch(f, iterations);
            if elapsed >= self.batch || iterations >= 1 << 32 {
                return iterations;
            }
            let grow = if elapsed.is_zero() {
                16.0
            } else {
                (self.batch.as_secs_f64() / elapsed.as_secs_f64()).min(16.0)
            };
            iterations = ((iterations as f64 * grow * 1.05).ceil() as u64).max(iterations + 1);
        }
    }

    /// Median ns per call of every job. The batches go round-robin over the jobs, so that
    /// a disturbance of the machine (other processes) falls on all of them alike.
    pub(super) fn measure(&self, jobs: &mut [Job<'_>]) -> Vec<f64> {
        let iterations: Vec<u64> = jobs.iter_mut().map(|f| self.calibrate(f)).collect();
        let mut samples = vec![Vec::with_capacity(self.batches); jobs.len()];
        for _ in 0..self.batches {
            for ((f, &n), s) in jobs.iter_mut().zip(&iterations).zip(&mut samples) {
                let elapsed = run_batch(f, n);
                s.push(elapsed.as_nanos() as f64 / n as f64);
            }
        }
        samples.iter_mut().map(|s| median(s)).collect()
    }
}

fn run_batch(f: &mut Job<'_>, iterations: u64) -> Duration {
    let start = thread_time();
    for _ in 0..iterations {
        f();
    }
    thread_time().saturating_sub(start)
}

/// What a batch is timed by.
pub(super) const CLOCK: &str = if cfg!(unix) {
    "thread CPU time"
} else {
    "wall clock"
};

/// The CPU time this thread has used (`CLOCK_THREAD_CPUTIME_ID`), or the wall clock since
/// the first call where that clock fails.
#[cfg(unix)]
pub(super) fn thread_time() -> Duration {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec; the clock id is a constant of every Linux
    // and BSD, and a failure is reported by the return value, which is checked.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    match (ok, u64::try_from(t.tv_sec), u32::try_from(t.tv_nsec)) {
        (true, Ok(s), Ok(ns)) => Duration::new(s, ns),
        _ => process_start().elapsed(),
    }
}

/// Without a thread CPU clock: the wall clock since the first call.
#[cfg(not(unix))]
pub(super) fn thread_time() -> Duration {
    process_start().elapsed()
}

fn process_start() -> Instant {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    *START.get_or_init(Instant::now)
}

/// The median of `v` (sorted here); NaN for none.
pub(super) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    // The two middle values, the same one for an odd count.
    let (Some(&lower), Some(&upper)) = (v.get(n.saturating_sub(1) / 2), v.get(n / 2)) else {
        return f64::NAN;
    };
    if n % 2 == 1 {
        upper
    } else {
        0.5 * (lower + upper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }

    #[test]
    fn a_cycling_job_goes_round_its_inputs() {
        let seen = std::cell::RefCell::new(Vec::new());
        let mut job = cycling(&[1, 2, 3], |x| seen.borrow_mut().push(*x));
        for _ in 0..5 {
            job();
        }
        drop(job);
        assert_eq!(seen.into_inner(), [1, 2, 3, 1, 2]);
    }
}
