//! One point's result: its status and its row of the table.

/// Status of one point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Optimised; the search converged.
    Converged,
    /// Optimised; the search used its whole budget (the result is feasible, maybe not optimal).
    BudgetExhausted,
    /// Planned at η₀ within every limit.
    WithinLimits,
    /// Planned at η₀; some limit is exceeded.
    LimitsExceeded,
    /// No time law satisfies the limits (a static term already exceeds one).
    Infeasible,
    /// The edited scenario is not valid (a value out of its range).
    Invalid,
    /// Another error (the reason says which).
    Failed,
}

impl Status {
    /// The name written in the table.
    pub fn key(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::BudgetExhausted => "budget_exhausted",
            Status::WithinLimits => "within_limits",
            Status::LimitsExceeded => "limits_exceeded",
            Status::Infeasible => "infeasible",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }

    pub(crate) fn parse(s: &str) -> Option<Self> {
        [
            Status::Converged,
            Status::BudgetExhausted,
            Status::WithinLimits,
            Status::LimitsExceeded,
            Status::Infeasible,
            Status::Invalid,
            Status::Failed,
        ]
        .into_iter()
        .find(|k| k.key() == s)
    }

    /// True if the point has a plan (T_f, η and peaks are set).
    pub fn planned(self) -> bool {
        matches!(
            self,
            Status::Converged
                | Status::BudgetExhausted
                | Status::WithinLimits
                | Status::LimitsExceeded
        )
    }
}

/// The result of one point: one line of the table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// Point id.
    pub point: usize,
    /// The values of the swept fields, in the order of the sweep.
    pub inputs: Vec<f64>,
    /// Status.
    pub status: Status,
    /// Duration of the motion T_f, s (planned points): the free-form law's in a free-form sweep.
    pub duration: Option<f64>,
    /// A free-form sweep's only: T_f of the bounded-snap optimum the free-form law started from,
    /// s (the column `T_f_bounded_snap`).
    pub bounded_snap_duration: Option<f64>,
    /// η = [v, a, j, s] of the plan (planned points); in a free-form sweep, of the bounded-snap
    /// optimum it started from.
    pub eta: Option<[f64; 4]>,
    /// Largest |y| / y_max over the constrained quantities (when the scenario has limits).
    pub worst_ratio: Option<f64>,
    /// The binding constraint, `quantity:name` (e.g. `motor_torque:left_w0`).
    pub binding: String,
    /// Wall time of the point, s.
    pub wall_time: f64,
    /// Why the point has no plan (empty otherwise).
    pub reason: String,
}
