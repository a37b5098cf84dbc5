//! The recordings side of the `adaptive_los` binary: `simulate --mcap FILE`
//! (the run as a rosbag2 MCAP file) and `plot BAG --out DIR` (a recording's
//! figure page). The work is `adaptive_los_bag`'s; this is the thin shell:
//! files, printing, and errors on one line.

use std::path::{Path, PathBuf};

use adaptive_los::shell::one_line;
use adaptive_los_bag::{
    figure_data, figure_notes, figure_title, read_recording, summary_line, BagError, McapRecorder,
};
use adaptive_los_offline::{Sample, Scenario};
use adaptive_los_report::plot;
use anyhow::{anyhow, Context, Result};

/// Draw the figure page of a rosbag2 / MCAP recording of the nodes.
///
/// The recording is what `ros2 bag record` writes (MCAP storage: a folder
/// with metadata.yaml, or one .mcap file) or a file of `simulate --mcap`;
/// the page is the one `simulate` draws, figures.png and figures.svg
/// (docs/BAGS.md). Observer internals a recording cannot have are left
/// empty.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The recording: a rosbag2 folder or an .mcap file.
    pub bag: PathBuf,
    /// Output folder for figures.png and figures.svg.
    #[arg(long)]
    pub out: PathBuf,
}

/// A bag error as one line, with no cause chain below it (the message
/// already says everything, file first).
fn on_one_line(e: &BagError) -> anyhow::Error {
    anyhow!("{}", one_line(e))
}

/// `simulate --mcap`: the recording being written, if asked for. The first
/// write error is kept and reported at the end (the run's callback cannot
/// return one).
pub struct McapOut {
    recorder: Option<(PathBuf, McapRecorder)>,
    error: Option<BagError>,
}

impl McapOut {
    /// Starts the recording at `path` (none without one).
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create(path: Option<&Path>, scenario: &Scenario) -> Result<Self> {
        let recorder = match path {
            Some(p) => Some((
                p.to_path_buf(),
                McapRecorder::create(p, scenario).map_err(|e| on_one_line(&e))?,
            )),
            None => None,
        };
        Ok(Self {
            recorder,
            error: None,
        })
    }

    /// Records one step.
    pub fn write(&mut self, s: &Sample) {
        if let (Some((_, r)), None) = (&mut self.recorder, &self.error) {
            self.error = r.write(s).err();
        }
    }

    /// Closes the file and says what it holds.
    ///
    /// # Errors
    /// A write failed, or closing does.
    pub fn finish(self) -> Result<()> {
        let Some((path, recorder)) = self.recorder else {
            return Ok(());
        };
        if let Some(e) = self.error {
            return Err(on_one_line(&e));
        }
        let s = recorder.finish().map_err(|e| on_one_line(&e))?;
        println!(
            "wrote {} ({} messages on {} topics, {:.1} s; open it in Foxglove with msg_config/foxglove/adaptive_los.json)",
            path.display(),
            s.messages,
            s.topics,
            s.end_s
        );
        Ok(())
    }
}

/// `plot BAG --out DIR`: reads the recording, says what it found (warnings
/// for what it could not use), draws `figures.png` and `figures.svg`.
///
/// # Errors
/// The recording cannot be read or has nothing to plot, or the figures
/// cannot be written; all on one line.
pub fn plot(bag: &Path, out: &Path) -> Result<()> {
    let rec = read_recording(bag).map_err(|e| on_one_line(&e))?;
    println!("{}", summary_line(&rec));
    for w in &rec.warnings {
        eprintln!("warning: {w}");
    }
    let data = figure_data(&rec).map_err(|e| on_one_line(&e))?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let png = out.join("figures.png");
    let drawing = plot::write_figures(
        &png,
        &out.join("figures.svg"),
        &data,
        &figure_title(&rec),
        &figure_notes(&rec, &data),
    )
    .map_err(|e| anyhow!("{}", one_line(&e)))?;
    for c in &drawing.clipped {
        eprintln!("warning: {}: {c}", png.display());
    }
    println!("wrote {}", out.display());
    Ok(())
}
