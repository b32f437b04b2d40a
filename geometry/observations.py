"""Exact observation geometry: where an emitter must be for a patrol to give a bearing line.

An *observation* is the region of emitter positions from which one element of a patrol
(an edge, or an in-place turn at a vertex) and one antenna yield a bearing line:

* omni edge A→B: the rectangle of points whose foot on AB lies inside the segment and
  within S_R of it; its line is perpendicular to AB;
* directional edge A→B, antenna offset ψ: the parallelogram swept by the boresight
  segment of length S_R; its line runs along the boresight, heading + ψ;
* directional turn at vertex V: the sector of radius S_R the boresight sweeps; its line
  passes through V towards the emitter, so its direction depends on the emitter.

Two lines are independent when their directions differ by at least θmin modulo π.
A point is triangulable when two independent observations contain it.  For a turn the
independence test is point-dependent, and it is still exact in polygons:

* turn at V against a fixed direction φ: the points whose bearing from V lies within θmin
  of φ (mod π) form a double wedge at V, which is removed;
* turns at V1 ≠ V2: the angle V1-p-V2 is the angle between the two lines, and by the
  inscribed-angle theorem the points where it lies in [θmin, π − θmin] are the symmetric
  difference of the two discs of radius |V1V2| / (2 sin θmin) through V1 and V2;
* turns at the same vertex give the same line, so never an independent pair.

E_r is what robot r triangulates from its own observations; T from all of them together.
Circular arcs are polygonised with chords every ``arc_step`` radians (vertices on the
true circle, so the polygons lie inside the exact regions).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from .errors import SensingError, describe
from .sensing import Sensing, antenna_offsets
from .shapes import Patrol

__all__ = [
    "Observations",
    "Coverage",
    "observations",
    "angular_distance",
    "pair_regions",
    "explicit_regions",
    "triangulable_region",
    "coverage",
    "coverage_from_observations",
]

_EMPTY = shapely.Polygon()
# Every overlay runs through GEOS's snap-rounding overlay on a 1 nm grid.  Observations share
# edges and rays by construction (a turn's sector starts on the ray where the previous
# edge's parallelogram ends), and on such input the floating overlay of GEOS 3.14 has
# returned a whole operand as an intersection, lost parts of unions and raised topology
# exceptions.  Snap rounding is robust there; 1e-9 m is far below any distance that
# matters, and keeps map-frame coordinates up to ~1e6 m exact in a double.
_GRID = 1e-9


def _areal(geoms: np.ndarray) -> np.ndarray:
    """Keep only the polygonal part of each result.

    Shapes that touch along an edge or at a point intersect in lines and points as well;
    those carry no area, and a mixed-dimension collection cannot enter a later overlay.
    """
    mixed = np.flatnonzero(shapely.get_type_id(geoms) == 7)
    for k in mixed:
        parts = shapely.get_parts(geoms[k])
        polys = parts[np.isin(shapely.get_type_id(parts), (3, 6))]
        geoms[k] = shapely.union_all(polys, grid_size=_GRID) if len(polys) else _EMPTY
    line_like = np.isin(shapely.get_type_id(geoms), (0, 1, 2, 4, 5))
    geoms[line_like] = _EMPTY
    return geoms


def _intersection(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return _areal(np.asarray(shapely.intersection(a, b, grid_size=_GRID), dtype=object))


def _difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return _areal(np.asarray(shapely.difference(a, b, grid_size=_GRID), dtype=object))


# Disc polygons for the turn-turn test: 4 * 64 chords keep the sagitta below 1e-4 of the radius.
_DISC_QUAD_SEGS = 64


@dataclass(frozen=True)
class Observations:
    """All observations of a swarm, one entry per (robot, element, antenna).

    Attributes
    ----------
    polygons
        (m,) shapely polygons.
    direction
        (m,) line direction in radians for edges; NaN for turns (point-dependent).
    apex
        (m, 2) the vertex of a turn; NaN for edges.
    sweep
        (m, 2) a turn's bearings from its apex: start and angular width, radians,
        counter-clockwise; NaN for edges.
    robot
        (m,) index of the robot in the patrol sequence.
    kind
        (m,) ``"edge"`` or ``"turn"``.
    element
        (m,) edge index k (vertex k → k+1) or vertex index of the turn.
    antenna
        (m,) antenna index into the patrol's offsets.
    """

    polygons: np.ndarray
    direction: np.ndarray
    apex: np.ndarray
    sweep: np.ndarray
    robot: np.ndarray
    kind: np.ndarray
    element: np.ndarray
    antenna: np.ndarray

    def __len__(self) -> int:
        return len(self.polygons)

    @property
    def is_turn(self) -> np.ndarray:
        return self.kind == "turn"

    def of_robot(self, r: int) -> np.ndarray:
        """Indices of robot ``r``'s observations."""
        return np.flatnonzero(self.robot == r)


@dataclass(frozen=True)
class Coverage:
    """Explicit regions and the joint triangulable region of a swarm.

    Attributes
    ----------
    explicit
        E_r per robot, in patrol order (Polygon or MultiPolygon, possibly empty).
    joint
        T, triangulable from all robots' observations together; ⊇ ∪E_r.
    observations
        The observations they were built from.
    """

    explicit: tuple[shapely.Geometry, ...]
    joint: shapely.Geometry
    observations: Observations


#: Directions closer than this to θmin apart count as exactly θmin apart (independent).
ANGLE_TIE_RAD = 1e-9


def angular_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between line directions ``a`` and ``b`` modulo π, in [0, π/2]."""
    d = np.mod(np.asarray(a) - np.asarray(b), np.pi)
    return np.minimum(d, np.pi - d)


def angular_spread(directions: np.ndarray) -> float:
    """Largest angle modulo π between two of the line ``directions``, in [0, π/2]
    (0 for fewer than two)."""
    phi = np.asarray(directions, dtype=float).reshape(-1)
    if phi.size < 2:
        return 0.0
    return float(angular_distance(phi[:, None], phi[None, :]).max())


def _unit(angle: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _arc_points(n_arc: int, apex: np.ndarray, start: np.ndarray, sweep: float,
                radius: float) -> np.ndarray:
    """(k, n_arc + 2, 2) rings apex → arc from ``start`` over ``sweep`` radians → apex."""
    t = start[:, None] + np.linspace(0.0, sweep, n_arc + 1)[None, :]
    arc = apex[:, None, :] + radius * _unit(t)
    return np.concatenate([apex[:, None, :], arc], axis=1)


def _patrol_observations(vertices: np.ndarray, offsets: Sequence[float], sensing: Sensing,
                         arc_step: float) -> dict[str, np.ndarray]:
    """Observations of same-shape patrols, vectorised over robots.

    ``vertices`` is (R, n, 2).  Returns flat arrays for R * n * (edges and turns) * antennas.
    """
    n_robots, n, _ = vertices.shape
    sr = sensing.range_m
    a = vertices
    b = np.roll(vertices, -1, axis=1)
    heading = np.arctan2(b[..., 1] - a[..., 1], b[..., 0] - a[..., 0])          # (R, n)
    out: dict[str, list[np.ndarray]] = {k: [] for k in
                                        ("polygons", "direction", "apex", "sweep", "kind", "element",
                                         "antenna", "robot_local")}
    robot_local = np.repeat(np.arange(n_robots), n)
    element = np.tile(np.arange(n), n_robots)

    def add(polys: np.ndarray, direction: np.ndarray, apex: np.ndarray, sweep: np.ndarray,
            kind: str, elem: np.ndarray, antenna: int) -> None:
        out["polygons"].append(polys)
        out["direction"].append(direction)
        out["apex"].append(apex)
        out["sweep"].append(sweep)
        out["kind"].append(np.full(len(polys), kind, dtype="<U4"))
        out["element"].append(elem)
        out["antenna"].append(np.full(len(polys), antenna))
        out["robot_local"].append(robot_local)

    flat_a = a.reshape(-1, 2)
    flat_b = b.reshape(-1, 2)
    flat_h = heading.reshape(-1)
    nan2 = np.full((len(flat_a), 2), np.nan)

    if sensing.antenna == "omni":
        normal = _unit(flat_h + np.pi / 2) * sr
        ring = np.stack([flat_a + normal, flat_b + normal, flat_b - normal, flat_a - normal], axis=1)
        add(shapely.polygons(ring), np.mod(flat_h + np.pi / 2, np.pi), nan2, nan2, "edge",
            element, 0)
        return {k: np.concatenate(v) for k, v in out.items()}

    # A clockwise turn at vertex k+1 sweeps the boresight from heading_k + ψ down to
    # heading_{k+1} + ψ = heading_k − 2π/n + ψ.
    turn = 2.0 * np.pi / n
    n_arc = max(1, math.ceil(turn / arc_step))
    apex = flat_b
    for ant, psi in enumerate(offsets):
        bore = _unit(flat_h + psi) * sr
        ring = np.stack([flat_a, flat_b, flat_b + bore, flat_a + bore], axis=1)
        add(shapely.polygons(ring), np.mod(flat_h + psi, np.pi), nan2, nan2, "edge", element, ant)
        start = flat_h - turn + psi
        ring = _arc_points(n_arc, apex, start, turn, sr)
        sweep = np.stack([start, np.full(len(start), turn)], axis=1)
        vertex = (element + 1) % n
        add(shapely.polygons(ring), np.full(len(apex), np.nan), apex, sweep, "turn", vertex, ant)
    return {k: np.concatenate(v) for k, v in out.items()}


def observations(patrols: Sequence[Patrol], sensing: Sensing, *,
                 arc_step: float = math.radians(2.0)) -> Observations:
    """Build every observation polygon of a swarm.

    Parameters
    ----------
    patrols
        One :class:`~geometry.shapes.Patrol` per robot.
    sensing
        The receiver model (antenna kind, range S_R).
    arc_step
        Largest angle, radians, between consecutive vertices of a polygonised arc.

    Returns
    -------
    Observations
        Entries grouped by shape; use ``robot`` to map back to the patrol order.

    Examples
    --------
    An omni square gives one rectangle per edge, 2 S_R across and s long:

    >>> from geometry import Patrol, Sensing
    >>> square, omni = Patrol("sq", (0.0, 0.0), 0.0, 2.0), Sensing.default("omni")
    >>> obs = observations([square], omni)
    >>> len(obs), obs.kind.tolist()
    (4, ['edge', 'edge', 'edge', 'edge'])
    >>> round(obs.polygons[0].area / (2 * omni.range_m * 2.0), 9)
    1.0

    Two directional antennas give an edge and a turn each per vertex:

    >>> obs = observations([square], Sensing.default("directional"))
    >>> len(obs), int(obs.is_turn.sum()), sorted(set(obs.antenna.tolist()))
    (16, 8, [0, 1])
    """
    if not (0.0 < arc_step <= math.pi / 4):
        raise SensingError("arc_step", "", "an angle in (0, π/4]", describe(arc_step))
    parts: list[dict[str, np.ndarray]] = []
    by_shape: dict[str, list[int]] = {}
    for r, p in enumerate(patrols):
        by_shape.setdefault(p.shape, []).append(r)
    for shape, robots in by_shape.items():
        vertices = np.stack([patrols[r].waypoints for r in robots])
        part = _patrol_observations(vertices, antenna_offsets(shape, sensing.antenna),
                                    sensing, arc_step)
        part["robot"] = np.asarray(robots)[part.pop("robot_local")]
        parts.append(part)
    if not parts:
        empty = np.empty(0)
        return Observations(np.empty(0, dtype=object), empty, np.empty((0, 2)),
                            np.empty((0, 2)), np.empty(0, dtype=int), np.empty(0, dtype="<U4"),
                            np.empty(0, dtype=int), np.empty(0, dtype=int))
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return Observations(cat["polygons"], cat["direction"], cat["apex"], cat["sweep"], cat["robot"],
                        cat["kind"], cat["element"], cat["antenna"])


def _interval_distance(start: np.ndarray, width: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Smallest angle modulo π between φ and any direction in [start, start + width]."""
    x = np.mod(np.asarray(phi) - start, np.pi)
    inside = x <= width
    return np.where(inside | (width >= np.pi), 0.0, np.minimum(x - width, np.pi - x))


def _wedge_pair(apex: np.ndarray, phi: np.ndarray, half_angle: float,
                reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Two triangles at ``apex`` covering bearings within ``half_angle`` of φ and φ + π."""
    side = reach / math.cos(half_angle)
    out = []
    for base in (phi, phi + np.pi):
        ring = np.stack([apex, apex + side * _unit(base - half_angle),
                         apex + side * _unit(base + half_angle)], axis=1)
        out.append(shapely.polygons(ring))
    return out[0], out[1]


def _chord_circles(v1: np.ndarray, v2: np.ndarray, theta: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres and radius of the two circles through V1, V2 on whose far arcs the chord
    V1V2 subtends ``theta`` (the inscribed-angle loci)."""
    chord = v2 - v1
    d = np.hypot(chord[:, 0], chord[:, 1])
    radius = d / (2.0 * math.sin(theta))
    offset = np.sqrt(np.maximum(radius**2 - (d / 2.0) ** 2, 0.0))
    normal = np.stack([-chord[:, 1], chord[:, 0]], axis=1) / d[:, None]
    mid = 0.5 * (v1 + v2)
    return mid + offset[:, None] * normal, mid - offset[:, None] * normal, radius


def _farthest_vertex(geoms: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Largest distance from each centre to a vertex of its geometry (0 for empty ones)."""
    coords, index = shapely.get_coordinates(geoms, return_index=True)
    out = np.zeros(len(geoms))
    if len(coords):
        np.maximum.at(out, index, np.hypot(*(coords - centres[index]).T))
    return out


def _apply_angle_test(region: np.ndarray, v1: np.ndarray, v2: np.ndarray,
                      theta: float) -> np.ndarray:
    """Keep the part of each region where lines through V1 and V2 meet at >= θ (mod π).

    That part is the symmetric difference of the two inscribed-angle discs.  Most regions
    lie wholly inside one disc and outside the other (kept whole) or inside both or
    neither (dropped); only the rest need the overlay with polygonised discs.
    """
    c1, c2, radius = _chord_circles(v1, v2, theta)
    in1 = _farthest_vertex(region, c1) <= radius
    in2 = _farthest_vertex(region, c2) <= radius
    out1 = shapely.distance(shapely.points(c1), region) >= radius
    out2 = shapely.distance(shapely.points(c2), region) >= radius
    region = region.copy()
    region[(in1 & in2) | (out1 & out2)] = _EMPTY
    hard = ~((in1 & out2) | (in2 & out1) | (in1 & in2) | (out1 & out2))
    hard &= ~shapely.is_empty(region)
    if hard.any():
        # Discs are clipped to each region's box first (a cheap, exact cut of a convex
        # polygon), so the overlays see a few arc chords instead of whole circles.
        x0, y0, x1, y1 = shapely.bounds(region[hard]).T
        discs = []
        for c in (c1, c2):
            disc = shapely.buffer(shapely.points(c[hard]), radius[hard], quad_segs=_DISC_QUAD_SEGS)
            discs.append(_areal(np.asarray([shapely.clip_by_rect(g, *b) for g, b in
                                            zip(disc, zip(x0, y0, x1, y1))], dtype=object)))
        ring = _areal(np.asarray(shapely.symmetric_difference(discs[0], discs[1], grid_size=_GRID),
                                 dtype=object))
        region[hard] = _intersection(region[hard], ring)
    return region


def pair_regions(obs: Observations, i: np.ndarray, j: np.ndarray, theta_min: float,
                 range_m: float) -> np.ndarray:
    """Where observations ``i[k]`` and ``j[k]`` together give two independent lines.

    Parameters
    ----------
    obs
        The observations.
    i, j
        Integer index arrays of equal length.
    theta_min
        Independence angle, radians.
    range_m
        Sensing range; bounds how far a turn's sector reaches from its apex.

    Returns
    -------
    ndarray
        (len(i),) shapely geometries, empty where the pair is never independent.
    """
    return _pair_regions(obs.polygons, obs.is_turn, obs.direction, obs.apex,
                         obs.sweep[:, None, :], np.asarray(i, dtype=int),
                         np.asarray(j, dtype=int), theta_min, range_m)


def _pair_regions(polygons: np.ndarray, is_turn: np.ndarray, direction: np.ndarray,
                  apex: np.ndarray, sweeps: np.ndarray, i: np.ndarray, j: np.ndarray,
                  theta_min: float, range_m: float) -> np.ndarray:
    """:func:`pair_regions` on sources that may each hold several observations.

    A source is one observation, or the union of several that give the same line (see
    :func:`_sources`): fixed ones with one direction, or turns at one apex.  ``sweeps`` is
    (m, A, 2): the bearing intervals (start, width) of a turn source's members, NaN
    padded; the wedge and disc cuts are skipped only when no pair of members needs them.
    """
    out = np.full(len(i), _EMPTY, dtype=object)
    if len(i) == 0:
        return out
    turn_i = is_turn[i]
    turn_j = is_turn[j]

    ff = ~turn_i & ~turn_j
    # Regular shapes at round rotations meet θmin exactly (a 30° triangle boresight
    # against a 45° square one); the tolerance decides such ties the same way whatever the
    # last bit of the directions computed from translated coordinates.
    ff[ff] = (angular_distance(direction[i[ff]], direction[j[ff]])
              >= theta_min - ANGLE_TIE_RAD)
    if ff.any():
        out[ff] = _intersection(polygons[i[ff]], polygons[j[ff]])

    tf = turn_i ^ turn_j
    if tf.any():
        t_idx = np.where(turn_i[tf], i[tf], j[tf])
        f_idx = np.where(turn_i[tf], j[tf], i[tf])
        region = _intersection(polygons[t_idx], polygons[f_idx])
        # The wedge only matters where a sector holds bearings within θmin of φ (mod π).
        sw = sweeps[t_idx]
        gap = _interval_distance(sw[..., 0], sw[..., 1], direction[f_idx][:, None])
        cut = np.nanmin(np.where(np.isnan(sw[..., 1]), np.inf, gap), axis=1)
        cut = (cut < theta_min - ANGLE_TIE_RAD) & ~shapely.is_empty(region)
        if cut.any():
            w1, w2 = _wedge_pair(apex[t_idx[cut]], direction[f_idx[cut]], theta_min,
                                 1.05 * range_m)
            part = region[cut]
            for wedge in (w1, w2):
                hit = shapely.intersects(part, wedge)
                part[hit] = _difference(part[hit], wedge[hit])
            region[cut] = part
        out[tf] = region

    tt = turn_i & turn_j
    if tt.any():
        v1 = apex[i[tt]]
        v2 = apex[j[tt]]
        distinct = np.hypot(*(v2 - v1).T) > 1e-9
        sel = np.flatnonzero(tt)[distinct]
        if len(sel):
            region = _intersection(polygons[i[sel]], polygons[j[sel]])
            # The angle between the two lines is bearing_i - bearing_j; it needs the disc test
            # only where that difference can come within θmin of 0 modulo π.
            si = sweeps[i[sel]][:, :, None, :]
            sj = sweeps[j[sel]][:, None, :, :]
            gap = _interval_distance(si[..., 0] - sj[..., 0] - sj[..., 1],
                                     si[..., 1] + sj[..., 1], 0.0)
            gap = np.where(np.isnan(si[..., 1] + sj[..., 1]), np.inf, gap)
            cut = gap.reshape(len(sel), -1).min(axis=1) < theta_min - ANGLE_TIE_RAD
            if cut.any():
                region[cut] = _apply_angle_test(region[cut], apex[i[sel[cut]]],
                                                apex[j[sel[cut]]], theta_min)
            out[sel] = region
    return out


@dataclass(frozen=True)
class _Sources:
    """Observations merged by the line they give; fields as in :class:`Observations`,
    with ``sweeps`` (m, A, 2) holding each turn source's member intervals."""

    polygons: np.ndarray
    is_turn: np.ndarray
    direction: np.ndarray
    apex: np.ndarray
    sweeps: np.ndarray
    robot: np.ndarray


def _sources(obs: Observations) -> _Sources:
    """Merge each robot's observations that give the same line.

    A pair's region depends on its two observations only through their polygons and
    lines: fixed lines by their direction, turn lines by their apex.  So the observations
    of one robot with one fixed direction (parallel edges of a shape, or two antennas whose
    boresights coincide modulo π) can be merged into their union, and so can the antennas
    of one turn: the pair regions of the merged sources are the unions of their members'
    pair regions, and there are several times fewer of them.  Directions within
    :data:`ANGLE_TIE_RAD` count as one.
    """
    keys: list[tuple] = []
    for k in range(len(obs)):
        r = int(obs.robot[k])
        if obs.is_turn[k]:
            keys.append((r, "turn", int(obs.element[k])))
            continue
        phi = float(obs.direction[k])
        for key in keys:
            if (key[0] == r and key[1] == "edge"
                    and angular_distance(key[2], phi) <= ANGLE_TIE_RAD):
                keys.append(key)
                break
        else:
            keys.append((r, "edge", phi))
    order: dict[tuple, list[int]] = {}
    for k, key in enumerate(keys):
        order.setdefault(key, []).append(k)
    members = list(order.values())
    width = max((len(m) for m in members), default=1)
    sweeps = np.full((len(members), width, 2), np.nan)
    polygons = np.empty(len(members), dtype=object)
    for g, m in enumerate(members):
        sweeps[g, :len(m)] = obs.sweep[m]
        polygons[g] = (obs.polygons[m[0]] if len(m) == 1
                       else shapely.union_all(obs.polygons[m], grid_size=_GRID))
    first = np.array([m[0] for m in members], dtype=int)
    return _Sources(polygons, obs.is_turn[first], obs.direction[first], obs.apex[first],
                    sweeps, obs.robot[first])


def _regions(obs: Observations, theta_min: float, range_m: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Robots of both sides and region of every overlapping pair of sources."""
    src = _sources(obs)
    tree = shapely.STRtree(src.polygons)
    i, j = tree.query(src.polygons, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]
    regions = _pair_regions(src.polygons, src.is_turn, src.direction, src.apex, src.sweeps,
                            i, j, theta_min, range_m)
    return src.robot[i], src.robot[j], regions


def _union(geoms: np.ndarray) -> shapely.Geometry:
    geoms = geoms[~shapely.is_empty(geoms)]
    if len(geoms) == 0:
        return _EMPTY
    return shapely.union_all(geoms, grid_size=_GRID)


def explicit_regions(obs: Observations, n_robots: int, sensing: Sensing
                     ) -> tuple[shapely.Geometry, ...]:
    """E_r for each robot: points two independent observations of robot r contain."""
    return coverage_from_observations(obs, n_robots, sensing).explicit


def triangulable_region(obs: Observations, sensing: Sensing) -> shapely.Geometry:
    """T: points two independent observations of any robots contain."""
    _, _, regions = _regions(obs, sensing.theta_min, sensing.range_m)
    return _union(regions)


def coverage_from_observations(obs: Observations, n_robots: int, sensing: Sensing) -> Coverage:
    """E_r for every robot and T, from observations already built."""
    ri, rj, regions = _regions(obs, sensing.theta_min, sensing.range_m)
    same = ri == rj
    explicit = tuple(_union(regions[same & (ri == r)]) for r in range(n_robots))
    cross = _union(regions[~same])
    joint = _union(np.array([*explicit, cross], dtype=object))
    return Coverage(explicit, joint, obs)


def coverage(patrols: Sequence[Patrol], sensing: Sensing, *,
             arc_step: float = math.radians(2.0)) -> Coverage:
    """Explicit regions E_r and the joint triangulable region T of a swarm.

    Parameters
    ----------
    patrols
        One patrol per robot.
    sensing
        Receiver model; ``sensing.theta_min`` is the independence angle.
    arc_step
        Polygonisation step of circular arcs, radians.

    Returns
    -------
    Coverage
        ``explicit[r]`` is E_r, ``joint`` is T.

    Examples
    --------
    >>> from geometry import Patrol, Sensing
    >>> s = 2.0
    >>> cov = coverage([Patrol("tri", (0.0, 0.0), 0.0, s)], Sensing.default("omni"))
    >>> round(cov.explicit[0].area / (3 ** 0.5 * s * s), 6)
    1.0
    """
    obs = observations(patrols, sensing, arc_step=arc_step)
    return coverage_from_observations(obs, len(patrols), sensing)
