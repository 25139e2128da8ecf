//! `stride.Policy` (what the controller of Fig. 8 selects) and the deployed list
//! as a numpy structured array.

use crate::arrays;
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use stride_core::control::Selection;
use stride_core::model::Apex;
use stride_core::policy::SituatedPolicy;

/// The policy the stride controller (Fig. 8) selected for an apex.
#[pyclass(module = "stride", name = "Policy", frozen, get_all)]
#[derive(Clone)]
pub struct PyPolicy {
    /// Stable id of the instantiated policy (slotmap key bits).
    pub id: u64,
    /// Its position in the deployed list (0 first).
    pub rank: u32,
    /// Its goal apex `(y, z, ydot)`, m, m, m/s.
    pub goal: (f64, f64, f64),
    /// The segment its foot lands on: `(center, height)`, m.
    pub segment: (f64, f64),
    /// The segment's index `k` on the global grid (it spans `[k·2l, (k+1)·2l]`).
    pub segment_index: i64,
    /// Index of its template (33).
    pub template: usize,
    /// Whether its goal is the global goal.
    pub is_goal_policy: bool,
}

#[pymethods]
impl PyPolicy {
    fn __repr__(&self) -> String {
        let g = self.goal;
        format!(
            "Policy(id={}, rank={}, goal=({:.3}, {:.3}, {:.3}), segment=({:.3}, {:.3}), template={}{})",
            self.id,
            self.rank,
            g.0,
            g.1,
            g.2,
            self.segment.0,
            self.segment.1,
            self.template,
            if self.is_goal_policy { ", goal policy" } else { "" }
        )
    }
}

impl From<Selection> for PyPolicy {
    fn from(s: Selection) -> Self {
        PyPolicy {
            id: s.policy.to_bits(),
            rank: s.rank,
            goal: (s.goal.y, s.goal.z, s.goal.ydot),
            segment: (s.segment.center(), s.segment.height()),
            segment_index: s.segment.index(),
            template: s.template,
            is_goal_policy: s.is_goal_policy,
        }
    }
}

/// One row of a deployed list.
pub struct Row<'a> {
    pub id: u64,
    pub situated: &'a SituatedPolicy,
    pub goal: Apex,
    pub safety: f64,
    pub is_goal_policy: bool,
    pub cost: Option<f64>,
}

/// The deployed list, in order (the row's rank is its index), as a numpy
/// structured array with fields `id`, `rank`, `template`, `segment_index`,
/// `segment_center`, `segment_height`, `domain_lo`, `domain_hi` (the domain's world
/// bounding box, `(y, z, ydot)`), `goal`, `safety`, `is_goal_policy`, and `cost`
/// (strides to the goal) if `with_cost` (an online planner's list).
pub fn table<'py>(
    py: Python<'py>,
    rows: &[Row<'_>],
    with_cost: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let n = rows.len();
    let col = |f: &dyn Fn(&Row) -> f64| arrays::column(py, rows.iter().map(f).collect()).into_any();
    let b3 = |f: &dyn Fn(&Row) -> [f64; 3]| {
        Array2::from(rows.iter().map(f).collect::<Vec<_>>())
            .into_pyarray(py)
            .into_any()
    };
    let mut fields = vec![
        (
            "id",
            "u8",
            arrays::column(py, rows.iter().map(|r| r.id).collect()).into_any(),
        ),
        (
            "rank",
            "u4",
            arrays::column(py, (0..n as u32).collect()).into_any(),
        ),
        (
            "template",
            "u4",
            arrays::column(
                py,
                rows.iter().map(|r| r.situated.template() as u32).collect(),
            )
            .into_any(),
        ),
        (
            "segment_index",
            "i8",
            arrays::column(
                py,
                rows.iter().map(|r| r.situated.segment().index()).collect(),
            )
            .into_any(),
        ),
        (
            "segment_center",
            "f8",
            col(&|r| r.situated.segment().center()),
        ),
        (
            "segment_height",
            "f8",
            col(&|r| r.situated.segment().height()),
        ),
        (
            "domain_lo",
            "f8",
            b3(&|r| {
                let d = r.situated.domain_box();
                [d.y.lo, d.z.lo, d.ydot.lo]
            }),
        ),
        (
            "domain_hi",
            "f8",
            b3(&|r| {
                let d = r.situated.domain_box();
                [d.y.hi, d.z.hi, d.ydot.hi]
            }),
        ),
        ("goal", "f8", b3(&|r| r.goal.to_array())),
        ("safety", "f8", col(&|r| r.safety)),
        (
            "is_goal_policy",
            "?",
            arrays::column(py, rows.iter().map(|r| r.is_goal_policy).collect()).into_any(),
        ),
    ];
    if with_cost {
        fields.push(("cost", "f8", col(&|r| r.cost.unwrap_or(f64::NAN))));
    }
    arrays::structured(py, n, fields)
}
