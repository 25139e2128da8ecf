//! The header's model block: what the controller's domain test (41) and the
//! fingerprint read, on the wire so that a reader in another language needs no
//! copy of the planner's configuration ([`write_model`]).

use super::{PolicyListHeader, TemplateRanges, WireError, MAX_TEMPLATES};
use stride_core::plan::PolicyDefinition;

/// Writes `c`'s parameters, half length, SLIP adjustments, collision radius and
/// template ranges into the header's model block, and its
/// [`config_fingerprint`](super::config_fingerprint). Fails if `c` has more
/// than [`MAX_TEMPLATES`] templates.
pub fn write_model(h: &mut PolicyListHeader, c: &PolicyDefinition) -> Result<(), WireError> {
    if c.templates.len() > MAX_TEMPLATES {
        return Err(WireError::TooManyTemplates {
            count: c.templates.len(),
            max: MAX_TEMPLATES,
        });
    }
    h.config_fingerprint = super::config_fingerprint(c);
    h.half_length = c.half_length;
    h.mass = c.params.mass;
    h.rho0 = c.params.rho0;
    h.g = c.params.g;
    h.template_count = c.templates.len() as u32;
    h.templates = [TemplateRanges::default(); MAX_TEMPLATES];
    for (w, t) in h.templates.iter_mut().zip(&c.templates) {
        *w = TemplateRanges {
            energy_lo: t.energy.lo,
            energy_hi: t.energy.hi,
            velocity_lo: t.velocity.lo,
            velocity_hi: t.velocity.hi,
            dy_lo: t.controls.dy.lo,
            dy_hi: t.controls.dy.hi,
            theta_lo: t.controls.theta.lo,
            theta_hi: t.controls.theta.hi,
            k_lo: t.controls.k.lo,
            k_hi: t.controls.k.hi,
        };
    }
    (h.slip_enabled, h.slip) = match &c.slip {
        None => (0, [0.0; 7]),
        Some(s) => (
            1,
            [
                s.limits.magnitude,
                s.limits.slope_a,
                s.limits.slope_b,
                s.limits.w0,
                s.theta_avg,
                s.ydot_max,
                s.rho0,
            ],
        ),
    };
    (h.collision_enabled, h.body_radius) = match &c.collision {
        None => (0, 0.0),
        Some(cp) => (1, cp.body_radius),
    };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{config_fingerprint, header_fingerprint};
    use stride_core::region::slip::SlipAdjust;

    /// The block carries exactly what the fingerprint covers: hashing the
    /// header alone gives the configuration's fingerprint, for BHop and SLIP,
    /// with and without collision pruning; and every covered number moves it.
    #[test]
    fn the_model_block_hashes_to_the_configurations_fingerprint() {
        let bhop = PolicyDefinition::default();
        let slip = PolicyDefinition {
            slip: Some(SlipAdjust::default()),
            ..PolicyDefinition::default()
        };
        let no_collision = PolicyDefinition {
            collision: None,
            ..PolicyDefinition::default()
        };
        let mut prints = Vec::new();
        for c in [bhop, slip, no_collision] {
            let mut h = PolicyListHeader::default();
            write_model(&mut h, &c).expect("model");
            assert_eq!(header_fingerprint(&h), config_fingerprint(&c));
            prints.push(h.config_fingerprint);
            h.templates[3].theta_hi += 1e-9;
            assert_ne!(header_fingerprint(&h), h.config_fingerprint);
        }
        prints.dedup();
        assert_eq!(prints.len(), 3, "three configurations, three fingerprints");
        let mut many = PolicyDefinition::default();
        many.templates = vec![many.templates[0]; MAX_TEMPLATES + 1];
        assert!(matches!(
            write_model(&mut PolicyListHeader::default(), &many),
            Err(WireError::TooManyTemplates { count: 65, max: 64 })
        ));
    }
}
