//! Commands that run the plant and the controllers need a mechanism's kernels compiled:
//! those are fixed-size code, specialised at build time. For a spec that is not built into
//! this parakin, the command builds a parakin of its own for it — a small crate whose build
//! script compiles the spec through `parakin_codegen::build` and whose `main` runs this
//! command line with that mechanism added ([`super::run_with`]) — and runs the same command
//! there.
//!
//! The crate lives in `target/parakin-jit/MECHANISM-HASH/` of the parakin sources this
//! binary was built from, with one target folder for all of them
//! (`target/parakin-jit/target/`): the first build compiles parakin's dependencies (about
//! two minutes on two cores), a later spec only its kernels and parakin's own crates.

use super::CliError;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The parakin sources this binary was built from.
fn sources() -> Result<PathBuf, CliError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if root.join("tools/cli/Cargo.toml").is_file() && root.join("codegen/Cargo.toml").is_file() {
        root.canonicalize()
            .map_err(|e| CliError::Message(format!("cannot resolve {}: {e}", root.display())))
    } else {
        Err(CliError::Message(format!(
            "this command needs the spec's kernels compiled, and the parakin sources it would \
             build them with are not at {}; build the spec into a crate of your own with \
             parakin_codegen::build (see examples/embed)",
            root.display()
        )))
    }
}

/// A TOML string literal of a path.
fn toml_path(p: &Path) -> String {
    format!("{:?}", p.display().to_string())
}

fn write_if_changed(path: &Path, text: &str) -> Result<(), CliError> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    parakin_atomic::write(path, text).map_err(CliError::Message)
}

/// The binary of the parakin for spec `text` named `name`: a name of its own, since all
/// share one target folder.
fn binary_name(name: &str, text: &str) -> String {
    let hash = parakin_codegen::emit::spec_hash(text);
    format!("parakin-{}-{hash:016x}", name.replace('_', "-"))
}

/// Writes the crate of a parakin with the kernels of the spec `text` (named `name`), and
/// returns its folder.
fn write_crate(root: &Path, name: &str, text: &str) -> Result<PathBuf, CliError> {
    let hash = parakin_codegen::emit::spec_hash(text);
    let dir = root
        .join("target/parakin-jit")
        .join(format!("{name}-{hash:016x}"));
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", dir.display())))?;
    let manifest = format!(
        "# Written by parakin: a parakin with the kernels of `{name}` compiled in.\n\
         [package]\nname = \"parakin-with-{package}\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
         publish = false\n\n[workspace]\n\n[[bin]]\nname = \"{binary}\"\npath = \"main.rs\"\n\n\
         [dependencies]\nparakin = {{ path = {cli} }}\n\
         parakin-kernel = {{ path = {kernel}, features = [\"std\"] }}\n\n\
         [build-dependencies]\nparakin-codegen = {{ path = {codegen} }}\n\n\
         [profile.release]\ndebug = false\n",
        package = name.replace('_', "-"),
        binary = binary_name(name, text),
        cli = toml_path(&root.join("tools/cli")),
        kernel = toml_path(&root.join("kernel")),
        codegen = toml_path(&root.join("codegen")),
    );
    let build = "fn main() -> Result<(), parakin_codegen::build::BuildError> {\n    \
                 parakin_codegen::build::Builder::new()\n        .spec_as(\"spec.toml\", \"extra\")\n        \
                 .compile()?;\n    Ok(())\n}\n";
    let main = "include!(concat!(env!(\"OUT_DIR\"), \"/mechanisms.rs\"));\n\n\
                struct Extra;\n\n\
                impl parakin::cli::Registry for Extra {\n    \
                fn visit_spec<V: parakin_kernel::MechanismVisitor>(hash: u64, visitor: V) -> Option<V::Output> {\n        \
                visit_spec(hash, visitor)\n    }\n    \
                const EXTENDED: bool = true;\n}\n\n\
                fn main() -> std::process::ExitCode {\n    parakin::cli::run_with::<Extra>()\n}\n";
    write_if_changed(&dir.join("Cargo.toml"), &manifest)?;
    write_if_changed(&dir.join("build.rs"), build)?;
    write_if_changed(&dir.join("main.rs"), main)?;
    write_if_changed(&dir.join("spec.toml"), text)?;
    // The project's lock file, so that the crate builds with the same dependency versions.
    if let Ok(lock) = std::fs::read_to_string(root.join("Cargo.lock"))
        && !dir.join("Cargo.lock").is_file()
    {
        write_if_changed(&dir.join("Cargo.lock"), &lock)?;
    }
    Ok(dir)
}

/// Builds a parakin for the spec at `spec` and runs this process's command line there;
/// returns its exit code. `command` names the command for the message.
pub fn run_in_build(spec: Option<&Path>, command: &str) -> ExitCode {
    match build_and_run(spec, command) {
        Ok(code) => code,
        Err(CliError::Message(m) | CliError::Diverged(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(CliError::Spec(e)) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}

fn build_and_run(spec: Option<&Path>, command: &str) -> Result<ExitCode, CliError> {
    let path = spec.ok_or_else(|| CliError::Message("no spec to build".into()))?;
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Message(format!("cannot read {}: {e}", path.display())))?;
    let mechanism = parakin_model::parse(&text, &path.display().to_string())?;
    let root = sources()?;
    let dir = write_crate(&root, &mechanism.name, &text)?;
    let target = root.join("target/parakin-jit/target");
    eprintln!(
        "parakin {command}: `{}` is not compiled into this parakin; building one with its \
         kernels in {} (the first time takes minutes)…",
        mechanism.name,
        dir.display()
    );
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let status = Command::new(&cargo)
        .args(["build", "--release", "--quiet", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", &target)
        .status()
        .map_err(|e| CliError::Message(format!("cannot run cargo ({cargo:?}): {e}")))?;
    if !status.success() {
        return Err(CliError::Message(format!(
            "building the kernels of `{}` failed ({status})",
            mechanism.name
        )));
    }
    let binary = target
        .join("release")
        .join(binary_name(&mechanism.name, &text));
    let status = Command::new(&binary)
        .args(std::env::args_os().skip(1))
        .status()
        .map_err(|e| CliError::Message(format!("cannot run {}: {e}", binary.display())))?;
    Ok(match status.code() {
        Some(code) => ExitCode::from(u8::try_from(code).unwrap_or(1)),
        None => ExitCode::FAILURE,
    })
}
