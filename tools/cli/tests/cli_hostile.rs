//! Hostile specs through the command line: every file of `tests/hostile/` (listed with its
//! expected diagnostic in `tests/hostile/expected.tsv`) and large cases generated here (a
//! 10 MB file, nesting 10 000 deep) make `parakin eval --spec FILE` exit with code 2 and
//! print the expected `FILE:LINE:COLUMN: error: MESSAGE` — no panic, no other exit.
//!
//! Each run's time is printed (`--nocapture` shows it), not asserted.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile")
}

/// Runs `parakin eval --spec FILE` in `dir` and returns a description of what is wrong with
/// its outcome against the expected `line:column` and message, or `None` if it is right.
fn check(dir: &Path, file: &str, position: &str, message: &str) -> Option<String> {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .current_dir(dir)
        .args(["eval", "--spec", file])
        .output()
        .expect("run parakin");
    let elapsed = start.elapsed();
    eprintln!("{file}: {:.1} ms", elapsed.as_secs_f64() * 1e3);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let expected = format!("{file}:{position}: error: {message}");
    let mut wrong = Vec::new();
    if out.status.code() != Some(2) {
        wrong.push(format!("exit {:?}, not 2", out.status.code()));
    }
    if stderr.contains("panicked") {
        wrong.push("a panic".to_string());
    }
    if !out.stdout.is_empty() {
        wrong.push("output on stdout".to_string());
    }
    if !stderr.contains(&expected) {
        wrong.push(format!("no `{expected}`"));
    }
    (!wrong.is_empty()).then(|| {
        let shown: String = stderr.chars().take(2000).collect();
        format!("{file}: {}\n{shown}", wrong.join(", "))
    })
}

#[test]
fn every_hostile_spec_is_refused_with_a_located_error() {
    let dir = corpus();
    let manifest = std::fs::read_to_string(dir.join("expected.tsv")).expect("the manifest");
    let mut listed = Vec::new();
    let mut failures = Vec::new();
    for line in manifest
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let fields: Vec<&str> = line.split('\t').collect();
        let [file, position, message] = fields.as_slice() else {
            panic!("a manifest line is `file<TAB>line:column<TAB>message`: {line:?}");
        };
        listed.push((*file).to_string());
        failures.extend(check(&dir, file, position, message));
    }
    // Every spec of the folder is listed, so none goes unchecked.
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("the corpus folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|name| name.ends_with(".toml"))
        .collect();
    files.sort();
    listed.sort();
    assert_eq!(files, listed, "the corpus files and the manifest's");
    assert!(listed.len() >= 60, "{} hostile specs", listed.len());
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// A small valid spec (the corpus's base): one cart on a rail.
fn slider() -> String {
    let text = std::fs::read_to_string(corpus().join("home_outside_range.toml")).expect("read");
    text.replacen("home = 0.5", "home = 0", 1)
}

/// 1-based line and column (in characters) of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> String {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    format!("{line}:{}", before[start..].chars().count() + 1)
}

/// Where a generated case's error is: at a byte offset, or `k` bytes after the first
/// occurrence of a needle.
enum At {
    Byte(usize),
    After(&'static str, usize),
}

#[test]
fn generated_hostile_specs_are_refused_with_a_located_error() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let base = slider();
    let limit = parakin_model::MAX_SPEC_BYTES;
    let deep = 10_000;
    let with = |from: &str, to: &str| {
        assert_eq!(base.matches(from).count(), 1, "{from}");
        base.replacen(from, to, 1)
    };
    let stroke = "stroke = 0.1";
    let nesting = format!("expression is nested too deeply (more than {} levels)", 64);
    let cases: Vec<(&str, String, At, String)> = vec![
        (
            "ten_megabyte_comment.toml",
            format!("{base}# {}\n", "x".repeat(10 << 20)),
            At::Byte(limit),
            format!(
                "the file is {} bytes, more than the {limit} parakin reads",
                base.len() + 3 + (10 << 20)
            ),
        ),
        (
            "ten_megabyte_string.toml",
            with(
                "description = \"One cart on a rail, one actuator\"",
                &format!("description = \"{}\"", "y".repeat(10 << 20)),
            ),
            At::Byte(limit),
            format!(
                "the file is {} bytes, more than the {limit} parakin reads (byte offset \
                 {limit} is past the limit)",
                base.len() + (10 << 20) - "One cart on a rail, one actuator".len()
            ),
        ),
        (
            "deep_parentheses.toml",
            with(
                stroke,
                &format!("stroke = \"{}0.1{}\"", "(".repeat(deep), ")".repeat(deep)),
            ),
            // The 65th `(`.
            At::After("((", 64),
            nesting.clone(),
        ),
        (
            "deep_negation.toml",
            with(stroke, &format!("stroke = \"{}0.1\"", "-".repeat(deep))),
            At::After("--", 64),
            nesting.clone(),
        ),
        (
            "deep_powers.toml",
            with(stroke, &format!("stroke = \"{}0.1\"", "1^".repeat(deep))),
            // The 65th `^`.
            At::After("1^", 2 * 64 + 1),
            nesting.clone(),
        ),
        (
            "deep_arrays.toml",
            with(
                "com = [0, 0, 0]",
                &format!("com = {}{}", "[".repeat(deep), "]".repeat(deep)),
            ),
            // The TOML parser's own limit: 80 levels (toml 1.x).
            At::After("[[[", 80),
            "cannot recurse further; max recursion depth met".to_string(),
        ),
        (
            "deep_tables.toml",
            with(
                "com = [0, 0, 0]",
                &format!("com = {}1{}", "{ a = ".repeat(deep), " }".repeat(deep)),
            ),
            At::After("{ a", 6 * 80),
            "cannot recurse further; max recursion depth met".to_string(),
        ),
    ];
    let mut failures = Vec::new();
    for (file, text, at, message) in &cases {
        std::fs::write(dir.join(file), text).expect("write");
        let offset = match at {
            At::Byte(offset) => *offset,
            At::After(needle, k) => text.find(needle).expect("the needle") + k,
        };
        let position = line_col(text, offset);
        failures.extend(check(&dir, file, &position, message));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn a_long_parameter_chain_and_a_long_sum_are_fine() {
    // Not hostile, only large: 10 000 parameters each defined by the next, and a sum of
    // 10 000 terms, evaluate without recursion.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let chain: String = (0..10_000)
        .map(|i| format!("p{i} = \"p{} + 0\"\n", i + 1))
        .collect::<String>()
        + "p10000 = 0.1\n";
    let sum = format!("\"{}0.1\"", "0 + ".repeat(10_000));
    for (file, stroke) in [
        ("long_chain.toml", format!("stroke = \"p0\"\n{chain}")),
        ("long_sum.toml", format!("stroke = {sum}")),
    ] {
        let text = slider().replacen("stroke = 0.1", &stroke, 1);
        std::fs::write(dir.join(file), &text).expect("write");
        let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
            .current_dir(&dir)
            .args(["eval", "--spec", file])
            .output()
            .expect("run parakin");
        assert!(
            out.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        assert_eq!(json["q"], serde_json::json!([0.0]), "{file}");
    }
}
