//! Writing the library's crate into the cache and building it with cargo.

use super::cache::{Cache, Entry};
use super::error::{JitError, Progress};
use super::sources;
use std::io::{BufRead, IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn io(path: &Path, e: impl std::fmt::Display) -> JitError {
    JitError::Io(format!("{}: {e}", path.display()))
}

/// Writes `text` to `path` unless it holds it already (atomically: a build that reads it
/// meanwhile sees the old or the new file).
fn write_if_changed(path: &Path, text: &str) -> Result<(), JitError> {
    if std::fs::read(path).is_ok_and(|old| old == text.as_bytes()) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
    }
    crate::atomic::write(path, text).map_err(JitError::Io)
}

/// Whether `item` of a `[features]` list names one of `removed` dependencies.
fn names_removed(item: &str, removed: &[String]) -> bool {
    let name = item.strip_prefix("dep:").unwrap_or(item);
    let name = name.split('/').next().unwrap_or(name).trim_end_matches('?');
    removed.iter().any(|r| r == name)
}

/// A member's manifest for the library's build: without what that build never uses — its
/// dev-dependencies, tests, benchmarks, examples and optional dependencies (the `host`
/// side of `parakin-sim`) — so that cargo needs none of them, not even to resolve.
pub fn library_manifest(text: &str) -> Result<String, String> {
    let mut manifest: toml::Table = text.parse().map_err(|e| format!("{e}"))?;
    for key in ["dev-dependencies", "bench", "test", "example"] {
        manifest.remove(key);
    }
    let mut removed = Vec::new();
    if let Some(toml::Value::Table(dependencies)) = manifest.get_mut("dependencies") {
        dependencies.retain(|name, spec| {
            let optional = spec
                .get("optional")
                .and_then(toml::Value::as_bool)
                .unwrap_or(false);
            if optional {
                removed.push(name.to_string());
            }
            !optional
        });
    }
    if let Some(toml::Value::Table(targets)) = manifest.get_mut("target") {
        for (_, target) in targets.iter_mut() {
            if let toml::Value::Table(target) = target {
                target.remove("dev-dependencies");
            }
        }
    }
    if let Some(toml::Value::Table(features)) = manifest.get_mut("features") {
        for (_, items) in features.iter_mut() {
            if let toml::Value::Array(items) = items {
                items.retain(|i| !i.as_str().is_some_and(|i| names_removed(i, &removed)));
            }
        }
    }
    toml::to_string(&manifest).map_err(|e| e.to_string())
}

/// The workspace manifest of the embedded crates: the project's, its members those crates,
/// its path dependencies only theirs.
pub fn workspace_manifest(text: &str, members: &[String]) -> Result<String, String> {
    let mut manifest: toml::Table = text.parse().map_err(|e| format!("{e}"))?;
    manifest.remove("profile");
    let Some(toml::Value::Table(workspace)) = manifest.get_mut("workspace") else {
        return Err("the project's manifest has no [workspace]".into());
    };
    workspace.insert(
        "members".into(),
        toml::Value::Array(members.iter().cloned().map(toml::Value::String).collect()),
    );
    workspace.remove("exclude");
    workspace.remove("default-members");
    if let Some(toml::Value::Table(dependencies)) = workspace.get_mut("dependencies") {
        dependencies.retain(
            |_, spec| match spec.get("path").and_then(toml::Value::as_str) {
                Some(path) => members.iter().any(|m| m == path),
                None => true,
            },
        );
    }
    toml::to_string(&manifest).map_err(|e| e.to_string())
}

/// Writes the embedded sources under `dir` (only the files that differ).
fn write_sources(dir: &Path) -> Result<(), JitError> {
    let members: Vec<String> = sources::FILES
        .iter()
        .filter_map(|(path, _)| path.strip_suffix("/Cargo.toml"))
        .map(str::to_string)
        .collect();
    let manifest = workspace_manifest(sources::ROOT_MANIFEST, &members)
        .map_err(|e| JitError::Io(format!("the embedded workspace manifest: {e}")))?;
    write_if_changed(&dir.join("Cargo.toml"), &manifest)?;
    for (path, text) in sources::FILES {
        if path.ends_with("Cargo.toml") {
            let stripped = library_manifest(text)
                .map_err(|e| JitError::Io(format!("the embedded {path}: {e}")))?;
            write_if_changed(&dir.join(path), &stripped)?;
        } else {
            write_if_changed(&dir.join(path), text)?;
        }
    }
    Ok(())
}

/// The library's package name (unique per spec text: all share one target folder).
fn package(entry: &Entry) -> String {
    format!("parakin-jit-{:016x}", entry.spec_hash())
}

/// The file cargo builds for `entry`.
fn built_library(cache: &Cache, entry: &Entry) -> PathBuf {
    cache.target().join("release").join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        package(entry).replace('-', "_"),
        std::env::consts::DLL_SUFFIX
    ))
}

/// The library's manifest from the template `template` (`jit/library.toml`): its package
/// named `package_name`, each dependency's path that of its crate under `sources`, and a
/// first line naming the mechanism `name`.
pub fn library_crate_manifest(
    template: &str,
    package_name: &str,
    name: &str,
    sources: &Path,
) -> Result<String, String> {
    let mut manifest: toml::Table = template.parse().map_err(|e| format!("{e}"))?;
    let Some(toml::Value::Table(package_table)) = manifest.get_mut("package") else {
        return Err("the template has no [package]".into());
    };
    package_table.insert("name".into(), toml::Value::String(package_name.to_string()));
    let Some(toml::Value::Table(dependencies)) = manifest.get_mut("dependencies") else {
        return Err("the template has no [dependencies]".into());
    };
    for (dependency, spec) in dependencies.iter_mut() {
        let Some(toml::Value::String(path)) = spec.get_mut("path") else {
            return Err(format!(
                "the template's dependency `{dependency}` has no path"
            ));
        };
        *path = sources.join(&*path).display().to_string();
    }
    let body = toml::to_string(&manifest).map_err(|e| e.to_string())?;
    Ok(format!(
        "# Written by parakin: the specialised kernels of `{name}` (see the `jit` module of \
         the parakin crate).\n{body}"
    ))
}

fn write_crate(cache: &Cache, entry: &Entry, name: &str, generated: &str) -> Result<(), JitError> {
    let manifest = library_crate_manifest(
        sources::LIBRARY_MANIFEST,
        &package(entry),
        name,
        &cache.sources(),
    )
    .map_err(|e| JitError::Io(format!("the embedded jit/library.toml: {e}")))?;
    let dir = entry.dir();
    write_if_changed(&dir.join("Cargo.toml"), &manifest)?;
    // The project's versions of the registry's crates.
    if !dir.join("Cargo.lock").is_file() {
        write_if_changed(&dir.join("Cargo.lock"), sources::LOCK)?;
    }
    write_if_changed(&dir.join("src/lib.rs"), sources::LIBRARY)?;
    write_if_changed(&dir.join("src/abi.rs"), sources::ABI)?;
    for (path, text) in sources::ABI_MODULES {
        write_if_changed(&dir.join("src/abi").join(path), text)?;
    }
    write_if_changed(&dir.join("src/spec.rs"), generated)?;
    write_if_changed(&dir.join("src/key.txt"), entry.key())?;
    Ok(())
}

/// Generates the kernels of `mechanism` (spec text `text`, shown as `shown`), writes the
/// crate and builds it; installs the library into `entry`.
pub fn build(
    cache: &Cache,
    entry: &Entry,
    mechanism: &parakin_model::Mechanism,
    text: &str,
    shown: &str,
    progress: Progress,
) -> Result<(), JitError> {
    let start = Instant::now();
    let set = parakin_codegen::derive::kernel_set(mechanism);
    parakin_codegen::check::mass_matrix_at_home(mechanism, &set)
        .map_err(|e| JitError::Spec(e.to_string()))?;
    let module = parakin_codegen::emit::generate_module(mechanism, &set, text, shown, "spec")
        .map_err(|e| JitError::Spec(format!("generating the kernels of {shown}: {e:?}")))?;
    write_sources(&cache.sources())?;
    write_crate(cache, entry, &mechanism.name, &module.source)?;
    let log = entry.log();
    let mut status = Status::new(&mechanism.name, &log, progress);
    let mut outcome = cargo(cache, entry, &log, true, &mut status, &mechanism.name)?;
    if !outcome.0 && outcome.1.contains("--offline") {
        // A crate of the registry is not on this machine yet: fetch it.
        outcome = cargo(cache, entry, &log, false, &mut status, &mechanism.name)?;
    }
    let (succeeded, tail, exit) = outcome;
    status.finish(succeeded, start.elapsed());
    if !succeeded {
        return Err(JitError::BuildFailed {
            mechanism: mechanism.name.clone(),
            status: exit,
            log,
            tail,
        });
    }
    entry.install(&built_library(cache, entry))?;
    Ok(())
}

/// Makes cargo rebuild the entry's library next time (its built files and fingerprints
/// removed), for a built file that does not load.
pub fn forget(cache: &Cache, entry: &Entry) {
    let package = package(entry);
    let release = cache.target().join("release");
    let _ = std::fs::remove_file(built_library(cache, entry));
    for dir in [release.join(".fingerprint"), release.join("deps")] {
        let Ok(listing) = std::fs::read_dir(&dir) else {
            continue;
        };
        for item in listing.flatten() {
            let name = item.file_name().to_string_lossy().into_owned();
            let ours = name.starts_with(&format!("{package}-"))
                || name.starts_with(&format!(
                    "{}{}-",
                    std::env::consts::DLL_PREFIX,
                    package.replace('-', "_")
                ));
            if ours {
                let path = item.path();
                let _ = if path.is_dir() {
                    std::fs::remove_dir_all(path)
                } else {
                    std::fs::remove_file(path)
                };
            }
        }
    }
}

/// Runs cargo on the entry's crate, its output appended to `log`; whether it succeeded,
/// the output's last lines and the exit status.
fn cargo(
    cache: &Cache,
    entry: &Entry,
    log: &Path,
    offline: bool,
    status: &mut Status,
    mechanism: &str,
) -> Result<(bool, String, String), JitError> {
    let program = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(&program);
    command
        .args(["build", "--release", "--color", "never", "--manifest-path"])
        .arg(entry.dir().join("Cargo.toml"))
        // cargo's configuration from the cache's folders and the user's, not from
        // wherever parakin was started.
        .current_dir(entry.dir())
        .env("CARGO_TARGET_DIR", cache.target())
        .env("CARGO_TERM_PROGRESS_WHEN", "never")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if offline {
        command.arg("--offline");
    }
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
        .map_err(|e| io(log, e))?;
    let _ = writeln!(file, "$ {command:?}");
    let mut child = command.spawn().map_err(|e| JitError::NoToolchain {
        mechanism: mechanism.to_string(),
        cargo: program.to_string_lossy().into_owned(),
        reason: e.to_string(),
    })?;
    status.started();
    let (sender, receiver) = std::sync::mpsc::channel::<String>();
    let mut readers = Vec::new();
    if let Some(out) = child.stderr.take() {
        let sender = sender.clone();
        readers.push(std::thread::spawn(move || {
            for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                let _ = sender.send(line);
            }
        }));
    }
    if let Some(out) = child.stdout.take() {
        let sender = sender.clone();
        readers.push(std::thread::spawn(move || {
            for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                let _ = sender.send(line);
            }
        }));
    }
    drop(sender);
    let mut tail: Vec<String> = Vec::new();
    loop {
        match receiver.recv_timeout(Duration::from_millis(250)) {
            Ok(line) => {
                let _ = writeln!(file, "{line}");
                status.line(&line);
                tail.push(line);
                if tail.len() > 12 {
                    tail.remove(0);
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => status.tick(),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    for reader in readers {
        let _ = reader.join();
    }
    let exit = child.wait().map_err(|e| io(log, e))?;
    let _ = writeln!(file, "({exit})");
    Ok((exit.success(), tail.join("\n"), exit.to_string()))
}

/// The progress of a build on stderr.
struct Status {
    mechanism: String,
    log: PathBuf,
    terminal: bool,
    silent: bool,
    announced: bool,
    start: Instant,
    compiled: usize,
    current: String,
}

impl Status {
    fn new(mechanism: &str, log: &Path, progress: Progress) -> Self {
        let silent = progress == Progress::Silent;
        Self {
            mechanism: mechanism.to_string(),
            log: log.to_path_buf(),
            terminal: !silent && std::io::stderr().is_terminal(),
            silent,
            announced: false,
            start: Instant::now(),
            compiled: 0,
            current: "starting cargo".into(),
        }
    }

    /// Once cargo runs: off a terminal, the one plain line.
    fn started(&mut self) {
        if !self.silent && !self.terminal && !self.announced {
            eprintln!(
                "parakin: compiling the kernels of `{}` (not built into this parakin; once per \
                 spec text, about a minute the first time); log: {}",
                self.mechanism,
                self.log.display()
            );
        }
        self.announced = true;
    }

    fn line(&mut self, line: &str) {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("Compiling ") {
            self.compiled += 1;
            let krate = rest.split_whitespace().next().unwrap_or(rest);
            self.current = format!("compiling {krate}");
        } else if line.starts_with("Blocking") {
            self.current = "waiting for another build".into();
        } else if line.starts_with("Downloading") || line.starts_with("Downloaded") {
            self.current = "downloading crates".into();
        }
        self.tick();
    }

    fn tick(&self) {
        if self.terminal {
            eprint!(
                "\r\x1b[2Kparakin: specialising `{}` — {} ({} compiled, {:.0} s)",
                self.mechanism,
                self.current,
                self.compiled,
                self.start.elapsed().as_secs_f64()
            );
            let _ = std::io::stderr().flush();
        }
    }

    fn finish(&self, succeeded: bool, elapsed: Duration) {
        if self.silent || !self.terminal {
            return;
        }
        if succeeded {
            eprintln!(
                "\r\x1b[2Kparakin: specialised `{}` in {:.1} s",
                self.mechanism,
                elapsed.as_secs_f64()
            );
        } else {
            eprintln!("\r\x1b[2K");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_library_manifest_drops_what_its_build_never_uses() {
        let text = "[package]\nname = \"s\"\n\n[features]\ndefault = [\"host\"]\n\
                    host = [\"dep:faer\", \"nalgebra/std\", \"other\"]\nother = []\n\n\
                    [dependencies]\nlibm = \"0.2\"\nfaer = { version = \"0.24\", optional = true }\n\
                    nalgebra = { version = \"0.35\", optional = true }\n\n\
                    [dev-dependencies]\ncriterion = \"0.8\"\n\n[[bench]]\nname = \"b\"\n";
        let stripped: toml::Table = library_manifest(text)
            .expect("strips")
            .parse()
            .expect("TOML");
        let dependencies = stripped["dependencies"].as_table().expect("table");
        assert!(dependencies.contains_key("libm"));
        assert!(!dependencies.contains_key("faer") && !dependencies.contains_key("nalgebra"));
        assert!(!stripped.contains_key("dev-dependencies") && !stripped.contains_key("bench"));
        assert_eq!(
            stripped["features"]["host"].as_array().expect("list"),
            &vec![toml::Value::String("other".into())]
        );
    }

    #[test]
    fn the_workspace_manifest_keeps_the_members_path_dependencies_only() {
        let text = "[workspace]\nmembers = [\"model\", \"kernel\"]\n\n\
                    [workspace.dependencies]\nparakin-model = { path = \"model\" }\n\
                    parakin-kernel = { path = \"kernel\", default-features = false }\n\
                    libm = \"0.2\"\n\n[profile.release]\ndebug = false\n";
        let out: toml::Table = workspace_manifest(text, &["kernel".to_string()])
            .expect("rewrites")
            .parse()
            .expect("TOML");
        let dependencies = out["workspace"]["dependencies"].as_table().expect("table");
        assert!(dependencies.contains_key("parakin-kernel") && dependencies.contains_key("libm"));
        assert!(!dependencies.contains_key("parakin-model"));
        assert!(!out.contains_key("profile"));
    }

    #[test]
    fn the_library_manifest_names_the_spec_and_depends_on_embedded_crates() {
        let sources = Path::new("/cache/sources");
        let text = library_crate_manifest(
            sources::LIBRARY_MANIFEST,
            "parakin-jit-0123456789abcdef",
            "pan_tilt",
            sources,
        )
        .expect("fills in");
        assert!(text.starts_with("# Written by parakin: the specialised kernels of `pan_tilt`"));
        let manifest: toml::Table = text.parse().expect("TOML");
        assert_eq!(
            manifest["package"]["name"].as_str(),
            Some("parakin-jit-0123456789abcdef")
        );
        assert_eq!(
            manifest["lib"]["crate-type"].as_array().expect("list"),
            &vec![toml::Value::String("cdylib".into())]
        );
        let dependencies = manifest["dependencies"].as_table().expect("table");
        assert!(!dependencies.is_empty());
        for (name, spec) in dependencies {
            let path = Path::new(spec["path"].as_str().expect("a path"));
            let member = path.strip_prefix(sources).expect("under the sources");
            let manifest = format!("{}/Cargo.toml", member.display());
            assert!(
                sources::FILES.iter().any(|(p, _)| *p == manifest),
                "{name}: {manifest} is not embedded"
            );
        }
    }

    #[test]
    fn every_embedded_manifest_strips() {
        for (path, text) in sources::FILES {
            if path.ends_with("Cargo.toml") {
                library_manifest(text).unwrap_or_else(|e| panic!("{path}: {e}"));
            }
        }
        assert!(
            sources::FILES
                .iter()
                .any(|(p, _)| *p == "tools/sim/src/lib.rs")
        );
    }
}
