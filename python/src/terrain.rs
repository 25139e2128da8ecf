//! `stride.Terrain` and `stride.course`.

use crate::arrays;
use crate::errors::OrInvalid;
use numpy::PyArray2;
use pyo3::prelude::*;
use stride_core::terrain::generate::CourseSpec;
use stride_core::terrain::{Region, Terrain};

/// A terrain: flat regions `(from, to, height)` in metres, sorted, with holes
/// between them. Build one from regions, `Terrain.load(name_or_path)` or
/// `stride.course(...)`.
#[pyclass(module = "stride", name = "Terrain", frozen)]
pub struct PyTerrain {
    pub terrain: Terrain,
    /// How it was made: the name or path loaded, or a description; the `terrain`
    /// of a sweep's spec.
    pub label: String,
}

#[pymethods]
impl PyTerrain {
    /// A terrain from its flat regions.
    ///
    /// Args:
    ///     regions: a sequence of `(from, to, height)` (m): sorted, non-overlapping,
    ///         from < to; gaps between regions are holes. Touching regions of equal
    ///         height are joined.
    ///     name: an optional name (shown in reprs and sweep specs).
    ///
    /// Raises:
    ///     InvalidInput (a ValueError): regions that overlap, are out of order, not
    ///         finite or beyond the terrain's limits; the message says which.
    #[new]
    #[pyo3(signature = (regions, *, name = None))]
    fn new(regions: Vec<(f64, f64, f64)>, name: Option<String>) -> PyResult<Self> {
        let regions = regions
            .into_iter()
            .map(|(from, to, height)| Region { from, to, height })
            .collect();
        let terrain = Terrain::new(regions)
            .or_invalid()?
            .with_meta(name.clone(), None);
        Ok(PyTerrain {
            label: name.unwrap_or_else(|| "<regions>".into()),
            terrain,
        })
    }

    /// Terrain.load(name_or_path)
    ///
    /// A built-in course (`flat-10m`, `rough-10m`, `well-14m`, `risers-12m`,
    /// `deadend-40m`) or a terrain JSON file, as `stride --terrain` takes.
    ///
    /// Raises:
    ///     InvalidInput: an unknown name, a file that cannot be read or parsed.
    #[staticmethod]
    fn load(name_or_path: &str) -> PyResult<Self> {
        Ok(PyTerrain {
            terrain: Terrain::load(name_or_path).or_invalid()?,
            label: name_or_path.to_string(),
        })
    }

    /// The regions as an `(n, 3)` float64 array of `[from, to, height]`, m.
    #[getter]
    fn regions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<[f64; 3]> = self
            .terrain
            .regions()
            .iter()
            .map(|r| [r.from, r.to, r.height])
            .collect();
        arrays::rows(py, &r)
    }

    /// `(start, end)` of the terrain, m.
    #[getter]
    fn span(&self) -> (f64, f64) {
        self.terrain.span()
    }

    /// The terrain's name, or how it was made.
    #[getter]
    fn name(&self) -> String {
        self.label.clone()
    }

    /// The ground height at `y` (m), or None over a hole or off the terrain.
    fn height_at(&self, y: f64) -> Option<f64> {
        self.terrain.height_at(y)
    }

    /// The default goal apex `(y, z, ydot)`: at rest 1.3 m above the last ground,
    /// 1 m before the terrain's end (the CLI's default `--goal`).
    fn default_goal(&self) -> (f64, f64, f64) {
        let g = stride_sim::experiment::default_goal(&self.terrain);
        (g.y, g.z, g.ydot)
    }

    /// The terrain as JSON, the format `Terrain.load` reads.
    fn to_json(&self) -> String {
        self.terrain.to_json_string()
    }

    fn __len__(&self) -> usize {
        self.terrain.regions().len()
    }

    fn __repr__(&self) -> String {
        let (a, b) = self.terrain.span();
        format!(
            "Terrain({:?}: {} regions over [{a}, {b}] m)",
            self.label,
            self.terrain.regions().len()
        )
    }
}

/// A seeded rough course (platforms, steps, gaps), as `stride course`.
///
/// Args:
///     length: its length, m (at least 5).
///     seed: the same seed gives the same course.
///     difficulty: in [0, 1]: shorter platforms, taller steps, more and wider gaps
///         (rough-10m is about 0.6).
///
/// Returns:
///     Terrain; its `default_goal()` is the course's goal.
///
/// Raises:
///     InvalidInput: a length or difficulty out of range.
#[pyfunction]
#[pyo3(signature = (length = 100.0, seed = 1, difficulty = 0.5))]
pub fn course(length: f64, seed: u64, difficulty: f64) -> PyResult<PyTerrain> {
    let c = CourseSpec {
        length,
        seed,
        difficulty,
    }
    .generate()
    .or_invalid()?;
    Ok(PyTerrain {
        terrain: c.terrain,
        label: format!("course(length={length}, seed={seed}, difficulty={difficulty})"),
    })
}

/// A terrain argument: a `Terrain`, or a built-in name or file path.
#[derive(FromPyObject)]
pub enum TerrainArg<'py> {
    /// A `Terrain` object.
    Object(PyRef<'py, PyTerrain>),
    /// A name or path for `Terrain.load`.
    Name(String),
}

impl TerrainArg<'_> {
    /// The terrain and its label.
    pub fn resolve(&self) -> PyResult<(Terrain, String)> {
        match self {
            TerrainArg::Object(t) => Ok((t.terrain.clone(), t.label.clone())),
            TerrainArg::Name(n) => Ok((Terrain::load(n).or_invalid()?, n.clone())),
        }
    }
}
