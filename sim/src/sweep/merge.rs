//! `stride merge`: the shards of one sweep back into the report a single run
//! gives, refusing parts of other experiments (naming the option that differs)
//! and outcomes that cannot belong to the sweep.

use super::{summarize, SweepReport};
use serde_json::Value;
use thiserror::Error;

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No parts given.
    #[error("nothing to merge")]
    Empty,
    /// Parts of different experiments.
    #[error(
        "part {part} is from a different experiment: {field}{} is {this} there but {first} in part 0",
        option_of(field).map(|o| format!(" ({o})")).unwrap_or_default()
    )]
    Mismatch {
        /// Index of the offending part.
        part: usize,
        /// The differing field of the report, as a JSON path (`spec.options.recovery`).
        field: String,
        /// Its value in part 0, as JSON.
        first: String,
        /// Its value in the offending part, as JSON.
        this: String,
    },
    /// An outcome's index is not a start of the sweep.
    #[error("part {part}: outcome index {index} is out of range (the sweep has {total} starts)")]
    OutOfRange {
        /// The part.
        part: usize,
        /// The index.
        index: usize,
        /// The sweep's starts.
        total: usize,
    },
    /// A part's own bookkeeping does not hold (edited or truncated output).
    #[error("part {part} is inconsistent: {reason}")]
    Inconsistent {
        /// The part.
        part: usize,
        /// What does not hold.
        reason: String,
    },
    /// Two parts ran the same start.
    #[error("start {index} appears in more than one part")]
    Duplicate {
        /// The start's index.
        index: usize,
    },
    /// Some starts are in no part.
    #[error(
        "{missing} of {total} starts are in no part (first missing: {first}); is a shard missing?"
    )]
    Incomplete {
        /// How many are missing.
        missing: usize,
        /// How many there should be.
        total: usize,
        /// The first missing index.
        first: usize,
    },
}

/// The `stride sweep` option behind a spec field, for the error message.
fn option_of(field: &str) -> Option<&'static str> {
    let leaf = field.strip_prefix("spec.")?;
    Some(match leaf.split('.').next()? {
        "terrain" | "terrain_digest" => "--terrain",
        "goal" => "--goal",
        "model" => "--model",
        "ydot0" => "--ydot0",
        "grid" => "--spacing or --y/--z/--n",
        "noise" => match leaf {
            "noise.wind" => "--wind",
            "noise.ground" => "--ground-noise",
            _ => "--sensor-noise",
        },
        "seed" => "--seed",
        "max_steps" => "--max-steps",
        "goal_tolerance" => "--goal-tolerance",
        "online_range" => "--planner online --range",
        "options" => match leaf.strip_prefix("options.")? {
            "pick_best" => "--pick-best/--depth-weight",
            "disturbance" => "--disturbance",
            "goal_box" => "--goal-box",
            "min_goal_margin" => "--min-goal-margin",
            "body_radius" => "--body-radius",
            "collision_pruning" => "--no-collision-pruning",
            "recovery" => "--recovery",
            "compensation" => "--compensation",
            "frontier" => "--frontier/--online-order/--wall-unsensed",
            "slip_limits" => "--slip-limits",
            "sensor_behind" => "--sensor-behind",
            "keep_behind" => "--keep-behind",
            "predict" => "--no-predict",
            "wind_bound" => "--wind-bound",
            "feel_ground" => "--no-feel-ground",
            _ => return None,
        },
        _ => return None,
    })
}

/// The first leaf (in key order) where `a` and `b` differ: its path and both values.
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let (va, vb) = (
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                );
                first_difference(va, vb, &format!("{path}.{k}"))
            })
        }
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

/// What must agree between parts: the spec and the grid's counts.
fn identity(r: &SweepReport) -> Value {
    serde_json::json!({
        "spec": r.spec,
        "grid_points": r.grid_points,
        "domain_points": r.domain_points,
        "initial_conditions": r.initial_conditions,
        "cell": r.cell,
        "shard_count": r.shard.map(|(_, n)| n),
    })
}

/// Checks part `i` on its own: counts, and that every outcome is a start of this
/// sweep and of this part's shard.
fn check_part(i: usize, p: &SweepReport) -> Result<(), MergeError> {
    let bad = |reason: String| Err(MergeError::Inconsistent { part: i, reason });
    if p.runs != p.outcomes.len() {
        return bad(format!(
            "it says {} runs but holds {} outcomes",
            p.runs,
            p.outcomes.len()
        ));
    }
    for (what, n) in [
        ("starts", p.initial_conditions),
        ("domain points", p.domain_points),
    ] {
        if n > p.grid_points {
            return bad(format!("{n} {what} of a grid of {} points", p.grid_points));
        }
    }
    for o in &p.outcomes {
        if o.index >= p.initial_conditions {
            return Err(MergeError::OutOfRange {
                part: i,
                index: o.index,
                total: p.initial_conditions,
            });
        }
        if let Some((k, n)) = p.shard {
            if n == 0 || o.index % n != k {
                return bad(format!("outcome index {} is not in shard {k}/{n}", o.index));
            }
        }
    }
    Ok(())
}

/// Combines the shards of one sweep into the report a single run gives.
pub fn merge(parts: Vec<SweepReport>) -> Result<SweepReport, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?.clone();
    let id0 = identity(&first);
    let mut all = Vec::new();
    for (i, p) in parts.into_iter().enumerate() {
        if let Some((field, first, this)) = first_difference(&id0, &identity(&p), "") {
            return Err(MergeError::Mismatch {
                part: i,
                field: field.trim_start_matches('.').to_string(),
                first,
                this,
            });
        }
        check_part(i, &p)?;
        all.extend(p.outcomes);
    }
    all.sort_by_key(|o| o.index);
    for w in all.windows(2) {
        if w[0].index == w[1].index {
            return Err(MergeError::Duplicate { index: w[0].index });
        }
    }
    let total = first.initial_conditions;
    if all.len() != total {
        let have: std::collections::BTreeSet<usize> = all.iter().map(|o| o.index).collect();
        let first_missing = (0..total).find(|i| !have.contains(i)).unwrap_or(total);
        return Err(MergeError::Incomplete {
            missing: total.saturating_sub(all.len()),
            total,
            first: first_missing,
        });
    }
    Ok(summarize(
        first.spec,
        None,
        (first.grid_points, first.domain_points),
        first.cell,
        total,
        all,
    ))
}
