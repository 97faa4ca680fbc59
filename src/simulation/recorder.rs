//! The log of a run as it is made: held in memory, streamed to a CSV file (memory flat however
//! long the run), or not kept at all (a sweep's summary-only runs); with the summary
//! accumulated row by row, and the budgets checked before anything is allocated.

use super::config::RunConfig;
use super::failure::RunFailure;
use super::summary::{RunInfo, Summary, SummaryAccumulator};
use crate::log::{Log, RowSink, Schema};
use crate::plant::Plant;

/// The outcome of a run: the log so far, its schema, and the metrics (with why it stopped
/// early, if it did).
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The log (its columns only, when it was streamed to `log_file`).
    pub log: Log,
    /// The file the log was streamed to, if it was.
    pub log_file: Option<std::path::PathBuf>,
    /// What each column of the log is.
    pub schema: Schema,
    /// The metrics.
    pub summary: Summary,
    /// The robot as the run loaded it (written beside the log as `robot.urdf`, `robot.json`).
    pub provenance: Option<std::sync::Arc<crate::description::Provenance>>,
    /// The ground the run drove on (its heightfield written beside the log as
    /// `heightfield.csv`).
    pub terrain: Option<std::sync::Arc<crate::terrain::Terrain>>,
}

/// What a run's summary records of its setting: the scenario, the plant and its timing.
pub(super) fn run_info(
    config: &RunConfig,
    plant: &dyn Plant,
    tracking: crate::log::Tracking,
) -> RunInfo {
    RunInfo {
        scenario: config.name.clone(),
        scenario_file: config.scenario_file.clone(),
        plant_settings: config.plant_settings.clone(),
        actuators: config.actuators.clone(),
        sensors: config.sensors.clone(),
        terrain: config.terrain.clone(),
        robot: config.robot.clone(),
        plant: plant.name().to_string(),
        plant_label: config.plant_label.clone(),
        control_period: config.timing.control_period(),
        plant_step: config.timing.plant_step(),
        tracking,
        manifest: config.manifest.clone(),
    }
}

/// What a run keeps of its control steps.
pub(super) struct Recorder<'a> {
    config: &'a RunConfig,
    /// Control steps after the first: the run covers `steps + 1` rows at most.
    pub(super) steps: usize,
    /// Log every this many control steps (the last one always).
    every: usize,
    expected_rows: usize,
    rows_made: usize,
    log: Log,
    schema: Schema,
    info: RunInfo,
    /// The summary, accumulated as rows are made: bit-identical to summarising the written
    /// log (its numbers round-trip exactly), so a complete run never reads its log back.
    online: SummaryAccumulator,
    stream: Option<LogStream>,
    /// The Parquet log written beside the CSV, if the scenario asks for it.
    parquet: Option<crate::log::parquet::ParquetLogWriter>,
    row: RowSink,
}

impl<'a> Recorder<'a> {
    /// The recorder of a run of `config` on `plant`, or the outcome of a run that cannot start
    /// (a plant at another step than the timing's, over a budget, a log that cannot be
    /// created).
    pub(super) fn open(
        config: &'a RunConfig,
        plant: &dyn Plant,
        schema: Schema,
        info: RunInfo,
    ) -> Result<Self, Box<RunOutcome>> {
        let log = Log::for_schema(&schema);
        let refuse = |log: Log, schema: Schema, reason: RunFailure| {
            Box::new(failed_before_start(log, schema, config, plant, reason))
        };
        if !config.timing.matches_plant_step(plant.step_size()) {
            let mismatch = RunFailure::TimingMismatch {
                t: 0.0,
                plant_step: plant.step_size(),
                timing_step: config.timing.plant_step(),
            };
            return Err(refuse(log, schema, mismatch));
        }
        let period = config.timing.control_period();
        // Bounded before anything is allocated or counted: O(1) whatever the duration.
        let Some(steps) = crate::safety::budget::control_steps(config.duration, period) else {
            let limit = crate::safety::budget::OverBudget {
                what: format!(
                    "a run of {} s at a control period of {period} s",
                    config.duration
                ),
                amount: format!("{:.3e} control steps", config.duration / period),
                limit: format!("{:.0e}", crate::safety::budget::MAX_CONTROL_STEPS as f64),
                remedy: "shorten the duration or lengthen the control period (docs/cli.md, Limits)"
                    .into(),
            };
            return Err(refuse(log, schema, RunFailure::over_budget(limit)));
        };
        let steps = steps as usize;
        let every = if config.summary_only {
            1
        } else {
            config.log_every.max(1)
        };
        let expected_rows = crate::safety::budget::logged_rows(steps as u64, every as u64) as usize;
        if !config.summary_only {
            if let Err(limit) = log_within_budget(config, expected_rows as u64, log.columns.len()) {
                return Err(refuse(log, schema, RunFailure::over_budget(limit)));
            }
        }
        let online = SummaryAccumulator::new(&schema, &info, expected_rows);
        let mut log = log;
        let stream = match config.stream.as_ref().filter(|_| !config.summary_only) {
            Some(path) => match LogStream::create(path, &log.columns) {
                Ok(s) => Some(s),
                Err(e) => return Err(refuse(log, schema, e)),
            },
            None => {
                if !config.summary_only {
                    log.rows.reserve(expected_rows);
                }
                None
            }
        };
        let parquet = match config
            .parquet_stream
            .as_ref()
            .filter(|_| !config.summary_only)
        {
            Some(path) => match crate::log::parquet::ParquetLogWriter::create(path, &schema) {
                Ok(w) => Some(w),
                Err(e) => return Err(refuse(log, schema, io_failure(path, 0.0, &e))),
            },
            None => None,
        };
        if let Some(o) = &config.observer {
            o.with(|o| o.start(&info.plant, &log.columns));
        }
        let row = RowSink::for_schema(&schema);
        Ok(Self {
            parquet,
            config,
            steps,
            every,
            expected_rows,
            rows_made: 0,
            log,
            schema,
            info,
            online,
            stream,
            row,
        })
    }

    /// The row of this control step, emptied, for the signals to be written into.
    pub(super) fn start_row(&mut self) -> &mut RowSink {
        self.row.start_row();
        &mut self.row
    }

    /// Keeps the row of control step `k` (at time `t`) if it is logged: into the summary and
    /// the log (in memory or streamed).
    pub(super) fn keep_row(&mut self, k: usize, t: f64) -> Result<(), RunFailure> {
        if !(k % self.every == 0 || k == self.steps) {
            return Ok(());
        }
        let row = self.row.values();
        self.online.push(row);
        self.rows_made += 1;
        if let Some(o) = &self.config.observer {
            o.with(|o| o.row(row));
        }
        if let Some(p) = &mut self.parquet {
            p.write_row(row).map_err(|e| io_failure(p.path(), t, &e))?;
        }
        match &mut self.stream {
            Some(s) => s.write(row).map_err(|e| s.failure(t, &e)),
            None if self.config.summary_only => Ok(()),
            None => {
                self.log.rows.push(row.to_vec());
                Ok(())
            }
        }
    }

    /// The run's outcome: its log, its summary (from the rows accumulated, or from the log of
    /// a run that stopped early), why it stopped, what broke the plant's model and the task's
    /// delay. `t` is the last sensed time.
    pub(super) fn finish(
        self,
        failure: Option<RunFailure>,
        model_violations: Vec<RunFailure>,
        task_delay: f64,
        t: f64,
    ) -> RunOutcome {
        let mut failure = failure;
        if let Some(p) = self.parquet {
            let path = p.path().to_path_buf();
            if let Err(e) = p.finish() {
                failure.get_or_insert(io_failure(&path, t, &e));
            }
        }
        let complete = self.rows_made == self.expected_rows;
        let (log, schema, info) = (self.log, self.schema, self.info);
        let (mut summary, log_file) = match self.stream {
            // A summary-only run that stopped early keeps the quarters of the planned run.
            None if self.config.summary_only || complete => (self.online.finish(), None),
            None => (Summary::from_log(&log, &schema, &info), None),
            Some(s) => match s.finish(&schema, &info, complete.then_some(self.online), t) {
                Ok((summary, path)) => (summary, Some(path)),
                Err(e) => {
                    failure.get_or_insert(e);
                    (Summary::from_log(&log, &schema, &info), None)
                }
            },
        };
        summary.failure = failure;
        summary.model_violations = model_violations;
        summary.task_delay = (task_delay > 0.0).then_some(task_delay);
        RunOutcome {
            log,
            log_file,
            schema,
            summary,
            provenance: self.config.provenance.clone(),
            terrain: self.config.monitor.terrain.clone(),
        }
    }
}

/// The failure of writing the log file `path` at time `t`.
fn io_failure(path: &std::path::Path, t: f64, error: &dyn std::fmt::Display) -> RunFailure {
    RunFailure::Io {
        t,
        path: path.display().to_string(),
        error: error.to_string(),
    }
}

/// The outcome of a run that could not start.
fn failed_before_start(
    log: Log,
    schema: Schema,
    config: &RunConfig,
    plant: &dyn Plant,
    reason: RunFailure,
) -> RunOutcome {
    let info = run_info(config, plant, crate::log::Tracking::default());
    let mut summary = Summary::from_log(&log, &schema, &info);
    summary.failure = Some(reason);
    RunOutcome {
        log,
        log_file: None,
        schema,
        summary,
        provenance: config.provenance.clone(),
        terrain: config.monitor.terrain.clone(),
    }
}

/// Whether a log of `rows` rows of `columns` numbers fits the stated budget
/// ([`crate::safety::budget::LOG_BUDGET_BYTES`], unless the run allows a large log) and, when
/// it is streamed to a file, the free space there. Estimated from the most bytes a number takes,
/// so a log that passes never outgrows the estimate.
fn log_within_budget(
    config: &RunConfig,
    rows: u64,
    columns: usize,
) -> Result<(), crate::safety::budget::OverBudget> {
    use crate::safety::budget::{available_space, human_bytes, log_bytes, LOG_BUDGET_BYTES};
    let bytes = log_bytes(rows, columns);
    let what = format!(
        "the log of '{}' ({rows} rows of {columns} numbers)",
        config.name
    );
    if bytes > LOG_BUDGET_BYTES && !config.allow_large {
        return Err(crate::safety::budget::OverBudget {
            what,
            amount: format!("{} at most", human_bytes(bytes)),
            limit: human_bytes(LOG_BUDGET_BYTES),
            remedy: "give --allow-large (allow_large=True in Python) to run it anyway, or set \
                     [simulation] log_period to log fewer rows, or shorten the duration"
                .into(),
        });
    }
    if let Some(free) = config.stream.as_deref().and_then(available_space) {
        if bytes > free && !config.allow_large {
            return Err(crate::safety::budget::OverBudget {
                what,
                amount: format!("{} at most", human_bytes(bytes)),
                limit: format!("the {} free where it is written", human_bytes(free)),
                remedy: "free some space, write elsewhere (--out), or set [simulation] \
                         log_period to log fewer rows; --allow-large runs it anyway"
                    .into(),
            });
        }
    }
    Ok(())
}

/// A log written to CSV as it is made, in the same shortest round-trip form as
/// [`Log::write_csv`] (so the file is the same either way). Numbers need no CSV quoting, so rows
/// are formatted straight into a reused buffer ([`crate::log::push_row`]): no allocation per value.
struct LogStream {
    path: std::path::PathBuf,
    writer: std::io::BufWriter<std::fs::File>,
    line: Vec<u8>,
    rows: usize,
}

impl LogStream {
    fn create(path: &std::path::Path, columns: &[String]) -> Result<Self, RunFailure> {
        let at = |e: &dyn std::fmt::Display| RunFailure::Io {
            t: 0.0,
            path: path.display().to_string(),
            error: e.to_string(),
        };
        let file = crate::log::create_file(path).map_err(|e| at(&e))?;
        let mut writer = std::io::BufWriter::with_capacity(1 << 16, file);
        // The header through the CSV writer, which quotes names that need it.
        let mut header = csv::Writer::from_writer(Vec::new());
        header.write_record(columns).map_err(|e| at(&e))?;
        let header = header.into_inner().map_err(|e| at(&e))?;
        std::io::Write::write_all(&mut writer, &header).map_err(|e| at(&e))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            line: Vec::with_capacity(1024),
            rows: 0,
        })
    }

    fn write(&mut self, row: &[f64]) -> Result<(), std::io::Error> {
        use std::io::Write;
        self.rows += 1;
        crate::log::push_row(&mut self.line, row);
        self.writer.write_all(&self.line)
    }

    /// The failure of writing this log at time `t`.
    fn failure(&self, t: f64, error: &dyn std::fmt::Display) -> RunFailure {
        RunFailure::Io {
            t,
            path: self.path.display().to_string(),
            error: error.to_string(),
        }
    }

    /// Flushes the file and summarises it: with the online summary of a complete run as it
    /// is, else (a run that stopped early, whose quarters differ from the planned run's) by
    /// reading it back row by row (its rows are plain comma-separated numbers, as written above).
    fn finish(
        mut self,
        schema: &Schema,
        info: &RunInfo,
        online: Option<SummaryAccumulator>,
        t: f64,
    ) -> Result<(Summary, std::path::PathBuf), RunFailure> {
        use std::io::{BufRead, Write};
        let path = self.path.display().to_string();
        let at = |e: &dyn std::fmt::Display| RunFailure::Io {
            t,
            path: path.clone(),
            error: e.to_string(),
        };
        self.writer.flush().map_err(|e| at(&e))?;
        drop(self.writer);
        if let Some(online) = online {
            return Ok((online.finish(), self.path));
        }
        let mut acc = SummaryAccumulator::new(schema, info, self.rows);
        let file = std::fs::File::open(&self.path).map_err(|e| at(&e))?;
        let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
        let mut line = String::new();
        reader.read_line(&mut line).map_err(|e| at(&e))?; // the header
        let mut row = Vec::with_capacity(schema.signals.len());
        loop {
            line.clear();
            if reader.read_line(&mut line).map_err(|e| at(&e))? == 0 {
                break;
            }
            row.clear();
            for field in line.trim_end().split(',') {
                row.push(field.parse::<f64>().map_err(|e| at(&e))?);
            }
            acc.push(&row);
        }
        Ok((acc.finish(), self.path))
    }
}
