//! The error type of the crate.
//!
//! Every variant names the item at fault (figure, panel, series, table), the offending value and
//! what was expected, so that a message can be shown to a user as it is.

/// Everything that can go wrong when a figure, a report or a spectrum is built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The requested image size is outside the supported range.
    #[error(
        "figure '{figure}': size {width} × {height} px, expected each side in {min}..={max} px"
    )]
    InvalidSize {
        /// Figure title.
        figure: String,
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Smallest accepted side.
        min: u32,
        /// Largest accepted side.
        max: u32,
    },
    /// A figure has no panel, or a grid with zero columns.
    #[error("figure '{figure}': {what}")]
    InvalidLayout {
        /// Figure title.
        figure: String,
        /// What is wrong, e.g. "0 columns, expected at least 1".
        what: String,
    },
    /// The x and y vectors of a series differ in length.
    #[error("panel '{panel}', series '{series}': {x_len} x values but {y_len} y values, expected equal lengths")]
    LengthMismatch {
        /// Panel title.
        panel: String,
        /// Series label.
        series: String,
        /// Number of abscissae.
        x_len: usize,
        /// Number of ordinates.
        y_len: usize,
    },
    /// An explicit axis range is not finite, not increasing, or not positive on a log axis.
    #[error("panel '{panel}': {axis} range [{min}, {max}], expected finite bounds with min < max{log_note}")]
    InvalidRange {
        /// Panel title.
        panel: String,
        /// "x" or "y".
        axis: &'static str,
        /// Lower bound given.
        min: f64,
        /// Upper bound given.
        max: f64,
        /// Extra note for log axes (empty otherwise).
        log_note: &'static str,
    },
    /// A reference line value is NaN or infinite.
    #[error("panel '{panel}', reference line '{line}': value {value}, expected a finite number")]
    InvalidReference {
        /// Panel title.
        panel: String,
        /// Reference line label.
        line: String,
        /// Value given.
        value: f64,
    },
    /// No series of a panel has a single drawable point and no range was given.
    #[error("panel '{panel}': no drawable point (all series empty, non-finite, or non-positive on a log axis), expected at least one")]
    NothingToDraw {
        /// Panel title.
        panel: String,
    },
    /// Input to a figure builder has the wrong number of channels or samples.
    #[error("{item}: {got} {what}, expected {expected}")]
    Shape {
        /// The input at fault, e.g. "motor torques 'plan'".
        item: String,
        /// What was counted, e.g. "channels".
        what: &'static str,
        /// Count found.
        got: usize,
        /// Count expected.
        expected: usize,
    },
    /// A scalar argument is out of its domain (e.g. a negative limit, a zero sample period).
    #[error("{item}: {value}, expected {expected}")]
    InvalidValue {
        /// The argument at fault, e.g. "torque limit of joint 'left_w1'".
        item: String,
        /// Value given.
        value: f64,
        /// What was expected, e.g. "> 0".
        expected: &'static str,
    },
    /// A report table row has the wrong number of cells.
    #[error("table '{table}', row {row}: {got} cells, expected {expected} (one per column)")]
    TableShape {
        /// Table caption (or its first header when it has no caption).
        table: String,
        /// Zero-based row index.
        row: usize,
        /// Cells in that row.
        got: usize,
        /// Number of columns.
        expected: usize,
    },
    /// The drawing backend failed.
    #[error("figure '{figure}': rendering failed: {message}")]
    Render {
        /// Figure title.
        figure: String,
        /// Backend message.
        message: String,
    },
}
