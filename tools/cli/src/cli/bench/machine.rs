//! The machine a `parakin bench` report was measured on: its CPU model and generation,
//! logical CPUs, the date (UTC), and the instruction-set extensions the binary was built
//! for (`-C target-cpu` / `-C target-feature`; none by default).

/// The machine and the day of a run.
#[derive(Debug, Clone)]
pub(super) struct Machine {
    /// The CPU model from /proc/cpuinfo ("unknown CPU" without it).
    pub(super) cpu: String,
    /// Its generation, `family F model M` from /proc/cpuinfo (empty without it): the
    /// model name alone ("AMD EPYC" on a VM) does not tell the generations apart.
    pub(super) generation: String,
    /// Logical CPUs.
    pub(super) cpus: usize,
    /// Today's date, `YYYY-MM-DD` (UTC).
    pub(super) date: String,
    /// The extensions beyond the target's baseline that this binary was compiled for
    /// (x86-64: of SSE3 … AVX-512, FMA), empty for a default build.
    pub(super) target_features: Vec<&'static str>,
}

impl Machine {
    /// This machine, today.
    pub(super) fn this() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let field = |name: &str| {
            cpuinfo
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .find(|l| l.split(':').next().is_some_and(|k| k.trim() == name))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        };
        let cpu = field("model name").unwrap_or_else(|| "unknown CPU".into());
        let generation = match (field("cpu family"), field("model")) {
            (Some(family), Some(model)) => format!("family {family} model {model}"),
            _ => String::new(),
        };
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let days = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs() / 86_400) as i64;
        Self {
            cpu,
            generation,
            cpus,
            date: civil_date(days),
            target_features: target_features(),
        }
    }
}

/// The x86-64 extensions this binary was compiled for (`cfg!(target_feature)`, decided at
/// build time): what `-C target-cpu=x86-64-v3` or `=native` adds to the SSE2 baseline.
fn target_features() -> Vec<&'static str> {
    [
        ("sse3", cfg!(target_feature = "sse3")),
        ("ssse3", cfg!(target_feature = "ssse3")),
        ("sse4.1", cfg!(target_feature = "sse4.1")),
        ("sse4.2", cfg!(target_feature = "sse4.2")),
        ("avx", cfg!(target_feature = "avx")),
        ("avx2", cfg!(target_feature = "avx2")),
        ("fma", cfg!(target_feature = "fma")),
        ("avx512f", cfg!(target_feature = "avx512f")),
    ]
    .into_iter()
    .filter_map(|(name, on)| on.then_some(name))
    .collect()
}

/// Days since 1970-01-01 → `YYYY-MM-DD` (H. Hinnant's algorithm).
fn civil_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(19_723), "2024-01-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
    }
}
