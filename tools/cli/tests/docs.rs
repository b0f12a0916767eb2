//! The documentation stays true to the tree and to the code: README.md and every Markdown
//! file under docs/ are read as a reader would follow them.
//!
//! - Every relative link and image resolves: the file or folder exists, and a `#anchor`
//!   names a heading of its Markdown target (GitHub's heading ids).
//! - Every `parakin` command they quote — in `sh` blocks, as `cargo run … -p parakin -- SUB
//!   …` or `parakin SUB …`, and in inline code as `parakin SUB …` — names a subcommand of
//!   `parakin --help`, and every `--option` it passes is one `parakin SUB --help` lists.
//!   Every `cargo … -p NAME` names a package of the workspace, every file a quoted
//!   `cargo run` command reads (`--spec`, `--trajectory`) exists, and the README's test
//!   command is the one `.ci/run` runs.
//! - Every TOML block they quote parses: a whole spec with `parakin_model::parse`, a
//!   trajectory file against the reference robot, and a fragment of a spec as TOML whose
//!   every table and field is one that the specs of this repository use at the same place
//!   (so that a renamed field leaves no stale example behind).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the repository's root")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// README.md and every `.md` under docs/, as (path relative to the root, text).
fn documents() -> Vec<(PathBuf, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let root = root();
    let mut files = vec![root.join("README.md")];
    walk(&root.join("docs"), &mut files);
    files
        .into_iter()
        .map(|path| {
            let text = read(&path);
            let relative = path
                .strip_prefix(&root)
                .expect("under the root")
                .to_path_buf();
            (relative, text)
        })
        .collect()
}

/// A fenced code block: its info string (`sh`, `toml`, …) and its text.
struct Fence {
    info: String,
    text: String,
}

/// Splits Markdown into its prose (fenced blocks and HTML comments blanked, line count
/// kept) and its fenced blocks.
fn split(markdown: &str) -> (String, Vec<Fence>) {
    let mut prose = String::new();
    let mut fences = Vec::new();
    let mut open: Option<Fence> = None;
    for line in markdown.lines() {
        let trimmed = line.trim_start();
        match open.as_mut() {
            Some(fence) => {
                if trimmed.starts_with("```") {
                    fences.extend(open.take());
                } else {
                    fence.text.push_str(line);
                    fence.text.push('\n');
                }
                prose.push('\n');
            }
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some(Fence {
                        info: info.trim().to_string(),
                        text: String::new(),
                    });
                    prose.push('\n');
                } else {
                    prose.push_str(line);
                    prose.push('\n');
                }
            }
        }
    }
    assert!(open.is_none(), "a code fence is not closed");
    (blank_comments(&prose), fences)
}

/// `<!-- … -->` replaced by as many newlines as it spans.
fn blank_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        let end = rest[start..]
            .find("-->")
            .map_or(rest.len(), |e| start + e + 3);
        out.extend(rest[start..end].chars().filter(|&c| c == '\n'));
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// The inline code spans of prose (`` `…` ``, within a paragraph), and the prose with
/// them blanked (so that a link written inside code is not taken for one).
fn code_spans(prose: &str) -> (Vec<String>, String) {
    let mut spans = Vec::new();
    let mut blanked = String::with_capacity(prose.len());
    let mut rest = prose;
    while let Some(start) = rest.find('`') {
        blanked.push_str(&rest[..start]);
        let ticks = rest[start..].chars().take_while(|&c| c == '`').count();
        let fence = &rest[start..start + ticks];
        let after = &rest[start + ticks..];
        match after.find(fence) {
            Some(end) if !after[..end].contains("\n\n") => {
                spans.push(after[..end].to_string());
                let span = &rest[start..start + ticks + end + ticks];
                blanked.extend(span.chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
                rest = &after[end + ticks..];
            }
            _ => {
                blanked.push_str(fence);
                rest = after;
            }
        }
    }
    blanked.push_str(rest);
    (spans, blanked)
}

/// The targets of every `[text](target)` and `![alt](target)` of prose whose code spans
/// are blanked, with their line numbers.
fn link_targets(prose: &str) -> Vec<(usize, String)> {
    let mut targets = Vec::new();
    let bytes = prose.as_bytes();
    let mut i = 0;
    while let Some(found) = prose[i..].find("](") {
        let at = i + found;
        let start = at + 2;
        let mut depth = 0usize;
        let mut end = start;
        while let Some(&b) = bytes.get(end) {
            match b {
                b'(' => depth += 1,
                b')' if depth == 0 => break,
                b')' => depth -= 1,
                b' ' | b'\n' => break,
                _ => {}
            }
            end += 1;
        }
        if bytes.get(end) == Some(&b')') {
            let line = prose[..at].matches('\n').count() + 1;
            targets.push((line, prose[start..end].to_string()));
        }
        i = start;
    }
    targets
}

/// GitHub's id of a heading: its text without Markdown markup, lower case, everything
/// but letters, digits, `_`, `-` and spaces removed, spaces made hyphens; a repeated id
/// gets `-1`, `-2`, ….
fn heading_ids(markdown: &str) -> BTreeSet<String> {
    let (prose, _) = split(markdown);
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut ids = BTreeSet::new();
    for line in prose.lines() {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let text = plain_text(line[hashes..].trim());
        let id: String = text
            .to_lowercase()
            .chars()
            .filter(|&c| c.is_alphanumeric() || c == '_' || c == '-' || c == ' ')
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let count = seen.entry(id.clone()).or_insert(0);
        let unique = if *count == 0 {
            id.clone()
        } else {
            format!("{id}-{count}")
        };
        *count += 1;
        ids.insert(unique);
    }
    ids
}

/// A heading's text as GitHub renders it: code spans' backticks dropped, links by their
/// text, emphasis markers dropped.
fn plain_text(heading: &str) -> String {
    let mut text = String::new();
    let mut rest = heading;
    while let Some(open) = rest.find("](") {
        let close = rest[open..].find(')').map_or(rest.len(), |c| open + c + 1);
        text.push_str(&rest[..open]);
        rest = &rest[close..];
    }
    text.push_str(rest);
    text.chars().filter(|&c| c != '`' && c != '*').collect()
}

#[test]
fn every_relative_link_resolves() {
    let root = root();
    let mut problems = Vec::new();
    let mut checked = 0;
    for (file, text) in documents() {
        let (prose, _) = split(&text);
        let (_, prose) = code_spans(&prose);
        let dir = file.parent().unwrap_or(Path::new(""));
        for (line, target) in link_targets(&prose) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, anchor) = match target.split_once('#') {
                Some((path, anchor)) => (path, Some(anchor)),
                None => (target.as_str(), None),
            };
            let resolved = if path.is_empty() {
                root.join(&file)
            } else {
                root.join(dir).join(path)
            };
            if !resolved.exists() {
                problems.push(format!(
                    "{}:{line}: `{target}`: no such file",
                    file.display()
                ));
                continue;
            }
            if let Some(anchor) = anchor
                && resolved.extension().is_some_and(|e| e == "md")
                && !heading_ids(&read(&resolved)).contains(anchor)
            {
                problems.push(format!(
                    "{}:{line}: `{target}`: no heading `#{anchor}` in {}",
                    file.display(),
                    path_or(path, &file)
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "broken links:\n{}",
        problems.join("\n")
    );
    assert!(
        checked > 100,
        "only {checked} links found: is the scanner broken?"
    );
}

fn path_or(path: &str, file: &Path) -> String {
    if path.is_empty() {
        file.display().to_string()
    } else {
        path.to_string()
    }
}

/// `parakin ARGS…` as the shell would pass it, up to a pipe, a redirection or the next
/// command.
struct Invocation {
    /// Where it is quoted, `file:line`.
    place: String,
    /// The arguments after `parakin` (or after `cargo run … --`).
    args: Vec<String>,
    /// Whether it is a `cargo run` from the repository's root (so its input files are
    /// paths from the root).
    from_root: bool,
}

/// Shell words of one command line, its comment dropped, cut at `|`, `>`, `&&` or `;`.
fn words(line: &str) -> Vec<String> {
    let line = match line.find(" #") {
        Some(comment) => &line[..comment],
        None => line,
    };
    line.split_whitespace()
        .take_while(|w| !matches!(*w, "|" | ">" | "2>" | ">>" | "&&" | ";"))
        .map(|w| w.trim_matches(|c| c == '[' || c == ']').to_string())
        .collect()
}

/// Every `parakin` command quoted in the documents, and every `cargo` command line of
/// their `sh` blocks.
fn quoted_commands() -> (Vec<Invocation>, Vec<(String, Vec<String>)>) {
    let mut parakin = Vec::new();
    let mut cargo = Vec::new();
    for (file, text) in documents() {
        let (prose, fences) = split(&text);
        for fence in fences.iter().filter(|f| f.info == "sh") {
            for line in fence.text.lines() {
                let words = words(line);
                let place = format!("{}: `{}`", file.display(), line.trim());
                match words.first().map(String::as_str) {
                    Some("cargo") => {
                        if words.get(1).map(String::as_str) == Some("run")
                            && let Some(dash) = words.iter().position(|w| w == "--")
                            && words.windows(2).any(|w| w[0] == "-p" && w[1] == "parakin")
                        {
                            parakin.push(Invocation {
                                place: place.clone(),
                                args: words[dash + 1..].to_vec(),
                                from_root: true,
                            });
                        }
                        cargo.push((place, words));
                    }
                    Some("parakin") => parakin.push(Invocation {
                        place,
                        args: words[1..].to_vec(),
                        from_root: false,
                    }),
                    _ => {}
                }
            }
        }
        let (spans, _) = code_spans(&prose);
        for span in spans {
            let span = span.replace('\n', " ");
            if let Some(rest) = span.strip_prefix("parakin ") {
                parakin.push(Invocation {
                    place: format!("{}: `{span}`", file.display()),
                    args: words(rest),
                    from_root: false,
                });
            }
        }
    }
    (parakin, cargo)
}

fn parakin_help(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "parakin {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 help")
}

/// The subcommands a `--help` text lists (none without a `Commands:` section).
fn subcommands(help: &str) -> BTreeSet<String> {
    let Some(commands) = help.split("Commands:").nth(1) else {
        return BTreeSet::new();
    };
    commands
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// Whether `help` lists the option `flag` (followed by a space, `=`, `,`, `>` or a line's
/// end, so that `--q` is not found in `--quick`).
fn lists_option(help: &str, flag: &str) -> bool {
    help.match_indices(flag).any(|(at, _)| {
        help[at + flag.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '-' || c == '_'))
    })
}

#[test]
fn every_quoted_command_is_one_parakin_has() {
    let root = root();
    let commands = subcommands(&parakin_help(&["--help"]));
    assert!(
        commands.len() >= 10 && commands.contains("paper"),
        "{commands:?}"
    );
    let (invocations, _) = quoted_commands();
    assert!(
        invocations.len() > 40,
        "only {} quoted commands found: is the scanner broken?",
        invocations.len()
    );
    let mut helps: BTreeMap<String, String> = BTreeMap::new();
    let mut problems = Vec::new();
    for call in &invocations {
        let Some(sub) = call.args.first() else {
            problems.push(format!("{}: no subcommand", call.place));
            continue;
        };
        if sub.starts_with("--") || sub.chars().all(|c| c.is_ascii_uppercase()) {
            continue; // `parakin --help`; `parakin COMMAND --help`, a placeholder
        }
        if !commands.contains(sub) {
            problems.push(format!("{}: no subcommand `{sub}`", call.place));
            continue;
        }
        let mut help = helps
            .entry(sub.clone())
            .or_insert_with(|| parakin_help(&[sub, "--help"]))
            .clone();
        // A subcommand of its own (`export mjcf`): its options are in its own help.
        if let Some(inner) = call.args.get(1)
            && subcommands(&help).contains(inner)
        {
            help = parakin_help(&[sub, inner, "--help"]);
        }
        let help = &help;
        for (i, arg) in call.args.iter().enumerate() {
            let flag = arg.split('=').next().unwrap_or(arg);
            if !flag.starts_with("--") || flag == "--" {
                continue;
            }
            if flag != "--help" && !lists_option(help, flag) {
                problems.push(format!(
                    "{}: `parakin {sub} --help` has no option `{flag}`",
                    call.place
                ));
            }
            let input = matches!(flag, "--spec" | "--trajectory");
            if call.from_root
                && input
                && let Some(path) = call.args.get(i + 1)
                && !root.join(path).exists()
            {
                problems.push(format!("{}: no file `{path}`", call.place));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "stale commands:\n{}",
        problems.join("\n")
    );
}

/// The package names of the workspace's members.
fn workspace_packages() -> BTreeSet<String> {
    let root = root();
    let manifest: toml::Table = read(&root.join("Cargo.toml")).parse().expect("Cargo.toml");
    let members = manifest["workspace"]["members"]
        .as_array()
        .expect("workspace members");
    members
        .iter()
        .map(|m| {
            let dir = m.as_str().expect("a member's path");
            let member: toml::Table = read(&root.join(dir).join("Cargo.toml"))
                .parse()
                .expect("a member's Cargo.toml");
            member["package"]["name"]
                .as_str()
                .expect("a package name")
                .to_string()
        })
        .collect()
}

#[test]
fn every_quoted_cargo_command_names_a_package_of_the_workspace() {
    let packages = workspace_packages();
    let (_, cargo) = quoted_commands();
    assert!(
        cargo.len() > 20,
        "only {} cargo commands found",
        cargo.len()
    );
    let mut problems = Vec::new();
    for (place, words) in &cargo {
        for pair in words.windows(2) {
            if pair[0] == "-p" && !packages.contains(&pair[1]) {
                problems.push(format!("{place}: no package `{}`", pair[1]));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_readme_test_command_is_what_ci_runs() {
    let root = root();
    let readme = read(&root.join("README.md"));
    let ci = read(&root.join(".ci/run"));
    let (_, fences) = split(&readme);
    let quoted: Vec<Vec<String>> = fences
        .iter()
        .filter(|f| f.info == "sh")
        .flat_map(|f| f.text.lines().map(words).collect::<Vec<_>>())
        .collect();
    let test = quoted
        .iter()
        .find(|w| w.get(1).map(String::as_str) == Some("test"))
        .expect("the README quotes a `cargo test` command");
    let ci_lines: Vec<Vec<String>> = ci
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .map(words)
        .collect();
    assert!(
        ci_lines.contains(test),
        "the README's test command `{}` is not a line of .ci/run",
        test.join(" ")
    );
    let paper = quoted
        .iter()
        .find(|w| w.iter().any(|a| a == "paper"))
        .expect("the README quotes the paper's experiment");
    assert_eq!(
        paper.join(" "),
        "cargo run --release -p parakin -- paper",
        "the README's main command"
    );
}

/// The TOML blocks of the documents, by where they are quoted.
fn toml_blocks() -> Vec<(String, String)> {
    let mut blocks = Vec::new();
    for (file, text) in documents() {
        let (_, fences) = split(&text);
        for (i, fence) in fences.iter().filter(|f| f.info == "toml").enumerate() {
            blocks.push((
                format!("{} (TOML block {})", file.display(), i + 1),
                fence.text.clone(),
            ));
        }
    }
    blocks
}

/// The places of a TOML document's keys, as dotted paths: an array of tables is one
/// place, and the user's names — parameters, points, drives — are `*`.
fn key_paths(value: &toml::Value, path: &str, out: &mut BTreeSet<String>) {
    match value {
        toml::Value::Table(table) => {
            let named = matches!(path, "parameters" | "points" | "drives");
            for (key, child) in table {
                let key = if named { "*" } else { key.as_str() };
                let child_path = if path.is_empty() {
                    key.to_string()
                } else {
                    format!("{path}.{key}")
                };
                out.insert(child_path.clone());
                key_paths(child, &child_path, out);
            }
        }
        toml::Value::Array(items) => {
            for item in items.iter().filter(|i| i.is_table()) {
                key_paths(item, path, out);
            }
        }
        _ => {}
    }
}

/// Every key place used by the specs of this repository.
fn known_key_paths() -> BTreeSet<String> {
    let root = root();
    let mut specs: Vec<PathBuf> = Vec::new();
    for dir in [
        "model/specs",
        "docs/tutorial",
        "examples/embed",
        "codegen/tests/oracle",
    ] {
        for entry in std::fs::read_dir(root.join(dir)).expect(dir) {
            let path = entry.expect("an entry").path();
            if path.extension().is_some_and(|e| e == "toml")
                && path.file_name().is_some_and(|n| n != "Cargo.toml")
            {
                specs.push(path);
            }
        }
    }
    let mut paths = BTreeSet::new();
    for spec in &specs {
        let value: toml::Value = read(spec)
            .parse::<toml::Table>()
            .map(toml::Value::Table)
            .unwrap_or_else(|e| panic!("{}: {e}", spec.display()));
        key_paths(&value, "", &mut paths);
    }
    assert!(paths.len() > 50, "{paths:?}");
    paths
}

#[test]
fn every_quoted_toml_block_parses() {
    let known = known_key_paths();
    let reference = parakin_model::reference();
    let mut kinds = BTreeMap::<&str, usize>::new();
    let mut problems = Vec::new();
    for (place, text) in toml_blocks() {
        let table: toml::Table = match text.parse() {
            Ok(table) => table,
            Err(e) => {
                problems.push(format!("{place}: not TOML: {e}"));
                continue;
            }
        };
        if table.contains_key("package") {
            *kinds.entry("manifest").or_default() += 1;
        } else if table.contains_key("trajectory") {
            *kinds.entry("trajectory").or_default() += 1;
            if let Err(e) = parakin_model::trajectory::parse(&text, "doc.toml", &reference) {
                problems.push(format!("{place}: {e}"));
            }
        } else if table.contains_key("mechanism") && table.contains_key("actuator") {
            *kinds.entry("spec").or_default() += 1;
            if let Err(e) = parakin_model::parse(&text, "doc.toml") {
                problems.push(format!("{place}: {e}"));
            }
        } else {
            *kinds.entry("fragment").or_default() += 1;
            // A fragment without a table header is the inside of `[parameters]` or
            // `[points]`.
            let fits = ["", "[parameters]\n", "[points]\n"].iter().any(|header| {
                let Ok(inside) = format!("{header}{text}").parse::<toml::Table>() else {
                    return false;
                };
                let mut paths = BTreeSet::new();
                key_paths(&toml::Value::Table(inside), "", &mut paths);
                paths.is_subset(&known)
            });
            if !fits {
                let mut paths = BTreeSet::new();
                key_paths(&toml::Value::Table(table), "", &mut paths);
                let unknown: Vec<&String> = paths.difference(&known).collect();
                problems.push(format!(
                    "{place}: fields no spec of this repository uses there: {unknown:?}"
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(
        kinds.get("spec") >= Some(&1)
            && kinds.get("trajectory") >= Some(&1)
            && kinds.get("fragment") >= Some(&10),
        "{kinds:?}"
    );
}

#[test]
fn the_scanners_see_what_they_must() {
    // Links: code spans and fenced blocks are not links; nested brackets in link text
    // are; a heading's id follows GitHub's rules.
    let sample = "# Part 2 — tutorial: a `[x]` head\n\nSee [a `[limb]`](b.md#c) and `[d](e)`.\n\n```sh\n[f](g)\n```\n<!-- [h](i) -->\n![j](k.png)\n";
    let (prose, fences) = split(sample);
    let (spans, blanked) = code_spans(&prose);
    let targets: Vec<String> = link_targets(&blanked).into_iter().map(|t| t.1).collect();
    assert_eq!(targets, ["b.md#c", "k.png"]);
    assert_eq!(fences.len(), 1);
    assert!(spans.contains(&"[d](e)".to_string()));
    assert_eq!(
        heading_ids(sample).into_iter().collect::<Vec<_>>(),
        ["part-2--tutorial-a-x-head"]
    );
    assert_eq!(
        heading_ids(
            "## `[limb_links]` and `[[limb]]`\n## Dyad limbs (`kind = \"dyad\"`)\n## A\n## A\n"
        )
        .into_iter()
        .collect::<Vec<_>>(),
        ["a", "a-1", "dyad-limbs-kind--dyad", "limb_links-and-limb"]
    );
    // Commands: a comment, a redirection and brackets do not count as arguments.
    assert_eq!(
        words("parakin swing [--spec FILE] > swing.csv   # the swing --nope"),
        ["parakin", "swing", "--spec", "FILE"]
    );
    assert!(lists_option("  --q <Q>\n  --quick", "--q"));
    assert!(!lists_option("  --quick\n", "--q"));
    // Fragments: a field no spec uses is caught.
    let mut paths = BTreeSet::new();
    let value = toml::Value::Table("[[body]]\nmas = 1".parse().expect("TOML"));
    key_paths(&value, "", &mut paths);
    assert!(!paths.is_subset(&known_key_paths()));
}
