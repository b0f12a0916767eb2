//! A batch of K states over the machine's cores: contiguous chunks, one per thread
//! (`std::thread::scope`), each writing its own blocks of the outputs. Every state is
//! computed on its own from its own inputs, so the result does not depend on the number
//! of threads; an error is the one of the lowest failing state.

use crate::backend::{Dims, Kernels, Single, StateError};
use std::ops::Range;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The fewest states worth a thread of their own.
const MIN_CHUNK: usize = 512;

/// The threads a batch may use; 0 for the machine's cores ([`set_threads`]).
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// Sets the threads a batch may use: `n`, or the machine's cores for `None` (one per
/// process is what a process pool wants).
pub fn set_threads(n: Option<usize>) {
    THREADS.store(n.unwrap_or(0), Ordering::Relaxed);
}

/// The machine's cores, looked up once (`available_parallelism` reads the cgroup files on
/// Linux: tens of µs, more than a single state's kernels).
fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// The threads a batch runs on: as set, else the machine's cores.
pub fn threads() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => cores(),
        n => n,
    }
}

/// A zeroed output buffer of `len` values. A large one is fresh memory (calloc maps zero
/// pages), whose page faults on first write cost more per state than writing the values:
/// on Linux it is marked for transparent huge pages (`MADV_HUGEPAGE`, which the common
/// `madvise` setting honours), so that the workers fault 2 MiB at a time, not 4 KiB.
fn output(len: usize) -> Vec<f64> {
    let buffer = vec![0.0; len];
    #[cfg(target_os = "linux")]
    advise_huge_pages(&buffer);
    buffer
}

/// Asks the kernel to back the whole 2 MiB pages inside `buffer` by huge pages; a hint
/// only (without effect where transparent huge pages are off), so its result is ignored.
#[cfg(target_os = "linux")]
fn advise_huge_pages(buffer: &[f64]) {
    const HUGE: usize = 2 << 20;
    let start = buffer.as_ptr() as usize;
    let end = start + std::mem::size_of_val(buffer);
    let (first, last) = (start.next_multiple_of(HUGE), end / HUGE * HUGE);
    if last > first {
        // SAFETY: `madvise` with MADV_HUGEPAGE on whole pages inside `buffer`'s allocation
        // only changes how the kernel backs them; it reads and writes no memory.
        unsafe {
            libc::madvise(
                first as *mut libc::c_void,
                last - first,
                libc::MADV_HUGEPAGE,
            );
        }
    }
}

/// K states in at most [`threads()`] contiguous ranges of at least [`MIN_CHUNK`] states
/// (one range, possibly empty, for a small batch).
fn ranges(k: usize) -> Vec<Range<usize>> {
    let count = (k / MIN_CHUNK).clamp(1, threads());
    let base = k / count;
    let extra = k % count;
    let mut start = 0;
    (0..count)
        .map(|c| {
            let len = base + usize::from(c < extra);
            let r = start..start + len;
            start += len;
            r
        })
        .collect()
}

/// `buf` (blocks of `size` values, one per state) cut along `ranges`.
fn split<'a>(mut buf: &'a mut [f64], size: usize, ranges: &[Range<usize>]) -> Vec<&'a mut [f64]> {
    ranges
        .iter()
        .map(|r| {
            let (head, tail) = std::mem::take(&mut buf).split_at_mut(r.len() * size);
            buf = tail;
            head
        })
        .collect()
}

/// The inputs of a range: its rows of N values.
fn rows<'a>(x: &'a [f64], n: usize, r: &Range<usize>) -> &'a [f64] {
    x.get(r.start * n..r.end * n).unwrap_or(&[])
}

/// Runs `work` on every range, the first on the calling thread, and returns the error of
/// the lowest failing state.
fn run<T: Send>(
    parts: Vec<(Range<usize>, T)>,
    work: impl Fn(&Range<usize>, T) -> Result<(), StateError> + Sync,
) -> Result<(), StateError> {
    let work = &work;
    let results: Vec<Result<(), StateError>> = std::thread::scope(|scope| {
        let mut parts = parts.into_iter();
        let first = parts.next();
        let handles: Vec<_> = parts
            .map(|(r, part)| scope.spawn(move || work(&r, part).map_err(|e| e.shifted(r.start))))
            .collect();
        let mut results = vec![match first {
            Some((r, part)) => work(&r, part).map_err(|e| e.shifted(r.start)),
            None => Ok(()),
        }];
        for h in handles {
            results.push(
                h.join().unwrap_or_else(|_| {
                    Err(StateError::Other(0, "a worker thread panicked".into()))
                }),
            );
        }
        results
    });
    results.into_iter().collect()
}

/// The outputs of [`Kernels::evaluate`] at K states, one buffer per key.
pub fn evaluate(
    kernels: &dyn Kernels,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    k: usize,
) -> Result<Vec<Vec<f64>>, StateError> {
    let dims: Dims = kernels.dims();
    let n = dims.dof;
    let sizes: Vec<usize> = dims
        .evaluate_shapes()
        .iter()
        .map(|s| s.iter().product())
        .collect();
    let mut buffers: Vec<Vec<f64>> = sizes.iter().map(|s| output(k * s)).collect();
    let ranges = ranges(k);
    // Per range, its block of every output.
    let mut parts: Vec<(Range<usize>, Vec<&mut [f64]>)> =
        ranges.iter().map(|r| (r.clone(), Vec::new())).collect();
    for (buffer, &size) in buffers.iter_mut().zip(&sizes) {
        for ((_, blocks), block) in parts.iter_mut().zip(split(buffer, size, &ranges)) {
            blocks.push(block);
        }
    }
    run(parts, |r, mut blocks| {
        kernels.evaluate(rows(q, n, r), rows(qd, n, r), rows(qdd, n, r), &mut blocks)
    })?;
    Ok(buffers)
}

/// `which` at K states.
pub fn single(
    kernels: &dyn Kernels,
    which: Single,
    q: &[f64],
    k: usize,
) -> Result<Vec<f64>, StateError> {
    let dims = kernels.dims();
    let size: usize = which.shape(dims).iter().product();
    let mut buffer = output(k * size);
    let ranges = ranges(k);
    let parts: Vec<(Range<usize>, &mut [f64])> = ranges
        .iter()
        .cloned()
        .zip(split(&mut buffer, size, &ranges))
        .collect();
    run(parts, |r, block| {
        kernels.single(which, rows(q, dims.dof, r), block)
    })?;
    Ok(buffer)
}
