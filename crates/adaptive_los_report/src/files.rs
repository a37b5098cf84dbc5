//! Writers for the simulator's files (`trajectory.csv`, `summary.json`,
//! `comparison.csv`, the Monte Carlo `runs.csv` and `summary.json`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::tables::{
    csv_row, csv_rows, sideslip_row, COMPARISON_HEADER, RUNS_HEADER, SIDESLIP_HEADER,
};
use adaptive_los_offline::{Sample, Summary};
use adaptive_los_studies::compare::LawStats;
use adaptive_los_studies::montecarlo::{McRun, McSummary};
use adaptive_los_studies::sideslip::SideslipRun;

/// Header of `trajectory.csv`; scripts depend on these names. SI units,
/// radians. The observer and current columns (`xe_hat` to
/// `current_direction_hat`) are empty for a law without a current estimate.
pub const TRAJECTORY_HEADER: &str = "t,north,east,psi,ur,vr,xe,ye,xe_hat,ye_hat,theta_x_hat,theta_y_hat,current_speed_hat,current_direction_hat,psi_d,u_rd";

/// Failures writing output files.
#[derive(Debug, Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The summary could not be serialised.
    #[error("cannot encode summary: {0}")]
    Json(#[from] serde_json::Error),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Streams samples into `trajectory.csv` (SI units, radians).
pub struct TrajectoryWriter {
    out: BufWriter<File>,
    path: PathBuf,
}

impl TrajectoryWriter {
    /// Creates the file and writes the header.
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(io_err(path))?;
        let mut out = BufWriter::new(file);
        writeln!(out, "{TRAJECTORY_HEADER}").map_err(io_err(path))?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
        })
    }

    /// Appends one row.
    ///
    /// # Errors
    /// A write fails.
    pub fn write(&mut self, s: &Sample) -> Result<(), OutputError> {
        let v = &s.vessel;
        let o = &s.out;
        // Observer and current columns stay empty for a law without them.
        let (obs, cur) = match o.adaptive() {
            Some(d) => (
                Some([
                    d.observer.xe_hat_m,
                    d.observer.ye_hat_m,
                    d.observer.theta_x_hat_m_s,
                    d.observer.theta_y_hat_m_s,
                ]),
                Some([d.current.speed_m_s, d.current.direction_rad]),
            ),
            None => (None, None),
        };
        let row: [Option<f64>; 16] = [
            Some(s.t_s),
            Some(v.position_ned.x),
            Some(v.position_ned.y),
            Some(v.heading_rad),
            Some(v.ur_m_s),
            Some(v.vr_m_s),
            Some(o.errors.xe_m),
            Some(o.errors.ye_m),
            obs.map(|x| x[0]),
            obs.map(|x| x[1]),
            obs.map(|x| x[2]),
            obs.map(|x| x[3]),
            cur.map(|x| x[0]),
            cur.map(|x| x[1]),
            Some(o.psi_d_rad),
            Some(o.u_rd_m_s),
        ];
        for (i, x) in row.into_iter().enumerate() {
            if i > 0 {
                self.out.write_all(b",").map_err(io_err(&self.path))?;
            }
            if let Some(x) = x {
                write!(self.out, "{x}").map_err(io_err(&self.path))?;
            }
        }
        self.out.write_all(b"\n").map_err(io_err(&self.path))
    }

    /// Flushes the file.
    ///
    /// # Errors
    /// The flush fails.
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(io_err(&self.path))
    }
}

/// Writes `summary.json`, pretty-printed.
///
/// # Errors
/// The file cannot be written.
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(summary)?;
    std::fs::write(path, text + "\n").map_err(io_err(path))
}

/// Writes `comparison.csv` ([`COMPARISON_HEADER`], one row per law).
///
/// # Errors
/// The file cannot be written.
pub fn write_comparison(path: &Path, stats: &[LawStats]) -> Result<(), OutputError> {
    let mut text = String::from(COMPARISON_HEADER);
    text.push('\n');
    for row in csv_rows(stats) {
        text.push_str(&row.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(io_err(path))
}

/// Writes `sideslip.csv` ([`SIDESLIP_HEADER`], the paper's law first).
///
/// # Errors
/// The file cannot be written.
pub fn write_sideslip(path: &Path, runs: &[SideslipRun]) -> Result<(), OutputError> {
    let mut text = String::from(SIDESLIP_HEADER);
    text.push('\n');
    for r in runs {
        text.push_str(&sideslip_row(&r.stats).join(","));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(io_err(path))
}

/// Writes the Monte Carlo `runs.csv` ([`RUNS_HEADER`], one row per run in
/// index order).
///
/// # Errors
/// The file cannot be written.
pub fn write_mc_runs(path: &Path, runs: &[McRun]) -> Result<(), OutputError> {
    let file = File::create(path).map_err(io_err(path))?;
    let mut out = BufWriter::new(file);
    writeln!(out, "{RUNS_HEADER}").map_err(io_err(path))?;
    for r in runs {
        let mut row = csv_row(r);
        // The error text is the only free-form cell: keep it CSV-safe.
        if let Some(e) = row.last_mut() {
            *e = e.replace([',', '\n', '"'], " ");
        }
        writeln!(out, "{}", row.join(",")).map_err(io_err(path))?;
    }
    out.flush().map_err(io_err(path))
}

/// Writes the Monte Carlo `summary.json`, pretty-printed.
///
/// # Errors
/// The file cannot be written.
pub fn write_mc_summary(path: &Path, summary: &McSummary) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(summary)?;
    std::fs::write(path, text + "\n").map_err(io_err(path))
}
