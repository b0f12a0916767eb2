//! `simulate`, `identify` and `tune` on specs that are not built in: specialised at run time into
//! the cache of `PARAKIN_CACHE_DIR` (`src/jit`). One cache for the whole test run (the
//! library's dependencies are compiled once, by whichever test comes first); each test's
//! spec texts are its own, so their entries are too.
//!
//! The specs are copies of a built-in spec with a comment added (not built in, since the
//! hash of the text differs, but the same mechanism): their figures must equal the
//! built-in kernels'.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The cache shared by this run's tests that build.
fn shared_cache() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("parakin-jit-cache")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-jit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn parakin(cache: &Path, args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .current_dir(dir)
        .env("PARAKIN_CACHE_DIR", cache)
        .output()
        .expect("parakin runs")
}

fn succeeded(o: &Output) -> String {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        o.status.success(),
        "{}\n{stderr}",
        String::from_utf8_lossy(&o.stdout)
    );
    stderr
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("JSON")
}

/// Every number of `a` within 1e-9 (relative, absolute below 1) of `b`'s, the rest equal;
/// keys in `skip` (wall times) ignored.
fn assert_close(a: &Value, b: &Value, at: &str, skip: &[&str]) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} against {y}"
            );
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                if !skip.contains(&k.as_str()) {
                    assert_close(v, &y[k], &format!("{at}.{k}"), skip);
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                assert_close(v, w, &format!("{at}[{i}]"), skip);
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The built-in planar 3-RPR's spec with `edit` applied and a comment naming `tag` added.
fn variant(dir: &Path, tag: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("model/specs/planar_3rpr.toml")).expect("spec");
    let path = dir.join(format!("{tag}.toml"));
    std::fs::write(&path, format!("{}\n# {tag}: a copy\n", edit(&text))).expect("write spec");
    path
}

/// This parakin's folder of the cache (its version and build).
fn this_build(cache: &Path) -> PathBuf {
    cache.join("jit").join(format!(
        "{}-{}",
        env!("CARGO_PKG_VERSION"),
        parakin::jit::build_id()
    ))
}

/// The entries of this build in the cache: its `specs/*` folders.
fn entries(cache: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(this_build(cache).join("specs"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    out.sort();
    out
}

/// The entry folder of the spec text at `spec`: the one whose name ends in its hash.
fn entry_of(cache: &Path, spec: &Path) -> PathBuf {
    let text = std::fs::read_to_string(spec).expect("spec");
    let hash = format!("{:016x}", parakin_codegen::emit::spec_hash(&text));
    entries(cache)
        .into_iter()
        .find(|e| e.to_string_lossy().ends_with(&hash))
        .unwrap_or_else(|| panic!("no cache entry for {}", spec.display()))
}

/// The library file an entry's manifest names, and the manifest's lines.
fn library_of(entry: &Path) -> (PathBuf, Vec<String>) {
    let manifest = std::fs::read_to_string(entry.join("entry")).expect("the entry's manifest");
    let lines: Vec<String> = manifest.lines().map(str::to_string).collect();
    (entry.join(&lines[1]), lines)
}

fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn simulate(cache: &Path, spec: &Path, out: &Path, dir: &Path) -> (Value, String) {
    let o = parakin(
        cache,
        &[
            "simulate",
            "--spec",
            spec.to_str().expect("UTF-8"),
            "--strategy",
            "force_position_hybrid",
            "--out",
            out.to_str().expect("UTF-8"),
        ],
        dir,
    );
    let stderr = succeeded(&o);
    (json(&out.join("simulate.json")), stderr)
}

#[test]
fn a_new_spec_is_specialised_once_per_text_and_a_bad_entry_rebuilt() {
    let dir = scratch("specialise");
    let cache = shared_cache();
    // Earlier builds' folders (of other sources) are of no use to this run.
    for build in std::fs::read_dir(cache.join("jit"))
        .into_iter()
        .flatten()
        .flatten()
    {
        if build.path() != this_build(&cache) {
            let _ = std::fs::remove_dir_all(build.path());
        }
    }
    let copy = variant(&dir, "copy", str::to_string);
    // The same name, one mass edited: a spec of its own.
    let heavier = variant(&dir, "heavier", |t| {
        assert!(t.contains("mass = 2.5"), "the platform's mass in the spec");
        t.replacen("mass = 2.5", "mass = 3.5", 1)
    });
    // This test builds its two entries (an earlier run's are removed; the dependencies
    // stay compiled).
    for spec in [&copy, &heavier] {
        let text = std::fs::read_to_string(spec).expect("spec");
        let hash = format!("{:016x}", parakin_codegen::emit::spec_hash(&text));
        for entry in entries(&cache) {
            if entry.to_string_lossy().ends_with(&hash) {
                std::fs::remove_dir_all(&entry).expect("remove an earlier run's entry");
            }
        }
    }

    // The built-in kernels' figures, then the specialised copy's: the same.
    let builtin_spec = root().join("model/specs/planar_3rpr.toml");
    let (builtin, stderr) = simulate(&cache, &builtin_spec, &dir.join("builtin"), &dir);
    assert!(!stderr.contains("compiling"), "built in: {stderr}");
    let (first, _) = simulate(&cache, &copy, &dir.join("copy"), &dir);
    assert_close(&first, &builtin, "simulate.json", &[]);
    // One plain line when stderr is not a terminal, naming the build's log.
    let (second, stderr) = simulate(&cache, &heavier, &dir.join("heavier"), &dir);
    assert_eq!(
        stderr
            .lines()
            .filter(|l| l.starts_with("parakin: "))
            .count(),
        1,
        "{stderr}"
    );
    assert!(stderr.contains("build.log"), "{stderr}");
    let rms = |v: &Value| v["strategies"]["force_position_hybrid"]["drive_error_rms"].as_f64();
    assert_ne!(rms(&first), rms(&second), "the edited spec's own kernels");
    let (copy_entry, heavier_entry) = (entry_of(&cache, &copy), entry_of(&cache, &heavier));
    assert_ne!(copy_entry, heavier_entry);

    // Cached: loaded without a build, the same figures.
    let (again, stderr) = simulate(&cache, &copy, &dir.join("again"), &dir);
    assert!(!stderr.contains("compiling"), "cached: {stderr}");
    assert_eq!(again, first);

    // A damaged library: rebuilt, the same figures.
    let (library, _) = library_of(&copy_entry);
    let bytes = std::fs::read(&library).expect("the library");
    std::fs::write(&library, &bytes[..bytes.len() / 2]).expect("damage it");
    let (repaired, stderr) = simulate(&cache, &copy, &dir.join("repaired"), &dir);
    assert!(stderr.contains("not usable"), "{stderr}");
    assert_eq!(repaired, first);

    // The other spec's library (intact, its manifest consistent) in this spec's entry: its
    // own key says it is not this spec's; rebuilt.
    let (other, _) = library_of(&heavier_entry);
    let (library, lines) = library_of(&copy_entry);
    let foreign = std::fs::read(&other).expect("the other library");
    std::fs::write(&library, &foreign).expect("swap");
    let manifest = format!("{}\n{}\n{}\n", lines[0], lines[1], fnv(&foreign));
    std::fs::write(copy_entry.join("entry"), manifest).expect("manifest");
    let (swapped, stderr) = simulate(&cache, &copy, &dir.join("swapped"), &dir);
    assert!(stderr.contains("built for"), "{stderr}");
    assert_eq!(swapped, first);

    // A library of another parakin version (its embedded key's version changed, the
    // manifest consistent): never loaded; rebuilt.
    let (library, lines) = library_of(&copy_entry);
    let mut bytes = std::fs::read(&library).expect("the library");
    let key = lines[0].as_bytes();
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("the key in the library");
    let version = env!("CARGO_PKG_VERSION").len();
    for b in &mut bytes[at..at + version] {
        if b.is_ascii_digit() {
            *b = b'9';
        }
    }
    std::fs::write(&library, &bytes).expect("patch");
    let manifest = format!("{}\n{}\n{}\n", lines[0], lines[1], fnv(&bytes));
    std::fs::write(copy_entry.join("entry"), manifest).expect("manifest");
    let (rebuilt, stderr) = simulate(&cache, &copy, &dir.join("rebuilt"), &dir);
    assert!(stderr.contains("built for `9"), "{stderr}");
    assert_eq!(rebuilt, first);

    // identify on the specialised kernels: the built-in kernels' report.
    let identify = |spec: &Path, out: &str| {
        let out = dir.join(out);
        let o = parakin(
            &cache,
            &[
                "identify",
                "--spec",
                spec.to_str().expect("UTF-8"),
                "--out",
                out.to_str().expect("UTF-8"),
            ],
            &dir,
        );
        succeeded(&o);
        json(&out.join("identification.json"))
    };
    assert_close(
        &identify(&copy, "identify-copy"),
        &identify(&builtin_spec, "identify-builtin"),
        "identification.json",
        &["identification_seconds", "design_seconds"],
    );

    // tune on the specialised kernels: the built-in kernels' gains and margins; the
    // heavier platform's own reflected inertias.
    let tune = |spec: &Path| {
        let o = parakin(
            &cache,
            &[
                "tune",
                "--spec",
                spec.to_str().expect("UTF-8"),
                "--delay",
                "1",
            ],
            &dir,
        );
        succeeded(&o);
        serde_json::from_slice::<Value>(&o.stdout).expect("tune's JSON")
    };
    let copy_tuning = tune(&copy);
    assert_close(&copy_tuning, &tune(&builtin_spec), "tune", &[]);
    let inertia = |v: &Value| v["actuators"][0]["reflected_inertia"].as_f64();
    assert!(
        inertia(&copy_tuning).is_some_and(|m| m > 0.0),
        "{copy_tuning}"
    );
    assert_ne!(inertia(&tune(&heavier)), inertia(&copy_tuning));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_toolchain_the_error_says_so_and_what_still_works() {
    let dir = scratch("no-toolchain");
    let cache = dir.join("cache");
    let spec = variant(&dir, "no-toolchain", str::to_string);
    let o = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["simulate", "--spec", spec.to_str().expect("UTF-8")])
        .current_dir(&dir)
        .env("PARAKIN_CACHE_DIR", &cache)
        .env("CARGO", dir.join("no-such-cargo"))
        .output()
        .expect("parakin runs");
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("needs a Rust toolchain"), "{stderr}");
    for command in ["`eval`", "`fk`", "`swing`", "`workspace`"] {
        assert!(stderr.contains(command), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_build_keeps_its_output_in_a_log_it_names() {
    let dir = scratch("failed");
    let cache = dir.join("cache");
    let spec = variant(&dir, "failed", str::to_string);
    // A "cargo" that fails as a build would, with output.
    let fake = dir.join("cargo.sh");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho 'error: the linker is broken' >&2\nexit 101\n",
    )
    .expect("script");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["identify", "--spec", spec.to_str().expect("UTF-8")])
        .current_dir(&dir)
        .env("PARAKIN_CACHE_DIR", &cache)
        .env("CARGO", &fake)
        .output()
        .expect("parakin runs");
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("failed"), "{stderr}");
    let log = stderr
        .split_whitespace()
        .find(|w| w.ends_with("build.log"))
        .unwrap_or_else(|| panic!("no log named: {stderr}"));
    let text = std::fs::read_to_string(log.trim_end_matches([',', ';'])).expect("the log");
    assert!(text.contains("the linker is broken"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_processes_specialising_the_same_new_spec_at_once_share_one_build() {
    let dir = scratch("concurrent");
    let cache = shared_cache();
    let spec = variant(&dir, "concurrent", str::to_string);
    let text = std::fs::read_to_string(&spec).expect("spec");
    let hash = format!("{:016x}", parakin_codegen::emit::spec_hash(&text));
    for entry in entries(&cache) {
        if entry.to_string_lossy().ends_with(&hash) {
            std::fs::remove_dir_all(&entry).expect("remove an earlier run's entry");
        }
    }
    // Both start before either has an entry; the cache's lock lets one build and the other
    // load what it built.
    let start = |out: &str| {
        Command::new(env!("CARGO_BIN_EXE_parakin"))
            .args([
                "simulate",
                "--spec",
                spec.to_str().expect("UTF-8"),
                "--strategy",
                "force_position_hybrid",
                "--out",
                dir.join(out).to_str().expect("UTF-8"),
            ])
            .current_dir(&dir)
            .env("PARAKIN_CACHE_DIR", &cache)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("parakin starts")
    };
    let (a, b) = (start("a"), start("b"));
    let (a, b) = (
        a.wait_with_output().expect("parakin ends"),
        b.wait_with_output().expect("parakin ends"),
    );
    let compiled = [&a, &b]
        .iter()
        .map(|o| succeeded(o))
        .filter(|stderr| stderr.contains("compiling the kernels"))
        .count();
    assert_eq!(compiled, 1, "exactly one of the two processes builds");
    assert_eq!(
        json(&dir.join("a/simulate.json")),
        json(&dir.join("b/simulate.json"))
    );
    // One entry for the text, whole: its manifest names a library that loads again.
    let entry = entry_of(&cache, &spec);
    let (library, _) = library_of(&entry);
    assert!(library.is_file(), "{}", library.display());
    let (again, stderr) = simulate(&cache, &spec, &dir.join("again"), &dir);
    assert!(!stderr.contains("compiling"), "{stderr}");
    assert_eq!(again, json(&dir.join("a/simulate.json")));
}
