//! # stride-core
//!
//! The mathematics of reactive footstep planning and control for a planar
//! spring–mass runner, after Arslan & Saranli, *Reactive Planning and Control of
//! Planar Spring–Mass Running on Rough Terrain*, IEEE T-RO 2012 ("the paper").
//! Equation numbers in these docs are the paper's. Pure mathematics: no I/O beyond
//! parsing terrain files, no threads.
//!
//! ## Where things are
//!
//! | paper | module |
//! |---|---|
//! | terrain, segment cover, `d_e` of (34) | [`terrain`] |
//! | BHop flight/stance/return map (17)–(24), deadbeat (25)–(29) | [`model::bhop`] |
//! | templates (4), the twenty of (33) | [`template`] |
//! | domain (5)/(41), feasible goal (6)/App. B | [`region`] |
//! | situated (8) and instantiated (9)(31) policies | [`policy`] |
//! | choice of intermediate goals (31) | [`instantiate`] |
//! | height steps at which a template pair can meet (31) | [`step_bands`] |
//! | safety measure (34) | [`safety`] |
//! | prepares graph, Def. 1 and Def. 2 | [`prepares`] |
//! | goal policies of Fig. 7 with a success box | [`goal_set`] |
//! | deployment, Fig. 7 | [`deploy`] |
//! | robust coverage of a goal's δ-box (the robust `pickbest`) | [`robust`] |
//! | stride controller, Fig. 8 | [`control`] |
//! | the whole static pipeline | [`plan`] |
//! | ballistic flight over real terrain | [`flight`] |
//! | the bounding-box index (Section V-A's locality) | [`index`] |
//! | body–ground and leg–ground collision (parry2d) | [`collision`] |
//!
//! ## Example
//!
//! Plan on the built-in rough course and take one stride towards the goal:
//!
//! ```
//! use stride_core::control::StrideController;
//! use stride_core::model::{bhop, Apex};
//! use stride_core::plan::{Plan, PlanConfig};
//! use stride_core::terrain::Terrain;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let terrain = Terrain::load("rough-10m")?;
//! let plan = Plan::build(PlanConfig::default(), terrain, Apex::new(9.5, 1.3, 0.0))?;
//! let controller = StrideController::new(&plan);
//!
//! let start = Apex::new(0.3, 1.5, 0.5);
//! let choice = controller.select(start).expect("the start lies in the deployed domain");
//! let u = bhop::deadbeat(&plan.config.policy.params, start, choice.goal, choice.segment.height())?;
//! let next = bhop::apex_return_map(&plan.config.policy.params, start, u, choice.segment.height())?;
//! assert!(next.max_abs_diff(choice.goal) < 1e-9);
//! # Ok(())
//! # }
//! ```

pub mod collision;
pub mod control;
pub mod deploy;
pub mod descent;
pub mod flight;
pub mod goal_set;
pub mod index;
pub mod instantiate;
pub mod list_source;
pub mod model;
pub mod plan;
mod plan_limits;
pub mod policy;
pub mod prepares;
pub mod region;
pub mod robust;
pub mod safety;
pub mod step_bands;
pub mod template;
pub mod terrain;
