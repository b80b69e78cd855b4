"""Reachability (capability) maps: in how many tool orientations each voxel is reachable.

For a voxel grid over the reachable workspace and a set of K tool
orientations R_k (:mod:`robokin.analysis.orientations`), the reachability
index of voxel v is

    index[v] = #{k : IK reaches T = (R_k, c_v) inside the joint limits} / K,

with c_v the voxel centre ``origin + (i + 0.5, j + 0.5, k + 0.5) * voxel``
(tool0's origin, base_link frame). A planar arm (every tool position in the
plane z = z0) gets a map one voxel thick centred on its plane, and rotations
about the plane's normal (task ``planar_pose``).

Voxels are pruned before IK by the reachable-workspace bound: only voxels
within one voxel of a voxel hit by a forward-kinematics sample of the joint box
are queried (the others get index 0). With a numerical IK, a candidate whose
centre the necessary test of :mod:`robokin.analysis.reach_bound` proves out of
reach gets index 0 without IK (an unreachable target costs a numerical IK every
restart it has). The queries run as chunks on an executor
(:mod:`robokin.parallel`), sized by the oracle's cost per target
(:func:`robokin.analysis.ik_oracle.query_cost`: closed chains count ~100 times a
serial arm): identical maps on every engine for a seed.
"""

from __future__ import annotations

import io
import time
from dataclasses import dataclass, field

import numpy as np

from robokin.analysis.ik_oracle import IKOracle, targets
from robokin.analysis.orientations import planar_orientations, rotations, spatial_orientations
from robokin.analysis.reach_bound import reach_bound
from robokin.analysis.sampling import joint_samples
from robokin.analysis.workspace import plane_chart, tool_positions
from robokin.errors import ReachabilityError, RobokinError  # noqa: F401 (re-exported)
from robokin.limits import MAX_MAP_ARRAY_BYTES, MAX_MAP_BYTES, MAX_ORIENTATIONS, MAX_VOXELS
from robokin.outputs import write_atomic
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.robots import robot_from_spec, spec_from_robot
from robokin.textfile import read_bytes

QUERIES_PER_CHUNK = 2.0e4  # analytic queries (~5 us each) per chunk: ~0.1 s
MAP_KEYS = ("index", "origin", "voxel", "orientations")


@dataclass
class ReachabilityMap:
    """A voxel map of the reachability index.

    Attributes:
        index: (nx, ny, nz) fraction of the K orientations reachable per voxel.
        origin: (3,) corner of voxel (0, 0, 0) in base_link [m].
        voxel: Voxel side [m].
        orientations: (K, 4) unit quaternions x, y, z, w of the tool orientations.
        robot: Robot name.
        planar: True for a planar arm (one voxel thick, rotations about z).
        meta: Run details (solver, seed, engine, queries, seconds, ...).
    """

    index: np.ndarray
    origin: np.ndarray
    voxel: float
    orientations: np.ndarray
    robot: str = ""
    planar: bool = False
    meta: dict = field(default_factory=dict)

    def centres(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Centres (n, 3) [m] of the voxels where ``mask`` is set (default index > 0)."""
        mask = self.index > 0 if mask is None else mask
        return self.origin + (np.argwhere(mask) + 0.5) * self.voxel

    def to_dict(self) -> dict:
        """The contract's JSON object (plus ``shape``, ``origin`` and run details)."""
        reach = self.index > 0
        # no orientation set for an arm that cannot orient (reach_task): nothing is dexterous
        dex = self.index >= 1.0 if "note" not in self.meta else np.zeros_like(reach)
        cell = self.voxel**3
        out = {
            "voxel": self.voxel,
            "orientations": len(self.orientations),
            "voxels": int(self.index.size),
            "reachable_voxels": int(reach.sum()),
            "mean_index": float(self.index[reach].mean()) if reach.any() else 0.0,
            "volume_reachable": float(reach.sum() * cell),
            "volume_dexterous": float(dex.sum() * cell),
            "engine": self.meta.get("engine", "local"),
            "robot": self.robot,
            "planar": self.planar,
            "shape": list(self.index.shape),
            "origin": self.origin.tolist(),
        }
        if self.planar:
            out["area_reachable"] = float(reach.sum() * self.voxel**2)
            out["area_dexterous"] = float(dex.sum() * self.voxel**2)
        out.update({k: v for k, v in self.meta.items() if k not in out and k != "table_yaml"})
        return out

    def to_bytes(self) -> bytes:
        """The .npz map file's bytes (the keys of :data:`MAP_KEYS` and the metadata)."""
        buf = io.BytesIO()
        np.savez_compressed(
            buf,
            index=self.index,
            origin=self.origin,
            voxel=np.float64(self.voxel),
            orientations=self.orientations,
            robot=np.str_(self.robot),
            planar=np.bool_(self.planar),
            frame=np.str_("tool0"),
            table=np.str_(self.meta.get("table_yaml", "")),
            solver=np.str_(self.meta.get("solver", "")),
            seed=np.int64(self.meta.get("seed", -1) if self.meta.get("seed") is not None else -1),
        )
        return buf.getvalue()

    def save(self, path) -> None:
        """Write the .npz map atomically, keeping an overwritten file's mode."""
        write_atomic(path, self.to_bytes())

    @classmethod
    def load(cls, path) -> ReachabilityMap:
        """Read a map written by :meth:`save` (any other file: ReachabilityError).

        The file is read up to ``MAX_MAP_BYTES``; each array's shape and dtype
        are read from its header in the zip before any array is loaded, and
        the arrays together may hold at most ``MAX_MAP_ARRAY_BYTES`` (a map of
        ``MAX_VOXELS`` float64 voxels); no pickle is ever loaded.
        """
        source = str(path)
        arrays = _map_arrays(read_bytes(path, ReachabilityError, MAX_MAP_BYTES), source)
        index, origin, voxel = arrays["index"], arrays["origin"], arrays["voxel"]
        orientations = arrays["orientations"]
        if (
            index.ndim != 3
            or index.dtype.kind not in "fiub"
            or origin.shape != (3,)
            or voxel.shape != ()
            or orientations.ndim != 2
            or orientations.shape[1] != 4
            or not np.all(np.isfinite(origin))
            or not 0 < float(voxel) < np.inf
        ):
            raise ReachabilityError(
                "not a map file: index (nx, ny, nz), origin (3,), voxel > 0 and "
                "orientations (K, 4) expected",
                source=source,
            )
        return cls(
            index=index,
            origin=origin.astype(float),
            voxel=float(voxel),
            orientations=orientations,
            robot=str(arrays["robot"]) if "robot" in arrays else "",
            planar=bool(arrays["planar"]) if "planar" in arrays else False,
        )


def _map_arrays(raw: bytes, source: str) -> dict[str, np.ndarray]:
    """The arrays of a map's .npz bytes, their headers checked before they are loaded."""
    import zipfile

    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            total = 0
            for info in archive.infolist():
                with archive.open(info) as member:
                    version = np.lib.format.read_magic(member)
                    read_header = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shape, _, dtype = read_header(member)
                if dtype.hasobject:
                    raise ReachabilityError(
                        f"not a map file: {info.filename[:40]!r} holds Python objects",
                        source=source,
                    )
                total += int(np.prod(shape, dtype=object)) * dtype.itemsize
                if total > MAX_MAP_ARRAY_BYTES:
                    raise ReachabilityError(
                        f"not a map file: its arrays hold more than {MAX_MAP_ARRAY_BYTES} "
                        "bytes (the largest map robokin writes)",
                        source=source,
                    )
            with np.load(io.BytesIO(raw), allow_pickle=False) as z:
                missing = [k for k in MAP_KEYS if k not in z]
                if missing:
                    raise ReachabilityError(f"not a map file: missing {missing}", source=source)
                return {k: z[k] for k in z.files}
    except ReachabilityError:
        raise
    except Exception as err:  # BadZipFile, zlib.error, ValueError, EOFError, OSError...
        what = " ".join(str(err).split())[:120]
        raise ReachabilityError(
            f"not a map file ({type(err).__name__}: {what})", source=source
        ) from err


def orientation_counts(task) -> tuple[np.ndarray, np.ndarray, int]:
    """Worker side: (voxel ids, reachable-orientation counts, IK queries) of one chunk."""
    spec, solve_task, engine, restarts, ids, centres, R, seedseq = task
    robot = robot_from_spec(spec)
    oracle = IKOracle(robot, solve_task, engine, restarts)
    ok = oracle.reachable(targets(centres, R), np.random.default_rng(seedseq))
    return ids, ok.reshape(len(centres), len(R)).sum(axis=1), oracle.queries


def _grid(P: np.ndarray, voxel: float, plane_z: float | None):
    """(origin (3,), shape (3,)) of a voxel grid holding the points P plus one voxel."""
    lo = np.floor(P.min(axis=0) / voxel) * voxel - voxel
    hi = P.max(axis=0) + voxel
    shape = np.ceil((hi - lo) / voxel - 1e-9).astype(int) + 1
    if plane_z is not None:
        lo[2], shape[2] = plane_z - 0.5 * voxel, 1
    return lo, shape


def candidate_mask(P: np.ndarray, origin: np.ndarray, shape, voxel: float, planar: bool):
    """Voxels within one voxel (26-neighbourhood) of a voxel holding a sample of P."""
    from scipy.ndimage import binary_dilation

    idx = np.floor((P - origin) / voxel).astype(np.int64)
    if planar:
        idx[:, 2] = 0
    keep = np.all((idx >= 0) & (idx < np.asarray(shape)), axis=1)
    occ = np.zeros(tuple(shape), bool)
    occ[tuple(idx[keep].T)] = True
    structure = np.ones((3, 3, 1) if planar else (3, 3, 3), bool)
    return binary_dilation(occ, structure=structure)


def orientation_set(robot, k: int, seed: int | None, planar: bool) -> np.ndarray:
    """The K tool orientations (K, 4) xyzw of a map (see :mod:`orientations`)."""
    if not planar:
        return spatial_orientations(k, seed)
    q_mid = 0.5 * (np.asarray(robot.lower) + np.asarray(robot.upper))
    return planar_orientations(k, robot.fk(q_mid)[:3, :3], (0, 0, 1), seed)


def reach_task(robot, planar: bool, k: int) -> tuple[str, int, str | None]:
    """(task, K, note): the pose task, or the position task for an arm that cannot orient.

    A spatial arm needs 6 joints to reach a position in every orientation, a
    planar one 3. With fewer, a K-orientation pose task would try K poses the
    arm cannot take (and find none reachable): the map then asks the
    position task once per voxel (K = 1) and says so in ``note``.
    """
    needed = 3 if planar else 6
    if robot.nq >= needed:
        return ("planar_pose" if planar else "pose"), k, None
    task = "planar" if planar else "position"
    where = "in the plane" if planar else "in space"
    note = (
        f"{robot.nq} joints cannot orient the tool {where} (a pose needs {needed}): "
        f"{task} task, one IK query per voxel; the index is 1 where the tool origin is "
        "reachable"
    )
    return task, 1, note


def reachability(
    robot,
    voxel: float = 0.05,
    orientations: int = 50,
    seed: int | None = 0,
    executor=None,
    engine: str = "auto",
    restarts: int = 4,
    bound_samples: int | None = None,
    progress: bool | None = None,
) -> ReachabilityMap:
    """Compute the reachability map of ``robot``'s tool0.

    Args:
        robot: The robot.
        voxel: Voxel side [m].
        orientations: K, tool orientations per voxel.
        seed: Seeds the orientation set's rotation, the bound samples' scrambling
            and the per-chunk IK restarts.
        executor: A :class:`robokin.parallel.Executor` (default: in-process).
        engine: IK engine (``auto`` | ``analytic`` | ``numerical``).
        restarts: Numerical IK starts per target.
        bound_samples: Joint-box samples for the workspace bound (default
            ~8 per voxel of the bounding box, 2**16 .. 2**20).
        progress: Progress bar on stderr (default: when a terminal).

    Returns:
        A :class:`ReachabilityMap`.
    """
    voxel = float(voxel)
    if not np.isfinite(voxel) or voxel <= 0:
        raise ReachabilityError(f"voxel must be > 0 m, got {voxel}", where="--voxel")
    if not 1 <= int(orientations) <= MAX_ORIENTATIONS:
        raise ReachabilityError(
            f"need 1 to {MAX_ORIENTATIONS} orientations, got {orientations}",
            where="--orientations",
        )
    k = int(orientations)
    t0 = time.perf_counter()
    P = tool_positions(robot, joint_samples(robot, 2**14, "sobol", seed))
    chart = plane_chart(P)
    planar = chart is not None
    if planar and abs(abs(chart.basis[2][2]) - 1.0) > 1e-9:
        raise ReachabilityError(
            "a planar arm's map needs its plane to be z = const (planar_pose task)",
            source=robot.source,
        )
    span = np.ptp(P, axis=0) + 2 * voxel
    box = float(np.prod(span[:2] if planar else span) / voxel ** (2 if planar else 3))
    n_bound = bound_samples or int(np.clip(8 * box, 2**16, 2**20))
    P = tool_positions(robot, joint_samples(robot, n_bound, "sobol", seed))
    plane_z = float(np.mean(P[:, 2])) if planar else None
    origin, shape = _grid(P, voxel, plane_z)
    if int(np.prod(shape)) > MAX_VOXELS:
        raise ReachabilityError(
            f"{int(np.prod(shape))} voxels: too many; use a larger --voxel", where="--voxel"
        )
    cand = candidate_mask(P, origin, shape, voxel, planar)
    ids = np.flatnonzero(cand)
    centres = origin + (np.column_stack(np.unravel_index(ids, shape)) + 0.5) * voxel
    task_name, k, note = reach_task(robot, planar, k)
    quats = orientation_set(robot, k, seed, planar)
    R = rotations(quats)
    oracle = IKOracle(robot, task_name, engine, restarts)  # fails early if no IK
    bound = reach_bound(robot, task_name) if oracle.kind == "numerical" else None
    skipped = 0
    if bound is not None:  # provably out of reach: index 0 without IK
        keep = bound.admits(centres)
        skipped = int(np.count_nonzero(~keep))
        ids, centres = ids[keep], centres[keep]
    slices = chunk_slices(len(ids), k * oracle.cost, QUERIES_PER_CHUNK)
    seeds = chunk_seeds(seed, len(slices))
    spec = spec_from_robot(robot)
    tasks = [
        (spec, task_name, engine, restarts, ids[s], centres[s], R, seeds[n])
        for n, s in enumerate(slices)
    ]
    counts = np.zeros(int(np.prod(shape)), np.int64)
    total = [0]

    def fold(state, part):
        chunk_ids, chunk_counts, queries = part
        state[chunk_ids] = chunk_counts
        total[0] += queries
        return state

    own = executor is None
    executor = LocalExecutor(1) if own else executor
    try:
        counts = run_job(
            executor, orientation_counts, tasks, fold, counts, "reachability", progress
        )
    finally:
        if own:
            executor.close()
    seconds = time.perf_counter() - t0
    from robokin.dh.parse import yaml_from_table

    table = robot.table
    meta = {
        "engine": executor.name,
        "workers": executor.workers_used,
        "solver": oracle.kind,
        "task": task_name,
        **({"note": note} if note else {}),
        "seed": seed,
        "candidates": int(len(ids)) + skipped,
        **({"bound_radius": bound.radius, "bound_skipped": skipped} if bound is not None else {}),
        "chunks": len(slices),
        "ik_queries": int(total[0]),
        "seconds": seconds,
        "queries_per_second": total[0] / seconds if seconds > 0 else None,
        "table_yaml": yaml_from_table(table) if table is not None else "",
    }
    index = (counts / k).reshape(tuple(shape))
    return ReachabilityMap(index, origin, voxel, quats, robot.name, planar, meta)


__all__ = [
    "ReachabilityError",
    "ReachabilityMap",
    "candidate_mask",
    "orientation_counts",
    "reachability",
]
