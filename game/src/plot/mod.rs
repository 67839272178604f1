//! Charts as PNG files for validation cases and parameter studies: line
//! charts, Pareto scatter charts and outcome maps. The data going in is plain
//! numbers and strings; nothing here knows about SPH.
//!
//! Every chart is [`WIDTH`] x [`HEIGHT`] pixels on white, the plot on the left
//! and the legend in a strip [`LEGEND_WIDTH`] pixels wide on the right. Text
//! needs a TrueType font found at run time (see [`font_notice`]); without one
//! the charts are drawn all the same, without any text.

mod axes;
mod canvas;
mod font;
mod line_chart;
mod outcome_map;
mod pareto_chart;
mod series;
#[cfg(test)]
mod test_png;

pub use canvas::{HEIGHT, LEGEND_WIDTH, WIDTH};
pub use font::font_notice;
pub use line_chart::{Axes, line_chart};
pub use outcome_map::{OutcomeCell, OutcomeKind, outcome_map};
pub use pareto_chart::{ParetoSeries, pareto_chart, pareto_front};
pub use series::{PALETTE, Series, SeriesStyle};

use std::path::PathBuf;

use plotters::prelude::{BitMapBackend, DrawingAreaErrorKind, DrawingBackend};
use thiserror::Error;

/// The words on a chart: its title, the description of each axis (with
/// its unit) and a footer line saying what made it (the device, the
/// commit), drawn small at the bottom-left corner.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChartText {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub footer: String,
}

/// The error plotters reports while drawing into its bitmap.
pub type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// Why a chart was not written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// No point could be plotted: no series, only empty ones, or only points
    /// that are not finite (or not positive on a log axis).
    #[error("nothing to plot in {path}: {what}")]
    NoData { path: PathBuf, what: String },
    /// An outcome cell names a column or row the grid does not have.
    #[error("cannot plot {path}: cell ({x}, {y}) is outside the {columns} x {rows} grid")]
    CellOutside { path: PathBuf, x: usize, y: usize, columns: usize, rows: usize },
    /// Drawing failed inside plotters.
    #[error("cannot draw {path}: {source}")]
    Draw {
        path: PathBuf,
        #[source]
        source: DrawError,
    },
    /// The PNG could not be encoded.
    #[error("cannot encode {path} as PNG: {source}")]
    Encode {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    /// The PNG could not be written.
    #[error(transparent)]
    Write(#[from] crate::output::OutputError),
}
