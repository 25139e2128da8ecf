//! `docs/IPC.md` documents the byte layout of the wire types; this test keeps
//! the document and `std::mem::offset_of!` of the real types in step.

use std::mem::{offset_of, size_of, size_of_val};

use stride_ipc::service::{ApexMsg, PatchRegion, TerrainPatchMsg};
use stride_ipc::wire::{
    PolicyEntry, PolicyListHeader, TemplateRanges, FORMAT_VERSION, MAX_TEMPLATES,
};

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
            template_count: "u32",
            mass: "f64",
            rho0: "f64",
            g: "f64",
            slip_enabled: "u32",
            collision_enabled: "u32",
            slip: "[f64; 7]",
            body_radius: "f64",
            templates: "[TemplateRanges; 64]",
        }),
    );
    check(
        "TemplateRanges",
        size_of::<TemplateRanges>(),
        layout!(TemplateRanges {
            energy_lo: "f64",
            energy_hi: "f64",
            velocity_lo: "f64",
            velocity_hi: "f64",
            dy_lo: "f64",
            dy_hi: "f64",
            theta_lo: "f64",
            theta_hi: "f64",
            k_lo: "f64",
            k_hi: "f64",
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

/// Size and alignment of every wire type by its name.
fn real_size(name: &str) -> Option<(usize, usize)> {
    use std::mem::align_of;
    Some(match name {
        "PolicyListHeader" => (
            size_of::<PolicyListHeader>(),
            align_of::<PolicyListHeader>(),
        ),
        "PolicyEntry" => (size_of::<PolicyEntry>(), align_of::<PolicyEntry>()),
        "TemplateRanges" => (size_of::<TemplateRanges>(), align_of::<TemplateRanges>()),
        "ApexMsg" => (size_of::<ApexMsg>(), align_of::<ApexMsg>()),
        "TerrainPatchMsg" => (size_of::<TerrainPatchMsg>(), align_of::<TerrainPatchMsg>()),
        "PatchRegion" => (size_of::<PatchRegion>(), align_of::<PatchRegion>()),
        _ => return None,
    })
}

/// The number written after `at` in `s` (digits, thin spaces allowed), if any.
fn number_after(s: &str, at: usize) -> Option<usize> {
    let digits: String = s[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == ' ' || *c == '\u{202f}')
        .filter(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// Every size the document states for a wire type, in the two forms it uses
/// (`` `T`: N bytes, alignment A `` and `` `stride::T` (size N, alignment A) ``),
/// is the real one; so are the entry size, the format version and the
/// template capacity it quotes.
#[test]
fn every_size_the_document_states_is_the_real_one() {
    let mut seen = 0;
    for (i, _) in DOC.match_indices("` (size ") {
        let name_start = DOC[..i].rfind('`').expect("an opening backtick") + 1;
        let name = DOC[name_start..i].trim_start_matches("stride::");
        let (size, align) = real_size(name).unwrap_or_else(|| panic!("unknown type `{name}`"));
        let rest = &DOC[i + "` (size ".len()..];
        assert_eq!(
            number_after(rest, 0),
            Some(size),
            "size of {name} in \"{}\"",
            &DOC[name_start - 1..i + 30]
        );
        let a = rest.find("alignment ").expect("alignment stated") + "alignment ".len();
        assert_eq!(number_after(rest, a), Some(align), "alignment of {name}");
        seen += 1;
    }
    for (i, _) in DOC.match_indices("`: ") {
        let name_start = DOC[..i].rfind('`').expect("an opening backtick") + 1;
        let name = &DOC[name_start..i];
        let Some((size, align)) = real_size(name) else {
            continue;
        };
        let rest = &DOC[i + 3..];
        if !rest
            .split_whitespace()
            .nth(1)
            .is_some_and(|w| w.starts_with("bytes"))
        {
            continue;
        }
        assert_eq!(number_after(rest, 0), Some(size), "size of {name}");
        let a = rest.find("alignment ").expect("alignment stated") + "alignment ".len();
        assert_eq!(number_after(rest, a), Some(align), "alignment of {name}");
        seen += 1;
    }
    assert!(
        seen >= 8,
        "found only {seen} size statements in docs/IPC.md"
    );
    for (i, _) in DOC.match_indices("bytes of one `PolicyEntry` (") {
        let n = number_after(DOC, i + "bytes of one `PolicyEntry` (".len());
        assert_eq!(n, Some(size_of::<PolicyEntry>()), "entry_size row");
    }
    for (i, _) in DOC.match_indices("`FORMAT_VERSION` = ") {
        let n = number_after(DOC, i + "`FORMAT_VERSION` = ".len());
        assert_eq!(n, Some(FORMAT_VERSION as usize), "FORMAT_VERSION");
    }
    assert!(DOC.contains(&format!("at most {MAX_TEMPLATES} templates")));
}
