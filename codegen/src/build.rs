//! The build-script API: one call in a crate's `build.rs` turns spec files into kernel
//! modules in `OUT_DIR`, the way `prost-build` turns `.proto` files into Rust.
//!
//! ```no_run
//! // build.rs — with `parakin-codegen` under [build-dependencies] and `parakin-kernel`
//! // under [dependencies] (the generated code refers to `::parakin_kernel`).
//! fn main() -> Result<(), parakin_codegen::build::BuildError> {
//!     parakin_codegen::build::Builder::new()
//!         .spec_as("robot.toml", "robot") // module `robot`, type `robot::Robot`
//!         .compile()?;
//!     Ok(())
//! }
//! ```
//!
//! and in the crate:
//!
//! ```ignore
//! mod robot {
//!     include!(concat!(env!("OUT_DIR"), "/robot.rs"));
//! }
//! use parakin_kernel::Mechanism;
//! let mut l = [0.0; robot::ACTUATORS];
//! robot::Robot::actuator_coordinates(&robot::HOME, &mut l);
//! ```
//!
//! Every compiled spec becomes `OUT_DIR/MODULE.rs`: its constants (`DOF`, `ACTUATORS`,
//! `PARAMETERS`, `REDUNDANT`, `HOME`, …), its kernels as free functions, and a unit type
//! (the module name in CamelCase) implementing `parakin_kernel::Mechanism`. An index,
//! `OUT_DIR/mechanisms.rs` by default, declares `pub mod MODULE { include!(…) }` for every
//! spec of the call. Files are rewritten only when their bytes change, and cargo is told to
//! rerun the build script whenever a spec (or a scanned folder) changes, so the kernels can
//! never be stale.
//!
//! A spec that does not parse or validate fails the build with its own located
//! diagnostics, `robot.toml:LINE:COLUMN: error: … — hint: …`, every problem of the failing
//! phase. [`BuildError`]'s `Debug` is its `Display`, so `main` can return it with `?`.

use crate::check::mass_matrix_at_home;
use crate::derive::kernel_set;
use crate::emit::{EmitError, GeneratedModule, generate_module, module_index_in, type_name};
use crate::symbolic::OperationCount;
use parakin_model::SpecError;
use std::fmt;
use std::path::{Path, PathBuf};

/// Compiles `specs` into `OUT_DIR`, each module named after its mechanism: the shorthand of
/// [`Builder`] for the common case.
pub fn compile<P: AsRef<Path>>(specs: &[P]) -> Result<Vec<CompiledSpec>, BuildError> {
    specs
        .iter()
        .fold(Builder::new(), |b, p| b.spec(p.as_ref()))
        .compile()
}

/// Which specs to compile, and where to.
#[derive(Debug, Clone)]
pub struct Builder {
    specs: Vec<Entry>,
    folders: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    index: Option<String>,
    shown_relative_to: Option<PathBuf>,
    rerun_if_changed: bool,
}

#[derive(Debug, Clone)]
struct Entry {
    path: PathBuf,
    module: Option<String>,
}

/// One compiled spec.
#[derive(Debug, Clone)]
pub struct CompiledSpec {
    /// The spec file.
    pub spec: PathBuf,
    /// The module name.
    pub module: String,
    /// The mechanism type's name inside the module.
    pub type_name: String,
    /// The written source file.
    pub file: PathBuf,
    /// Operation count of every kernel after CSE, in emission order.
    pub operation_counts: Vec<(String, OperationCount)>,
}

impl Default for Builder {
    fn default() -> Self {
        Self::new()
    }
}

impl Builder {
    /// No specs yet; output to `OUT_DIR`, index `mechanisms.rs`, `cargo:rerun-if-changed`
    /// lines on.
    pub fn new() -> Self {
        Self {
            specs: Vec::new(),
            folders: Vec::new(),
            out_dir: None,
            index: Some("mechanisms.rs".to_string()),
            shown_relative_to: None,
            rerun_if_changed: true,
        }
    }

    /// Adds a spec; its module is named after the mechanism (`[mechanism] name`).
    pub fn spec(mut self, path: impl AsRef<Path>) -> Self {
        self.specs.push(Entry {
            path: path.as_ref().to_path_buf(),
            module: None,
        });
        self
    }

    /// Adds a spec whose module is called `module` (a Rust identifier), whatever the
    /// mechanism's name; its type is `module` in CamelCase (`robot` → `Robot`).
    pub fn spec_as(mut self, path: impl AsRef<Path>, module: &str) -> Self {
        self.specs.push(Entry {
            path: path.as_ref().to_path_buf(),
            module: Some(module.to_string()),
        });
        self
    }

    /// Adds every `*.toml` file of `folder` (in file-name order), and reruns when the
    /// folder's listing changes, so an added spec is picked up.
    pub fn specs_in(mut self, folder: impl AsRef<Path>) -> Self {
        self.folders.push(folder.as_ref().to_path_buf());
        self
    }

    /// Writes into `dir` instead of `OUT_DIR`; the index then includes the modules by
    /// absolute path.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// The index file's name (default `mechanisms.rs`); `None` writes no index.
    pub fn index_file(mut self, name: Option<&str>) -> Self {
        self.index = name.map(str::to_string);
        self
    }

    /// Names specs in diagnostics and generated headers relative to `root` (the
    /// workspace, say) instead of as given.
    pub fn show_paths_relative_to(mut self, root: impl AsRef<Path>) -> Self {
        self.shown_relative_to = Some(root.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:rerun-if-changed` lines (default on; off outside a build
    /// script).
    pub fn rerun_if_changed(mut self, on: bool) -> Self {
        self.rerun_if_changed = on;
        self
    }

    /// Parses, validates and generates every spec, then writes the modules and the index.
    /// Nothing is written unless every spec succeeds.
    pub fn compile(self) -> Result<Vec<CompiledSpec>, BuildError> {
        let out_dir = match &self.out_dir {
            Some(dir) => dir.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let mut entries = self.specs.clone();
        for folder in &self.folders {
            self.rerun(folder);
            entries.extend(
                toml_files(folder)?
                    .into_iter()
                    .map(|path| Entry { path, module: None }),
            );
        }
        if entries.is_empty() {
            return Err(BuildError::NoSpecs);
        }
        let mut generated: Vec<(PathBuf, GeneratedModule)> = Vec::new();
        for entry in &entries {
            self.rerun(&entry.path);
            let module = self.generate(entry)?;
            if let Some((first, _)) = generated.iter().find(|(_, g)| g.name == module.name) {
                return Err(BuildError::DuplicateModule {
                    module: module.name,
                    first: first.clone(),
                    second: entry.path.clone(),
                });
            }
            generated.push((entry.path.clone(), module));
        }
        std::fs::create_dir_all(&out_dir).map_err(|e| BuildError::io(&out_dir, e))?;
        let mut compiled = Vec::new();
        for (spec, module) in &generated {
            let file = out_dir.join(format!("{}.rs", module.name));
            write_if_changed(&file, &module.source)?;
            compiled.push(CompiledSpec {
                spec: spec.clone(),
                module: module.name.clone(),
                type_name: type_name(&module.name),
                file,
                operation_counts: module.operation_counts.clone(),
            });
        }
        if let Some(index) = &self.index {
            let modules: Vec<GeneratedModule> = generated.into_iter().map(|(_, g)| g).collect();
            let absolute = self.out_dir.as_ref().map(|_| out_dir.as_path());
            let source = module_index_in(&modules, absolute).map_err(BuildError::Emit)?;
            write_if_changed(&out_dir.join(index), &source)?;
        }
        Ok(compiled)
    }

    fn rerun(&self, path: &Path) {
        if self.rerun_if_changed {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }

    fn generate(&self, entry: &Entry) -> Result<GeneratedModule, BuildError> {
        let text = std::fs::read(&entry.path).map_err(|e| BuildError::io(&entry.path, e))?;
        let shown = match &self.shown_relative_to {
            Some(root) => entry.path.strip_prefix(root).unwrap_or(&entry.path),
            None => &entry.path,
        }
        .display()
        .to_string();
        let text = String::from_utf8(text).map_err(|e| {
            let offset = e.utf8_error().valid_up_to();
            let valid = e.as_bytes().get(..offset).unwrap_or_default();
            let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            BuildError::NotUtf8 {
                spec: shown.clone(),
                line: valid.iter().filter(|&&b| b == b'\n').count() + 1,
                column: offset - line_start + 1,
                offset,
            }
        })?;
        let mechanism = parakin_model::parse(&text, &shown).map_err(BuildError::Spec)?;
        let module = match &entry.module {
            Some(name) => {
                check_module_name(name)?;
                name.clone()
            }
            None => mechanism.name.clone(),
        };
        let set = kernel_set(&mechanism);
        mass_matrix_at_home(&mechanism, &set).map_err(BuildError::Spec)?;
        generate_module(&mechanism, &set, &text, &shown, &module).map_err(BuildError::Emit)
    }
}

/// A module name must be a plain Rust identifier that is not a keyword, and must name a
/// type when put in CamelCase.
fn check_module_name(name: &str) -> Result<(), BuildError> {
    let bad = |reason: &'static str| {
        Err(BuildError::InvalidModuleName {
            module: name.to_string(),
            reason,
        })
    };
    let mut chars = name.chars();
    let starts_well = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !starts_well || !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return bad("it must be an ASCII identifier ([A-Za-z_][A-Za-z0-9_]*)");
    }
    if syn::parse_str::<syn::Ident>(name).is_err() {
        return bad("it is a Rust keyword");
    }
    let ty = type_name(name);
    if ty.is_empty() || syn::parse_str::<syn::Ident>(&ty).is_err() {
        return bad("its CamelCase form does not name a type");
    }
    Ok(())
}

fn toml_files(folder: &Path) -> Result<Vec<PathBuf>, BuildError> {
    let listing = std::fs::read_dir(folder).map_err(|e| BuildError::io(folder, e))?;
    let mut files = Vec::new();
    for entry in listing {
        let path = entry.map_err(|e| BuildError::io(folder, e))?.path();
        if path.extension().is_some_and(|x| x == "toml") {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

fn write_if_changed(path: &Path, contents: &str) -> Result<(), BuildError> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == contents) {
        return Ok(());
    }
    std::fs::write(path, contents).map_err(|e| BuildError::io(path, e))
}

/// Why a build failed.
pub enum BuildError {
    /// A spec is invalid: its located diagnostics.
    Spec(SpecError),
    /// A spec file is not UTF-8.
    NotUtf8 {
        /// The spec as shown.
        spec: String,
        /// Line of the first invalid byte (1-based).
        line: usize,
        /// Its column in bytes (1-based).
        column: usize,
        /// Its byte offset.
        offset: usize,
    },
    /// A file or folder could not be read or written.
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
    /// A module name given to [`Builder::spec_as`] is unusable.
    InvalidModuleName {
        /// The name.
        module: String,
        /// Why.
        reason: &'static str,
    },
    /// Two specs of one call would write the same module.
    DuplicateModule {
        /// The module name.
        module: String,
        /// The first spec.
        first: PathBuf,
        /// The second spec.
        second: PathBuf,
    },
    /// No specs were given (or the scanned folders hold none).
    NoSpecs,
    /// `OUT_DIR` is not set (not in a build script) and no [`Builder::out_dir`] was given.
    NoOutDir,
    /// The emitter produced tokens that are not Rust (a parakin bug).
    Emit(EmitError),
}

impl BuildError {
    fn io(path: &Path, error: std::io::Error) -> Self {
        BuildError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Spec(e) => write!(f, "{e}"),
            BuildError::NotUtf8 {
                spec,
                line,
                column,
                offset,
            } => write!(
                f,
                "{spec}:{line}:{column}: error: the spec is not UTF-8 text (invalid byte at \
                 offset {offset})"
            ),
            BuildError::Io { path, error } => write!(f, "{}: {error}", path.display()),
            BuildError::InvalidModuleName { module, reason } => {
                write!(f, "module name `{module}` is unusable: {reason}")
            }
            BuildError::DuplicateModule {
                module,
                first,
                second,
            } => write!(
                f,
                "{} and {} would both generate module `{module}`; give one another name \
                 with Builder::spec_as",
                first.display(),
                second.display()
            ),
            BuildError::NoSpecs => f.write_str("no spec files to compile"),
            BuildError::NoOutDir => f.write_str(
                "OUT_DIR is not set: call the build API from a build script, or give \
                 Builder::out_dir",
            ),
            BuildError::Emit(e) => write!(f, "{e}"),
        }
    }
}

/// The same text as `Display`, so that `fn main() -> Result<(), BuildError>` in a build
/// script prints the spec's diagnostics as they are, not as an escaped debug string.
impl fmt::Debug for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl std::error::Error for BuildError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            BuildError::Spec(e) => Some(e),
            BuildError::Io { error, .. } => Some(error),
            BuildError::Emit(e) => Some(e),
            _ => None,
        }
    }
}
