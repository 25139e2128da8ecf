//! `docs/IPC.md` documents the byte layout of the wire types; this test keeps
//! the document and `std::mem::offset_of!` of the real types in step.

use std::mem::{offset_of, size_of, size_of_val};

use stride_ipc::service::{ApexMsg, PatchRegion, TerrainPatchMsg};
use stride_ipc::wire::{PolicyEntry, PolicyListHeader};

const DOC: &str = include_str!("../../docs/IPC.md");

/// `(field, offset, size, type)` of each field, from the real type.
macro_rules! layout {
    ($t:ty { $($f:ident : $ty:literal),* $(,)? }) => {{
        let v: $t = Default::default();
        let _ = &v;
        vec![$((stringify!($f), offset_of!($t, $f), size_of_val(&v.$f), $ty)),*]
    }};
}

/// Rows `| `field` | offset | size | type | … |` of the table under `## heading`.
fn doc_rows(heading: &str) -> Vec<(String, usize, usize, String)> {
    let start = DOC
        .find(&format!("### `{heading}`"))
        .unwrap_or_else(|| panic!("docs/IPC.md has no section ### `{heading}`"));
    let rest = &DOC[start..];
    let body = rest[4..].find("\n### ").map_or(rest, |e| &rest[..e + 4]);
    body.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            (
                c[1].trim_matches('`').to_string(),
                c[2].parse().unwrap_or(usize::MAX),
                c[3].parse().unwrap_or(usize::MAX),
                c[4].trim_matches('`').to_string(),
            )
        })
        .collect()
}

fn check(heading: &str, size: usize, real: Vec<(&str, usize, usize, &str)>) {
    let want: Vec<(String, usize, usize, String)> = real
        .iter()
        .map(|(f, o, s, t)| (f.to_string(), *o, *s, t.to_string()))
        .collect();
    let rows: String = want
        .iter()
        .map(|(f, o, s, t)| format!("| `{f}` | {o} | {s} | `{t}` |\n"))
        .collect();
    assert_eq!(doc_rows(heading), want, "docs/IPC.md must list:\n{rows}");
    assert!(
        DOC.contains(&format!("`{heading}`: {size} bytes")),
        "docs/IPC.md must say \"`{heading}`: {size} bytes\""
    );
    let end = real.last().map_or(0, |(_, o, s, _)| o + s);
    assert_eq!(end, size, "{heading} has trailing padding");
}

#[test]
fn the_documented_layout_is_the_real_one() {
    assert_eq!(stride_ipc::wire::MAGIC, 0x4c50_4544_4952_5453);
    assert!(DOC.contains("`0x4c50454449525453`"));
    check(
        "PolicyListHeader",
        size_of::<PolicyListHeader>(),
        layout!(PolicyListHeader {
            magic: "u64",
            format_version: "u32",
            entry_size: "u32",
            list_version: "u64",
            stamp_ns: "u64",
            config_fingerprint: "u64",
            goal_y: "f64",
            goal_z: "f64",
            goal_ydot: "f64",
            half_length: "f64",
            reach_lo: "f64",
            reach_hi: "f64",
            k0: "i64",
            entry_count: "u32",
            segment_slots: "u32",
            slot_start: "[u32; 1025]",
            slot_selectable_end: "[u32; 1024]",
            reserved: "u32",
        }),
    );
    check("PolicyEntry", size_of::<PolicyEntry>(), entry_layout());
    check(
        "ApexMsg",
        size_of::<ApexMsg>(),
        layout!(ApexMsg {
            stamp_ns: "u64",
            list_version: "u64",
            policy_id: "u64",
            y: "f64",
            z: "f64",
            ydot: "f64",
        }),
    );
    check(
        "TerrainPatchMsg",
        size_of::<TerrainPatchMsg>(),
        layout!(TerrainPatchMsg {
            stamp_ns: "u64",
            from: "f64",
            to: "f64",
            count: "u32",
            reserved: "u32",
            regions: "[PatchRegion; 64]",
        }),
    );
    check(
        "PatchRegion",
        size_of::<PatchRegion>(),
        layout!(PatchRegion {
            from: "f64",
            to: "f64",
            height: "f64",
        }),
    );
}

/// `PolicyEntry` has no `Default`; sizes come from a value of the type.
fn entry_layout() -> Vec<(&'static str, usize, usize, &'static str)> {
    let v = stride_ipc::wire::synthetic_list(1, &Default::default())
        .expect("list")
        .entries[0];
    macro_rules! f {
        ($($f:ident : $ty:literal),* $(,)?) => {
            vec![$((stringify!($f), offset_of!(PolicyEntry, $f), size_of_val(&v.$f), $ty)),*]
        };
    }
    f!(
        policy_id: "u64",
        situated_id: "u64",
        cost: "f64",
        segment_index: "i64",
        segment_center: "f64",
        segment_height: "f64",
        segment_half_length: "f64",
        segment_edge_distance: "f64",
        goal_y: "f64",
        goal_z: "f64",
        goal_ydot: "f64",
        energy_lo: "f64",
        energy_hi: "f64",
        velocity_lo: "f64",
        velocity_hi: "f64",
        domain_y_lo: "f64",
        domain_y_hi: "f64",
        domain_z_lo: "f64",
        domain_z_hi: "f64",
        domain_ydot_lo: "f64",
        domain_ydot_hi: "f64",
        rank: "u32",
        template: "u32",
        flags: "u32",
        reserved: "u32",
    )
}
