#!/usr/bin/env python3
"""A stride controller in Python, written from docs/IPC.md alone.

It opens the planner's services with the iceoryx2 Python binding
(``pip install iceoryx2==0.10.0``), says hello so the planner delivers the
current list, validates every list (magic, format version, entry size, the
fingerprint recomputed from the header's model block and compared with the one
expected, the segment table), and for every apex given selects by Fig. 8 of
Arslan & Saranli (2012): among the selectable entries of the segments near the
apex whose domain (41) contains it, the lowest rank.

    controller.py --prefix P --apexes FILE [--terrain FILE] [--fingerprint HEX]
                  [--lists N] [--timeout S]

FILE holds one apex ``y z ydot`` a line (m, m, m/s; world frame). Prints
``ready`` once subscribed, ``refused <why>`` for a refused list, and for each
accepted list ``list <version> <entries>`` then ``select <i> <policy_id>`` per
apex (0: none). Exits after N accepted lists (default 1), or with status 1
after S seconds without one (default 30).

For a list planned with collision pruning (``collision_enabled``) the domain
test is (41) and the fall check of docs/IPC.md: the virtual foot falling from
the apex (still air) must touch down first on the entry's segment. That needs
the terrain the planner was given, ``--terrain FILE`` (the terrain JSON of
``stride``: ``{"regions": [{"from", "to", "height"}, ...]}``); without it this
example warns and tests (41) alone. SLIP lists (``slip_enabled``) are refused:
the toe offset of (36)-(37) is not implemented here.
"""

import argparse
import bisect
import ctypes
import json
import math
import struct
import sys
import time

import iceoryx2 as iox2

MAGIC = 0x4C50454449525453  # b"STRIDEPL" little-endian
FORMAT_VERSION = 2
SEGMENT_SLOTS = 1024
MAX_TEMPLATES = 64
FLAG_SELECTABLE = 2
EVENT_HELLO = 1
FNV_OFFSET = 0xCBF29CE484222325
FNV_PRIME = 0x100000001B3


class PolicyEntry(ctypes.Structure):
    """docs/IPC.md, `PolicyEntry` (184 bytes)."""

    _fields_ = [
        ("policy_id", ctypes.c_uint64),
        ("situated_id", ctypes.c_uint64),
        ("cost", ctypes.c_double),
        ("segment_index", ctypes.c_int64),
        ("segment_center", ctypes.c_double),
        ("segment_height", ctypes.c_double),
        ("segment_half_length", ctypes.c_double),
        ("segment_edge_distance", ctypes.c_double),
        ("goal_y", ctypes.c_double),
        ("goal_z", ctypes.c_double),
        ("goal_ydot", ctypes.c_double),
        ("energy_lo", ctypes.c_double),
        ("energy_hi", ctypes.c_double),
        ("velocity_lo", ctypes.c_double),
        ("velocity_hi", ctypes.c_double),
        ("domain_y_lo", ctypes.c_double),
        ("domain_y_hi", ctypes.c_double),
        ("domain_z_lo", ctypes.c_double),
        ("domain_z_hi", ctypes.c_double),
        ("domain_ydot_lo", ctypes.c_double),
        ("domain_ydot_hi", ctypes.c_double),
        ("rank", ctypes.c_uint32),
        ("template", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        return "stride::PolicyEntry"


TEMPLATE_FIELDS = [
    "energy_lo", "energy_hi", "velocity_lo", "velocity_hi", "dy_lo", "dy_hi",
    "theta_lo", "theta_hi", "k_lo", "k_hi",
]


class TemplateRanges(ctypes.Structure):
    """docs/IPC.md, `TemplateRanges` (80 bytes)."""

    _fields_ = [(f, ctypes.c_double) for f in TEMPLATE_FIELDS]

    @staticmethod
    def type_name() -> str:
        return "stride::TemplateRanges"


class PolicyListHeader(ctypes.Structure):
    """docs/IPC.md, `PolicyListHeader` (13520 bytes)."""

    _fields_ = [
        ("magic", ctypes.c_uint64),
        ("format_version", ctypes.c_uint32),
        ("entry_size", ctypes.c_uint32),
        ("list_version", ctypes.c_uint64),
        ("stamp_ns", ctypes.c_uint64),
        ("config_fingerprint", ctypes.c_uint64),
        ("goal_y", ctypes.c_double),
        ("goal_z", ctypes.c_double),
        ("goal_ydot", ctypes.c_double),
        ("half_length", ctypes.c_double),
        ("reach_lo", ctypes.c_double),
        ("reach_hi", ctypes.c_double),
        ("k0", ctypes.c_int64),
        ("entry_count", ctypes.c_uint32),
        ("segment_slots", ctypes.c_uint32),
        ("slot_start", ctypes.c_uint32 * (SEGMENT_SLOTS + 1)),
        ("slot_selectable_end", ctypes.c_uint32 * SEGMENT_SLOTS),
        ("template_count", ctypes.c_uint32),
        ("mass", ctypes.c_double),
        ("rho0", ctypes.c_double),
        ("g", ctypes.c_double),
        ("slip_enabled", ctypes.c_uint32),
        ("collision_enabled", ctypes.c_uint32),
        ("slip", ctypes.c_double * 7),
        ("body_radius", ctypes.c_double),
        ("templates", TemplateRanges * MAX_TEMPLATES),
    ]

    @staticmethod
    def type_name() -> str:
        return "stride::PolicyListHeader"


def fingerprint(h: PolicyListHeader) -> int:
    """docs/IPC.md, "Configuration fingerprint", from the header alone."""
    out = bytearray(b"stride-config-v1")
    f64 = lambda v: out.extend(struct.pack("<d", v))  # noqa: E731
    u64 = lambda v: out.extend(struct.pack("<Q", v))  # noqa: E731
    for v in (h.mass, h.rho0, h.g, h.half_length):
        f64(v)
    u64(h.template_count)
    for t in h.templates[: min(h.template_count, MAX_TEMPLATES)]:
        for f in TEMPLATE_FIELDS:
            f64(getattr(t, f))
    u64(1 if h.slip_enabled else 0)
    if h.slip_enabled:
        for v in h.slip:
            f64(v)
    u64(1 if h.collision_enabled else 0)
    if h.collision_enabled:
        f64(h.body_radius)
    x = FNV_OFFSET
    for b in out:
        x = ((x ^ b) * FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return x


def check(h: PolicyListHeader, n: int, expected):
    """docs/IPC.md, "Reading" step 2: the reason to refuse, or None."""
    if h.magic != MAGIC:
        return f"magic {h.magic:#x}"
    if h.format_version != FORMAT_VERSION:
        return f"format version {h.format_version}, this reader understands {FORMAT_VERSION}"
    if h.entry_size != ctypes.sizeof(PolicyEntry):
        return f"entry size {h.entry_size}"
    computed = fingerprint(h)
    if computed != h.config_fingerprint:
        return f"model block hashes to {computed:#x}, header says {h.config_fingerprint:#x}"
    if expected is not None and h.config_fingerprint != expected:
        return f"fingerprint {h.config_fingerprint:#x}, expected {expected:#x}"
    if h.template_count > MAX_TEMPLATES:
        return f"{h.template_count} templates"
    if h.slip_enabled:
        return "SLIP lists are not implemented by this example"
    if h.entry_count != n:
        return f"header says {h.entry_count} entries, the sample holds {n}"
    s = h.segment_slots
    if s > SEGMENT_SLOTS or (n > 0 and s == 0):
        return f"segment_slots {s}"
    if n > 0 and not (h.half_length > 0 and math.isfinite(h.half_length)):
        return "half length"
    if not (math.isfinite(h.reach_lo) and math.isfinite(h.reach_hi)):
        return "reach not finite"
    start = h.slot_start
    if start[0] != 0 or start[s] != n:
        return "slot table ends"
    for j in range(s):
        if start[j] > start[j + 1]:
            return "slot starts decrease"
        if not start[j] <= h.slot_selectable_end[j] <= start[j + 1]:
            return "selectable end outside its slot"
    return None


def in_domain(h: PolicyListHeader, e: PolicyEntry, y: float, z: float, ydot: float) -> bool:
    """The domain box, then (41) on the apex local to the entry's segment."""
    if not (e.domain_y_lo <= y <= e.domain_y_hi and e.domain_z_lo <= z <= e.domain_z_hi
            and e.domain_ydot_lo <= ydot <= e.domain_ydot_hi):
        return False
    if e.template >= h.template_count:
        return False
    t = h.templates[e.template]
    ly, lz = y - e.segment_center, z - e.segment_height
    zeta = lz - h.rho0
    if zeta < 0.0 or not t.velocity_lo <= ydot <= t.velocity_hi:
        return False
    energy = h.mass * h.g * zeta + 0.5 * h.mass * ydot * ydot
    if not t.energy_lo <= energy <= t.energy_hi:
        return False
    y_td = ly + ydot * math.sqrt(2.0 * zeta / h.g) + 0.0
    return -h.half_length <= y_td <= h.half_length


def load_terrain(path: str):
    """The regions ``(from, to, height)`` of a terrain JSON file, checked (finite,
    non-empty, in order, not overlapping) and with touching regions of one
    height merged, as core's ``Terrain::new`` does."""
    with open(path, encoding="utf-8") as f:
        raw = json.load(f)["regions"]
    out = []
    for i, r in enumerate(raw):
        a, b, height = float(r["from"]), float(r["to"]), float(r["height"])
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(height) and a < b):
            raise ValueError(f"terrain region {i}: [{a}, {b}) at {height}")
        if out and a < out[-1][1]:
            raise ValueError(f"terrain region {i} starts at {a}, before the previous one ends")
        if out and out[-1][1] == a and out[-1][2] == height:
            out[-1][1] = b
        else:
            out.append([a, b, height])
    return [tuple(r) for r in out]


def height_at(regions, y: float):
    """Ground height at ``y`` (regions ``[from, to)``, the last ``[from, to]``), or None."""
    i = bisect.bisect_right([r[0] for r in regions], y) - 1
    if i < 0:
        return None
    a, b, height = regions[i]
    return height if y < b or (i + 1 == len(regions) and y <= b) else None


HEIGHT_TOL = 1e-9


def fall_touchdown(regions, g: float, y0: float, z0: float, vy: float):
    """docs/IPC.md, "The fall check": the first contact of the foot falling from
    ``(y0, z0)`` with horizontal speed ``vy`` (no wind). ``(y, height)`` for a
    touchdown from above, None for a riser, a hole's wall or no ground ahead.
    Exact: z(t) is concave and y(t) monotone, so a region is met either at its
    near edge (a wall, if the foot is below its top there) or from above."""

    def z_at(t):
        return z0 + 0.0 * t - 0.5 * g * t * t

    def touchdown(height, ta, tb):
        disc = 0.0 * 0.0 + 2.0 * g * (z0 - height)
        if disc < 0.0:
            return None
        t = (0.0 + math.sqrt(disc)) / g
        slack = 1e-12 * (1.0 + abs(t))
        if ta + slack < t <= tb + slack:
            return (y0 + vy * t, height)
        return None

    if vy == 0.0:
        height = height_at(regions, y0)
        return None if height is None else touchdown(height, 0.0, math.inf)
    forward = vy > 0.0
    if forward:
        k = sum(1 for r in regions if r[1] <= y0)
    else:
        k = sum(1 for r in regions if r[0] < y0) - 1
    while 0 <= k < len(regions):
        a, b, height = regions[k]
        near, far = (a, b) if forward else (b, a)
        if (forward and near <= y0) or (not forward and near >= y0):
            t_in = 0.0
        else:
            t_in = (near - y0) / vy
        t_out = (far - y0) / vy
        t_in = max(t_in, 0.0)
        if t_out >= t_in:
            if t_in > 0.0 and z_at(t_in) < height - HEIGHT_TOL:
                return None  # a riser or a hole's far wall
            c = touchdown(height, t_in, t_out)
            if c is not None:
                return c
        k += 1 if forward else -1
    return None


def fall_is_clear(h: PolicyListHeader, e: PolicyEntry, regions, y: float, z: float, ydot: float) -> bool:
    """The fall of the virtual foot (the apex ``rho0`` lower) lands first on ground
    of the entry's height (to 1e-12 m), within its segment."""
    c = fall_touchdown(regions, h.g, y + 0.0, z + -h.rho0, ydot)
    if c is None:
        return False
    y_td, height = c
    return abs(height - e.segment_height) < 1e-12 and abs(y_td - e.segment_center) <= e.segment_half_length


def select(h: PolicyListHeader, entries, y: float, z: float, ydot: float, terrain=None):
    """Fig. 8: "Reading" step 3. The selected entry, or None."""
    s = h.segment_slots
    if s == 0 or not all(math.isfinite(v) for v in (y, z, ydot)):
        return None
    two_l = 2.0 * h.half_length
    lo = max(math.floor((y - h.reach_hi) / two_l - 0.5) - 1.0, float(h.k0))
    hi = min(math.ceil((y - h.reach_lo) / two_l - 0.5) + 1.0, float(h.k0 + s - 1))
    best = None
    for j in range(int(lo - h.k0), int(hi - h.k0) + 1):
        for i in range(h.slot_start[j], h.slot_selectable_end[j]):
            e = entries[i]
            if best is not None and best.rank <= e.rank:
                continue
            if in_domain(h, e, y, z, ydot) and (
                terrain is None or fall_is_clear(h, e, terrain, y, z, ydot)
            ):
                best = e
    return best


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--prefix", default="stride")
    p.add_argument("--apexes", required=True)
    p.add_argument("--terrain", help="terrain JSON file, for the fall check")
    p.add_argument("--fingerprint", type=lambda s: int(s, 16))
    p.add_argument("--lists", type=int, default=1)
    p.add_argument("--timeout", type=float, default=30.0)
    a = p.parse_args()
    with open(a.apexes, encoding="ascii") as f:
        apexes = [tuple(float(x) for x in line.split()) for line in f if line.strip()]
    terrain = load_terrain(a.terrain) if a.terrain else None

    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    node = (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(f"{a.prefix}/python-controller"))
        .create(iox2.ServiceType.Ipc)
    )
    name = lambda s: iox2.ServiceName.new(f"{a.prefix}/{s}")  # noqa: E731
    policies = (
        node.service_builder(name("policies"))
        .publish_subscribe(iox2.Slice[PolicyEntry])
        .user_header(PolicyListHeader)
        .open()
    )
    subscriber = policies.subscriber_builder().create()
    listener = node.service_builder(name("policies/ready")).event().open_or_create().listener_builder().create()
    hello = node.service_builder(name("planner/wake")).event().open_or_create().notifier_builder().create()
    hello.notify_with_custom_event_id(iox2.EventId.new(EVENT_HELLO))
    print("ready", flush=True)

    accepted, last_version = 0, None
    deadline = time.monotonic() + a.timeout
    while accepted < a.lists:
        if time.monotonic() > deadline:
            print("timeout", flush=True)
            return 1
        listener.timed_wait(iox2.Duration.from_millis(100))
        while (sample := subscriber.receive()) is not None:
            h = sample.user_header().contents
            payload = sample.payload()
            # The element count is the sample header's: the binding's
            # `Slice.len()` counts bytes for a slice published from Rust.
            n = sample.header.number_of_elements
            why = check(h, n, a.fingerprint)
            if why is not None:
                print(f"refused {why}", flush=True)
                continue
            if last_version is not None and h.list_version <= last_version:
                continue
            last_version = h.list_version
            fall_ground = terrain if h.collision_enabled else None
            if h.collision_enabled and terrain is None:
                print("warning: collision pruning without --terrain, testing (41) alone", file=sys.stderr)
            # Zero copy: an array over the sample's shared memory.
            entries = (PolicyEntry * n).from_address(payload.as_ptr()) if n else []
            print(f"list {h.list_version} {n}", flush=True)
            for i, (y, z, ydot) in enumerate(apexes):
                e = select(h, entries, y, z, ydot, fall_ground)
                print(f"select {i} {e.policy_id if e is not None else 0}")
            sys.stdout.flush()
            accepted += 1
            deadline = time.monotonic() + a.timeout
    return 0


if __name__ == "__main__":
    sys.exit(main())
