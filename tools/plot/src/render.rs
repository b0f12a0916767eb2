//! What every kind of plot shares — the line plots of `super`, the heat maps and the
//! drawings: the error ([`PlotError`]), the image sizes and the palette, the embedded
//! fonts, the text and line sizes for a width, the ranges plotters can draw, and the
//! atomic write of a finished file. Below all of them, it knows none.

use ab_glyph::FontRef;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Why a figure could not be written.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// The figure has no panels.
    NoPanels,
    /// A heat map's grid is malformed (see [`HeatMap`](super::HeatMap)).
    BadGrid {
        /// Caption of the map.
        panel: String,
        /// What is wrong.
        message: String,
    },
    /// A series has different numbers of xs and ys.
    LengthMismatch {
        /// Caption of its panel.
        panel: String,
        /// Name of the series.
        series: String,
        /// Number of xs.
        xs: usize,
        /// Number of ys.
        ys: usize,
    },
    /// A panel has no point with both coordinates finite.
    NoData {
        /// Caption of the panel.
        panel: String,
    },
    /// A panel's data span a range its axes cannot show: beyond ±f64::MAX once padded,
    /// or of no length.
    BadRange {
        /// Caption of the panel.
        panel: String,
    },
    /// The image size is outside [`MIN_SIZE`]..=[`MAX_SIZE`] pixels per side.
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The path has no file name to write to.
    BadPath(PathBuf),
    /// The embedded font could not be loaded.
    Font,
    /// Drawing or encoding failed.
    Draw(String),
    /// The finished file could not be moved into place.
    Io {
        /// Destination.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
}

impl core::fmt::Display for PlotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlotError::NoPanels => write!(f, "the figure has no panels"),
            PlotError::BadGrid { panel, message } => {
                write!(f, "heat map `{panel}`: {message}")
            }
            PlotError::LengthMismatch {
                panel,
                series,
                xs,
                ys,
            } => write!(
                f,
                "series `{series}` of panel `{panel}` has {xs} x values but {ys} y values"
            ),
            PlotError::NoData { panel } => {
                write!(f, "panel `{panel}` has no point with finite coordinates")
            }
            PlotError::BadRange { panel } => write!(
                f,
                "panel `{panel}`: the data's range is too large or of no length for axes"
            ),
            PlotError::BadSize { width, height } => write!(
                f,
                "image size {width}×{height} px: each side must be {MIN_SIZE}..={MAX_SIZE} px"
            ),
            PlotError::BadPath(p) => write!(f, "cannot write a plot to `{}`", p.display()),
            PlotError::Font => write!(f, "the embedded DejaVu font could not be loaded"),
            PlotError::Draw(m) => write!(f, "drawing the plot failed: {m}"),
            PlotError::Io { path, message } => {
                write!(f, "cannot write plot {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for PlotError {}

/// The smallest image side, in pixels.
pub const MIN_SIZE: u32 = 100;
/// The largest image side, in pixels.
pub const MAX_SIZE: u32 = 16384;

/// The series colours, in order (Tableau 10).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The font family every text of a figure uses; registered from the embedded DejaVu Sans.
pub(super) const FAMILY: &str = "sans-serif";

/// The embedded faces, parsed once.
pub(super) struct Faces {
    pub(super) regular: FontRef<'static>,
    pub(super) bold: FontRef<'static>,
}

/// Parses the embedded fonts and registers them with plotters (which lays text out with
/// them), once per process.
pub(super) fn faces() -> Result<&'static Faces, PlotError> {
    static FACES: OnceLock<Option<Faces>> = OnceLock::new();
    FACES
        .get_or_init(|| {
            let (regular, bold) = (dejavu::sans::regular(), dejavu::sans::bold());
            register_font(FAMILY, FontStyle::Normal, regular).ok()?;
            register_font(FAMILY, FontStyle::Bold, bold).ok()?;
            Some(Faces {
                regular: FontRef::try_from_slice(regular).ok()?,
                bold: FontRef::try_from_slice(bold).ok()?,
            })
        })
        .as_ref()
        .ok_or(PlotError::Font)
}

/// Draws to a temporary file with extension `ext` beside `path`, then renames it (the
/// figure is validated by the caller).
pub(super) fn write_with(
    path: &Path,
    ext: &str,
    width: u32,
    height: u32,
    draw: impl FnOnce(&Path, (u32, u32)) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    faces()?;
    path.file_name()
        .ok_or_else(|| PlotError::BadPath(path.to_path_buf()))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(PlotError::Io {
            path: path.to_path_buf(),
            message: format!("no directory {}", dir.display()),
        });
    }
    // The backends choose the format by extension: the temporary name ends in it. The
    // backend is dropped inside `draw`, so the temporary file is closed when it returns.
    parakin_atomic::write_by(
        path,
        ext,
        |tmp| draw(tmp, (width, height)),
        |e| PlotError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
    )
}

/// Whether `width`×`height` is a size the writers accept.
pub(super) fn validate_size(width: u32, height: u32) -> Result<(), PlotError> {
    if !(MIN_SIZE..=MAX_SIZE).contains(&width) || !(MIN_SIZE..=MAX_SIZE).contains(&height) {
        return Err(PlotError::BadSize { width, height });
    }
    Ok(())
}

pub(super) fn draw_error<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// A range of positive length: padded by `pad` of its span, or around a constant value.
pub(super) fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 1e-12 * lo.abs().max(hi.abs()) && span.is_finite() {
        (lo - pad * span, hi + pad * span)
    } else {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    }
}

/// Whether plotters can divide `lo..hi` into ticks: finite and of finite positive length
/// (on an infinite range it does not return).
pub(super) fn drawable(lo: f64, hi: f64) -> bool {
    lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()
}

/// Pixel sizes of the figure's texts and marks.
pub(super) struct Sizes {
    pub(super) title: u32,
    pub(super) caption: u32,
    pub(super) axis: u32,
    pub(super) ticks: u32,
    pub(super) legend: u32,
    pub(super) line: u32,
}

impl Sizes {
    pub(super) fn for_width(width: u32) -> Self {
        let k = (f64::from(width) / 1200.0).clamp(0.6, 3.0);
        let px = |base: f64| (base * k).round().max(8.0) as u32;
        Self {
            title: px(22.0),
            caption: px(17.0),
            axis: px(15.0),
            ticks: px(13.0),
            legend: px(14.0),
            line: px(2.0).clamp(1, 6),
        }
    }
}
