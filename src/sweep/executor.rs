//! Running a sweep: every point missing from its table, in parallel on a rayon pool, each row
//! appended to the table as its point finishes.

use super::{evaluate, invalid, Outcome, Row, Status, Sweep, SweepError};
use crate::io::sweep_table::record_bytes;
use crate::Error;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

/// What [`Sweep::run`] reports to its caller: once before the first point (no row), then after
/// each row of this run is written. Only the points computed in this run are counted: a
/// resumed sweep's rows read back are in `resumed`, not in `to_run` or `finished`.
#[derive(Clone, Copy, Debug)]
pub struct SweepProgress<'a> {
    /// Rows read back from the table file.
    pub resumed: usize,
    /// Points this run computes (the missing ones, at most [`RunOptions::limit`]).
    pub to_run: usize,
    /// Points of this run finished so far.
    pub finished: usize,
    /// The row just written.
    pub row: Option<&'a Row>,
}

/// Options of [`Sweep::run`].
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Size of the rayon pool; `None` for rayon's default (one thread per core, or
    /// `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
    /// Run at most this many of the missing points, then stop (the table is left partial, as
    /// an interruption would leave it). `None` for all.
    pub limit: Option<usize>,
}

/// The outcome of [`Sweep::run`].
#[derive(Clone, Debug)]
pub struct Table {
    /// Rows in point order (those read back from the file and those run now).
    pub rows: Vec<Row>,
    /// How many rows were read back from an earlier run.
    pub resumed: usize,
    /// True if every point of the sweep has a row.
    pub complete: bool,
}

impl Sweep {
    /// Runs point `id` alone (no file): the unit of work for an external scheduler.
    pub fn run_point(&self, id: usize) -> Result<Row, Error> {
        Ok(self.point_row(id)?)
    }

    fn point_row(&self, id: usize) -> Result<Row, SweepError> {
        let started = Instant::now();
        let file = self.scenario_file(id)?;
        let outcome = evaluate(file, self.origin.clone(), self.run, self.optimize);
        Ok(outcome.into_row(id, self.points[id].clone(), started.elapsed().as_secs_f64()))
    }

    /// Runs every point that `table` (a CSV file, if given) does not hold yet, appending each
    /// row as its point finishes; `on_progress` hears once before the first point and after
    /// each row is written (for a progress display; it may be called from any thread). Returns
    /// all rows in point order.
    pub fn run(
        &self,
        table: Option<&Path>,
        options: &RunOptions,
        on_progress: &(dyn Fn(&SweepProgress<'_>) + Sync),
    ) -> Result<Table, Error> {
        Ok(self.run_table(table, options, on_progress)?)
    }

    fn run_table(
        &self,
        table: Option<&Path>,
        options: &RunOptions,
        on_progress: &(dyn Fn(&SweepProgress<'_>) + Sync),
    ) -> Result<Table, SweepError> {
        use rayon::prelude::*;
        let (done, mut file) = match table {
            Some(path) => {
                let (rows, file) = self.open_table(path)?;
                (rows, Some(file))
            }
            None => (Vec::new(), None),
        };
        let resumed = done.len();
        let mut have = vec![false; self.points.len()];
        for r in &done {
            have[r.point] = true;
        }
        let mut todo: Vec<usize> = (0..self.points.len()).filter(|&i| !have[i]).collect();
        if let Some(limit) = options.limit {
            todo.truncate(limit);
        }
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = options.threads {
            if t == 0 {
                return Err(invalid("threads", "0, expected at least 1"));
            }
            builder = builder.num_threads(t);
        }
        let pool = builder
            .build()
            .map_err(|e| SweepError::Pool(e.to_string()))?;
        let to_run = todo.len();
        on_progress(&SweepProgress {
            resumed,
            to_run,
            finished: 0,
            row: None,
        });
        let writer = Mutex::new((file.as_mut(), None::<SweepError>, 0usize));
        let new_rows: Vec<Row> = pool.install(|| {
            todo.par_iter()
                .map(|&id| {
                    let row = match self.point_row(id) {
                        Ok(r) => r.finite_or_failed(),
                        // Ids come from the sweep itself and the paths were checked at load.
                        Err(e) => Outcome::failed(Status::Failed, &e).into_row(
                            id,
                            self.points[id].clone(),
                            0.0,
                        ),
                    };
                    let mut guard = writer.lock().unwrap_or_else(|p| p.into_inner());
                    let (file, error, finished) = &mut *guard;
                    if let (Some(f), None) = (file.as_deref_mut(), error.as_ref()) {
                        if let Err(e) = f.append(&self.record(&row)) {
                            *error = Some(e);
                        }
                    }
                    *finished += 1;
                    let finished = *finished;
                    drop(guard);
                    on_progress(&SweepProgress {
                        resumed,
                        to_run,
                        finished,
                        row: Some(&row),
                    });
                    row
                })
                .collect()
        });
        let (_, error, _) = writer.into_inner().unwrap_or_else(|p| p.into_inner());
        if let Some(e) = error {
            return Err(e);
        }
        let mut rows = done;
        rows.extend(new_rows);
        rows.sort_by_key(|r| r.point);
        let complete = rows.len() == self.points.len();
        if let (true, Some(path)) = (complete, table) {
            // Rewrite in point order, atomically.
            let mut text = Vec::new();
            text.extend_from_slice(&record_bytes(&self.header()));
            for r in &rows {
                text.extend_from_slice(&record_bytes(&self.record(r)));
            }
            crate::io::write_atomic(path, &text)?;
        }
        Ok(Table {
            rows,
            resumed,
            complete,
        })
    }
}
