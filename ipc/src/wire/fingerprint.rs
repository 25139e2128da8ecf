//! [`config_fingerprint`]: a hash of everything the controller's domain test
//! depends on, so that a list planned with other parameters is refused.

use super::PolicyListHeader;
use stride_core::model::Params;
#[cfg(doc)]
use stride_core::plan::PlanConfig;
use stride_core::plan::PolicyDefinition;
use stride_core::template::Interval;

/// 64-bit FNV-1a, byte-exact and the same in every language.
#[derive(Debug, Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    fn u(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn interval(&mut self, i: Interval) {
        self.f(i.lo);
        self.f(i.hi);
    }
}

/// The fingerprint of what the controller's domain test depends on, the policy
/// definition: the hopper's parameters, the half segment length, every template
/// (ranges and control limits), the SLIP adjustments, and whether (and with
/// which body radius) collision pruning is on. FNV-1a 64 over the little-endian
/// bytes of these numbers, in this order (`docs/IPC.md`). The planner's other
/// settings ([`PlanConfig`]'s weights, orders, margins) do not enter: they
/// choose which policies a list holds, not how a controller tests them.
pub fn config_fingerprint(c: &PolicyDefinition) -> u64 {
    let mut h = Fnv::new();
    h.bytes(b"stride-config-v1");
    params_into(&mut h, &c.params);
    h.f(c.half_length);
    h.u(c.templates.len() as u64);
    for t in &c.templates {
        h.interval(t.energy);
        h.interval(t.velocity);
        h.interval(t.controls.dy);
        h.interval(t.controls.theta);
        h.interval(t.controls.k);
    }
    match &c.slip {
        None => h.u(0),
        Some(s) => {
            h.u(1);
            for v in [
                s.limits.magnitude,
                s.limits.slope_a,
                s.limits.slope_b,
                s.limits.w0,
                s.theta_avg,
                s.ydot_max,
                s.rho0,
            ] {
                h.f(v);
            }
        }
    }
    match &c.collision {
        None => h.u(0),
        Some(cp) => {
            h.u(1);
            h.f(cp.body_radius);
        }
    }
    h.0
}

fn params_into(h: &mut Fnv, p: &Params) {
    h.f(p.mass);
    h.f(p.rho0);
    h.f(p.g);
}

/// [`config_fingerprint`] recomputed from the header's model block alone (the
/// same bytes in the same order), what a reader checks the block against: a
/// header whose block does not hash to its `config_fingerprint` is refused.
/// A `template_count` above the block's capacity hashes the whole block.
pub fn header_fingerprint(h: &PolicyListHeader) -> u64 {
    let mut f = Fnv::new();
    f.bytes(b"stride-config-v1");
    for v in [h.mass, h.rho0, h.g, h.half_length] {
        f.f(v);
    }
    let n = (h.template_count as usize).min(h.templates.len());
    f.u(u64::from(h.template_count));
    for t in &h.templates[..n] {
        for v in t.numbers() {
            f.f(v);
        }
    }
    f.u(u64::from(h.slip_enabled != 0));
    if h.slip_enabled != 0 {
        for v in h.slip {
            f.f(v);
        }
    }
    f.u(u64::from(h.collision_enabled != 0));
    if h.collision_enabled != 0 {
        f.f(h.body_radius);
    }
    f.0
}
