//! A self-contained HTML report (to come).
