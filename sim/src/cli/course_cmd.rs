//! `stride course`: generate a long rough course.

use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use stride_core::terrain::generate::CourseSpec;

/// Arguments of `stride course`.
#[derive(Debug, Args)]
pub struct CourseCmd {
    /// Length, m (≥ 5).
    #[arg(long, default_value_t = 100.0)]
    length: f64,
    /// Seed: the same seed gives the same course.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Difficulty in [0, 1]: shorter platforms, taller steps, more and wider gaps
    /// (rough-10m is about 0.6).
    #[arg(long, default_value_t = 0.5)]
    difficulty: f64,
    /// Write the terrain JSON here (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Serialize)]
struct CourseOut<'a> {
    out: Option<String>,
    regions: usize,
    span: [f64; 2],
    goal: [f64; 3],
    name: Option<&'a str>,
}

impl CourseCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let c = CourseSpec {
            length: self.length,
            seed: self.seed,
            difficulty: self.difficulty,
        }
        .generate()?;
        let text = c.terrain.to_json_string();
        let (a, b) = c.terrain.span();
        match &self.out {
            Some(path) => std::fs::write(path, &text).map_err(|e| {
                anyhow::anyhow!("cannot write the course to {}: {e}", path.display())
            })?,
            None => {
                outln!("{text}");
                return Ok(());
            }
        }
        if json {
            return super::print_json(&CourseOut {
                out: self.out.as_ref().map(|p| p.display().to_string()),
                regions: c.terrain.regions().len(),
                span: [a, b],
                goal: c.goal.to_array(),
                name: c.terrain.name(),
            });
        }
        outln!(
            "wrote {} ({} regions over [{a}, {b}] m); its default goal is [{}, {}, {}]",
            self.out
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string()),
            c.terrain.regions().len(),
            c.goal.y,
            c.goal.z,
            c.goal.ydot
        );
        Ok(())
    }
}
