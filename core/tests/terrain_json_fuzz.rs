//! Fuzzing the terrain JSON reader (issue 14): generated documents, valid and not
//! (extreme numbers, overlaps, gaps, NaN as a string, wrong types, missing and
//! unknown fields, many regions, truncation), each checked against an independent
//! statement of the rules. A document is either refused with the error the rules
//! name, whose message says which region and field, or accepted as a terrain that
//! is sorted, non-overlapping, within the limits and canonical, and that reads
//! back from its own JSON unchanged.

use proptest::prelude::*;
use stride_core::terrain::{Region, Terrain, TerrainError, MAX_HEIGHT, MAX_POSITION};

/// One JSON value where a number is expected.
#[derive(Debug, Clone)]
enum Val {
    Num(f64),
    /// A JSON string (e.g. "NaN").
    Text(&'static str),
    Null,
    Bool,
    /// The field is left out.
    Missing,
    /// Text that is not a JSON number serde accepts (e.g. `1e999`, `NaN`).
    Raw(&'static str),
}

#[derive(Debug, Clone)]
struct RegionDoc {
    from: Val,
    to: Val,
    height: Val,
    extra: bool,
}

#[derive(Debug, Clone)]
enum Regions {
    List(Vec<RegionDoc>),
    NotAList(Val),
    Missing,
}

#[derive(Debug, Clone)]
struct Doc {
    name: Option<Val>,
    regions: Regions,
    extra: bool,
    /// Cut the text at this share of its length.
    truncate: Option<prop::sample::Index>,
}

/// What the rules say about a document.
#[derive(Debug, Clone, PartialEq)]
enum Expect {
    Json,
    NoRegions,
    OutOfBounds { region: usize, field: &'static str },
    Empty { region: usize },
    OutOfOrder { region: usize },
    Overlap { region: usize },
    Accept(Vec<Region>, Option<String>),
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => (-8i32..=8).prop_map(|k| f64::from(k) * 0.5),
        2 => prop::sample::select(vec![
            1e308, -1e308, 1e20, -1e20, f64::MAX, f64::MIN, MAX_POSITION, -MAX_POSITION,
            MAX_POSITION + 0.5, MAX_HEIGHT, -MAX_HEIGHT, MAX_HEIGHT + 1e-9, 5e-324, -0.0,
        ]),
        1 => any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ]
}

fn val() -> impl Strategy<Value = Val> {
    prop_oneof![
        20 => number().prop_map(Val::Num),
        1 => prop::sample::select(vec!["NaN", "Infinity", "1", ""]).prop_map(Val::Text),
        1 => Just(Val::Null),
        1 => Just(Val::Bool),
        1 => Just(Val::Missing),
        1 => prop::sample::select(vec!["1e999", "-1e400", "NaN", "Infinity", "01", "1.", "+1"])
            .prop_map(Val::Raw),
    ]
}

/// Arbitrary regions: mostly refused.
fn loose_regions() -> impl Strategy<Value = Vec<RegionDoc>> {
    let region =
        (val(), val(), val(), prop::bool::weighted(0.03)).prop_map(|(from, to, height, extra)| {
            RegionDoc {
                from,
                to,
                height,
                extra,
            }
        });
    prop::collection::vec(region, 0..6)
}

/// A chain of regions on a 0.25 m grid: touching, gaps, overlaps, empty regions
/// and equal heights all common; mostly accepted. Up to 3 000 regions.
fn chain_regions() -> impl Strategy<Value = Vec<RegionDoc>> {
    let gap = prop_oneof![18 => 0i32..=3, 1 => Just(-1), 1 => Just(-3)];
    let len = prop_oneof![9 => 1i32..=4, 1 => Just(0)];
    let link = (gap, len, 0usize..3);
    let count = prop_oneof![8 => 0usize..12, 1 => 1000usize..3000];
    (count, prop::collection::vec(link, 1..12), -4i32..4).prop_map(|(n, links, start)| {
        let mut at = f64::from(start) * 0.25;
        (0..n)
            .map(|i| {
                let (gap, len, h) = links[i % links.len()];
                let from = at + f64::from(gap) * 0.25;
                let to = from + f64::from(len) * 0.25;
                at = to;
                RegionDoc {
                    from: Val::Num(from),
                    to: Val::Num(to),
                    height: Val::Num([0.0, 0.5, -0.25][h]),
                    extra: false,
                }
            })
            .collect()
    })
}

fn doc() -> impl Strategy<Value = Doc> {
    let regions = prop_oneof![
        6 => chain_regions().prop_map(Regions::List),
        3 => loose_regions().prop_map(Regions::List),
        1 => val().prop_map(Regions::NotAList),
        1 => Just(Regions::Missing),
    ];
    let name = prop::option::weighted(
        0.3,
        prop_oneof![
            4 => prop::sample::select(vec!["a", "q\"uote", "ü/λ", "", "line\nbreak"]).prop_map(Val::Text),
            1 => Just(Val::Null),
            1 => number().prop_map(Val::Num),
        ],
    );
    (
        name,
        regions,
        prop::bool::weighted(0.03),
        prop::option::weighted(0.1, any::<prop::sample::Index>()),
    )
        .prop_map(|(name, regions, extra, truncate)| Doc {
            name,
            regions,
            extra,
            truncate,
        })
}

fn render_val(v: &Val) -> Option<String> {
    match v {
        Val::Num(x) => Some(serde_json::Number::from_f64(*x).unwrap().to_string()),
        Val::Text(s) => Some(serde_json::to_string(s).unwrap()),
        Val::Null => Some("null".into()),
        Val::Bool => Some("true".into()),
        Val::Missing => None,
        Val::Raw(s) => Some((*s).into()),
    }
}

fn render(doc: &Doc) -> String {
    let mut fields = Vec::new();
    if let Some(name) = doc.name.as_ref().and_then(render_val) {
        fields.push(format!("\"name\": {name}"));
    }
    match &doc.regions {
        Regions::List(list) => {
            let items: Vec<String> = list
                .iter()
                .map(|r| {
                    let mut f: Vec<String> =
                        [("from", &r.from), ("to", &r.to), ("height", &r.height)]
                            .iter()
                            .filter_map(|(k, v)| render_val(v).map(|v| format!("\"{k}\": {v}")))
                            .collect();
                    if r.extra {
                        f.push("\"slope\": 0".into());
                    }
                    format!("{{{}}}", f.join(", "))
                })
                .collect();
            fields.push(format!("\"regions\": [{}]", items.join(",\n")));
        }
        Regions::NotAList(v) => {
            if let Some(v) = render_val(v) {
                fields.push(format!("\"regions\": {v}"));
            }
        }
        Regions::Missing => {}
    }
    if doc.extra {
        fields.push("\"extra\": 1".into());
    }
    let text = format!("{{{}}}", fields.join(",\n"));
    match doc.truncate {
        Some(at) => {
            let mut cut = at.index(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
        None => text,
    }
}

/// The rules, stated independently of the reader.
fn expect(doc: &Doc) -> Expect {
    let num = |v: &Val| match v {
        Val::Num(x) => Some(*x),
        _ => None,
    };
    let name = match &doc.name {
        None | Some(Val::Null) => None,
        Some(Val::Text(s)) => Some((*s).to_owned()),
        Some(_) => return Expect::Json,
    };
    let Regions::List(list) = &doc.regions else {
        return Expect::Json;
    };
    if doc.truncate.is_some() || doc.extra {
        return Expect::Json;
    }
    let mut regions = Vec::new();
    for r in list {
        match (num(&r.from), num(&r.to), num(&r.height)) {
            (Some(from), Some(to), Some(height)) if !r.extra => {
                regions.push(Region { from, to, height })
            }
            _ => return Expect::Json,
        }
    }
    if regions.is_empty() {
        return Expect::NoRegions;
    }
    let mut canonical: Vec<Region> = Vec::new();
    for (i, r) in regions.iter().enumerate() {
        for (field, value, limit) in [
            ("from", r.from, MAX_POSITION),
            ("to", r.to, MAX_POSITION),
            ("height", r.height, MAX_HEIGHT),
        ] {
            if value.abs() > limit {
                return Expect::OutOfBounds { region: i, field };
            }
        }
        if r.from >= r.to {
            return Expect::Empty { region: i };
        }
        if i > 0 && r.from < regions[i - 1].from {
            return Expect::OutOfOrder { region: i };
        }
        if i > 0 && r.from < regions[i - 1].to {
            return Expect::Overlap { region: i };
        }
        match canonical.last_mut() {
            Some(last) if last.to == r.from && last.height == r.height => last.to = r.to,
            _ => canonical.push(*r),
        }
    }
    Expect::Accept(canonical, name)
}

fn check_invariants(t: &Terrain) -> Result<(), TestCaseError> {
    let r = t.regions();
    prop_assert!(!r.is_empty());
    for x in r {
        prop_assert!(x.from < x.to);
        prop_assert!(x.from.abs() <= MAX_POSITION && x.to.abs() <= MAX_POSITION);
        prop_assert!(x.height.abs() <= MAX_HEIGHT);
    }
    for w in r.windows(2) {
        prop_assert!(w[0].to <= w[1].from, "overlap: {:?}", w);
        prop_assert!(
            !(w[0].to == w[1].from && w[0].height == w[1].height),
            "touching regions of one height not joined: {:?}",
            w
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_document_is_refused_for_its_fault_or_read_as_canonical_ground(doc in doc()) {
        let text = render(&doc);
        let got = Terrain::from_json_str(&text);
        let msg = got.as_ref().err().map(ToString::to_string).unwrap_or_default();
        let names_region = |i: usize| msg.contains(&format!("region {i}"));
        match (expect(&doc), got) {
            (Expect::Accept(regions, name), Ok(t)) => {
                check_invariants(&t)?;
                prop_assert_eq!(t.regions(), &regions[..]);
                prop_assert_eq!(t.name(), name.as_deref());
                let back = Terrain::from_json_str(&t.to_json_string()).unwrap();
                prop_assert_eq!(&back, &t);
            }
            (Expect::Json, Err(TerrainError::Json { .. })) => {
                prop_assert!(msg.contains("line"), "{}", msg);
            }
            (Expect::NoRegions, Err(TerrainError::NoRegions)) => {}
            (Expect::OutOfBounds { region, field }, Err(TerrainError::OutOfBounds { region: r, field: f, limit, .. })) => {
                prop_assert_eq!((region, field), (r, f));
                prop_assert!(names_region(region) && msg.contains(field), "{}", msg);
                prop_assert!(msg.contains(&limit.to_string()), "{}", msg);
            }
            (Expect::Empty { region }, Err(TerrainError::EmptyRegion { region: r, .. }))
            | (Expect::OutOfOrder { region }, Err(TerrainError::OutOfOrder { region: r, .. }))
            | (Expect::Overlap { region }, Err(TerrainError::Overlap { region: r, .. })) => {
                prop_assert_eq!(region, r);
                prop_assert!(names_region(region), "{}", msg);
            }
            (want, got) => prop_assert!(false, "expected {:?}, got {:?}\n{}", want, got, text),
        }
    }
}

#[test]
fn the_issue_s_extreme_regions_are_refused_by_the_limit() {
    for doc in [
        r#"{"regions":[{"from":-1e308,"to":1e308,"height":0}]}"#,
        r#"{"regions":[{"from":0,"to":1e20,"height":0}]}"#,
    ] {
        let e = Terrain::from_json_str(doc).unwrap_err();
        assert!(matches!(e, TerrainError::OutOfBounds { .. }), "{e}");
        assert!(e.to_string().contains("2000000"), "{e}");
    }
}

/// The generator reaches every outcome, so the property above tests each rule.
#[test]
fn the_documents_reach_every_outcome() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let mut seen = std::collections::BTreeSet::new();
    for _ in 0..400 {
        let d = doc().new_tree(&mut runner).unwrap().current();
        let kind = match expect(&d) {
            Expect::Accept(r, _) if r.len() > 100 => "accept many",
            e => match e {
                Expect::Json => "json",
                Expect::NoRegions => "no regions",
                Expect::OutOfBounds { .. } => "out of bounds",
                Expect::Empty { .. } => "empty",
                Expect::OutOfOrder { .. } => "out of order",
                Expect::Overlap { .. } => "overlap",
                Expect::Accept(..) => "accept",
            },
        };
        seen.insert(kind);
    }
    assert_eq!(seen.len(), 8, "{seen:?}");
}
