"""Every input limit robokin enforces, in one place (docs/security.md lists them).

A limit is checked before the work it protects starts: file sizes while the
file is read (at most limit + 1 bytes are ever read), counts before anything
is allocated for them. Each is chosen so that the largest accepted input runs
in seconds and a few hundred MB at most on a small machine; docs/security.md
gives the measured time and memory at each limit.
"""

from __future__ import annotations

# ----------------------------------------------------------------- file sizes [bytes]
MAX_TABLE_BYTES = 1_000_000
"""A DH table file (YAML) [bytes]."""

MAX_URDF_BYTES = 10_000_000
"""A URDF file or URDF text handed to Pinocchio [bytes]."""

MAX_CSV_BYTES = 16_000_000
"""A measurement or trajectory CSV file [bytes]."""

MAX_REPORT_BYTES = 16_000_000
"""A calibration report (JSON) read back [bytes]."""

MAX_MESH_BYTES = 32_000_000
"""One mesh (STL, OBJ, COLLADA) or texture file the viewer loads [bytes]
(example-robot-data's largest, go1's, is 28.8 MB)."""

MAX_MESH_TOTAL_BYTES = 96_000_000
"""All mesh and texture files one arm's visuals load, each reference counted [bytes]
(example-robot-data's largest, b1-z1, needs 89.8 MB)."""

# ----------------------------------------------------------------- model sizes [count]
MAX_MOVING_JOINTS = 128
"""Moving (non-fixed) joints of a model. Pinocchio's data grows with n^3:
128 joints take ~0.2 GB, 256 ~1.2 GB, 1000 more than 24 GB."""

MAX_JOINTS = 1024
"""``<joint>`` elements of a URDF, fixed ones included [count]."""

MAX_LINKS = 1025
"""``<link>`` elements of a URDF [count]."""

MAX_LENGTH = 1e4
"""Largest coordinate of a joint origin or frame placement [m]; larger ones
are rejected as absurd (1e308 would overflow to inf/NaN in the products)."""

# ----------------------------------------------------------------- CSV [count, characters]
MAX_CSV_ROWS = 20_000
"""Data lines of a measurement or trajectory file [count]."""

MAX_CSV_COLUMNS = MAX_MOVING_JOINTS + 7
"""Columns of a measurement or trajectory file [count]."""

MAX_CELL_CHARS = 64
"""Characters in one CSV cell (a number needs at most ~25) [characters]."""

MAX_MEASURED_VALUE = 1e6
"""Largest |value| of a joint value [rad or m] or measured coordinate [m] in a CSV."""

# ----------------------------------------------------------------- command options [count]
MAX_SAMPLES = 2**21
"""``workspace --samples`` [count of joint-space samples] (8 x the default 2**18)."""

MAX_ORIENTATIONS = 10_000
"""``reachability --orientations`` [count of tool orientations per voxel] (200 x the default)."""

MAX_VOXELS = 200_000_000
"""Voxels of a reachability map's box [count] (its index array alone is 1.6 GB)."""

MAX_POSES = MAX_CSV_ROWS
"""``simulate --poses`` [count of measured configurations]."""

MAX_SEED = 2**63 - 1
"""Largest random seed; seeds are integers in [0, MAX_SEED]."""

MIN_PORT, MAX_PORT = 1, 65535
"""``view --port`` range [TCP port number]."""

# ----------------------------------------------------------------- parallel jobs
MAX_WORKERS_PER_CORE = 4
"""``--workers`` [processes per core]: each worker holds a model and its kernels
(~100-300 MB), so more than a few per core only costs memory and start-up."""

MAX_DASK_TIMEOUT = 600.0
"""``--dask-timeout`` [s]: the bound of every wait on a Dask cluster."""

# ----------------------------------------------------------------- live viewer (server)
WS_MAX_MESSAGE_BYTES = 65_536
"""One websocket message a page sends [bytes]; a larger one closes that socket
(code 1009) before it is buffered. A jog request of 128 joints needs ~4 KB."""

WS_MAX_NESTING = 16
"""``[`` and ``{`` outside strings in one websocket message [count], checked
before ``json.loads`` (the teach messages use 2)."""

WS_MESSAGES_PER_S = 100
"""Sustained websocket messages per second one socket may send [1/s]; more are
dropped, answered by at most one error message per second."""

WS_BURST = 200
"""Websocket messages one socket may send at once before the rate applies [count]."""

WS_MAX_PENDING_BYTES = 16_000_000
"""Outgoing bytes one socket may have waiting for its client to read [bytes];
a client further behind is closed (it reloads the page to catch up). Joint
broadcasts to a busy client are coalesced to the latest one."""

WS_SLOW_CLIENT_S = 20.0
"""A socket whose oldest outgoing message has waited this long is closed [s]."""

MAX_WEBSOCKETS = 64
"""Open websockets (scene and teach together) [count]; more are closed at once (code 1013)."""

MAX_HTTP_CONNECTIONS = 256
"""Open HTTP connections, websockets included [count] (at most half the
open-file limit); at the cap a new connection closes the oldest one that is not
a websocket, so half-open requests cannot lock out a real one."""

HTTP_HEADER_TIMEOUT_S = 10.0
"""Time a connection has to send a complete request head [s]."""

HTTP_CONNECTION_MAX_S = 60.0
"""Lifetime of an HTTP connection that has not become a websocket [s] (a
client that never reads its page is closed then)."""

MAX_ERROR_CHARS = 200
"""Characters of an error message the viewer sends back (never the whole bad input)."""

MAX_JOG_STEP_M = 0.05
"""Largest |step| of a translation jog request [m] (25 substeps of 2 mm, ~65 ms
for a 6-joint arm; the page's default step is 10 mm)."""

MAX_JOG_STEP_RAD = 0.25
"""Largest |step| of a rotation jog request [rad] (13 substeps of 0.02 rad)."""

JOG_CPU_SHARE = 0.5
"""Share of the server thread jog requests of all sockets may take [s/s]; a jog
beyond it is answered "busy" (one jog takes at most ~65 ms, so the page is
answered in between)."""

JOG_BURST_S = 0.05
"""Jog work the server does in a row before it must wait for the share to refill [s]."""

# ----------------------------------------------------------------- viewer pages
MAX_VISUAL_SIZE = MAX_LENGTH
"""Largest size or origin coordinate of a URDF visual (box, sphere, cylinder,
mesh extent) [m]; a larger or non-finite one is refused (exit 2)."""

MAX_DRAWN_RANGE = 1e3
"""Largest |joint limit| a page sweeps or offers on a slider [rad or m]; a
larger (or infinite) limit is drawn as [-pi, pi]."""

MAX_LABEL_CHARS = 48
"""Characters of a frame or name label drawn in a page; longer names are cut
with an ellipsis (a 100,000-character name would need a 1.2e8-pixel picture)."""

# ----------------------------------------------------------------- parser budgets [count]
MAX_YAML_NODES = 20_000
"""Values (scalars, lists, mappings) in a table file's YAML [count], counted while
it is parsed, before anything is composed. The largest valid table (256 rows with
every key) needs about 7 000; 20 000 events take ~0.03 s in libyaml, ~0.5 s in
the pure-Python parser."""

MAX_XML_ATTRIBUTES = 64
"""Attributes on one element of a URDF [count] (a URDF element has at most ~6);
expat takes 8 s for 700 000 attributes on one element, Pinocchio's TinyXML grows
with their square."""

MAX_XML_ELEMENTS = 200_000
"""Elements of a URDF [count] (the 10 MB chain of 1024 joints has ~9 000; ET
builds 200 000 in ~1 s)."""

MAX_XML_DEPTH = 64
"""Nesting depth of a URDF's elements [levels] (a URDF needs 5)."""

MAX_LOOPS = MAX_MOVING_JOINTS
"""Loop closures of a closed chain (table ``loops`` or URDF ``<robokin_loop>``) [count]."""

MAX_PLAN_WORK = 10**10
"""``plan-poses`` cost, poses x candidates x (measured rows x parameters)^2 [count]:
about 2e8 per CPU second here, so the largest allowed search takes about a minute
(stanford, 10 poses, 5000 candidates, full pose, dh,base,tool: 2.5e9 in 12 s)."""

MAX_SIMULATE_SIGMA = 1e3
"""``simulate --noise``, ``--noise-angle`` and ``--perturb`` [m or rad]: larger sigmas
overflow into values the measurement reader refuses (> 1e6) or NaN."""

MIN_VOXEL, MAX_VOXEL = 1e-6, 1e3
"""``reachability --voxel`` range [m]: the voxel count of any arm's box stays finite
(then ``MAX_VOXELS`` bounds it) and the grid's index arithmetic does not overflow."""

MAX_JOINT_LIMIT = 1e12
"""Largest |lower| or |upper| of a URDF joint's ``<limit>`` [m or rad], the bound a
table's limits have (robokin/dh/expr.py MAX_MAGNITUDE): 1e308 overflows the
samplers' ``upper - lower``."""

MAX_MAP_BYTES = 256_000_000
"""A reachability map file (``.npz``) ``ReachabilityMap.load`` reads [bytes]."""

MAX_MAP_ARRAY_BYTES = 8 * MAX_VOXELS + 1_000_000
"""All arrays of a map file together, from their headers, before loading [bytes]:
a map of ``MAX_VOXELS`` float64 voxels plus its orientations and metadata."""

MAX_TARGET_COORDINATE = 1e6
"""Largest |x|, |y|, |z| of an IK target [m]: beyond it a target is refused, not
reported "NOT solved"."""

MAX_IK_RESTARTS = 100_000
"""``restarts`` of an IK solve [count] (default 100)."""

MAX_IK_ITERATIONS = 100_000
"""``max_iterations`` per IK attempt [count] (default 30)."""
