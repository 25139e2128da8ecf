//! `stride course`: generate a long course, rough or made of hazards.

use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use stride_core::terrain::generate::{Course, CourseSpec};
use stride_core::terrain::hazards::{HazardSpec, MAX_LENGTH};

use super::bounds::{unit, within};

/// `--length`: in `[5, MAX_LENGTH]`, the hazard generator's limit for both
/// generators (the rough one writes about a region per metre, so 1e6 m is a
/// terrain file of tens of MB).
fn length(s: &str) -> Result<f64, String> {
    within(s, 5.0, MAX_LENGTH)
}

/// Which generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CourseKind {
    /// Platforms joined by steps and gaps, all scaled by `--difficulty`.
    Rough,
    /// The shapes that walk a short-sighted planner into dead ends: narrow
    /// platforms beside risers, fast approaches, steps and gaps (no difficulty).
    Hazards,
}

/// Arguments of `stride course`.
#[derive(Debug, Args)]
pub struct CourseCmd {
    /// Which generator.
    #[arg(long, value_enum, default_value = "rough")]
    kind: CourseKind,
    /// Length, m, in [5, 1e6].
    #[arg(long, allow_hyphen_values = true, value_parser = length, default_value = "100")]
    length: f64,
    /// Seed: the same seed gives the same course.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// With `--kind rough`: difficulty in [0, 1], default 0.5: shorter platforms,
    /// taller steps, more and wider gaps (rough-10m is about 0.6). Refused with
    /// `--kind hazards`.
    #[arg(long, allow_hyphen_values = true, value_parser = unit)]
    difficulty: Option<f64>,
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
    /// The course the arguments ask for.
    fn course(&self) -> anyhow::Result<Course> {
        Ok(match self.kind {
            CourseKind::Rough => CourseSpec {
                length: self.length,
                seed: self.seed,
                difficulty: self.difficulty.unwrap_or(0.5),
            }
            .generate()?,
            CourseKind::Hazards => {
                if let Some(d) = self.difficulty {
                    anyhow::bail!(
                        "--difficulty {d}: hazard courses have no difficulty; \
                         --difficulty applies only to --kind rough"
                    );
                }
                HazardSpec {
                    length: self.length,
                    seed: self.seed,
                }
                .generate()?
            }
        })
    }

    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let c = self.course()?;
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
