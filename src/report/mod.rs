//! Figures and the self-contained HTML report of a run or batch directory.
//!
//! [`write_report`] reads what the simulator wrote (see [`load`]), draws the paper's figures
//! into `DIR/figures/` and writes `DIR/report.html`, one file with everything inline.

pub mod batch_fig;
pub mod captures_fig;
pub mod curves;
pub mod error;
pub mod figures;
pub mod gifdelta;
pub mod heatmap;
pub mod html;
pub mod load;
pub mod mapchart;
pub mod methods_fig;
pub mod output;
pub mod palette;
pub mod paths_fig;
pub mod prior_fig;
pub mod raster;
pub mod replay;
pub mod sarenv_fig;
pub mod sensing;
pub mod suite;
pub mod synthetic;
pub mod world_fig;

use std::path::{Path, PathBuf};

pub use error::ReportError;

/// What [`write_report`] wrote.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    /// Every figure file written (PNG, SVG, GIF), under `DIR/figures/`.
    pub figures: Vec<PathBuf>,
    /// The HTML report, `DIR/report.html`.
    pub html: PathBuf,
}

/// Writes the figures and `report.html` of a run or batch directory.
///
/// The kind of `dir` is taken from `summary.json` (`"kind": "run"` or `"batch"`); a benchmark
/// suite's directory (`bench --out`, no `summary.json`) gets the suite's report
/// ([`suite::write_suite_report`]). Every file is
/// written under a temporary name and renamed into place, the figures first and `report.html`
/// last. A directory with missing inputs gives [`ReportError::Missing`] naming them.
///
/// The figures are drawn in parallel (rayon); the output does not depend on the number of
/// threads.
pub fn write_report(dir: &Path) -> Result<ReportSummary, ReportError> {
    if suite::is_suite_dir(dir) {
        return suite::write_suite_report(dir, &suite::asked_of(dir)?);
    }
    palette::ensure_font();
    let input = load::load(dir)?;
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| ReportError::io(&fig_dir, e))?;
    let figs = figures::render_all(&input, &fig_dir)?;
    let files: Vec<(&Path, &[u8])> = figs
        .iter()
        .flat_map(|f| &f.files)
        .map(|f| (f.path.as_path(), f.bytes.as_slice()))
        .collect();
    // The page is built while the figure files are being written.
    let (written, page) = rayon::join(
        || output::write_all_atomic(&files),
        || html::page(&input, &figs),
    );
    written?;
    let html = dir.join("report.html");
    output::write_atomic(&html, page.as_bytes())?;
    Ok(ReportSummary {
        figures: files.iter().map(|(p, _)| p.to_path_buf()).collect(),
        html,
    })
}
