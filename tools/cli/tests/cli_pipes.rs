//! A closed stdout pipe ends every command quietly, as it ends a Unix tool: no panic, no
//! message, and an exit that is success or SIGPIPE's (the shell's 141). And a command that
//! writes files writes them atomically: none is left behind half-written or as a temporary.
#![cfg(unix)]

use std::io::Read;
use std::os::fd::FromRawFd;
use std::os::unix::process::ExitStatusExt;
use std::process::{Command, ExitStatus, Stdio};

fn parakin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
}

/// The write end of a pipe whose read end is already closed: every write to it fails with
/// EPIPE (SIGPIPE), from the first byte on.
fn closed_pipe() -> Stdio {
    let mut fds = [0; 2];
    // SAFETY: `pipe` fills two fresh descriptors; each is owned once below.
    let rc = unsafe { libc::pipe(fds.as_mut_ptr()) };
    assert_eq!(rc, 0, "pipe()");
    // SAFETY: both descriptors were just created and are owned by nothing else.
    let (reader, writer) = unsafe {
        (
            std::fs::File::from_raw_fd(fds[0]),
            std::fs::File::from_raw_fd(fds[1]),
        )
    };
    drop(reader);
    Stdio::from(writer)
}

/// Success, or the end by SIGPIPE's default action.
fn quiet_exit(status: ExitStatus) -> bool {
    status.success() || status.signal() == Some(libc::SIGPIPE)
}

const COMMANDS: &[&[&str]] = &[
    &["eval"],
    &["eval", "--spec", "../../model/specs/planar_3rpr.toml"],
    &["swing"],
    &["codegen"],
    &["export", "mjcf"],
    &["--help"],
];

#[test]
fn a_pipe_closed_before_the_first_byte_ends_every_command_quietly() {
    for args in COMMANDS {
        let out = parakin()
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(*args)
            .stdout(closed_pipe())
            .stderr(Stdio::piped())
            .output()
            .expect("run parakin");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            quiet_exit(out.status),
            "{args:?}: {:?}\n{stderr}",
            out.status
        );
        assert!(stderr.is_empty(), "{args:?} printed on stderr:\n{stderr}");
    }
}

#[test]
fn a_reader_that_stops_early_ends_the_command_quietly() {
    // `parakin swing | head -c 600`: the CSV is far longer than a pipe's buffer, so the
    // command is still writing when the reader goes.
    for args in [&["swing"][..], &["codegen"][..]] {
        let mut child = parakin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run parakin");
        let mut head = [0u8; 600];
        child
            .stdout
            .take()
            .expect("stdout")
            .read_exact(&mut head)
            .expect("600 bytes");
        let out = child.wait_with_output().expect("wait");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            quiet_exit(out.status),
            "{args:?}: {:?}\n{stderr}",
            out.status
        );
        assert!(stderr.is_empty(), "{args:?} printed on stderr:\n{stderr}");
    }
}

#[test]
fn the_workspace_outputs_are_complete_and_no_temporary_is_left() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("atomic-workspace");
    let _ = std::fs::remove_dir_all(&dir);
    let out = parakin()
        .args([
            "workspace",
            "--spec",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../docs/tutorial/pan_tilt.toml"
            ),
            "--grid",
            "5",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("the output folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert!(!names.is_empty());
    for name in &names {
        assert!(
            !name.starts_with('.') && !name.contains("partial"),
            "{names:?}"
        );
    }
    let csv = names.iter().find(|n| n.ends_with(".csv")).expect("a CSV");
    let text = std::fs::read_to_string(dir.join(csv)).expect("read the CSV");
    assert!(text.ends_with('\n') && text.lines().count() > 1, "{csv}");
}
