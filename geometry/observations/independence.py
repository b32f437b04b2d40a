"""Where two observations give independent lines: the pair regions, with the wedge and
inscribed-angle cuts of turns."""

from __future__ import annotations

import math

import numpy as np
import shapely

from .angles import ANGLE_TIE_RAD, angular_distance, unit
from .overlay import EMPTY, GRID, areal, difference, intersection
from .polygons import Observations

__all__ = ["pair_regions", "source_pair_regions"]

# Disc polygons for the turn-turn test: 4 * 64 chords keep the sagitta below 1e-4 of the radius.
_DISC_QUAD_SEGS = 64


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
        ring = np.stack([apex, apex + side * unit(base - half_angle),
                         apex + side * unit(base + half_angle)], axis=1)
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
    region[(in1 & in2) | (out1 & out2)] = EMPTY
    hard = ~((in1 & out2) | (in2 & out1) | (in1 & in2) | (out1 & out2))
    hard &= ~shapely.is_empty(region)
    if hard.any():
        # Discs are clipped to each region's box first (a cheap, exact cut of a convex
        # polygon), so the overlays see a few arc chords instead of whole circles.
        x0, y0, x1, y1 = shapely.bounds(region[hard]).T
        discs = []
        for c in (c1, c2):
            disc = shapely.buffer(shapely.points(c[hard]), radius[hard], quad_segs=_DISC_QUAD_SEGS)
            discs.append(areal(np.asarray([shapely.clip_by_rect(g, *b) for g, b in
                                            zip(disc, zip(x0, y0, x1, y1))], dtype=object)))
        ring = areal(np.asarray(shapely.symmetric_difference(discs[0], discs[1], grid_size=GRID),
                                 dtype=object))
        region[hard] = intersection(region[hard], ring)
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
    return source_pair_regions(obs.polygons, obs.is_turn, obs.direction, obs.apex,
                         obs.sweep[:, None, :], np.asarray(i, dtype=int),
                         np.asarray(j, dtype=int), theta_min, range_m)


def source_pair_regions(polygons: np.ndarray, is_turn: np.ndarray, direction: np.ndarray,
                  apex: np.ndarray, sweeps: np.ndarray, i: np.ndarray, j: np.ndarray,
                  theta_min: float, range_m: float) -> np.ndarray:
    """:func:`pair_regions` on sources that may each hold several observations.

    A source is one observation, or the union of several that give the same line (see
    :func:`_sources`): fixed ones with one direction, or turns at one apex.  ``sweeps`` is
    (m, A, 2): the bearing intervals (start, width) of a turn source's members, NaN
    padded; the wedge and disc cuts are skipped only when no pair of members needs them.
    """
    out = np.full(len(i), EMPTY, dtype=object)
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
        out[ff] = intersection(polygons[i[ff]], polygons[j[ff]])

    tf = turn_i ^ turn_j
    if tf.any():
        t_idx = np.where(turn_i[tf], i[tf], j[tf])
        f_idx = np.where(turn_i[tf], j[tf], i[tf])
        region = intersection(polygons[t_idx], polygons[f_idx])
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
                part[hit] = difference(part[hit], wedge[hit])
            region[cut] = part
        out[tf] = region

    tt = turn_i & turn_j
    if tt.any():
        v1 = apex[i[tt]]
        v2 = apex[j[tt]]
        distinct = np.hypot(*(v2 - v1).T) > 1e-9
        sel = np.flatnonzero(tt)[distinct]
        if len(sel):
            region = intersection(polygons[i[sel]], polygons[j[sel]])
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
