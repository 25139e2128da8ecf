//! Benchmarks of issue 6, each beside its baseline in the same run:
//!
//! * `latency`: publish → subscriber-visible latency of a policy list of 1k, 10k
//!   and 40k entries, p50 and p99: over iceoryx2 shared
//!   memory (loan, copy the entries in, send, wake; the subscriber wakes,
//!   receives, checks the header and borrows the slice) against a Unix domain
//!   socket carrying the same list with manual little-endian serialisation
//!   (field by field, no serde; the receiver deserialises into a `Vec` and
//!   checks the header). Latency is the receiver's wall clock minus the stamp
//!   the sender took just before loaning/serialising. Measured between two
//!   threads and between two processes (this binary re-executed as the
//!   receiver). Printed as a table; not a criterion measurement (criterion
//!   reports means, not percentiles).
//! * the same, the list built straight into the loaned sample
//!   (`PolicyPublisher::publish_from_fn`, stamped once built): what the planner
//!   process does (`prepare_list` + `publish_prepared`), so that publishing
//!   copies nothing.
//! * `select/slice` vs `select/plan`: one controller selection for an apex on
//!   `rough-10m`, on the borrowed wire slice, against `StrideController::select`
//!   over the plan's own index.
//!
//! Run with `cargo bench -p stride-ipc --bench transport`.

use std::hint::black_box;
use std::io::{Read, Write};
use std::os::unix::net::UnixStream;
use std::sync::mpsc::channel;
use std::time::Duration;

use criterion::{criterion_group, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig, PolicyDefinition};
use stride_core::terrain::Terrain;
use stride_ipc::service::{now_ns, IpcOptions, PolicyPublisher, PolicySubscriber};
use stride_ipc::wire::{
    build_list, check_header, synthetic_list, ListController, PolicyEntry, PolicyList,
    PolicyListHeader, TemplateRanges, SEGMENT_SLOTS,
};

const SIZES: [usize; 3] = [1_000, 10_000, 40_000];
const WARMUP: usize = 20;
const ROUNDS: usize = 300;

fn percentiles(mut v: Vec<u64>) -> (f64, f64) {
    v.sort_unstable();
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize] as f64 / 1000.0;
    (at(0.5), at(0.99))
}

/// The subscriber's side: for every list, the latency from its stamp to now.
fn iox_receive(o: &IpcOptions, n: usize, ready: impl FnOnce(), mut sink: impl FnMut(u64)) {
    let mut sub = PolicySubscriber::new(o, None, Duration::from_secs(1)).expect("sub");
    ready();
    for _ in 0..WARMUP + ROUNDS {
        while sub.wait(Duration::from_secs(5)).expect("wait").is_none() {}
        let view = sub.view().expect("view");
        let t = now_ns();
        assert_eq!(view.entries().len(), n);
        black_box(view.entries()[n - 1].rank);
        sink(t.saturating_sub(view.header().stamp_ns));
    }
}

/// The publisher's side: publish, then wait for the receiver's latency.
fn iox_send(o: &IpcOptions, list: &PolicyList, mut latency: impl FnMut() -> u64) -> Vec<u64> {
    let mut publisher = PolicyPublisher::new(o).expect("publisher");
    let mut out = Vec::new();
    for i in 0..WARMUP + ROUNDS {
        publisher.publish(list).expect("publish");
        let l = latency();
        if i >= WARMUP {
            out.push(l);
        }
    }
    out
}

/// The publisher's side, the list built in the loaned sample (stamped when built).
fn iox_send_in_place(
    o: &IpcOptions,
    list: &PolicyList,
    mut latency: impl FnMut() -> u64,
) -> Vec<u64> {
    let mut publisher = PolicyPublisher::new(o).expect("publisher");
    let mut out = Vec::new();
    for i in 0..WARMUP + ROUNDS {
        publisher
            .publish_from_fn(&list.header, list.entries.len(), |k| list.entries[k])
            .expect("publish");
        let l = latency();
        if i >= WARMUP {
            out.push(l);
        }
    }
    out
}

fn iceoryx2_processes_in_place(list: &PolicyList) -> Vec<u64> {
    let n = list.entries.len();
    let o = iox_options(n, "q");
    let mut c = ChildProc::spawn(&format!("iox {} {n}", o.prefix));
    iox_send_in_place(&o, list, || c.latency())
}

fn iox_options(n: usize, mode: &str) -> IpcOptions {
    IpcOptions::with_prefix(format!("bench{}-{mode}-{n}", std::process::id()))
}

fn iceoryx2_threads(list: &PolicyList) -> Vec<u64> {
    let o = iox_options(list.entries.len(), "t");
    let (ready_tx, ready_rx) = channel();
    let (lat_tx, lat_rx) = channel();
    let so = o.clone();
    let n = list.entries.len();
    let receiver = std::thread::spawn(move || {
        iox_receive(
            &so,
            n,
            || ready_tx.send(()).expect("ready"),
            |l| lat_tx.send(l).expect("send"),
        )
    });
    ready_rx.recv().expect("ready");
    let out = iox_send(&o, list, || lat_rx.recv().expect("latency"));
    receiver.join().expect("receiver");
    out
}

/// This bench binary re-executed as the receiving process.
struct ChildProc {
    child: std::process::Child,
    lines: std::io::Lines<std::io::BufReader<std::process::ChildStdout>>,
}

impl ChildProc {
    fn spawn(role: &str) -> ChildProc {
        let mut child = std::process::Command::new(std::env::current_exe().expect("exe"))
            .env(CHILD, role)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("spawn the receiver");
        let out = child.stdout.take().expect("stdout");
        let mut c = ChildProc {
            child,
            lines: std::io::BufRead::lines(std::io::BufReader::new(out)),
        };
        assert_eq!(c.line(), "ready");
        c
    }
    fn line(&mut self) -> String {
        self.lines.next().expect("a line").expect("utf-8")
    }
    fn latency(&mut self) -> u64 {
        self.line().parse().expect("latency")
    }
}

impl Drop for ChildProc {
    fn drop(&mut self) {
        let _ = self.child.wait();
    }
}

const CHILD: &str = "STRIDE_IPC_BENCH_CHILD";

fn iceoryx2_processes(list: &PolicyList) -> Vec<u64> {
    let n = list.entries.len();
    let o = iox_options(n, "p");
    let mut c = ChildProc::spawn(&format!("iox {} {n}", o.prefix));
    iox_send(&o, list, || c.latency())
}

fn put_u32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_u64(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_f64(b: &mut Vec<u8>, v: f64) {
    b.extend_from_slice(&v.to_le_bytes());
}

/// Manual serialisation, field by field, little-endian.
fn serialise(h: &PolicyListHeader, entries: &[PolicyEntry], b: &mut Vec<u8>) {
    b.clear();
    put_u64(b, 0); // length, patched below
    put_u64(b, h.magic);
    put_u32(b, h.format_version);
    put_u32(b, h.entry_size);
    put_u64(b, h.list_version);
    put_u64(b, h.stamp_ns);
    put_u64(b, h.config_fingerprint);
    for v in [
        h.goal_y,
        h.goal_z,
        h.goal_ydot,
        h.half_length,
        h.reach_lo,
        h.reach_hi,
    ] {
        put_f64(b, v);
    }
    put_u64(b, h.k0 as u64);
    put_u32(b, h.entry_count);
    put_u32(b, h.segment_slots);
    for &s in h.slot_start.iter().chain(&h.slot_selectable_end) {
        put_u32(b, s);
    }
    // The model block: the templates in use only.
    for v in [h.template_count, h.slip_enabled, h.collision_enabled] {
        put_u32(b, v);
    }
    for &v in [h.mass, h.rho0, h.g, h.body_radius].iter().chain(&h.slip) {
        put_f64(b, v);
    }
    for t in &h.templates[..h.template_count as usize] {
        for v in t.numbers() {
            put_f64(b, v);
        }
    }
    for e in entries {
        put_u64(b, e.policy_id);
        put_u64(b, e.situated_id);
        put_f64(b, e.cost);
        put_u64(b, e.segment_index as u64);
        for v in [
            e.segment_center,
            e.segment_height,
            e.segment_half_length,
            e.segment_edge_distance,
            e.goal_y,
            e.goal_z,
            e.goal_ydot,
            e.energy_lo,
            e.energy_hi,
            e.velocity_lo,
            e.velocity_hi,
            e.domain_y_lo,
            e.domain_y_hi,
            e.domain_z_lo,
            e.domain_z_hi,
            e.domain_ydot_lo,
            e.domain_ydot_hi,
        ] {
            put_f64(b, v);
        }
        put_u32(b, e.rank);
        put_u32(b, e.template);
        put_u32(b, e.flags);
    }
    let len = (b.len() - 8) as u64;
    b[..8].copy_from_slice(&len.to_le_bytes());
}

struct Cursor<'a>(&'a [u8]);
impl Cursor<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let (a, r) = self.0.split_at(N);
        self.0 = r;
        a.try_into().expect("N bytes")
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

fn deserialise(b: &[u8]) -> (PolicyListHeader, Vec<PolicyEntry>) {
    let mut c = Cursor(b);
    let h = read_header(&mut c);
    let entries = (0..h.entry_count).map(|_| read_entry(&mut c)).collect();
    (h, entries)
}

/// The header, field by field in `serialise`'s order.
fn read_header(c: &mut Cursor) -> PolicyListHeader {
    let mut h = PolicyListHeader {
        magic: c.u64(),
        format_version: c.u32(),
        entry_size: c.u32(),
        list_version: c.u64(),
        stamp_ns: c.u64(),
        config_fingerprint: c.u64(),
        goal_y: c.f64(),
        goal_z: c.f64(),
        goal_ydot: c.f64(),
        half_length: c.f64(),
        reach_lo: c.f64(),
        reach_hi: c.f64(),
        k0: c.u64() as i64,
        entry_count: c.u32(),
        segment_slots: c.u32(),
        ..PolicyListHeader::default()
    };
    for s in h.slot_start.iter_mut().take(SEGMENT_SLOTS + 1) {
        *s = c.u32();
    }
    for s in h.slot_selectable_end.iter_mut() {
        *s = c.u32();
    }
    h.template_count = c.u32();
    h.slip_enabled = c.u32();
    h.collision_enabled = c.u32();
    (h.mass, h.rho0, h.g, h.body_radius) = (c.f64(), c.f64(), c.f64(), c.f64());
    for v in h.slip.iter_mut() {
        *v = c.f64();
    }
    let n = (h.template_count as usize).min(h.templates.len());
    for t in h.templates.iter_mut().take(n) {
        let mut v = [0.0; 10];
        for x in v.iter_mut() {
            *x = c.f64();
        }
        *t = TemplateRanges {
            energy_lo: v[0],
            energy_hi: v[1],
            velocity_lo: v[2],
            velocity_hi: v[3],
            dy_lo: v[4],
            dy_hi: v[5],
            theta_lo: v[6],
            theta_hi: v[7],
            k_lo: v[8],
            k_hi: v[9],
        };
    }
    h
}

/// One entry, field by field in `serialise`'s order.
fn read_entry(c: &mut Cursor) -> PolicyEntry {
    PolicyEntry {
        policy_id: c.u64(),
        situated_id: c.u64(),
        cost: c.f64(),
        segment_index: c.u64() as i64,
        segment_center: c.f64(),
        segment_height: c.f64(),
        segment_half_length: c.f64(),
        segment_edge_distance: c.f64(),
        goal_y: c.f64(),
        goal_z: c.f64(),
        goal_ydot: c.f64(),
        energy_lo: c.f64(),
        energy_hi: c.f64(),
        velocity_lo: c.f64(),
        velocity_hi: c.f64(),
        domain_y_lo: c.f64(),
        domain_y_hi: c.f64(),
        domain_z_lo: c.f64(),
        domain_z_hi: c.f64(),
        domain_ydot_lo: c.f64(),
        domain_ydot_hi: c.f64(),
        rank: c.u32(),
        template: c.u32(),
        flags: c.u32(),
        reserved: 0,
    }
}

fn uds_receive(mut rx: UnixStream, mut sink: impl FnMut(u64)) {
    let mut buf = Vec::new();
    for _ in 0..WARMUP + ROUNDS {
        let mut len = [0u8; 8];
        rx.read_exact(&mut len).expect("len");
        buf.resize(u64::from_le_bytes(len) as usize, 0);
        rx.read_exact(&mut buf).expect("body");
        let (h, entries) = deserialise(&buf);
        check_header(&h, entries.len(), None).expect("valid");
        let t = now_ns();
        black_box(entries.last().map(|e| e.rank));
        sink(t.saturating_sub(h.stamp_ns));
    }
}

fn uds_send(mut tx: UnixStream, list: &PolicyList, mut latency: impl FnMut() -> u64) -> Vec<u64> {
    let mut buf = Vec::new();
    let mut out = Vec::new();
    for i in 0..WARMUP + ROUNDS {
        let mut h = list.header;
        h.list_version = i as u64 + 1;
        h.stamp_ns = now_ns();
        serialise(&h, &list.entries, &mut buf);
        tx.write_all(&buf).expect("write");
        let l = latency();
        if i >= WARMUP {
            out.push(l);
        }
    }
    out
}

fn uds_threads(list: &PolicyList) -> Vec<u64> {
    let (tx, rx) = UnixStream::pair().expect("socket pair");
    let (lat_tx, lat_rx) = channel();
    let receiver = std::thread::spawn(move || uds_receive(rx, |l| lat_tx.send(l).expect("send")));
    let out = uds_send(tx, list, || lat_rx.recv().expect("latency"));
    receiver.join().expect("receiver");
    out
}

fn uds_processes(list: &PolicyList) -> Vec<u64> {
    let path = std::env::temp_dir().join(format!(
        "stride-ipc-bench-{}-{}.sock",
        std::process::id(),
        list.entries.len()
    ));
    let _ = std::fs::remove_file(&path);
    let listener = std::os::unix::net::UnixListener::bind(&path).expect("bind");
    let mut c = ChildProc::spawn(&format!("uds {}", path.display()));
    let (tx, _) = listener.accept().expect("accept");
    let out = uds_send(tx, list, || c.latency());
    let _ = std::fs::remove_file(&path);
    out
}

/// The receiving process: `iox <prefix> <n>` or `uds <path>`; prints `ready`,
/// then one latency (ns) a line.
fn child(role: &str) {
    let mut out = std::io::stdout();
    let mut print = |l: u64| {
        writeln!(out, "{l}").expect("stdout");
        out.flush().expect("stdout");
    };
    let parts: Vec<&str> = role.split(' ').collect();
    match parts.as_slice() {
        ["iox", prefix, n] => iox_receive(
            &IpcOptions::with_prefix(*prefix),
            n.parse().expect("n"),
            || println!("ready"),
            &mut print,
        ),
        ["uds", path] => {
            let rx = UnixStream::connect(path).expect("connect");
            println!("ready");
            uds_receive(rx, &mut print)
        }
        _ => panic!("unknown child role {role:?}"),
    }
}

fn latency_report() {
    let config = PolicyDefinition::default();
    println!(
        "latency: publish -> subscriber-visible, {ROUNDS} lists each after {WARMUP} warm-up (µs)"
    );
    println!("| entries | bytes | between | iceoryx2 p50 | iceoryx2 p99 | UDS+manual p50 | UDS+manual p99 |");
    println!("|---|---|---|---|---|---|---|");
    let mut in_place = Vec::new();
    for n in SIZES {
        let list = synthetic_list(n, &config).expect("list");
        let bytes =
            n * std::mem::size_of::<PolicyEntry>() + std::mem::size_of::<PolicyListHeader>();
        let (i50, i99) = percentiles(iceoryx2_threads(&list));
        let (u50, u99) = percentiles(uds_threads(&list));
        println!("| {n} | {bytes} | threads | {i50:.1} | {i99:.1} | {u50:.1} | {u99:.1} |");
        let (i50, i99) = percentiles(iceoryx2_processes(&list));
        let (u50, u99) = percentiles(uds_processes(&list));
        println!("| {n} | {bytes} | processes | {i50:.1} | {i99:.1} | {u50:.1} | {u99:.1} |");
        let (p50, p99) = percentiles(iceoryx2_processes_in_place(&list));
        in_place.push((n, p50, p99, u50, u99));
    }
    println!();
    println!("the list built in the loaned sample (publish_from_fn), between processes,");
    println!("stamped when built, beside the socket figures above (µs):");
    println!("| entries | iceoryx2 in place p50 | p99 | UDS+manual p50 | p99 | p50 ratio |");
    println!("|---|---|---|---|---|---|");
    for (n, p50, p99, u50, u99) in in_place {
        println!(
            "| {n} | {p50:.1} | {p99:.1} | {u50:.1} | {u99:.1} | {:.0}× |",
            u50 / p50
        );
    }
}

fn select(c: &mut Criterion) {
    let terrain = Terrain::builtin("rough-10m").expect("built-in course");
    let plan = Plan::build(PlanConfig::default(), terrain, Apex::new(9.5, 1.3, 0.0)).expect("plan");
    let list = build_list(&plan).expect("list");
    let controller = ListController::new(&plan.config.policy)
        .expect("regions")
        .with_terrain(plan.terrain.clone());
    let view = controller.view(&list.header, &list.entries).expect("view");
    let shared = controller.on(view);
    let on_slice = StrideController::new(&shared);
    let reference = StrideController::new(&plan);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let apexes: Vec<Apex> = (0..1024)
        .map(|_| {
            Apex::new(
                rng.random_range(0.0..9.5),
                rng.random_range(1.1..1.9),
                rng.random_range(-0.5..1.5),
            )
        })
        .collect();
    let name = format!("rough-10m/{}", list.entries.len());
    let mut g = c.benchmark_group("select");
    let mut i = 0;
    g.bench_function(BenchmarkId::new("slice", &name), |b| {
        b.iter(|| {
            i = (i + 1) % apexes.len();
            black_box(on_slice.select(apexes[i]))
        })
    });
    g.bench_function(BenchmarkId::new("plan", &name), |b| {
        b.iter(|| {
            i = (i + 1) % apexes.len();
            black_box(reference.select(apexes[i]))
        })
    });
    g.finish();
}

criterion_group!(benches, select);

fn main() {
    stride_ipc::service::quiet_logs();
    if let Ok(role) = std::env::var(CHILD) {
        child(&role);
        return;
    }
    latency_report();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
