//! [`synthetic_list`]: a made-up list, the fixture of the transport's tests and
//! benchmarks.

use super::{
    index_entries, write_model, PolicyEntry, PolicyList, PolicyListHeader, WireError, SEGMENT_SLOTS,
};
use stride_core::plan::PolicyDefinition;

/// A list of `n` made-up entries for tests and benchmarks of the transport: 50
/// entries a segment (at most [`SEGMENT_SLOTS`] segments), templates cycling
/// through `policy`'s, stamped with `policy`'s model and fingerprint. Their domain boxes
/// are not those of real policies.
pub fn synthetic_list(n: usize, policy: &PolicyDefinition) -> Result<PolicyList, WireError> {
    let per = n.div_ceil(SEGMENT_SLOTS).max(50);
    let l = policy.half_length;
    let nt = policy.templates.len().max(1);
    let mut entries: Vec<PolicyEntry> = (0..n)
        .map(|i| {
            let k = (i / per) as i64;
            let c = (k as f64 + 0.5) * 2.0 * l;
            let t = i % nt;
            let (e, v) = policy
                .templates
                .get(t)
                .map_or(((0.0, 0.0), (0.0, 0.0)), |t| {
                    ((t.energy.lo, t.energy.hi), (t.velocity.lo, t.velocity.hi))
                });
            PolicyEntry {
                policy_id: i as u64 + 1,
                situated_id: (i / 3) as u64 + 1,
                cost: i as f64,
                segment_index: k,
                segment_center: c,
                segment_height: 0.0,
                segment_half_length: l,
                segment_edge_distance: 1.0,
                goal_y: c + 0.5,
                goal_z: 1.3,
                goal_ydot: 0.5,
                energy_lo: e.0,
                energy_hi: e.1,
                velocity_lo: v.0,
                velocity_hi: v.1,
                domain_y_lo: c - 1.0,
                domain_y_hi: c + 1.0,
                domain_z_lo: 1.0,
                domain_z_hi: 2.5,
                domain_ydot_lo: v.0,
                domain_ydot_hi: v.1,
                rank: i as u32,
                template: t as u32,
                flags: 0,
                reserved: 0,
            }
        })
        .collect();
    let mut header = PolicyListHeader {
        goal_y: 9.5,
        goal_z: 1.3,
        ..PolicyListHeader::default()
    };
    write_model(&mut header, policy)?;
    index_entries(&mut header, &mut entries)?;
    Ok(PolicyList { header, entries })
}
