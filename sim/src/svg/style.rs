//! The figures' look: the page layout (pixels), the colours, and the blue ramp
//! of steps to the goal.

/// Page width (px) the plot is fitted to.
pub(super) const WIDTH: f64 = 1200.0;
pub(super) const LEFT: f64 = 66.0;
pub(super) const RIGHT: f64 = 24.0;
pub(super) const TOP: f64 = 64.0;
/// Below the plot: tick labels and axis title, before the legend rows.
pub(super) const BELOW_PLOT: f64 = 52.0;
pub(super) const LEGEND_ROW: f64 = 22.0;
pub(super) const MIN_PLOT_H: f64 = 100.0;
pub(super) const MAX_PLOT_H: f64 = 760.0;
pub(super) const FONT: &str = "Helvetica, Arial, sans-serif";
/// Rough advance of a 12 px sans-serif character, for laying out the legend.
pub(super) const CHAR_W: f64 = 6.6;

pub(super) const INK: &str = "#222222";
pub(super) const GRID: &str = "#e8e8e8";
pub(super) const GROUND_FILL: &str = "#d0d0d0";
pub(super) const GROUND_SIDE: &str = "#a8a8a8";
pub(super) const GROUND_TOP: &str = "#4a4a4a";
pub(super) const PATH: &str = "#1f5fbf";
pub(super) const LEG: &str = "#5a5a5a";
pub(super) const FOOT: &str = "#e07b00";
pub(super) const FAIL: &str = "#d62728";
pub(super) const DOMAIN: &str = "#8b0000";
pub(super) const GOAL_FILL: &str = "#7ccf7c";
pub(super) const GOAL_EDGE: &str = "#2e8b57";
pub(super) const CLIP_ID: &str = "stride-plot";
pub(super) const RAMP_ID: &str = "stride-steps";
/// Light to dark blue (ColorBrewer "Blues"), for steps to the goal.
pub(super) const RAMP: [[u8; 3]; 5] = [
    [0xde, 0xeb, 0xf7],
    [0x9e, 0xca, 0xe1],
    [0x42, 0x92, 0xc6],
    [0x08, 0x51, 0x9c],
    [0x08, 0x30, 0x6b],
];
/// Light reds, one per failure kind (cycled).
pub(super) const FAIL_SHADES: [&str; 6] = [
    "#f4a3a3", "#f9c9a9", "#e890b8", "#fbd5d5", "#f08c6e", "#d8a1a1",
];
/// Distinct step counts up to this many get one legend swatch each; more get a bar.
pub(super) const MAX_STEP_SWATCHES: usize = 12;

/// Blue ramp colour at `t` in `[0, 1]`.
pub(super) fn ramp(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = t * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let u = x - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    let c = |k: usize| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * u).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(0), c(1), c(2))
}
